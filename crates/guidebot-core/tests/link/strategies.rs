//! Messages of every kind, and the frames they make.

use guidebot_core::link::{
    ErrorCode, ErrorReport, LinkState, MAX_FRAME_LEN, Message, Status, encode,
};
use guidebot_core::{
    Behavior, EncoderCounts, MAX_RANGE_SENSORS, MAX_WAYPOINTS, Route, SensorFrame, Vec2,
    WheelSpeeds,
};
use proptest::prelude::*;
use proptest::test_runner::Config;

/// `PROPTEST_CASES` cases if set, else `default`.
pub(crate) fn cases(default: u32) -> Config {
    let from_env = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok());
    Config { cases: from_env.unwrap_or(default), ..Config::default() }
}

/// Any f32 bit pattern: NaNs of every payload, infinities, subnormals, signed zeros.
fn any_bits() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => -5.0f32..5.0,
        1 => any::<u32>().prop_map(f32::from_bits),
        1 => Just(f32::NAN),
        1 => Just(-0.0f32),
    ]
}

/// Any finite f32 (mapped, not filtered: a million cases would reject too many).
fn finite() -> impl Strategy<Value = f32> {
    any_bits().prop_map(|x| if x.is_finite() { x } else { f32::MAX })
}

pub(crate) fn sensors() -> impl Strategy<Value = SensorFrame> {
    (
        proptest::option::of((any::<i32>(), any::<i32>())),
        proptest::option::of(any_bits()),
        proptest::collection::vec(any_bits(), MAX_RANGE_SENSORS),
    )
        .prop_map(|(encoders, compass, ranges)| {
            let mut frame = SensorFrame::empty();
            frame.encoders = encoders.map(|(l, r)| EncoderCounts::new(l, r));
            frame.compass = compass;
            frame.ranges.copy_from_slice(&ranges);
            frame
        })
}

pub(crate) fn command() -> impl Strategy<Value = WheelSpeeds> {
    (finite(), finite()).prop_map(|(left, right)| WheelSpeeds::new(left, right))
}

pub(crate) fn route(max_points: usize) -> impl Strategy<Value = Route> {
    proptest::collection::vec((finite(), finite()), 0..=max_points.min(MAX_WAYPOINTS)).prop_map(
        |points| {
            let points: Vec<Vec2> = points.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
            Route::from_points(&points).expect("at most MAX_WAYPOINTS")
        },
    )
}

pub(crate) fn status() -> impl Strategy<Value = Status> {
    let link = prop_oneof![Just(LinkState::Alive), Just(LinkState::Lost)];
    (any::<u32>(), proptest::sample::select(&Behavior::ALL[..]), link, any::<u32>()).prop_map(
        |(sequence, behavior, link, bad_frames)| Status { sequence, behavior, link, bad_frames },
    )
}

pub(crate) fn error() -> impl Strategy<Value = ErrorReport> {
    (proptest::sample::select(&ErrorCode::ALL[..]), any::<u32>())
        .prop_map(|(code, detail)| ErrorReport { code, detail })
}

/// A message of any kind; routes of at most `max_points` points.
pub(crate) fn message(max_points: usize) -> impl Strategy<Value = Message> {
    prop_oneof![
        sensors().prop_map(Message::Sensors),
        command().prop_map(Message::Command),
        route(max_points).prop_map(Message::Route),
        status().prop_map(Message::Status),
        error().prop_map(Message::Error),
    ]
}

/// The frame a message makes on the wire, delimiter included.
pub(crate) fn frame(message: &Message) -> Vec<u8> {
    let mut out = [0u8; MAX_FRAME_LEN];
    let len = encode(message, &mut out).expect("any message fits MAX_FRAME_LEN");
    out[..len].to_vec()
}

/// Whether a message read back is the one sent: bit for bit, except that a range sent as a
/// NaN (which trailing NaNs are not) may come back as another NaN.
pub(crate) fn same(sent: &Message, read: &Message) -> bool {
    match (sent, read) {
        (Message::Sensors(a), Message::Sensors(b)) => {
            let bits = |x: Option<f32>| x.map(f32::to_bits);
            a.encoders == b.encoders
                && bits(a.compass) == bits(b.compass)
                && a.ranges
                    .iter()
                    .zip(&b.ranges)
                    .all(|(x, y)| if x.is_nan() { y.is_nan() } else { x.to_bits() == y.to_bits() })
        }
        (Message::Command(a), Message::Command(b)) => {
            (a.left.to_bits(), a.right.to_bits()) == (b.left.to_bits(), b.right.to_bits())
        }
        (Message::Route(a), Message::Route(b)) => {
            let bits = |r: &Route| {
                r.points().iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect::<Vec<_>>()
            };
            bits(a) == bits(b)
        }
        (a, b) => a == b,
    }
}
