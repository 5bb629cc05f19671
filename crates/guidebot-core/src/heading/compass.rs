//! The compass: its offset averaged at rest, and the gate that keeps it out of the fusion
//! near steel.

use super::*;

/// A stretch of travel over which the compass's turn is compared with the odometry's.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stretch {
    /// The filtered difference of the compass and odometry's heading when it began, rad.
    difference: f32,
    /// How far odometry has turned since, rad.
    turned: f32,
    /// How far the robot has driven since, m.
    travelled: f32,
}

/// A stretch ends after this much travel, m...
const STRETCH: f32 = 0.25;
/// ...or this much turning, rad.
const STRETCH_TURN: f32 = 0.5;
/// The compass and odometry may disagree by this much over a stretch, rad, plus the
/// odometry's drift allowance per metre of it.
const AGREE: f32 = 0.03;
/// Odometry's turns are less sure than its straights (the wheels slip as they turn in place):
/// a stretch may disagree by this much more per radian turned.
const AGREE_PER_RADIAN: f32 = 0.1;
/// A compass found disturbed is trusted again once it reads within this of the estimate, rad,
/// or...
const RESUME: f32 = 0.04;
/// ...once this many stretches in a row have agreed (the estimate itself may have drifted
/// while the compass was left out).
const RESUME_STRETCHES: u8 = 3;
/// Time constant of the filter on the compass-odometry difference the gate compares, s.
const GATE_FILTER: f32 = 0.15;
/// A stretch counts as steady when the compass and odometry turned alike within this, rad,
/// plus [`STEADY_PER_METRE`] per metre and [`STEADY_PER_RADIAN`] per radian of it: about a
/// third of what passes the gate, what a compass far from steel and a learnt drive show.
const STEADY: f32 = 0.02;
const STEADY_PER_METRE: f32 = 0.04;
const STEADY_PER_RADIAN: f32 = 0.05;
/// Steady stretches in a row (a metre of travel) that make the compass a referee for walls.
const PROVEN_STRETCHES: u8 = 4;
/// Time constant of the filter on the compass's offset from the heading estimate, s.
const OFFSET_FILTER: f32 = 0.5;
/// A proven compass has also read within this of the estimate lately, rad...
const PROVEN_OFFSET: f32 = 0.02;
/// ...and then contradicts a heading farther than this from its reading, rad (twice what a
/// compass's noise and a wall's angle from one pair of echoes differ by).
const CONTRADICTS: f32 = 0.04;

/// Keeps a disturbed compass (steel in a wall, a lift) out of the heading fusion.
///
/// Gating each reading on its distance from the estimate fails against a disturbance that
/// comes on smoothly: the estimate follows the compass as it drifts. A disturbance does,
/// however, turn the compass where the wheels do not turn the robot, so the gate compares
/// increments: over each short stretch of travel (or turning), the compass's turn against
/// the odometry's. A stretch that disagrees marks the compass disturbed; it is trusted again
/// once a stretch agrees and it reads near the estimate, or a few stretches in a row agree
/// (the disturbance has passed, or the estimate drifted while the compass was left out).
///
/// What is filtered (against the compass's noise) is the difference of the compass and a
/// heading integrated from odometry alone, not the compass itself: a filtered compass lags a
/// turning robot, and that lag would read as a disturbance on every turn.
///
/// A compass whose turns have matched the wheels' closely for a metre and that reads where
/// the estimate is also referees the walls ([`contradicts`](Self::contradicts)): a side pair
/// of echoes that takes a door jamb or a cupboard for a known wall reads the heading a few
/// hundredths of a radian off, and such a compass tells it so.
///
/// Two side walls that agree outrank it: the navigator then holds it disturbed
/// ([`distrust`](Self::distrust)). Trusted again by its turns alone while it reads away from
/// the estimate, the gate says so once ([`take_resumed_off`](Self::take_resumed_off)): what
/// is left is the compass's zero, off since it was set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct CompassGate {
    /// The heading odometry alone has turned through since the gate began, rad.
    turned: f32,
    /// The filtered difference of the compass and `turned`, rad.
    filtered: Option<f32>,
    stretch: Option<Stretch>,
    disturbed: bool,
    /// Stretches in a row that agreed.
    agreed: u8,
    /// Stretches in a row that agreed within the steady bound.
    steady: u8,
    /// The filtered difference of the compass and the heading estimate, rad.
    offset: f32,
    /// This tick's reading, rad.
    reading: Option<f32>,
    /// The compass was trusted again by its turns alone, reading away from the estimate.
    resumed_off: bool,
    /// The compass is held disturbed because walls said so, not its own turns: trusted
    /// again, its zero is left as it is (the walls it disagreed with may be the ones off).
    distrusted: bool,
}

