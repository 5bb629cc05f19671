//! Faults a scenario can switch on. Each is off (`None`) by default; each wraps a clean model
//! (the robot's body, its motors, its sensors) rather than adding branches through it.

use serde::{Deserialize, Serialize};

/// Every fault of a scenario.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Faults {
    /// Wheels that skid: a slippery floor and motors that spin up fast.
    pub skid: Option<Skid>,
    /// A robot that does not drive straight.
    pub crooked: Option<Crooked>,
    /// Noisy, biased range sensors that sometimes return nothing.
    pub sensors: Option<SensorFaults>,
    /// Encoders that report in coarse steps.
    pub encoders: Option<EncoderFaults>,
    /// A compass with noise, bias and magnetic disturbances.
    pub compass: Option<CompassFaults>,
}

/// Wheel skid: the paper's first field problem.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Skid {
    /// Tyre-floor friction coefficient under the powered wheels (the robot's own is 0.8).
    pub friction: f32,
    /// Time constant of the motors' speed response, s (the robot's own is 0.059): a faster
    /// motor asks more of the tyres when the set-point steps.
    pub motor_time_constant: f32,
}

impl Default for Skid {
    fn default() -> Self {
        Self { friction: 0.2, motor_time_constant: 0.03 }
    }
}

/// Crooked drive: the paper's second field problem, from its four listed causes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Crooked {
    /// Right wheel radius relative to nominal, minus 1 (0.02: 2% larger).
    pub wheel_radius_mismatch: f32,
    /// Right motor's speed gain relative to the left, minus 1 (0.02: 2% faster).
    pub motor_gain_mismatch: f32,
    /// Yaw of the right wheel's axle from square, rad (positive toes it to the left).
    pub axle_yaw: f32,
    /// Centre of mass offset from the axle centre in the robot frame, m.
    pub com_offset: [f32; 2],
}

/// Range sensor corruption, applied to every sensor of the navigator's layout (infrared,
/// ultrasonic and laser; not the lidar, which has a noise of its own).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorFaults {
    /// Standard deviation of infrared output noise, V.
    pub ir_noise: f32,
    /// Standard deviation of ultrasonic range noise, m.
    pub ultrasonic_noise: f32,
    /// Constant error added to every range, m.
    pub bias: f32,
    /// Probability that a reading is lost, 0-1.
    pub dropout: f32,
}

/// Encoder corruption.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EncoderFaults {
    /// Counts are reported in steps of this many ticks (1 = exact).
    pub quantum: u32,
}

impl Default for EncoderFaults {
    fn default() -> Self {
        Self { quantum: 4 }
    }
}

/// Compass corruption.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompassFaults {
    /// Standard deviation of heading noise, rad.
    pub noise: f32,
    /// Constant heading offset, rad (a navigator that calibrates at start absorbs it).
    pub bias: f32,
    /// Amplitude of hard-iron distortion, rad: the error is `hard_iron · sin(heading)`.
    pub hard_iron: f32,
    /// Places where steel in the building bends the field.
    pub disturbances: Vec<Disturbance>,
}

/// A local magnetic disturbance: the compass error is `deflection · exp(-(d / radius)²)` at
/// distance `d` from the centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// Centre, world frame, m.
    pub centre: [f32; 2],
    /// Radius, m.
    pub radius: f32,
    /// Heading error at the centre, rad.
    pub deflection: f32,
}
