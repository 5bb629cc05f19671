//! The link watchdog: no valid frame for too long, and the wheels must stop.

/// What the link watchdog says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum LinkState {
    /// A valid frame came within the timeout.
    Alive = 0,
    /// Nothing valid for the timeout (or nothing yet): the robot must stop.
    Lost = 1,
}

impl LinkState {
    /// The state a status byte names, if any.
    pub const fn from_byte(byte: u8) -> Option<LinkState> {
        match byte {
            0 => Some(LinkState::Alive),
            1 => Some(LinkState::Lost),
            _ => None,
        }
    }
}

/// Times the silence since the last valid frame, fed the time step and whether one came.
///
/// It starts lost (a board that has heard nothing does not drive) and is alive again as soon
/// as a valid frame comes: a noisy line makes the robot pause, not give up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkWatchdog {
    /// How long the link may be silent, s.
    timeout: f32,
    /// Time since the last valid frame, s (infinite before the first).
    silence: f32,
}

impl LinkWatchdog {
    /// A watchdog allowing `timeout` s of silence; a timeout that is not a positive number
    /// never lets the robot drive.
    pub fn new(timeout: f32) -> Self {
        let timeout = if timeout > 0.0 { timeout } else { 0.0 };
        Self { timeout, silence: f32::INFINITY }
    }

    /// Takes in `dt` s in which a valid frame did (or did not) come; returns the new state.
    /// A NaN `dt` counts as the whole timeout, a negative one as none.
    pub fn update(&mut self, dt: f32, frame_received: bool) -> LinkState {
        let dt = if dt.is_nan() { self.timeout } else { dt.max(0.0) };
        self.silence = if frame_received { 0.0 } else { self.silence + dt };
        self.state()
    }

    /// Whether a valid frame came within the timeout.
    pub fn state(&self) -> LinkState {
        if self.silence < self.timeout { LinkState::Alive } else { LinkState::Lost }
    }

    /// Whether the wheels must be stopped.
    pub fn must_stop(&self) -> bool {
        self.state() == LinkState::Lost
    }

    /// Time since the last valid frame, s (infinite before the first).
    pub fn silence(&self) -> f32 {
        self.silence
    }

    /// How long the link may be silent, s.
    pub fn timeout(&self) -> f32 {
        self.timeout
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_after_the_timeout_and_recovers_on_a_frame() {
        let mut dog = LinkWatchdog::new(0.1);
        assert!(dog.must_stop(), "nothing heard yet");
        assert_eq!(dog.update(0.01, true), LinkState::Alive);
        for _ in 0..9 {
            assert_eq!(dog.update(0.01, false), LinkState::Alive);
        }
        assert_eq!(dog.update(0.0101, false), LinkState::Lost);
        assert_eq!(dog.update(0.01, true), LinkState::Alive);
    }

    #[test]
    fn bad_times_err_on_the_side_of_stopping() {
        let mut dog = LinkWatchdog::new(0.1);
        dog.update(0.0, true);
        assert_eq!(dog.update(f32::NAN, false), LinkState::Lost);
        dog.update(0.0, true);
        assert_eq!(dog.update(-5.0, false), LinkState::Alive, "time does not run backwards");
        for timeout in [0.0, -1.0, f32::NAN] {
            let mut never = LinkWatchdog::new(timeout);
            assert_eq!(never.update(0.0, true), LinkState::Lost, "{timeout}");
        }
    }
}