impl CompassGate {
    #[cfg(test)]
    /// Whether the compass is held to be disturbed now.
    pub(crate) fn is_disturbed(&self) -> bool {
        self.disturbed
    }

    /// Whether this tick's reading, from a compass proven steady, puts the heading farther
    /// than [`CONTRADICTS`] from `heading` (rad).
    pub(crate) fn contradicts(&self, heading: f32) -> bool {
        self.contradiction(heading).is_some_and(|by| by > CONTRADICTS)
    }

    /// How far this tick's reading, from a compass proven steady, puts the heading from
    /// `heading` (rad, unsigned); `None` from a compass not proven.
    pub(crate) fn contradiction(&self, heading: f32) -> Option<f32> {
        let proven =
            !self.disturbed && self.steady >= PROVEN_STRETCHES && self.offset.abs() < PROVEN_OFFSET;
        self.reading.filter(|_| proven).map(|r| angle_between(r, heading).abs())
    }

    /// Whether the compass was trusted again, since the last call, by its turns alone while
    /// it read away from the estimate.
    pub(crate) fn take_resumed_off(&mut self) -> bool {
        core::mem::take(&mut self.resumed_off)
    }

    /// Holds the compass disturbed: something surer than its proof (two walls that agree)
    /// says it reads wrong.
    pub(crate) fn distrust(&mut self) {
        self.distrusted = true;
        self.hold_disturbed();
    }

    /// Takes this tick's compass reading (world frame, rad, if any), the heading estimate, how
    /// far odometry turned and drove this tick (`None` without encoders: then there is
    /// nothing to judge the compass by, and it is passed), and how much heading drift per metre
    /// odometry may show ([`WheelScaleLearner::drift_allowance`]); returns the reading if it
    /// may be fused.
    pub(crate) fn check(
        &mut self,
        compass: Option<f32>,
        estimate: f32,
        odometry: Option<(f32, f32)>,
        drift_allowance: f32,
        dt: f32,
    ) -> Option<f32> {
        self.reading = compass.filter(|c| c.is_finite());
        let raw = self.reading?;
        let offset = angle_between(estimate, raw);
        if offset.is_finite() {
            let gain = HeadingFusion { time_constant: OFFSET_FILTER }.gain(dt);
            self.offset += gain * (offset - self.offset);
        }
        let Some((turned, moved)) = odometry.filter(|(t, m)| t.is_finite() && m.is_finite()) else {
            self.stretch = None;
            self.filtered = None;
            return Some(raw);
        };
        let filtered = self.filter_difference(turned, raw, dt);
        self.judge_stretch(
            filtered,
            (turned, moved),
            drift_allowance,
            angle_between(estimate, raw),
        );
        (!self.disturbed).then_some(raw)
    }

