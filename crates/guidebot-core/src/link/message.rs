//! The messages the boards exchange and their payloads' byte layout (little-endian).

use crate::automaton::Behavior;
use crate::geometry::Vec2;
use crate::kinematics::WheelSpeeds;
use crate::navigator::{MAX_WAYPOINTS, Route};
use crate::odometry::EncoderCounts;
use crate::sensors::{MAX_RANGE_SENSORS, SensorFrame};

use super::error::LinkError;
use super::watchdog::LinkState;

/// Bytes of a sensor payload before its ranges: flags, two encoder counts, compass, count.
const SENSORS_HEADER: usize = 14;
/// Sensor payload flag: the encoder counts are present.
const HAS_ENCODERS: u8 = 0b01;
/// Sensor payload flag: the compass heading is present.
const HAS_COMPASS: u8 = 0b10;

/// The longest payload, bytes: a full route's, or a sensor frame's with every range sent.
pub(super) const MAX_PAYLOAD: usize = {
    let route = 1 + 8 * MAX_WAYPOINTS;
    let sensors = SENSORS_HEADER + 4 * MAX_RANGE_SENSORS;
    if route > sensors { route } else { sensors }
};

/// What a frame carries, as its kind byte names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    /// A [`Message::Sensors`].
    Sensors = 1,
    /// A [`Message::Command`].
    Command = 2,
    /// A [`Message::Route`].
    Route = 3,
    /// A [`Message::Status`].
    Status = 4,
    /// A [`Message::Error`].
    Error = 5,
}

impl Kind {
    /// Every kind, in byte order.
    pub const ALL: [Kind; 5] =
        [Kind::Sensors, Kind::Command, Kind::Route, Kind::Status, Kind::Error];

    /// The kind a frame's kind byte names, if any.
    pub const fn from_byte(byte: u8) -> Option<Kind> {
        match byte {
            1 => Some(Kind::Sensors),
            2 => Some(Kind::Command),
            3 => Some(Kind::Route),
            4 => Some(Kind::Status),
            5 => Some(Kind::Error),
            _ => None,
        }
    }

    /// A short lowercase name.
    pub const fn name(self) -> &'static str {
        match self {
            Kind::Sensors => "sensors",
            Kind::Command => "command",
            Kind::Route => "route",
            Kind::Status => "status",
            Kind::Error => "error",
        }
    }
}

/// One message between the boards.
// A route is as large as it is, and without an allocator it travels by value.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// One tick's sensor readings, wheel board to navigator board. Trailing ranges that are
    /// NaN are not sent, and read back as NaN.
    Sensors(SensorFrame),
    /// Wheel set-points to drive, rad/s, navigator board to wheel board; finite.
    Command(WheelSpeeds),
    /// A new route to drive: waypoints then the goal, world frame, m; finite.
    Route(Route),
    /// A heartbeat saying how the sending board is doing.
    Status(Status),
    /// Something went wrong on the sending board.
    Error(ErrorReport),
}

/// A board's heartbeat.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Status {
    /// The sender's count of status messages, wrapping: a gap shows lost heartbeats.
    pub sequence: u32,
    /// The behavior the navigator runs (the wheel board repeats the last one it heard).
    pub behavior: Behavior,
    /// What the sender's link watchdog says.
    pub link: LinkState,
    /// Frames the sender's decoder has dropped so far, wrapping.
    pub bad_frames: u32,
}

/// What went wrong, with a number whose meaning depends on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum ErrorCode {
    /// The link watchdog stopped the robot; detail: how long nothing valid came, ms.
    LinkLost = 1,
    /// A frame could not be read; detail: its [`LinkError::code`].
    BadFrame = 2,
    /// The navigator refused a route update; detail: the index of the first bad point.
    RouteRejected = 3,
    /// The navigator gave up on its goal; detail: 0 unreachable, 1 boxed in.
    Blocked = 4,
}

