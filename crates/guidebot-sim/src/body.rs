//! The robot's physical body as the simulator knows it: what the navigator's `Config` only
//! believes (wheel radius, axle length, encoder resolution) is here the truth, and may differ.

use serde::{Deserialize, Serialize};

/// How the motors respond to a wheel-speed set-point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotorModel {
    /// A first-order lag with the body's `motor_time_constant`.
    #[default]
    FirstOrder,
    /// The paper's identified model `G(z)` (eq. 4), run at its 10 ms sample time.
    Identified,
    /// A discrete transfer function from set-point to wheel speed, as `guidebot sysid
    /// --write-motor-model` writes one.
    TransferFunction(TransferFunction),
}

/// Most coefficients of a [`TransferFunction`]'s numerator or denominator.
pub const MAX_TF_COEFFICIENTS: usize = 11;

/// A discrete transfer function `G(z) = (b0 z^m + ... + bm) / (a0 z^n + ... + an)`, its
/// coefficients in descending powers of `z`, run once a sample time; `n - m` is its delay in
/// samples. Fixed capacity, so a [`Body`] stays `Copy`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TransferFunctionFile", into = "TransferFunctionFile")]
pub struct TransferFunction {
    numerator: [f64; MAX_TF_COEFFICIENTS],
    denominator: [f64; MAX_TF_COEFFICIENTS],
    numerator_len: usize,
    denominator_len: usize,
    /// The sample time, s.
    pub sample_time: f32,
}

/// A [`TransferFunction`] as the scenario file has it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransferFunctionFile {
    numerator: Vec<f64>,
    denominator: Vec<f64>,
    sample_time: f32,
}

impl TryFrom<TransferFunctionFile> for TransferFunction {
    type Error = String;

    fn try_from(file: TransferFunctionFile) -> Result<Self, String> {
        Self::new(&file.numerator, &file.denominator, file.sample_time)
    }
}

impl From<TransferFunction> for TransferFunctionFile {
    fn from(tf: TransferFunction) -> Self {
        Self {
            numerator: tf.numerator().to_vec(),
            denominator: tf.denominator().to_vec(),
            sample_time: tf.sample_time,
        }
    }
}

impl TransferFunction {
    /// A transfer function of these coefficients (descending powers of `z`): proper (the
    /// numerator no longer than the denominator), finite, with a non-zero leading denominator
    /// coefficient and at most [`MAX_TF_COEFFICIENTS`] each.
    pub fn new(numerator: &[f64], denominator: &[f64], sample_time: f32) -> Result<Self, String> {
        let most = MAX_TF_COEFFICIENTS;
        if numerator.is_empty() || numerator.len() > most {
            return Err(format!(
                "numerator: needs 1 to {most} coefficients, not {}",
                numerator.len()
            ));
        }
        if denominator.is_empty() || denominator.len() > most {
            return Err(format!(
                "denominator: needs 1 to {most} coefficients, not {}",
                denominator.len()
            ));
        }
        if numerator.len() > denominator.len() {
            return Err("numerator: more coefficients than the denominator (the motor would \
                        answer before it is told)"
                .into());
        }
        if numerator.iter().chain(denominator).any(|c| !c.is_finite()) {
            return Err("coefficients must be finite numbers".into());
        }
        if denominator[0] == 0.0 {
            return Err("denominator: the leading coefficient must not be zero".into());
        }
        let mut tf = Self {
            numerator: [0.0; MAX_TF_COEFFICIENTS],
            denominator: [0.0; MAX_TF_COEFFICIENTS],
            numerator_len: numerator.len(),
            denominator_len: denominator.len(),
            sample_time,
        };
        tf.numerator[..numerator.len()].copy_from_slice(numerator);
        tf.denominator[..denominator.len()].copy_from_slice(denominator);
        Ok(tf)
    }

    /// The numerator's coefficients, descending powers of `z`.
    pub fn numerator(&self) -> &[f64] {
        &self.numerator[..self.numerator_len]
    }

    /// The denominator's coefficients, descending powers of `z`.
    pub fn denominator(&self) -> &[f64] {
        &self.denominator[..self.denominator_len]
    }

    /// Samples between a set-point and the first speed it changes: `n - m`.
    pub fn delay(&self) -> usize {
        self.denominator_len - self.numerator_len
    }

    /// Whether its impulse response dies away (every pole inside the unit circle), judged
    /// by running it: after 20 000 samples it must have fallen under a millionth of its peak.
    pub fn is_stable(&self) -> bool {
        let mut state = crate::motor::TfState::default();
        let mut peak = 0.0f64;
        let mut last = 0.0f64;
        for k in 0..20_000 {
            let y = state.step(self, if k == 0 { 1.0 } else { 0.0 });
            if !y.is_finite() {
                return false;
            }
            peak = peak.max(y.abs());
            last = y.abs();
        }
        last <= 1e-6 * peak.max(f64::MIN_POSITIVE)
    }
}

