//! Why a frame could not be written or read.

use core::fmt;

use super::message::Kind;

/// Why a frame could not be encoded or decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkError {
    /// The output buffer cannot hold the encoded frame ([`MAX_FRAME_LEN`] bytes always can).
    ///
    /// [`MAX_FRAME_LEN`]: super::MAX_FRAME_LEN
    BufferTooSmall,
    /// More bytes arrived before a delimiter than the longest frame holds: they were dropped.
    FrameTooLong,
    /// The bytes are not a COBS frame, or too few for a header and a CRC.
    Framing,
    /// The CRC does not match: the frame was corrupted on the way.
    BadCrc,
    /// The frame is of a format version this code does not know.
    UnknownVersion(u8),
    /// The frame's kind byte names no message.
    UnknownKind(u8),
    /// The payload's length or values are not what its kind allows.
    Malformed(Kind),
}

impl LinkError {
    /// A stable number for the error, as an [`ErrorReport`](super::ErrorReport) carries it.
    pub const fn code(self) -> u32 {
        match self {
            LinkError::BufferTooSmall => 1,
            LinkError::FrameTooLong => 2,
            LinkError::Framing => 3,
            LinkError::BadCrc => 4,
            LinkError::UnknownVersion(_) => 5,
            LinkError::UnknownKind(_) => 6,
            LinkError::Malformed(_) => 7,
        }
    }
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::BufferTooSmall => f.write_str("the buffer is too small for the frame"),
            LinkError::FrameTooLong => f.write_str("the frame is longer than any message"),
            LinkError::Framing => f.write_str("the bytes are not a COBS frame with a header"),
            LinkError::BadCrc => f.write_str("the frame's CRC does not match"),
            LinkError::UnknownVersion(v) => write!(f, "unknown link format version {v}"),
            LinkError::UnknownKind(k) => write!(f, "unknown message kind {k}"),
            LinkError::Malformed(kind) => write!(f, "malformed {} payload", kind.name()),
        }
    }
}

impl core::error::Error for LinkError {}
