//! The stall watchdog: notices when the robot gets nowhere — stopped in front of a chair,
//! turning back and forth on the spot, chattering between behaviors — so the navigator can
//! run its escape manoeuvre, and after enough fruitless escapes, give up and say so.

use crate::geometry::Vec2;

/// Escapes that end farther than this from where the first of them began count as having got
/// somewhere, m.
const ESCAPED_FAR: f32 = 1.5;

/// What the watchdog says about this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Verdict {
    /// No net progress for the stall time.
    pub stuck: bool,
    /// Stuck again after the allowed number of escapes.
    pub give_up: bool,
}

/// Progress bookkeeping for the stall watchdog.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Watchdog {
    /// Where the robot was when it last made progress, odometry frame, m.
    anchor: Vec2,
    /// Its distance to the goal then, m.
    anchor_dist: f32,
    /// Time since then, s.
    since: f32,
    /// Escapes since the robot last got anywhere.
    escapes: u32,
    /// Where the first of those escapes began.
    escape_origin: Vec2,
    /// The least distance to the goal since those escapes began, m.
    best_dist: f32,
}

impl Watchdog {
    /// A watchdog that counts progress from `position`, `dist` m from the goal.
    pub(crate) fn new(position: Vec2, dist: f32) -> Self {
        Self {
            anchor: position,
            anchor_dist: dist,
            since: 0.0,
            escapes: 0,
            escape_origin: position,
            best_dist: dist,
        }
    }

    /// Escapes run since the robot last got anywhere.
    pub(crate) fn escapes(&self) -> u32 {
        self.escapes
    }

    /// Takes in one tick of `dt` s at `position`, `dist` m from the goal.
    ///
    /// Progress is moving `stall_distance` from where the last progress was, or getting that
    /// much nearer the goal; none for `stall_time` is a stall. Escapes are forgiven once the
    /// robot gets well away from where they began or nearer the goal than it was then.
    pub(crate) fn observe(
        &mut self,
        position: Vec2,
        dist: f32,
        dt: f32,
        stall_time: f32,
        stall_distance: f32,
        max_escapes: u32,
    ) -> Verdict {
        let moved = (position - self.anchor).norm_squared() > stall_distance * stall_distance;
        if moved || dist < self.anchor_dist - stall_distance || !dist.is_finite() {
            self.anchor = position;
            self.anchor_dist = dist;
            self.since = 0.0;
        } else {
            self.since += dt;
        }
        if self.escapes > 0 {
            let far = (position - self.escape_origin).norm_squared() > ESCAPED_FAR * ESCAPED_FAR;
            if far || dist < self.best_dist - stall_distance {
                self.escapes = 0;
            }
        }
        let stuck = self.since >= stall_time;
        Verdict { stuck, give_up: stuck && self.escapes >= max_escapes }
    }

    /// Moves the places it keeps by `by` (the estimate was moved by a position fix).
    pub(crate) fn shift(&mut self, by: Vec2) {
        self.anchor += by;
        self.escape_origin += by;
    }

    /// An escape begins at `position`, `dist` m from the goal: the stall clock starts over.
    pub(crate) fn escape_started(&mut self, position: Vec2, dist: f32) {
        if self.escapes == 0 {
            self.escape_origin = position;
            self.best_dist = dist;
        }
        self.escapes = self.escapes.saturating_add(1);
        self.best_dist = self.best_dist.min(dist);
        self.anchor = position;
        self.anchor_dist = dist;
        self.since = 0.0;
    }

    /// A new goal: progress is counted afresh from `position`, `dist` m away.
    pub(crate) fn retarget(&mut self, position: Vec2, dist: f32) {
        *self = Self::new(position, dist);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_still_is_a_stall_and_moving_is_not() {
        let mut w = Watchdog::new(Vec2::zeros(), 5.0);
        let mut verdict = Verdict::default();
        for _ in 0..499 {
            verdict = w.observe(Vec2::new(0.01, 0.0), 5.0, 0.01, 5.0, 0.25, 3);
        }
        assert!(!verdict.stuck);
        verdict = w.observe(Vec2::new(0.01, 0.0), 5.0, 0.01, 5.0, 0.25, 3);
        assert!(verdict.stuck && !verdict.give_up);
        // Driving along resets the clock.
        let mut w = Watchdog::new(Vec2::zeros(), 5.0);
        for k in 0..2000 {
            let v = w.observe(Vec2::new(0.001 * k as f32, 0.0), 5.0, 0.01, 5.0, 0.25, 3);
            assert!(!v.stuck, "{k}");
        }
    }

    #[test]
    fn fruitless_escapes_give_up() {
        let mut w = Watchdog::new(Vec2::zeros(), 5.0);
        for _ in 0..3 {
            w.escape_started(Vec2::zeros(), 5.0);
        }
        let mut verdict = Verdict::default();
        for _ in 0..600 {
            verdict = w.observe(Vec2::zeros(), 5.0, 0.01, 5.0, 0.25, 3);
        }
        assert!(verdict.give_up);
        // Getting well away forgives them.
        w.observe(Vec2::new(2.0, 0.0), 5.0, 0.01, 5.0, 0.25, 3);
        assert_eq!(w.escapes(), 0);
    }
}