    /// The difference of the compass reading `raw` and the heading odometry alone has turned
    /// through (`turned` more this tick), filtered against the compass's noise, rad.
    fn filter_difference(&mut self, turned: f32, raw: f32, dt: f32) -> f32 {
        self.turned = wrap_angle(self.turned + turned);
        let difference = angle_between(self.turned, raw);
        let gain = HeadingFusion { time_constant: GATE_FILTER }.gain(dt);
        let filtered = match self.filtered {
            Some(f) => wrap_angle(f + gain * angle_between(f, difference)),
            None => difference,
        };
        self.filtered = Some(filtered);
        filtered
    }

    /// Adds this tick's odometry (`turned`, `moved`) and filtered difference to the stretch
    /// under way, and judges it: a disagreement beyond what odometry's drift allows marks the
    /// compass disturbed at once; a stretch done that agreed counts towards trusting it again
    /// (with `off`, the reading's distance from the estimate, rad) and towards proving it.
    fn judge_stretch(
        &mut self,
        filtered: f32,
        (turned, moved): (f32, f32),
        drift_allowance: f32,
        off: f32,
    ) {
        let stretch = self.stretch.get_or_insert(Stretch {
            difference: filtered,
            turned: 0.0,
            travelled: 0.0,
        });
        stretch.turned += turned;
        stretch.travelled += moved.abs();
        let stretch = *stretch;
        let disagreement = angle_between(stretch.difference, filtered);
        let allowed =
            AGREE + drift_allowance * stretch.travelled + AGREE_PER_RADIAN * stretch.turned.abs();
        let done = stretch.travelled >= STRETCH || stretch.turned.abs() >= STRETCH_TURN;
        if disagreement.abs() > allowed {
            self.hold_disturbed();
        } else if done {
            self.agreed = self.agreed.saturating_add(1);
            let steady = STEADY
                + STEADY_PER_METRE * stretch.travelled
                + STEADY_PER_RADIAN * stretch.turned.abs();
            self.steady =
                if disagreement.abs() <= steady { self.steady.saturating_add(1) } else { 0 };
            let near = off.abs() < RESUME;
            if near || self.agreed >= RESUME_STRETCHES {
                if self.disturbed && !near && !self.distrusted {
                    self.resumed_off = true;
                }
                self.disturbed = false;
                self.distrusted = false;
            }
            self.stretch = None;
        }
    }

    /// Marks the compass disturbed and starts its count of agreeing stretches afresh.
    fn hold_disturbed(&mut self) {
        self.disturbed = true;
        self.agreed = 0;
        self.steady = 0;
        self.stretch = None;
    }
}

/// The offset from a compass's zero to the world's +x, found by averaging at rest.
///
/// A single reading would bake its noise into every heading after it; the circular mean of
/// `heading - compass` over the readings of a calibration window does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CompassOffset {
    /// Summing unit vectors of `heading - compass` so far.
    Collecting {
        /// Sum of the sines.
        sin: f32,
        /// Sum of the cosines.
        cos: f32,
        /// Readings summed.
        count: u32,
    },
    /// The offset, rad: world heading = compass + offset.
    Fixed(f32),
}

impl Default for CompassOffset {
    fn default() -> Self {
        Self::Collecting { sin: 0.0, cos: 0.0, count: 0 }
    }
}

impl CompassOffset {
    /// Adds a reading taken while the heading is known to be `heading` (rad).
    pub(crate) fn collect(&mut self, compass: f32, heading: f32) {
        if let Self::Collecting { sin, cos, count } = self
            && compass.is_finite()
            && heading.is_finite()
        {
            let d = angle_between(compass, heading);
            let (s, c) = crate::math::sin_cos(d);
            *sin += s;
            *cos += c;
            *count += 1;
        }
    }

    /// Ends collecting: the mean of what was collected, or, if nothing was, the offset that
    /// maps `compass` to `heading` now.
    pub(crate) fn fix(&mut self, compass: f32, heading: f32) -> f32 {
        let offset = match *self {
            Self::Fixed(offset) => offset,
            Self::Collecting { sin, cos, count } if count > 0 => crate::math::atan2(sin, cos),
            Self::Collecting { .. } => angle_between(compass, heading),
        };
        let offset = wrap_angle(offset);
        *self = Self::Fixed(offset);
        offset
    }

