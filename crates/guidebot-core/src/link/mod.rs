//! The serial link between a robot's two boards: the board that reads the sensors and drives
//! the wheels, and the board that runs the navigator (cargo feature `link`).
//!
//! Each [`Message`] travels as one frame: a version byte, a kind byte, the payload and a
//! CRC-32, COBS-encoded so that the only 0x00 on the wire is the delimiter that ends the frame
//! (`docs/link.md` has the byte layout). [`encode`] writes a frame into a caller's buffer;
//! [`Decoder`] takes the bytes one at a time, as a UART interrupt receives them, resyncs at the
//! next 0x00 after garbage and counts the frames it had to drop. [`LinkWatchdog`] tells the
//! wheel board when it has heard nothing valid for too long and must stop.
//!
//! ```
//! use guidebot_core::WheelSpeeds;
//! use guidebot_core::link::{Decoder, MAX_FRAME_LEN, Message, encode};
//!
//! let command = Message::Command(WheelSpeeds::new(4.0, 4.5));
//! let mut wire = [0u8; MAX_FRAME_LEN];
//! let len = encode(&command, &mut wire)?;
//! assert_eq!(wire[len - 1], 0x00, "a frame ends with its delimiter");
//!
//! // The other board: garbage on the line first, then the frame, byte by byte.
//! let mut decoder = Decoder::new();
//! let mut received = None;
//! for &byte in [0x13, 0x37, 0x00].iter().chain(&wire[..len]) {
//!     if let Some(Ok(message)) = decoder.push(byte) {
//!         received = Some(message);
//!     }
//! }
//! assert_eq!(received, Some(command));
//! assert_eq!(decoder.bad_frames(), 1, "the garbage counted as one bad frame");
//! # Ok::<(), guidebot_core::link::LinkError>(())
//! ```

mod decoder;
mod error;
mod frame;
mod message;
mod watchdog;

pub use decoder::Decoder;
pub use error::LinkError;
pub use frame::{MAX_FRAME_LEN, VERSION, decode, encode};
pub use message::{ErrorCode, ErrorReport, Kind, Message, Status};
pub use watchdog::{LinkState, LinkWatchdog};
