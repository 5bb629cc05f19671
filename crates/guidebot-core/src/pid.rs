//! A PID controller that shows its work: each update returns the P, I and D contributions
//! alongside the output, so logs and tuning can see what the controller did.

use crate::geometry::{angle_between, wrap_angle};
use crate::math;

/// Gains and limits of a [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PidGains {
    /// Proportional gain, output units per error unit.
    pub kp: f32,
    /// Integral gain, output units per (error unit · s).
    pub ki: f32,
    /// Derivative gain, output units per (error unit / s).
    pub kd: f32,
    /// Largest output magnitude, output units.
    pub output_limit: f32,
    /// Largest magnitude of the integral contribution, output units.
    pub integral_limit: f32,
    /// Time constant of the first-order filter on the derivative, s (0 = unfiltered).
    pub derivative_filter: f32,
}

/// One PID update: the output and the three contributions that sum to it (before clamping).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidOutput {
    /// The control output, clamped to the output limit.
    pub output: f32,
    /// The proportional contribution `kp · e`.
    pub proportional: f32,
    /// The integral contribution `ki · ∫e dt`, clamped.
    pub integral: f32,
    /// The derivative contribution `-kd · d(measurement)/dt`, filtered.
    pub derivative: f32,
}

/// A PID controller with anti-windup and a filtered derivative on the measurement.
///
/// Anti-windup: the integral is clamped to `integral_limit`, and it does not grow while the
/// output is saturated in the direction the error pushes (conditional integration).
/// Derivative: taken on the measurement, not the error, so a set-point step (a behavior switch)
/// gives no derivative kick; then low-pass filtered against sensor noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    gains: PidGains,
    /// The output limit as used: finite and non-negative.
    limit: f32,
    /// The integral limit as used: finite, non-negative, at most `limit`.
    integral_limit: f32,
    /// The derivative filter's time constant as used: finite and non-negative.
    derivative_filter: f32,
    integral: f32,
    derivative: f32,
    last_measurement: Option<f32>,
}

/// `x` if finite, else zero.
const fn finite_or_zero(x: f32) -> f32 {
    if x.is_finite() { x } else { 0.0 }
}

impl Pid {
    /// A controller at rest with the given gains.
    pub const fn new(gains: PidGains) -> Self {
        let limit = finite_or_zero(gains.output_limit).abs();
        Self {
            gains,
            limit,
            integral_limit: finite_or_zero(gains.integral_limit).abs().min(limit),
            derivative_filter: finite_or_zero(gains.derivative_filter).max(0.0),
            integral: 0.0,
            derivative: 0.0,
            last_measurement: None,
        }
    }

    /// The gains in use.
    pub const fn gains(&self) -> &PidGains {
        &self.gains
    }

