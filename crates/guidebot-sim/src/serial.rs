//! The serial line between a robot's two boards as a scenario's `[link]` table describes it:
//! bytes take their time on the wire, and some are corrupted, lost, delayed or cut off.

use std::collections::VecDeque;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Bits a byte takes on the wire: 8N1 framing, a start bit, eight data bits, a stop bit.
const BITS_PER_BYTE: f64 = 10.0;

/// A serial line between the wheel board and the navigator board (`[link]` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SerialLink {
    /// Line speed, bit/s (8N1: ten bits a byte).
    pub baud: u32,
    /// Probability that a byte arrives with some of its bits flipped, 0-1.
    pub byte_error_rate: f32,
    /// Probability that a byte is lost on the way, 0-1.
    pub dropped_byte_rate: f32,
    /// Delay from a byte leaving one board to its reaching the other, s.
    pub latency: f32,
    /// Time from which no byte passes either way, s (none: the line holds).
    pub cut_time: Option<f32>,
    /// The wheel board's link watchdog: it stops the wheels after this long with no valid
    /// frame, s.
    pub watchdog_timeout: f32,
}

impl Default for SerialLink {
    fn default() -> Self {
        Self {
            baud: 115_200,
            byte_error_rate: 0.0,
            dropped_byte_rate: 0.0,
            latency: 0.0,
            cut_time: None,
            watchdog_timeout: 0.25,
        }
    }
}

impl SerialLink {
    /// Whether a run's seed changes what the line does to the bytes.
    pub fn is_random(&self) -> bool {
        self.byte_error_rate > 0.0 || self.dropped_byte_rate > 0.0
    }
}

/// What a run's line did to the first robot's frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkTally {
    /// Frames the two boards' decoders dropped as bad (corrupted, cut short, garbled).
    pub bad_frames: u32,
    /// Frames not sent because the line was still busy with the one before.
    pub skipped_frames: u32,
}

/// One direction of the line: a transmitter sending a frame at a time, and the bytes on
/// their way, each with the time it arrives.
#[derive(Debug, Clone)]
pub(crate) struct Wire {
    link: SerialLink,
    /// Time one byte takes on the wire, s.
    byte_time: f64,
    /// When the transmitter is done with the bytes it has, s.
    free_at: f64,
    in_flight: VecDeque<(f64, u8)>,
    rng: ChaCha8Rng,
    /// Frames not sent because the line was still busy with an earlier one.
    skipped: u32,
}

impl Wire {
    /// A line as `link` describes it, drawing its faults from `seed` on `stream`.
    pub(crate) fn new(link: SerialLink, seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self {
            link,
            byte_time: BITS_PER_BYTE / f64::from(link.baud.max(1)),
            free_at: f64::NEG_INFINITY,
            in_flight: VecDeque::new(),
            rng,
            skipped: 0,
        }
    }

    /// Starts sending a frame at `now`, s; a frame written while the last one is still going
    /// out is skipped, as firmware that always sends the newest reading would. Returns
    /// whether it was sent.
    pub(crate) fn send(&mut self, now: f64, frame: &[u8]) -> bool {
        if self.free_at > now {
            self.skipped = self.skipped.wrapping_add(1);
            return false;
        }
        let cut = self.link.cut_time.map_or(f64::INFINITY, f64::from);
        let latency = f64::from(self.link.latency);
        for (i, &byte) in frame.iter().enumerate() {
            let sent = now + (i + 1) as f64 * self.byte_time;
            let dropped = self.rng.random::<f32>() < self.link.dropped_byte_rate;
            let corrupted = self.rng.random::<f32>() < self.link.byte_error_rate;
            let flips = self.rng.random_range(1..=u8::MAX);
            if dropped || sent >= cut {
                continue;
            }
            let byte = if corrupted { byte ^ flips } else { byte };
            self.in_flight.push_back((sent + latency, byte));
        }
        self.free_at = now + frame.len() as f64 * self.byte_time;
        true
    }

    /// The next byte to arrive by `until`, s, with the time it arrives.
    pub(crate) fn receive(&mut self, until: f64) -> Option<(f64, u8)> {
        let &(at, _) = self.in_flight.front()?;
        if at <= until { self.in_flight.pop_front() } else { None }
    }

    /// Frames skipped so far because the line was busy.
    pub(crate) fn skipped(&self) -> u32 {
        self.skipped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_take_ten_bits_each_then_the_latency() {
        let link = SerialLink { baud: 10_000, latency: 0.5, ..SerialLink::default() };
        let mut wire = Wire::new(link, 1, 0);
        assert!(wire.send(1.0, &[7, 8]));
        assert!(!wire.send(1.0015, &[9]), "the line is busy for 2 ms");
        assert_eq!(wire.skipped(), 1);
        assert_eq!(wire.receive(1.5009), None);
        let (at, byte) = wire.receive(2.0).expect("arrived");
        assert!((at - 1.501).abs() < 1e-9 && byte == 7, "{at} {byte}");
        let (at, byte) = wire.receive(2.0).expect("arrived");
        assert!((at - 1.502).abs() < 1e-9 && byte == 8, "{at} {byte}");
        assert!(wire.send(1.002, &[9]), "free again");
    }

    #[test]
    fn a_cut_line_passes_nothing_after_the_cut() {
        let link = SerialLink { baud: 1000, cut_time: Some(0.025), ..SerialLink::default() };
        let mut wire = Wire::new(link, 1, 0);
        wire.send(0.0, &[1, 2, 3, 4]);
        let arrived: Vec<u8> = std::iter::from_fn(|| wire.receive(1.0)).map(|(_, b)| b).collect();
        assert_eq!(arrived, [1, 2], "bytes done at 10 and 20 ms pass; at 30 and 40 ms, not");
    }

    #[test]
    fn errors_and_drops_come_at_their_rates() {
        let link =
            SerialLink { byte_error_rate: 0.1, dropped_byte_rate: 0.05, ..SerialLink::default() };
        let mut wire = Wire::new(link, 3, 0);
        let sent = [0x5Au8; 20_000];
        wire.send(0.0, &sent);
        let arrived: Vec<u8> = std::iter::from_fn(|| wire.receive(10.0)).map(|(_, b)| b).collect();
        let lost = sent.len() - arrived.len();
        let wrong = arrived.iter().filter(|&&b| b != 0x5A).count();
        assert!((900..1100).contains(&lost), "{lost} lost");
        assert!((1700..2100).contains(&wrong), "{wrong} corrupted");
    }
}