    /// Turns a fixed offset by `by` rad (nothing while collecting).
    pub(crate) fn turn(&mut self, by: f32) {
        if let Self::Fixed(offset) = self
            && by.is_finite()
        {
            *offset = wrap_angle(*offset + by);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::wheel::DRIFT_LEARNT;
    use super::*;
    use core::f32::consts::PI;

    #[test]
    fn compass_offset_is_the_circular_mean() {
        let mut c = CompassOffset::default();
        // Offsets of 3.1 and -3.1 rad average to π, not 0.
        c.collect(0.0, 3.1);
        c.collect(0.0, -3.1);
        let offset = c.fix(0.0, 0.0);
        assert!((offset.abs() - PI).abs() < 1e-4, "{offset}");
        assert_eq!(c.fix(1.0, 1.0), offset, "fixed stays fixed");
        let mut empty = CompassOffset::default();
        assert!((empty.fix(0.5, 0.2) + 0.3).abs() < 1e-6);
    }

    #[test]
    fn a_compass_that_turns_where_the_wheels_do_not_is_gated() {
        let mut gate = CompassGate::default();
        let allowance = DRIFT_LEARNT;
        let straight = Some((0.0, 0.0035));
        // Straight along 0.5 rad: the compass agrees and is passed.
        for _ in 0..100 {
            assert_eq!(gate.check(Some(0.5), 0.5, straight, allowance, 0.01), Some(0.5));
        }
        // Steel: the compass drifts 0.3 rad per metre while the wheels drive straight.
        let mut reading = 0.5;
        let mut passed = 0;
        for _ in 0..100 {
            reading += 0.3 * 0.0035;
            let fused = gate.check(Some(reading), 0.5, straight, allowance, 0.01);
            passed += usize::from(fused.is_some());
        }
        // Found out within 0.3 m (86 ticks), and nothing fused after.
        assert!(gate.is_disturbed());
        assert!(passed < 86, "{passed} of 100 disturbed readings fused");
        // Past the steel: the compass reads true again and agrees; it is trusted again.
        for _ in 0..300 {
            gate.check(Some(0.5), 0.5, straight, allowance, 0.01);
        }
        assert!(!gate.is_disturbed());
        assert_eq!(gate.check(None, 0.5, straight, allowance, 0.01), None);
        assert_eq!(gate.check(Some(f32::NAN), 0.5, straight, allowance, 0.01), None);
        // Without odometry there is nothing to judge by: the reading is passed.
        assert_eq!(gate.check(Some(2.0), 0.5, None, allowance, 0.01), Some(2.0));
        // An unlearnt wheel mismatch drifts like a mild disturbance: before learning, the
        // allowance lets it through.
        let learner = WheelScaleLearner::default();
        let mut gate = CompassGate::default();
        let mut reading = 0.5;
        for _ in 0..300 {
            reading += 0.1 * 0.0035;
            gate.check(Some(reading), reading, straight, learner.drift_allowance(), 0.01);
        }
        assert!(!gate.is_disturbed());
    }

    #[test]
    fn a_compass_trusted_again_by_its_turns_alone_says_it_reads_off() {
        let straight = Some((0.0, 0.0035));
        let allowance = DRIFT_LEARNT;
        let mut gate = CompassGate::default();
        for _ in 0..100 {
            gate.check(Some(0.5), 0.5, straight, allowance, 0.01);
        }
        assert!(!gate.take_resumed_off(), "never disturbed");
        // Steel turns the compass 0.3 rad where the wheels do not turn the robot...
        for i in 0..100 {
            gate.check(Some(0.5 + 0.003 * i as f32), 0.5, straight, allowance, 0.01);
        }
        assert!(gate.is_disturbed());
        // ...and it reads steadily 0.3 off from there: its turns agree again, its zero is off.
        for _ in 0..300 {
            gate.check(Some(0.8), 0.5, straight, allowance, 0.01);
        }
        assert!(!gate.is_disturbed());
        assert!(gate.take_resumed_off());
        assert!(!gate.take_resumed_off(), "said once");
        // Held disturbed by walls rather than by its own turns, it is trusted again without a
        // word on its zero.
        gate.distrust();
        assert!(gate.is_disturbed());
        for _ in 0..300 {
            gate.check(Some(0.8), 0.5, straight, allowance, 0.01);
        }
        assert!(!gate.is_disturbed());
        assert!(!gate.take_resumed_off());
    }

    #[test]
    fn a_fixed_offset_turns_and_a_collecting_one_does_not() {
        let mut offset = CompassOffset::Fixed(3.0);
        offset.turn(0.3);
        assert!((offset.fix(0.0, 0.0) - (3.3 - 2.0 * PI)).abs() < 1e-5, "wrapped");
        offset.turn(f32::NAN);
        assert!(offset.fix(0.0, 0.0).is_finite());
        let mut collecting = CompassOffset::default();
        collecting.turn(0.3);
        assert_eq!(collecting, CompassOffset::default());
    }

    #[test]
    fn only_a_compass_proven_steady_referees_the_walls() {
        let mut gate = CompassGate::default();
        let straight = Some((0.0, 0.0035));
        // Not yet proven: 0.7 m of agreement is under the metre it takes.
        for _ in 0..200 {
            gate.check(Some(0.5), 0.5, straight, DRIFT_LEARNT, 0.01);
        }
        assert!(!gate.contradicts(0.6));
        // Past a metre of steady agreement it contradicts a wall 0.06 rad off, not one
        // within its noise.
        for _ in 0..200 {
            gate.check(Some(0.5), 0.5, straight, DRIFT_LEARNT, 0.01);
        }
        assert!(gate.contradicts(0.56) && gate.contradicts(0.44));
        assert!(!gate.contradicts(0.52) && !gate.contradicts(0.48));
        // A compass reading away from the estimate has not shown it is right: no referee.
        let mut offset = gate;
        for _ in 0..100 {
            offset.check(Some(0.55), 0.5, straight, DRIFT_LEARNT, 0.01);
        }
        assert!(!offset.contradicts(0.6) && !offset.contradicts(0.45));
        // Nor is one that drifts 0.2 rad/m where the wheels drive straight (steel that came
        // on gently), though before the drive is learnt the gate still passes it.
        let mut drifting = CompassGate::default();
        let mut reading = 0.5;
        for _ in 0..600 {
            reading += 0.2 * 0.0035;
            let passed = drifting.check(Some(reading), reading, straight, DRIFT_UNLEARNT, 0.01);
            assert!(passed.is_some());
        }
        assert!(!drifting.contradicts(reading + 0.1));
        // Without a reading this tick, nothing is contradicted.
        gate.check(None, 0.5, straight, DRIFT_LEARNT, 0.01);
        assert!(!gate.contradicts(0.6));
    }

    #[test]
    fn a_compass_that_turns_with_the_robot_is_not_gated() {
        // Turning in place at 1.5 rad/s for two turns: the compass reads the true heading, and
        // odometry agrees but for 3% (wheel slip). A filtered compass would lag the turn by
        // 0.2 rad; the gate filters the difference instead, which does not lag.
        let mut gate = CompassGate::default();
        let mut heading = 0.0_f32;
        for _ in 0..840 {
            heading = wrap_angle(heading + 0.015);
            let odometry = Some((0.015 * 0.97, 0.0));
            let passed = gate.check(Some(heading), heading, odometry, DRIFT_UNLEARNT, 0.01);
            assert_eq!(passed, Some(heading));
        }
        assert!(!gate.is_disturbed());
    }
}
