//! The right wheel's radius relative to the left's, learnt from the corrections an absolute
//! heading makes to the odometry's.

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
pub(crate) struct WheelScaleLearner {
    /// The learnt scale's deviation from 1.
    error: f32,
    /// How far the right wheel has travelled under an absolute heading so far, m.
    learnt_over: f32,
}

/// Before any learning, odometry may drift this much in heading per metre against a true
/// compass (a 3% mismatch on a 0.3 m axle is 0.1 rad/m), rad/m...
pub(super) const DRIFT_UNLEARNT: f32 = 0.15;
/// ...and once the scale is learnt, this much (noise and what is left of the mismatch).
pub(super) const DRIFT_LEARNT: f32 = 0.04;
/// The allowance shrinks from one to the other over this much learning, m.
const LEARNING_DISTANCE: f32 = 5.0;

impl WheelScaleLearner {
    /// The right wheel's learnt radius over the left's.
    pub(crate) fn scale(&self) -> f32 {
        1.0 + self.error
    }

    /// How much heading drift per metre of travel odometry may still show against a true
    /// compass, rad/m: large before the scale is learnt, small after.
    pub(crate) fn drift_allowance(&self) -> f32 {
        let learnt = (self.learnt_over / LEARNING_DISTANCE).min(1.0);
        DRIFT_UNLEARNT + (DRIFT_LEARNT - DRIFT_UNLEARNT) * learnt
    }

    /// Takes one correction: `innovation` (absolute heading minus estimate, rad) seen while
    /// the right wheel travelled `right_travel` m; returns the new scale (within ±10%).
    pub(crate) fn learn(&mut self, innovation: f32, right_travel: f32) -> f32 {
        let step = LEARN_RATE * innovation * right_travel;
        if step.is_finite() {
            let (lo, hi) = crate::odometry::RIGHT_SCALE_RANGE;
            self.error = (self.error + step).clamp(lo - 1.0, hi - 1.0);
            self.learnt_over += right_travel.abs();
        }
        self.scale()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