impl ErrorCode {
    /// Every code, in byte order.
    pub const ALL: [ErrorCode; 4] =
        [ErrorCode::LinkLost, ErrorCode::BadFrame, ErrorCode::RouteRejected, ErrorCode::Blocked];

    /// The code a byte names, if any.
    pub const fn from_byte(byte: u8) -> Option<ErrorCode> {
        match byte {
            1 => Some(ErrorCode::LinkLost),
            2 => Some(ErrorCode::BadFrame),
            3 => Some(ErrorCode::RouteRejected),
            4 => Some(ErrorCode::Blocked),
            _ => None,
        }
    }
}

/// An error a board reports to the other.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ErrorReport {
    /// What went wrong.
    pub code: ErrorCode,
    /// A number saying more, as [`ErrorCode`]'s variants document.
    pub detail: u32,
}

/// Where a payload's bytes go as they are written.
pub(super) trait Sink {
    /// Appends bytes, or fails if there is no room.
    fn put(&mut self, bytes: &[u8]) -> Result<(), LinkError>;
}

impl Message {
    /// The kind byte that goes with the message.
    pub const fn kind(&self) -> Kind {
        match self {
            Message::Sensors(_) => Kind::Sensors,
            Message::Command(_) => Kind::Command,
            Message::Route(_) => Kind::Route,
            Message::Status(_) => Kind::Status,
            Message::Error(_) => Kind::Error,
        }
    }

    /// Writes the payload; a non-finite command or route point is refused as malformed, so
    /// that everything written reads back.
    pub(super) fn write_payload(&self, out: &mut impl Sink) -> Result<(), LinkError> {
        let malformed = Err(LinkError::Malformed(self.kind()));
        match self {
            Message::Sensors(frame) => {
                let encoders = frame.encoders.unwrap_or_default();
                let flags = (u8::from(frame.encoders.is_some()) * HAS_ENCODERS)
                    | (u8::from(frame.compass.is_some()) * HAS_COMPASS);
                let sent = frame.ranges.iter().rposition(|r| !r.is_nan()).map_or(0, |i| i + 1);
                out.put(&[flags])?;
                out.put(&encoders.left.to_le_bytes())?;
                out.put(&encoders.right.to_le_bytes())?;
                out.put(&frame.compass.unwrap_or(0.0).to_le_bytes())?;
                out.put(&[sent as u8])?;
                for range in &frame.ranges[..sent] {
                    out.put(&range.to_le_bytes())?;
                }
            }
            Message::Command(wheels) => {
                if !(wheels.left.is_finite() && wheels.right.is_finite()) {
                    return malformed;
                }
                out.put(&wheels.left.to_le_bytes())?;
                out.put(&wheels.right.to_le_bytes())?;
            }
            Message::Route(route) => {
                let points = route.points();
                if !points.iter().all(|p| p.x.is_finite() && p.y.is_finite()) {
                    return malformed;
                }
                out.put(&[points.len() as u8])?;
                for p in points {
                    out.put(&p.x.to_le_bytes())?;
                    out.put(&p.y.to_le_bytes())?;
                }
            }
            Message::Status(status) => {
                out.put(&status.sequence.to_le_bytes())?;
                out.put(&[status.behavior.index() as u8, status.link as u8])?;
                out.put(&status.bad_frames.to_le_bytes())?;
            }
            Message::Error(report) => {
                out.put(&[report.code as u8])?;
                out.put(&report.detail.to_le_bytes())?;
            }
        }
        Ok(())
    }

    /// Reads a payload of `kind`: every byte must be accounted for.
    pub(super) fn read_payload(kind: Kind, payload: &[u8]) -> Result<Message, LinkError> {
        let mut r = Reader(payload);
        let message = read(kind, &mut r);
        match message {
            Some(message) if r.0.is_empty() => Ok(message),
            _ => Err(LinkError::Malformed(kind)),
        }
    }
}

