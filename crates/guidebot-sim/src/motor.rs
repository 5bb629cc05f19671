//! The wheel motors: a speed-controlled drive with a lag, saturation and a stall band.
//!
//! The motor sets the wheel's angular speed; whether the ground follows is the traction
//! model's business, so a step in set-point spins the wheel up faster than the robot can
//! accelerate and the encoder (which counts wheel turns) over-counts, as on the paper's robot.

use crate::body::{MAX_TF_COEFFICIENTS, MotorModel, TransferFunction};

/// Denominator of the paper's eq. 4, `z² + a1 z + a0`, 10 ms samples: `a1`.
pub const G_A1: f64 = -1.843;
/// Eq. 4's `a0`.
pub const G_A0: f64 = 0.8431;
/// The sample time eq. 4 was identified at, s.
pub const IDENTIFIED_PERIOD: f32 = 0.01;

/// The fast pole of eq. 4 (≈ 0.8436, a 59 ms lag at 10 ms samples).
///
/// The other pole (≈ 0.9994) is the integrator from wheel speed to the measured wheel angle;
/// the identification, over a short record, placed it just inside the unit circle. Taken
/// literally it would make a held speed decay with a 14 s time constant, so the model runs
/// it as the exact integrator it stands for, with unit speed gain. What remains of `G(z)` is
/// its lag and its one-sample delay.
pub fn identified_pole() -> f32 {
    let disc = (G_A1 * G_A1 - 4.0 * G_A0).sqrt();
    ((-G_A1 - disc) / 2.0) as f32
}

// A transfer function's coefficients and history are inline (a few hundred bytes) rather than
// boxed: the motors step every tick, and the control loop is tested to allocate nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
enum Response {
    FirstOrder { time_constant: f32, target: f32 },
    Identified { pole: f32, previous_input: f32 },
    TransferFunction { tf: TransferFunction, state: TfState },
}

/// The past inputs and outputs of a [`TransferFunction`] being run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct TfState {
    /// `u[k], u[k-1], ...`.
    inputs: [f64; MAX_TF_COEFFICIENTS],
    /// `y[k-1], y[k-2], ...`.
    outputs: [f64; MAX_TF_COEFFICIENTS],
}

impl TfState {
    /// Takes `u[k]` and returns `y[k]`:
    /// `a0 y[k] = Σ b(j) u[k-d-j] - Σ a(i) y[k-i]`, `d = n - m` the delay.
    pub(crate) fn step(&mut self, tf: &TransferFunction, input: f64) -> f64 {
        self.inputs.copy_within(0..MAX_TF_COEFFICIENTS - 1, 1);
        self.inputs[0] = input;
        let (b, a, delay) = (tf.numerator(), tf.denominator(), tf.delay());
        let forced: f64 = b.iter().enumerate().map(|(j, b)| b * self.inputs[delay + j]).sum();
        let free: f64 = a[1..].iter().zip(&self.outputs).map(|(a, y)| a * y).sum();
        let y = (forced - free) / a[0];
        self.outputs.copy_within(0..MAX_TF_COEFFICIENTS - 1, 1);
        self.outputs[0] = y;
        y
    }
}

/// One wheel's motor and the wheel angle it has turned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motor {
    response: Response,
    gain: f32,
    max_speed: f32,
    stall_speed: f32,
    speed: f32,
    angle: f64,
}

impl Motor {
    /// A motor at rest; `gain` scales its speed relative to the set-point (1 = exact).
    pub fn new(
        model: MotorModel,
        time_constant: f32,
        max_speed: f32,
        stall_speed: f32,
        gain: f32,
    ) -> Self {
        let response = match model {
            MotorModel::FirstOrder => Response::FirstOrder { time_constant, target: 0.0 },
            MotorModel::Identified => {
                Response::Identified { pole: identified_pole(), previous_input: 0.0 }
            }
            MotorModel::TransferFunction(tf) => {
                Response::TransferFunction { tf, state: TfState::default() }
            }
        };
        Self { response, gain, max_speed, stall_speed, speed: 0.0, angle: 0.0 }
    }

    /// Takes this control tick's set-point, rad/s: the driver clamps it to the top speed and
    /// leaves the motor stalled below the stall speed.
    pub fn command(&mut self, setpoint: f32) {
        let driven = if !setpoint.is_finite() || setpoint.abs() < self.stall_speed {
            0.0
        } else {
            setpoint.clamp(-self.max_speed, self.max_speed)
        };
        let input = driven * self.gain;
        match &mut self.response {
            Response::FirstOrder { target, .. } => *target = input,
            Response::Identified { pole, previous_input } => {
                // s[k+1] = p s[k] + (1 - p) u[k-1]: the speed over the coming tick.
                self.speed = *pole * self.speed + (1.0 - *pole) * *previous_input;
                *previous_input = input;
            }
            Response::TransferFunction { tf, state } => {
                // The speed over the coming tick, as the identified model's.
                self.speed = state.step(tf, f64::from(input)) as f32;
            }
        }
    }

