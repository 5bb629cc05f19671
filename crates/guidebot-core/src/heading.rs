//! Heading fusion: odometry's smooth but drifting heading corrected by an absolute one
//! (compass, or a wall seen by the side ultrasonic pair) through a complementary filter; the
//! drift's cause (one wheel larger than the other) learnt from the corrections ([`wheel`]);
//! walls of known direction ([`walls`]); the straight-move hold on a wall beside the robot and
//! the walls surveyed at rest ([`hold`]); and the compass's offset and the gate that keeps a
//! compass near steel out of the fusion ([`compass`]).

use crate::geometry::{angle_between, wrap_angle};

mod compass;
mod hold;
mod walls;
mod wheel;

pub(crate) use compass::{CompassGate, CompassOffset};
pub(crate) use hold::{COOLDOWN, DRIFT_BASE, HeadingHold, WallSurvey, wall_lines};
pub(crate) use walls::{KnownWalls, direction_between};
use wheel::DRIFT_UNLEARNT;
pub(crate) use wheel::WheelScaleLearner;

/// A complementary filter on angles with time constant `tau`.
///
/// Each update moves the prediction towards the measurement by `dt / (tau + dt)` of their
/// wrapped difference, so a compass reading of 179° and a prediction of -179° pull 2° apart,
/// not 358°. Over times much shorter than `tau` the prediction (odometry) dominates; over
/// longer times the measurement does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HeadingFusion {
    /// Time constant, s. Zero trusts the measurement completely.
    pub time_constant: f32,
}

impl HeadingFusion {
    /// The fraction of the innovation applied over `dt` seconds, in `[0, 1]`.
    pub(crate) fn gain(&self, dt: f32) -> f32 {
        if !(dt > 0.0 && dt.is_finite()) {
            return 0.0;
        }
        let tau = if self.time_constant.is_finite() { self.time_constant.max(0.0) } else { 0.0 };
        dt / (tau + dt)
    }

    /// The fused heading from a prediction and a measurement, both in rad, over `dt` seconds.
    ///
    /// A non-finite measurement leaves the prediction unchanged.
    pub(crate) fn fuse(&self, predicted: f32, measured: f32, dt: f32) -> f32 {
        if !measured.is_finite() {
            return wrap_angle(predicted);
        }
        wrap_angle(predicted + self.gain(dt) * angle_between(predicted, measured))
    }
}

/// How sure the heading estimate is, rad: zero at a known pose, grown by odometry's drift
/// allowance for each metre the right wheel travels, and set back when a known wall is
/// recognised.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct HeadingDoubt(f32);

impl HeadingDoubt {
    /// The doubt, rad.
    pub(crate) fn get(self) -> f32 {
        self.0
    }

    /// Grows the doubt by `drift_allowance` (rad/m) for `right_travel` m.
    pub(crate) fn grow(&mut self, drift_allowance: f32, right_travel: f32) {
        let grown = self.0 + drift_allowance * right_travel.abs();
        if grown.is_finite() {
            self.0 = grown;
        }
    }

    /// Sets the doubt (a known pose, a recognised wall), rad.
    pub(crate) fn set(&mut self, doubt: f32) {
        if doubt.is_finite() {
            self.0 = doubt.max(0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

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
    fn doubt_grows_with_travel_and_ignores_nonsense() {
        let mut doubt = HeadingDoubt::default();
        doubt.grow(0.1, -2.0);
        assert!((doubt.get() - 0.2).abs() < 1e-6);
        doubt.grow(f32::NAN, 1.0);
        doubt.set(f32::INFINITY);
        assert!((doubt.get() - 0.2).abs() < 1e-6);
        doubt.set(-1.0);
        assert_eq!(doubt.get(), 0.0);
    }

    #[test]
    fn bad_inputs_change_nothing() {
        let f = HeadingFusion { time_constant: 0.5 };
        assert_eq!(f.fuse(0.3, f32::NAN, 0.01), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, -1.0), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, f32::NAN), 0.3);
    }
}