/// The outline of the robot's footprint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyShape {
    /// A `length` x `width` rectangle centred on the axle.
    #[default]
    Box,
    /// A disc of diameter `width` centred on the axle (IR-SIM's robots).
    Disc,
}

/// Physical parameters of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Body {
    /// Mass, kg.
    pub mass: f32,
    /// Footprint length along x, m (centred on the axle).
    pub length: f32,
    /// Footprint width along y, m (the diameter of a disc).
    pub width: f32,
    /// The footprint's outline.
    pub shape: BodyShape,
    /// True wheel radius, m (by default what the navigator believes: `config.drive`).
    pub wheel_radius: f32,
    /// True distance between the wheels, m (by default `config.drive.axle_length`).
    pub axle_length: f32,
    /// True encoder counts per wheel revolution (by default `config.ticks_per_rev`).
    pub ticks_per_rev: f32,
    /// Fraction of the weight carried by the two powered wheels (the casters carry the rest).
    pub drive_load: f32,
    /// Tyre-floor friction coefficient, along and across the wheel.
    pub friction: f32,
    /// Rolling resistance coefficient of the omni casters.
    pub caster_rolling_resistance: f32,
    /// Time constant of the motors' closed-loop speed response, s.
    pub motor_time_constant: f32,
    /// The motor response model.
    pub motor_model: MotorModel,
    /// Top wheel speed the motors reach, rad/s.
    pub motor_max_speed: f32,
    /// Wheel speed set-points under this leave the motor stalled, rad/s.
    pub motor_stall_speed: f32,
    /// World heading at which the compass reads zero (magnetic north), rad.
    pub compass_zero: f32,
    /// Rays cast across each ultrasonic sensor's cone (the nearest echo wins).
    pub ultrasonic_rays: u32,
}

impl Default for Body {
    fn default() -> Self {
        Self::paper_robot()
    }
}

impl Body {
    /// The paper's robot (masses and friction are ours; the paper gives none).
    pub fn paper_robot() -> Self {
        Self {
            mass: 20.0,
            length: 0.40,
            width: 0.36,
            shape: BodyShape::Box,
            wheel_radius: 0.05,
            axle_length: 0.30,
            ticks_per_rev: 8400.0,
            drive_load: 0.7,
            friction: 0.8,
            caster_rolling_resistance: 0.02,
            motor_time_constant: 0.059,
            motor_model: MotorModel::FirstOrder,
            motor_max_speed: 9.0,
            motor_stall_speed: 0.7,
            compass_zero: 0.35,
            ultrasonic_rays: 3,
        }
    }

    /// The footprint's collision shape, centred on the axle.
    pub fn footprint(&self) -> rapier2d::parry::shape::SharedShape {
        use rapier2d::parry::shape::SharedShape;
        match self.shape {
            BodyShape::Box => SharedShape::cuboid(self.length / 2.0, self.width / 2.0),
            BodyShape::Disc => SharedShape::ball(self.width / 2.0),
        }
    }

    /// Half the footprint's smallest extent, m: how near an obstacle its centre can get.
    pub fn half_width(&self) -> f32 {
        match self.shape {
            BodyShape::Box => self.length.min(self.width) / 2.0,
            BodyShape::Disc => self.width / 2.0,
        }
    }

    /// Distance from the centre to the farthest point of the footprint, m: the radius a turn in
    /// place sweeps.
    pub fn swept_radius(&self) -> f32 {
        match self.shape {
            BodyShape::Box => self.length.hypot(self.width) / 2.0,
            BodyShape::Disc => self.width / 2.0,
        }
    }

    /// Moment of inertia about the centre for a uniform body of this footprint, kg m².
    pub fn inertia(&self) -> f32 {
        match self.shape {
            BodyShape::Box => self.mass * (self.length.powi(2) + self.width.powi(2)) / 12.0,
            BodyShape::Disc => self.mass * self.width.powi(2) / 8.0,
        }
    }

    /// The paper's robot built exactly as `config` believes it is (wheel radius, axle
    /// length, encoder resolution).
    pub fn matching(config: &guidebot_core::Config) -> Self {
        Self {
            wheel_radius: config.drive.wheel_radius,
            axle_length: config.drive.axle_length,
            ticks_per_rev: config.ticks_per_rev,
            ..Self::paper_robot()
        }
    }
}