    /// Advances `h` seconds; returns the mean wheel speed over the interval, rad/s.
    pub fn advance(&mut self, h: f32) -> f32 {
        let mean = match self.response {
            Response::FirstOrder { time_constant, target } => {
                let decay = (-h / time_constant.max(1e-6)).exp();
                let start = self.speed;
                self.speed = target + (start - target) * decay;
                // Exact integral of the exponential approach over the interval.
                target + (start - target) * time_constant * (1.0 - decay) / h.max(1e-9)
            }
            Response::Identified { .. } | Response::TransferFunction { .. } => self.speed,
        };
        self.angle += f64::from(mean) * f64::from(h);
        mean
    }

    /// The wheel's angular speed now, rad/s.
    pub fn speed(&self) -> f32 {
        self.speed
    }

    /// The wheel angle turned since the start, rad.
    pub fn angle(&self) -> f64 {
        self.angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_reaches_63_percent_in_one_time_constant() {
        let mut m = Motor::new(MotorModel::FirstOrder, 0.059, 9.0, 0.7, 1.0);
        m.command(5.0);
        for _ in 0..59 {
            m.advance(0.001);
        }
        assert!((m.speed() / 5.0 - 0.632).abs() < 0.01, "{}", m.speed());
    }

    #[test]
    fn identified_pole_is_the_59_ms_lag() {
        let p = identified_pole();
        let tau = -0.01 / p.ln();
        assert!((tau - 0.059).abs() < 0.002, "τ = {tau}");
    }

    #[test]
    fn identified_model_delays_one_sample_then_lags() {
        let mut m = Motor::new(MotorModel::Identified, 0.059, 9.0, 0.7, 1.0);
        m.command(5.0);
        assert_eq!(m.advance(0.01), 0.0, "one-sample delay");
        let mut last = 0.0;
        for _ in 0..200 {
            m.command(5.0);
            last = m.advance(0.01);
        }
        assert!((last - 5.0).abs() < 1e-3, "unit speed gain: {last}");
    }

    #[test]
    fn the_identified_model_as_a_transfer_function_runs_the_same() {
        let p = f64::from(identified_pole());
        let tf = TransferFunction::new(&[1.0 - p], &[1.0, -p], 0.01).expect("valid");
        assert!(tf.is_stable());
        let mut a = Motor::new(MotorModel::Identified, 0.059, 9.0, 0.7, 1.0);
        let mut b = Motor::new(MotorModel::TransferFunction(tf), 0.059, 9.0, 0.7, 1.0);
        for k in 0..300 {
            let setpoint = if (k / 17) % 2 == 0 { 4.0 } else { -2.5 };
            a.command(setpoint);
            b.command(setpoint);
            assert!((a.advance(0.01) - b.advance(0.01)).abs() < 1e-5, "tick {k}");
        }
    }

    #[test]
    fn an_integrator_is_not_a_stable_motor() {
        let tf = TransferFunction::new(&[0.1], &[1.0, -1.0], 0.01).expect("valid");
        assert!(!tf.is_stable());
        assert!(TransferFunction::new(&[1.0, 2.0], &[1.0], 0.01).is_err());
    }

    #[test]
    fn stall_and_saturation() {
        let mut m = Motor::new(MotorModel::FirstOrder, 0.01, 9.0, 0.7, 1.0);
        m.command(0.5);
        for _ in 0..100 {
            m.advance(0.001);
        }
        assert_eq!(m.speed(), 0.0);
        m.command(20.0);
        for _ in 0..1000 {
            m.advance(0.001);
        }
        assert!((m.speed() - 9.0).abs() < 1e-3);
    }

    #[test]
    fn gain_mismatch_scales_the_speed() {
        let mut m = Motor::new(MotorModel::FirstOrder, 0.01, 9.0, 0.7, 1.02);
        m.command(5.0);
        for _ in 0..1000 {
            m.advance(0.001);
        }
        assert!((m.speed() - 5.1).abs() < 1e-3);
    }

    #[test]
    fn angle_integrates_speed() {
        let mut m = Motor::new(MotorModel::FirstOrder, 0.05, 9.0, 0.7, 1.0);
        m.command(4.0);
        let mut sum = 0.0f64;
        for _ in 0..2000 {
            sum += f64::from(m.advance(0.001)) * f64::from(0.001f32);
        }
        assert!((m.angle() - sum).abs() < 1e-9);
        // 2 s at 4 rad/s less the lag's 4 · 0.05 rad.
        assert!((m.angle() - (8.0 - 0.2)).abs() < 1e-3, "{}", m.angle());
    }
}