/// The body of [`Message::read_payload`]: `None` for any payload its kind does not allow.
fn read(kind: Kind, r: &mut Reader<'_>) -> Option<Message> {
    Some(match kind {
        Kind::Sensors => {
            let flags = r.u8()?;
            let (left, right, compass, sent) = (r.i32()?, r.i32()?, r.f32()?, r.u8()?);
            if flags & !(HAS_ENCODERS | HAS_COMPASS) != 0 || usize::from(sent) > MAX_RANGE_SENSORS {
                return None;
            }
            let mut frame = SensorFrame::empty();
            frame.encoders = (flags & HAS_ENCODERS != 0).then_some(EncoderCounts::new(left, right));
            frame.compass = (flags & HAS_COMPASS != 0).then_some(compass);
            for range in &mut frame.ranges[..usize::from(sent)] {
                *range = r.f32()?;
            }
            Message::Sensors(frame)
        }
        Kind::Command => {
            let wheels = WheelSpeeds::new(r.f32()?, r.f32()?);
            let finite = wheels.left.is_finite() && wheels.right.is_finite();
            finite.then_some(Message::Command(wheels))?
        }
        Kind::Route => {
            let count = usize::from(r.u8()?);
            let mut route = Route::new();
            for _ in 0..count {
                let point = Vec2::new(r.f32()?, r.f32()?);
                if !(point.x.is_finite() && point.y.is_finite()) {
                    return None;
                }
                route.push(point).ok()?;
            }
            Message::Route(route)
        }
        Kind::Status => {
            let sequence = r.u32()?;
            let behavior = *Behavior::ALL.get(usize::from(r.u8()?))?;
            let link = LinkState::from_byte(r.u8()?)?;
            Message::Status(Status { sequence, behavior, link, bad_frames: r.u32()? })
        }
        Kind::Error => {
            let code = ErrorCode::from_byte(r.u8()?)?;
            Message::Error(ErrorReport { code, detail: r.u32()? })
        }
    })
}

/// Reads little-endian fields off the front of a payload.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.0.split_first_chunk::<N>()?;
        self.0 = rest;
        Some(*head)
    }

    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|[b]| b)
    }

    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }

    fn i32(&mut self) -> Option<i32> {
        self.take().map(i32::from_le_bytes)
    }

    fn f32(&mut self) -> Option<f32> {
        self.take().map(f32::from_le_bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_payload_is_the_header_and_the_ranges_sent() {
        let mut frame = SensorFrame::empty();
        frame.ranges[2] = 0.5;
        struct Count(usize);
        impl Sink for Count {
            fn put(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
                self.0 += bytes.len();
                Ok(())
            }
        }
        let mut count = Count(0);
        Message::Sensors(frame).write_payload(&mut count).expect("no limit");
        assert_eq!(count.0, SENSORS_HEADER + 3 * 4, "ranges up to the last one not NaN");
    }

    #[test]
    fn a_payload_with_bytes_left_over_or_missing_is_malformed() {
        let command = [0u8; 8];
        assert!(Message::read_payload(Kind::Command, &command).is_ok());
        for bad in [&command[..7], &[0u8; 9][..]] {
            let e = Message::read_payload(Kind::Command, bad);
            assert_eq!(e, Err(LinkError::Malformed(Kind::Command)));
        }
        // A status naming no behavior; a route of more points than a route holds.
        let status = [0, 0, 0, 0, Behavior::ALL.len() as u8, 0, 0, 0, 0, 0];
        assert!(Message::read_payload(Kind::Status, &status).is_err());
        let mut route = [0u8; MAX_PAYLOAD + 8];
        route[0] = MAX_WAYPOINTS as u8 + 1;
        assert!(Message::read_payload(Kind::Route, &route).is_err());
    }

    #[test]
    fn every_kind_byte_reads_back() {
        for kind in Kind::ALL {
            assert_eq!(Kind::from_byte(kind as u8), Some(kind));
        }
        assert_eq!(Kind::from_byte(0), None);
        assert_eq!(Kind::from_byte(6), None);
    }
}
