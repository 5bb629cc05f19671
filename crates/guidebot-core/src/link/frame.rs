//! A frame: `version, kind, payload, CRC-32 (little-endian)`, COBS-encoded and ended by 0x00.

use cobs::CobsEncoder;
use crc::{CRC_32_ISO_HDLC, Crc, Digest};

use super::error::LinkError;
use super::message::{Kind, MAX_PAYLOAD, Message, Sink};

/// The frame format version this code writes and reads.
pub const VERSION: u8 = 1;

/// Bytes of a frame before COBS: version and kind, then the CRC after the payload.
const HEADER: usize = 2;
const CRC_LEN: usize = 4;
/// The longest frame before COBS, bytes.
pub(super) const MAX_RAW_LEN: usize = HEADER + MAX_PAYLOAD + CRC_LEN;
/// The longest frame on the wire, COBS overhead and delimiter included, bytes: a buffer this
/// long holds any encoded message.
pub const MAX_FRAME_LEN: usize = cobs::max_encoding_length(MAX_RAW_LEN) + 1;

/// CRC-32/ISO-HDLC (the Ethernet and zlib CRC) over the version, kind and payload.
const CRC: Crc<u32> = Crc::<u32>::new(&CRC_32_ISO_HDLC);

/// COBS-encodes bytes into the output and checksums them on the way.
struct Writer<'a> {
    cobs: CobsEncoder<'a>,
    crc: Digest<'static, u32>,
}

impl Sink for Writer<'_> {
    fn put(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.crc.update(bytes);
        self.cobs.push(bytes).map_err(|_| LinkError::BufferTooSmall)
    }
}

/// Encodes a message as one frame, delimiter included, into `out`; returns the bytes written.
///
/// Fails if `out` is too short ([`MAX_FRAME_LEN`] bytes never are) or if a command or route
/// holds a non-finite number.
pub fn encode(message: &Message, out: &mut [u8]) -> Result<usize, LinkError> {
    let mut w = Writer { cobs: CobsEncoder::new(out), crc: CRC.digest() };
    w.put(&[VERSION, message.kind() as u8])?;
    message.write_payload(&mut w)?;
    let crc = w.crc.finalize();
    w.cobs.push(&crc.to_le_bytes()).map_err(|_| LinkError::BufferTooSmall)?;
    let len = w.cobs.finalize();
    // The encoder leaves the last code byte unwritten when it falls past the end: `len` then
    // exceeds the room there was, and no room is left for the delimiter either way.
    let delimiter = out.get_mut(len).ok_or(LinkError::BufferTooSmall)?;
    *delimiter = 0x00;
    Ok(len + 1)
}

/// Decodes one COBS frame (up to its 0x00 delimiter, or the whole slice without one) in
/// place: `frame` is left holding the decoded bytes.
pub fn decode(frame: &mut [u8]) -> Result<Message, LinkError> {
    let len = cobs::decode_in_place(frame).map_err(|_| LinkError::Framing)?;
    parse(frame.get(..len).ok_or(LinkError::Framing)?)
}

