//! Heading fusion: odometry's smooth but drifting heading corrected by an absolute one
//! (compass, or a wall seen by the side ultrasonic pair) through a complementary filter; the
//! drift's cause (one wheel larger than the other) learnt from the corrections; and a gate
//! that keeps a compass near steel out of the fusion.

use crate::geometry::{angle_between, wrap_angle};

/// A complementary filter on angles with time constant `tau`.
///
/// Each update moves the prediction towards the measurement by `dt / (tau + dt)` of their
/// wrapped difference, so a compass reading of 179° and a prediction of -179° pull 2° apart,
/// not 358°. Over times much shorter than `tau` the prediction (odometry) dominates; over
/// longer times the measurement does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingFusion {
    /// Time constant, s. Zero trusts the measurement completely.
    pub time_constant: f32,
}

impl HeadingFusion {
    /// The fraction of the innovation applied over `dt` seconds, in `[0, 1]`.
    pub fn gain(&self, dt: f32) -> f32 {
        if !(dt > 0.0 && dt.is_finite()) {
            return 0.0;
        }
        let tau = if self.time_constant.is_finite() { self.time_constant.max(0.0) } else { 0.0 };
        dt / (tau + dt)
    }

    /// The fused heading from a prediction and a measurement, both in rad, over `dt` seconds.
    ///
    /// A non-finite measurement leaves the prediction unchanged.
    pub fn fuse(&self, predicted: f32, measured: f32, dt: f32) -> f32 {
        if !measured.is_finite() {
            return wrap_angle(predicted);
        }
        wrap_angle(predicted + self.gain(dt) * angle_between(predicted, measured))
    }
}

/// How fast the right wheel's scale is learnt from heading corrections, per (rad · m).
///
/// A right wheel larger than believed turns the robot left of where odometry says, so an
/// absolute heading reads left of the estimate (a positive innovation `e`) while the right
/// wheel drives forward (positive travel `D_r`); the scale grows by `RATE · e · D_r` each
/// tick, which learns a 3% mismatch in about 10 s of driving.
const LEARN_RATE: f32 = 3.0;

/// Learns the right wheel's radius relative to the left's (the configured one) from the
/// corrections an absolute heading makes to the odometry's.
///
/// Odometry on wheels of unequal radii drifts in heading at a rate proportional to the right
/// wheel's travel (eq. 3 with `D_r` scaled); learnt, that scale corrects both the heading and
/// the distance the right wheel covers, so a robot that will not drive straight is not also
/// short of its goal. The left wheel is the reference: its radius is the configured one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelScaleLearner {
    /// The learnt scale's deviation from 1.
    error: f32,
    /// How far the right wheel has travelled under an absolute heading so far, m.
    learnt_over: f32,
}

/// Before any learning, odometry may drift this much in heading per metre against a true
/// compass (a 3% mismatch on a 0.3 m axle is 0.1 rad/m), rad/m...
const DRIFT_UNLEARNT: f32 = 0.15;
/// ...and once the scale is learnt, this much (noise and what is left of the mismatch).
const DRIFT_LEARNT: f32 = 0.04;
/// The allowance shrinks from one to the other over this much learning, m.
const LEARNING_DISTANCE: f32 = 5.0;

impl WheelScaleLearner {
    /// The right wheel's learnt radius over the left's.
    pub fn scale(&self) -> f32 {
        1.0 + self.error
    }

    /// How much heading drift per metre of travel odometry may still show against a true
    /// compass, rad/m: large before the scale is learnt, small after.
    pub fn drift_allowance(&self) -> f32 {
        let learnt = (self.learnt_over / LEARNING_DISTANCE).min(1.0);
        DRIFT_UNLEARNT + (DRIFT_LEARNT - DRIFT_UNLEARNT) * learnt
    }

    /// Takes one correction: `innovation` (absolute heading minus estimate, rad) seen while
    /// the right wheel travelled `right_travel` m; returns the new scale (within ±10%).
    pub fn learn(&mut self, innovation: f32, right_travel: f32) -> f32 {
        let step = LEARN_RATE * innovation * right_travel;
        if step.is_finite() {
            let (lo, hi) = crate::odometry::RIGHT_SCALE_RANGE;
            self.error = (self.error + step).clamp(lo - 1.0, hi - 1.0);
            self.learnt_over += right_travel.abs();
        }
        self.scale()
    }
}

/// A stretch of travel over which the compass's turn is compared with the odometry's.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stretch {
    /// The (filtered) compass reading when it began, rad.
    compass: f32,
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
/// Time constant of the filter on the compass readings the gate compares, s.
const GATE_FILTER: f32 = 0.15;

/// Keeps a disturbed compass (steel in a wall, a lift) out of the heading fusion.
///
/// Gating each reading on its distance from the estimate fails against a disturbance that
/// comes on smoothly: the estimate follows the compass as it drifts. A disturbance does,
/// however, turn the compass where the wheels do not turn the robot, so the gate compares
/// increments: over each short stretch of travel (or turning), the compass's turn against
/// the odometry's. A stretch that disagrees marks the compass disturbed; it is trusted again
/// once a stretch agrees and it reads near the estimate, or a few stretches in a row agree
/// (the disturbance has passed, or the estimate drifted while the compass was left out).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CompassGate {
    /// The filtered compass reading, rad.
    filtered: Option<f32>,
    stretch: Option<Stretch>,
    disturbed: bool,
    /// Stretches in a row that agreed.
    agreed: u8,
}

