//! A slew-rate limiter for set-points: the paper's fix for wheels that skid when a motor is
//! asked to jump from standstill to full speed.

use crate::kinematics::WheelSpeeds;
use crate::math;

/// Limits how fast a set-point may change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    /// Largest rate of change, set-point units per second (for wheels, rad/s²).
    pub max_rate: f32,
}

impl Ramp {
    /// The value after moving from `current` towards `target` for `dt` seconds at most at the
    /// ramp's rate. A non-finite target holds `current`; a non-finite `current` restarts at 0.
    pub fn step(&self, current: f32, target: f32, dt: f32) -> f32 {
        let current = math::finite_or(current, 0.0);
        if !target.is_finite() {
            return current;
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return current;
        }
        let rate = math::finite_or(self.max_rate, f32::INFINITY).abs();
        let max_step = rate * dt;
        current + math::clamp(target - current, -max_step, max_step)
    }

    /// [`step`](Self::step) applied to both wheels.
    pub fn step_wheels(&self, current: WheelSpeeds, target: WheelSpeeds, dt: f32) -> WheelSpeeds {
        WheelSpeeds::new(
            self.step(current.left, target.left, dt),
            self.step(current.right, target.right, dt),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_the_step() {
        let ramp = Ramp { max_rate: 20.0 };
        assert!((ramp.step(0.0, 9.0, 0.01) - 0.2).abs() < 1e-6);
        assert!((ramp.step(9.0, 0.0, 0.01) - 8.8).abs() < 1e-6);
        assert_eq!(ramp.step(1.0, 1.1, 0.01), 1.1);
    }

    #[test]
    fn reaches_the_target_in_the_expected_time() {
        let ramp = Ramp { max_rate: 20.0 };
        let mut w = 0.0;
        let mut ticks = 0;
        while w < 9.0 {
            w = ramp.step(w, 9.0, 0.01);
            ticks += 1;
        }
        // 9 / 0.2 = 45 steps, give or take one for f32 rounding of 0.2.
        assert!((45..=46).contains(&ticks), "{ticks}");
    }

    #[test]
    fn infinite_rate_is_a_step() {
        let ramp = Ramp { max_rate: f32::INFINITY };
        assert_eq!(ramp.step(0.0, 9.0, 0.01), 9.0);
    }

    #[test]
    fn garbage_holds() {
        let ramp = Ramp { max_rate: 20.0 };
        assert_eq!(ramp.step(1.0, f32::NAN, 0.01), 1.0);
        assert!((ramp.step(f32::NAN, 1.0, 0.01) - 0.2).abs() < 1e-6);
        assert_eq!(ramp.step(1.0, 2.0, -0.01), 1.0);
    }
}
