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

    /// Both wheels moved towards `target` as [`step_wheels`](Self::step_wheels) does, except
    /// that a drop of forward speed takes the whole rate first: for a robot that must stop
    /// short of something.
    ///
    /// Each wheel's change is its share of a change of forward speed (the wheels' mean) and
    /// of turn (half their difference), and changes by at most the sum of the two. Ramped
    /// wheel by wheel, a robot asked to stop and reverse its turn keeps its forward speed
    /// until both wheels have crossed over (one speeds up while the other slows), and drives
    /// on into what it was stopping for; here the turn changes with what the drop leaves.
    pub fn brake_wheels(&self, current: WheelSpeeds, target: WheelSpeeds, dt: f32) -> WheelSpeeds {
        let (given_current, given_target) = (current, target);
        let current = WheelSpeeds::new(
            math::finite_or(current.left, 0.0),
            math::finite_or(current.right, 0.0),
        );
        let target = WheelSpeeds::new(
            math::finite_or(target.left, current.left),
            math::finite_or(target.right, current.right),
        );
        let max_step = math::finite_or(self.max_rate, f32::INFINITY).abs() * dt;
        let (v, turn) = mean_and_half_difference(current);
        let (v_target, turn_target) = mean_and_half_difference(target);
        let slowing = v_target.abs() < v.abs() || v_target * v < 0.0;
        if !(slowing && max_step.is_finite() && dt > 0.0) {
            return self.step_wheels(given_current, given_target, dt);
        }
        let dv = math::clamp(v_target - v, -max_step, max_step);
        let rest = max_step - dv.abs();
        let dturn = math::clamp(turn_target - turn, -rest, rest);
        let (v, turn) = (v + dv, turn + dturn);
        WheelSpeeds::new(v - turn, v + turn)
    }
}

/// The wheels' mean (forward) and half their difference (turn), wheel units.
fn mean_and_half_difference(w: WheelSpeeds) -> (f32, f32) {
    ((w.left + w.right) / 2.0, (w.right - w.left) / 2.0)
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

    #[test]
    fn slowing_down_comes_before_reversing_a_turn() {
        let ramp = Ramp { max_rate: 20.0 };
        // Driving on at 4 rad/s and turning left; asked to stop and turn right in place.
        let mut w = WheelSpeeds::new(-0.7, 9.0);
        let target = WheelSpeeds::new(4.5, -4.5);
        let mut ticks = 0;
        while (w.left + w.right) / 2.0 > 1e-4 {
            let next = ramp.brake_wheels(w, target, 0.01);
            assert!((next.left - w.left).abs() <= 0.2 + 1e-5, "{next:?}");
            assert!((next.right - w.right).abs() <= 0.2 + 1e-5, "{next:?}");
            w = next;
            ticks += 1;
        }
        // 4.15 rad/s of forward speed gone at the full rate: 21 ticks, not the 68 the right
        // wheel needs to cross over.
        assert!(ticks <= 22, "{ticks}");
        for _ in 0..200 {
            w = ramp.brake_wheels(w, target, 0.01);
        }
        assert!((w.left - 4.5).abs() < 1e-4 && (w.right + 4.5).abs() < 1e-4, "{w:?}");
    }

    #[test]
    fn speeding_up_ramps_each_wheel_on_its_own() {
        let ramp = Ramp { max_rate: 20.0 };
        let w = ramp.brake_wheels(WheelSpeeds::new(1.0, 1.0), WheelSpeeds::new(9.0, 1.1), 0.01);
        assert!((w.left - 1.2).abs() < 1e-6 && (w.right - 1.1).abs() < 1e-6, "{w:?}");
        let held = ramp.brake_wheels(w, WheelSpeeds::new(f32::NAN, f32::INFINITY), 0.01);
        assert_eq!(held, w);
    }
}