    /// Clears the integral, the derivative filter and the measurement history.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.derivative = 0.0;
        self.last_measurement = None;
    }

    /// One update for a linear quantity over `dt` seconds.
    pub fn update(&mut self, setpoint: f32, measurement: f32, dt: f32) -> PidOutput {
        let change = self.last_measurement.map(|last| measurement - last);
        self.step(setpoint - measurement, measurement, change, dt)
    }

    /// One update for an angle: the error and the measurement change are wrapped to (-π, π],
    /// so a heading crossing ±π is a small step, not a 2π jump.
    pub fn update_angle(&mut self, setpoint: f32, measurement: f32, dt: f32) -> PidOutput {
        let measurement = wrap_angle(measurement);
        self.update_angle_error(angle_between(measurement, setpoint), measurement, dt)
    }

    /// [`update_angle`](Self::update_angle) for a `measurement` already wrapped, given its
    /// `error`, `angle_between(measurement, setpoint)`.
    pub(crate) fn update_angle_error(
        &mut self,
        error: f32,
        measurement: f32,
        dt: f32,
    ) -> PidOutput {
        let change = self.last_measurement.map(|last| angle_between(last, measurement));
        self.step(error, measurement, change, dt)
    }

    #[inline]
    fn step(&mut self, error: f32, measurement: f32, change: Option<f32>, dt: f32) -> PidOutput {
        let g = &self.gains;
        let (limit, i_limit) = (self.limit, self.integral_limit);
        if !error.is_finite() || !measurement.is_finite() {
            return self.output(0.0, limit);
        }
        let proportional = g.kp * error;
        let dt_ok = dt > 0.0 && dt.is_finite();
        if dt_ok {
            if let Some(change) = change.filter(|c| c.is_finite()) {
                let raw = -g.kd * change / dt;
                let tau = self.derivative_filter;
                self.derivative += dt / (tau + dt) * (raw - self.derivative);
                // A filter fed a constant measurement decays into subnormal numbers and stays
                // there (each step rounds to nothing), and many CPUs take a slow path on every
                // operation with one, every tick: flush it to zero.
                if self.derivative.abs() < f32::MIN_POSITIVE {
                    self.derivative = 0.0;
                }
                self.derivative = math::clamp(self.derivative, -limit, limit);
            }
            let unclamped = proportional + self.integral + self.derivative;
            let pushing_further =
                (unclamped >= limit && error > 0.0) || (unclamped <= -limit && error < 0.0);
            if !pushing_further {
                self.integral = math::clamp(self.integral + g.ki * error * dt, -i_limit, i_limit);
            }
        }
        self.last_measurement = Some(measurement);
        self.output(proportional, limit)
    }

    fn output(&self, proportional: f32, limit: f32) -> PidOutput {
        let proportional = math::finite_or(proportional, 0.0);
        let sum = proportional + self.integral + self.derivative;
        PidOutput {
            output: math::clamp(sum, -limit, limit),
            proportional,
            integral: self.integral,
            derivative: self.derivative,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

    #[test]
    fn a_settled_derivative_filter_reaches_zero_not_a_subnormal() {
        let mut pid = Pid::new(PidGains { derivative_filter: 0.03, ..gains(1.0, 0.0, 0.15) });
        pid.update(0.0, 0.5, 0.01);
        pid.update(0.0, 0.0, 0.01);
        assert!(pid.derivative != 0.0, "the measurement's step is in the filter");
        for _ in 0..2000 {
            pid.update(0.0, 0.0, 0.01);
            assert!(pid.derivative == 0.0 || pid.derivative.is_normal(), "{:e}", pid.derivative);
        }
        assert_eq!(pid.derivative, 0.0);
    }

    fn gains(kp: f32, ki: f32, kd: f32) -> PidGains {
        PidGains { kp, ki, kd, output_limit: 10.0, integral_limit: 2.0, derivative_filter: 0.0 }
    }

    #[test]
    fn contributions_sum_to_output() {
        let mut pid = Pid::new(gains(2.0, 1.0, 0.5));
        pid.update(1.0, 0.0, 0.1);
        let out = pid.update(1.0, 0.1, 0.1);
        assert!((out.proportional - 1.8).abs() < 1e-6);
        assert!((out.integral - 0.19).abs() < 1e-6);
        assert!((out.derivative + 0.5).abs() < 1e-5);
        assert!((out.output - (out.proportional + out.integral + out.derivative)).abs() < 1e-6);
    }

    #[test]
    fn integral_is_clamped() {
        let mut pid = Pid::new(gains(0.0, 10.0, 0.0));
        for _ in 0..100 {
            pid.update(1.0, 0.0, 0.1);
        }
        assert_eq!(pid.update(1.0, 0.0, 0.1).integral, 2.0);
    }

    #[test]
    fn no_windup_while_saturated() {
        let mut g = gains(20.0, 1.0, 0.0);
        g.integral_limit = 10.0;
        let mut pid = Pid::new(g);
        for _ in 0..100 {
            pid.update(1.0, 0.0, 0.1);
        }
        // P alone saturates the output, so the integral never grew.
        assert_eq!(pid.update(1.0, 0.0, 0.1).integral, 0.0);
    }

    #[test]
    fn setpoint_step_gives_no_derivative_kick() {
        let mut pid = Pid::new(gains(1.0, 0.0, 5.0));
        pid.update(0.0, 0.0, 0.01);
        let out = pid.update(100.0, 0.0, 0.01);
        assert_eq!(out.derivative, 0.0);
    }

    #[test]
    fn derivative_filter_smooths() {
        let mut g = gains(0.0, 0.0, 1.0);
        g.derivative_filter = 0.09;
        let mut pid = Pid::new(g);
        pid.update(0.0, 0.0, 0.01);
        let out = pid.update(0.0, 0.01, 0.01);
        // Raw derivative -1.0, filtered by dt/(tau+dt) = 0.1.
        assert!((out.derivative + 0.1).abs() < 1e-6);
    }

    #[test]
    fn angle_error_wraps() {
        let mut pid = Pid::new(gains(1.0, 0.0, 0.0));
        let out = pid.update_angle(-PI + 0.1, PI - 0.1, 0.01);
        assert!((out.proportional - 0.2).abs() < 1e-5, "{out:?}");
    }

    #[test]
    fn angle_measurement_crossing_pi_is_a_small_change() {
        let mut pid = Pid::new(gains(0.0, 0.0, 1.0));
        pid.update_angle(0.0, PI - 0.005, 0.01);
        let out = pid.update_angle(0.0, -PI + 0.005, 0.01);
        assert!((out.derivative + 1.0).abs() < 1e-3, "{out:?}");
    }

    #[test]
    fn garbage_in_is_finite_out() {
        let mut pid = Pid::new(gains(1.0, 1.0, 1.0));
        for (s, m, dt) in [
            (f32::NAN, 0.0, 0.01),
            (0.0, f32::INFINITY, 0.01),
            (1.0, 0.0, f32::NAN),
            (1.0, 0.0, -1.0),
        ] {
            let out = pid.update(s, m, dt);
            assert!(out.output.is_finite());
        }
    }
}
