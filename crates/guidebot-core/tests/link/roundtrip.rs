//! Every kind of message reads back as it was written, from a buffer and byte by byte.

use guidebot_core::link::{Decoder, Kind, LinkError, MAX_FRAME_LEN, Message, decode, encode};
use guidebot_core::{MAX_WAYPOINTS, Route, Vec2, WheelSpeeds};
use proptest::prelude::*;

use crate::strategies::{self, cases, frame, same};

/// Encodes, checks the framing, and decodes both ways.
fn round_trip(message: &Message) -> Result<(), TestCaseError> {
    let mut bytes = frame(message);
    prop_assert!(bytes.len() <= MAX_FRAME_LEN);
    let zeros = bytes.iter().filter(|&&b| b == 0).count();
    prop_assert_eq!((zeros, bytes.last()), (1, Some(&0)), "one delimiter, at the end");
    let mut decoder = Decoder::new();
    let streamed: Vec<_> = bytes.iter().filter_map(|&b| decoder.push(b)).collect();
    prop_assert_eq!(streamed.len(), 1);
    let streamed = streamed[0].as_ref().map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert!(same(message, streamed), "{:?}\nstreamed back as\n{:?}", message, streamed);
    let read = decode(&mut bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert!(same(message, &read), "{:?}\nread back as\n{:?}", message, read);
    prop_assert_eq!(read.kind(), message.kind());
    Ok(())
}

proptest! {
    #![proptest_config(cases(2_000))]

    #[test]
    fn sensor_frames_read_back(frame in strategies::sensors()) {
        round_trip(&Message::Sensors(frame))?;
    }

    #[test]
    fn commands_read_back(wheels in strategies::command()) {
        round_trip(&Message::Command(wheels))?;
    }

    #[test]
    fn routes_read_back(route in strategies::route(MAX_WAYPOINTS)) {
        round_trip(&Message::Route(route))?;
    }

    #[test]
    fn statuses_read_back(status in strategies::status()) {
        round_trip(&Message::Status(status))?;
    }

    #[test]
    fn errors_read_back(report in strategies::error()) {
        round_trip(&Message::Error(report))?;
    }
}

#[test]
fn what_would_not_read_back_is_not_sent() {
    let mut out = [0u8; MAX_FRAME_LEN];
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let command = Message::Command(WheelSpeeds::new(1.0, bad));
        assert_eq!(encode(&command, &mut out), Err(LinkError::Malformed(Kind::Command)));
        let route = Route::from_points(&[Vec2::new(0.0, 0.0), Vec2::new(bad, 1.0)]).expect("fits");
        assert_eq!(
            encode(&Message::Route(route), &mut out),
            Err(LinkError::Malformed(Kind::Route))
        );
    }
}
