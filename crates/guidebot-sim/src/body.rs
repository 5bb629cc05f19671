//! The robot's physical body as the simulator knows it: what the navigator's `Config` only
//! believes (wheel radius, axle length, encoder resolution) is here the truth, and may differ.

use serde::{Deserialize, Serialize};

/// How the motors respond to a wheel-speed set-point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotorModel {
    /// A first-order lag with the body's `motor_time_constant`.
    #[default]
    FirstOrder,
    /// The paper's identified model `G(z)` (eq. 4), run at its 10 ms sample time.
    Identified,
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