impl CompassGate {
    /// Whether the compass is held to be disturbed now.
    pub fn is_disturbed(&self) -> bool {
        self.disturbed
    }

    /// Takes this tick's compass reading (world frame, rad, if any), the heading estimate, how
    /// far odometry turned and drove this tick (`None` without encoders: then there is
    /// nothing to judge the compass by, and it is passed), and how much heading drift per metre
    /// odometry may show ([`WheelScaleLearner::drift_allowance`]); returns the reading if it
    /// may be fused.
    pub fn check(
        &mut self,
        compass: Option<f32>,
        estimate: f32,
        odometry: Option<(f32, f32)>,
        drift_allowance: f32,
        dt: f32,
    ) -> Option<f32> {
        let raw = compass.filter(|c| c.is_finite())?;
        let gain = HeadingFusion { time_constant: GATE_FILTER }.gain(dt);
        let filtered = match self.filtered {
            Some(f) => wrap_angle(f + gain * angle_between(f, raw)),
            None => raw,
        };
        self.filtered = Some(filtered);
        let Some((turned, moved)) = odometry.filter(|(t, m)| t.is_finite() && m.is_finite()) else {
            self.stretch = None;
            return Some(raw);
        };
        let stretch =
            self.stretch.get_or_insert(Stretch { compass: filtered, turned: 0.0, travelled: 0.0 });
        stretch.turned += turned;
        stretch.travelled += moved.abs();
        let disagreement = angle_between(stretch.compass, filtered) - stretch.turned;
        let allowed =
            AGREE + drift_allowance * stretch.travelled + AGREE_PER_RADIAN * stretch.turned.abs();
        let done = stretch.travelled >= STRETCH || stretch.turned.abs() >= STRETCH_TURN;
        if disagreement.abs() > allowed {
            self.disturbed = true;
            self.agreed = 0;
            self.stretch = None;
        } else if done {
            self.agreed = self.agreed.saturating_add(1);
            let near = angle_between(estimate, raw).abs() < RESUME;
            if near || self.agreed >= RESUME_STRETCHES {
                self.disturbed = false;
            }
            self.stretch = None;
        }
        (!self.disturbed).then_some(raw)
    }
}

/// The offset from a compass's zero to the world's +x, found by averaging at rest.
///
/// A single reading would bake its noise into every heading after it; the circular mean of
/// `heading - compass` over the readings of a calibration window does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CompassOffset {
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
    pub fn collect(&mut self, compass: f32, heading: f32) {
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
    pub fn fix(&mut self, compass: f32, heading: f32) -> f32 {
        let offset = match *self {
            Self::Fixed(offset) => offset,
            Self::Collecting { sin, cos, count } if count > 0 => crate::math::atan2(sin, cos),
            Self::Collecting { .. } => angle_between(compass, heading),
        };
        let offset = wrap_angle(offset);
        *self = Self::Fixed(offset);
        offset
    }
}

#[cfg(test)]
mod tests {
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
    fn converges_to_measurement() {
        let f = HeadingFusion { time_constant: 0.5 };
        let mut h = 0.0;
        for _ in 0..1000 {
            h = f.fuse(h, 1.0, 0.01);
        }
        assert!((h - 1.0).abs() < 1e-4);
    }

    #[test]
    fn pulls_the_short_way_across_the_wrap() {
        let f = HeadingFusion { time_constant: 0.0 };
        let predicted = PI - 0.01;
        let fused = f.fuse(predicted, -PI + 0.01, 0.01);
        assert!((fused - (-PI + 0.01)).abs() < 1e-5);
        let half = HeadingFusion { time_constant: 0.01 };
        let mid = half.fuse(predicted, -PI + 0.01, 0.01);
        assert!((mid.abs() - PI).abs() < 1e-5, "half way is ±π, got {mid}");
    }

    #[test]
    fn the_scale_grows_when_the_robot_turns_left_of_odometry() {
        let mut learner = WheelScaleLearner::default();
        for _ in 0..1000 {
            learner.learn(0.01, 0.0035);
        }
        assert!(learner.scale() > 1.03, "{}", learner.scale());
        // Backing up, the same wheel turns the robot the other way.
        let mut back = WheelScaleLearner::default();
        back.learn(-0.01, -0.0035);
        assert!(back.scale() > 1.0);
        for _ in 0..1_000_000 {
            learner.learn(1.0, 1.0);
        }
        assert_eq!(learner.scale(), crate::odometry::RIGHT_SCALE_RANGE.1);
        assert_eq!(learner.learn(f32::NAN, 1.0), crate::odometry::RIGHT_SCALE_RANGE.1);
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
    fn bad_inputs_change_nothing() {
        let f = HeadingFusion { time_constant: 0.5 };
        assert_eq!(f.fuse(0.3, f32::NAN, 0.01), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, -1.0), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, f32::NAN), 0.3);
    }
}
