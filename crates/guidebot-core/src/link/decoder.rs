//! The receiving end: frames out of a byte stream, one byte at a time.

use super::error::LinkError;
use super::frame::{MAX_FRAME_LEN, parse};
use super::message::Message;

/// Collects bytes up to each 0x00 delimiter and reads the frame they make, in a fixed buffer
/// of [`MAX_FRAME_LEN`] bytes: small and bounded enough for a UART receive interrupt.
///
/// Garbage on the line (noise, a frame cut short, the middle of a frame at power-up) costs
/// the frame it lands in, and nothing after the next delimiter: each dropped frame is counted.
#[derive(Debug, Clone)]
pub struct Decoder {
    buffer: [u8; MAX_FRAME_LEN],
    len: usize,
    /// More bytes came than the buffer holds: the rest of this frame is skipped.
    overflowed: bool,
    frames: u32,
    bad_frames: u32,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// A decoder that has seen nothing yet.
    pub const fn new() -> Self {
        Self { buffer: [0; MAX_FRAME_LEN], len: 0, overflowed: false, frames: 0, bad_frames: 0 }
    }

    /// Takes one received byte: at a delimiter that ends a frame, gives the message read or
    /// why none could be; `None` otherwise (bytes of a frame, or a delimiter after nothing).
    pub fn push(&mut self, byte: u8) -> Option<Result<Message, LinkError>> {
        if byte != 0x00 {
            match self.buffer.get_mut(self.len) {
                Some(slot) if !self.overflowed => {
                    *slot = byte;
                    self.len += 1;
                }
                _ => self.overflowed = true,
            }
            return None;
        }
        let (len, overflowed) = (self.len, self.overflowed);
        self.len = 0;
        self.overflowed = false;
        if len == 0 && !overflowed {
            // Delimiters back to back: the line idles, or a sender flushes the receiver.
            return None;
        }
        let result = if overflowed {
            Err(LinkError::FrameTooLong)
        } else {
            let frame = &mut self.buffer[..len];
            cobs::decode_in_place(frame)
                .map_err(|_| LinkError::Framing)
                .and_then(|n| parse(frame.get(..n).ok_or(LinkError::Framing)?))
        };
        match result {
            Ok(_) => self.frames = self.frames.wrapping_add(1),
            Err(_) => self.bad_frames = self.bad_frames.wrapping_add(1),
        }
        Some(result)
    }

    /// Frames read so far, wrapping.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Frames dropped so far (corrupted, cut short, too long or not understood), wrapping.
    pub fn bad_frames(&self) -> u32 {
        self.bad_frames
    }

    /// Forgets the frame being received (the counts are kept).
    pub fn clear(&mut self) {
        self.len = 0;
        self.overflowed = false;
    }
}

#[cfg(test)]
mod tests {
    use super::super::encode;
    use super::*;
    use crate::kinematics::WheelSpeeds;

    type Results = heapless::Vec<Result<Message, LinkError>, 4>;

    /// What the decoder gives for the bytes (at most four results).
    fn feed(decoder: &mut Decoder, bytes: &[u8]) -> Results {
        let mut results = Results::new();
        for result in bytes.iter().filter_map(|&b| decoder.push(b)) {
            results.push(result).expect("at most four frames");
        }
        results
    }

    fn frame(message: &Message) -> ([u8; MAX_FRAME_LEN], usize) {
        let mut out = [0u8; MAX_FRAME_LEN];
        let len = encode(message, &mut out).expect("fits");
        (out, len)
    }

    #[test]
    fn an_overlong_frame_is_one_bad_frame_and_the_next_is_read() {
        let mut decoder = Decoder::new();
        for _ in 0..MAX_FRAME_LEN + 10 {
            assert_eq!(decoder.push(0x55), None);
        }
        assert_eq!(decoder.push(0x00), Some(Err(LinkError::FrameTooLong)));
        let command = Message::Command(WheelSpeeds::new(3.0, 3.0));
        let (bytes, len) = frame(&command);
        assert_eq!(feed(&mut decoder, &bytes[..len]), [Ok(command)]);
        assert_eq!((decoder.frames(), decoder.bad_frames()), (1, 1));
    }

    #[test]
    fn a_corrupted_byte_costs_its_frame_only() {
        let command = Message::Command(WheelSpeeds::new(-1.0, 2.0));
        let (bytes, len) = frame(&command);
        let mut decoder = Decoder::new();
        for i in 0..len - 1 {
            let mut corrupted = bytes;
            corrupted[i] ^= 0x10;
            let first = feed(&mut decoder, &corrupted[..len]);
            // A byte turned to 0x00 splits the frame in two: both halves are dropped.
            assert!(!first.is_empty() && first.iter().all(Result::is_err), "byte {i}: {first:?}");
            assert_eq!(feed(&mut decoder, &bytes[..len]), [Ok(command.clone())]);
        }
        assert!(decoder.bad_frames() as usize >= len - 1);
        assert_eq!(decoder.frames() as usize, len - 1);
    }
}