/// Checks and reads a frame already COBS-decoded.
pub(super) fn parse(raw: &[u8]) -> Result<Message, LinkError> {
    if raw.len() < HEADER + CRC_LEN {
        return Err(LinkError::Framing);
    }
    let (body, crc) = raw.split_at(raw.len() - CRC_LEN);
    let mut sent = [0u8; CRC_LEN];
    sent.copy_from_slice(crc);
    if CRC.checksum(body) != u32::from_le_bytes(sent) {
        return Err(LinkError::BadCrc);
    }
    let (&[version, kind], payload) = body.split_at(HEADER) else {
        return Err(LinkError::Framing);
    };
    if version != VERSION {
        return Err(LinkError::UnknownVersion(version));
    }
    let kind = Kind::from_byte(kind).ok_or(LinkError::UnknownKind(kind))?;
    Message::read_payload(kind, payload)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;
    use crate::kinematics::WheelSpeeds;
    use crate::navigator::{MAX_WAYPOINTS, Route};

    #[test]
    fn the_longest_message_fits_the_longest_frame() {
        let route = Route::from_points(&[Vec2::new(-1.5, 2.25); MAX_WAYPOINTS]).expect("fits");
        let mut out = [0u8; MAX_FRAME_LEN];
        let len = encode(&Message::Route(route.clone()), &mut out).expect("fits");
        assert!(len <= MAX_FRAME_LEN);
        assert_eq!(decode(&mut out[..len]), Ok(Message::Route(route)));
    }

    #[test]
    fn wire_sizes_are_as_docs_link_md_gives_them() {
        use crate::link::{ErrorCode, ErrorReport, LinkState, Status};
        use crate::{Behavior, sensors::SensorFrame};
        let wire = |message: Message| {
            let mut out = [0u8; MAX_FRAME_LEN];
            encode(&message, &mut out).expect("fits")
        };
        let mut frame = SensorFrame::empty();
        frame.ranges[..16].fill(1.0);
        assert_eq!(wire(Message::Sensors(frame)), 22 + 4 * 16);
        assert_eq!(wire(Message::Command(WheelSpeeds::new(1.0, 2.0))), 16);
        // COBS adds a byte for each run of 254 bytes without a zero: 1.0 has zero bytes,
        // 1.1 and -2.3 have none.
        let route = |p: usize, at: Vec2| Route::from_points(&[at; MAX_WAYPOINTS][..p]);
        let (zeros, no_zeros) = (Vec2::new(1.0, 1.0), Vec2::new(1.1, -2.3));
        assert_eq!(wire(Message::Route(route(64, zeros).expect("fits"))), 9 + 8 * 64);
        let longest = wire(Message::Route(route(64, no_zeros).expect("fits")));
        assert!((9 + 8 * 64 + 1..=MAX_FRAME_LEN).contains(&longest), "{longest}");
        assert_eq!(MAX_FRAME_LEN, 523);
        let status = Status {
            sequence: 1,
            behavior: Behavior::Blocked,
            link: LinkState::Lost,
            bad_frames: 2,
        };
        assert_eq!(wire(Message::Status(status)), 18);
        let report = ErrorReport { code: ErrorCode::Blocked, detail: 1 };
        assert_eq!(wire(Message::Error(report)), 13);
    }

    #[test]
    fn every_short_buffer_is_refused() {
        let command = Message::Command(WheelSpeeds::new(1.0, -2.0));
        let mut out = [0u8; MAX_FRAME_LEN];
        let len = encode(&command, &mut out).expect("fits");
        for short in 0..len {
            assert_eq!(encode(&command, &mut out[..short]), Err(LinkError::BufferTooSmall));
        }
    }

    #[test]
    fn crc_version_and_kind_are_checked_in_that_order() {
        let frame = |bytes: &[u8]| {
            let mut raw = [0u8; 16];
            raw[..bytes.len()].copy_from_slice(bytes);
            let crc = CRC.checksum(bytes).to_le_bytes();
            raw[bytes.len()..bytes.len() + 4].copy_from_slice(&crc);
            parse(&raw[..bytes.len() + 4])
        };
        assert_eq!(frame(&[2, 2, 0, 0, 0, 0, 0, 0, 0, 0]), Err(LinkError::UnknownVersion(2)));
        assert_eq!(frame(&[VERSION, 9]), Err(LinkError::UnknownKind(9)));
        assert_eq!(frame(&[VERSION, 2, 0]), Err(LinkError::Malformed(Kind::Command)));
        assert!(frame(&[VERSION, 2, 0, 0, 0, 0, 0, 0, 0, 0]).is_ok());
        assert_eq!(parse(&[VERSION, 2, 0, 0, 0, 0]), Err(LinkError::BadCrc));
        assert_eq!(parse(&[VERSION, 2, 0, 0, 0]), Err(LinkError::Framing));
    }

    #[test]
    fn a_non_finite_command_is_not_sent() {
        let mut out = [0u8; MAX_FRAME_LEN];
        let nan = Message::Command(WheelSpeeds::new(f32::NAN, 0.0));
        assert_eq!(encode(&nan, &mut out), Err(LinkError::Malformed(Kind::Command)));
    }
}
