//! What a scenario can add for multi-robot and lidar worlds: a ring-of-rays sensor, IR-SIM's
//! `dash` controller, and more robots.

use serde::{Deserialize, Serialize};

pub use crate::rvo::{Rvo, RvoMode};
use crate::world::Point;

/// A 2D lidar at the robot's centre: `beams` rays spread evenly over `angle_range` centred on
/// the heading (one beam points straight ahead), as IR-SIM's `lidar2d`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Lidar {
    /// Number of rays.
    pub beams: u32,
    /// Nearest valid range, m.
    pub range_min: f32,
    /// Farthest range, m; a ray that hits nothing nearer reads this.
    pub range_max: f32,
    /// Angle from the first ray to the last, rad.
    pub angle_range: f32,
    /// Standard deviation of range noise, m.
    pub noise: f32,
    /// Where the lidar sits on the robot: forward and left of its centre, m, and the angle its
    /// middle ray makes with the heading, rad (IR-SIM's sensor `offset`).
    #[serde(skip_serializing_if = "is_zero")]
    pub offset: [f32; 3],
}

fn is_zero(offset: &[f32; 3]) -> bool {
    *offset == [0.0; 3]
}

impl Default for Lidar {
    fn default() -> Self {
        Self {
            beams: 16,
            range_min: 0.0,
            range_max: 1.5,
            angle_range: 5.890486,
            noise: 0.0,
            offset: [0.0; 3],
        }
    }
}

impl Lidar {
    /// The direction of each ray relative to the heading, rad.
    pub fn angles(&self) -> impl Iterator<Item = f32> + '_ {
        let n = self.beams.max(1);
        (0..n).map(move |i| {
            if n == 1 {
                0.0
            } else {
                -self.angle_range / 2.0 + self.angle_range * i as f32 / (n - 1) as f32
            }
        })
    }
}

/// IR-SIM's `dash` behaviour instead of the navigator: turn towards the goal at `turn_rate`
/// until within `angle_tolerance` of it, drive at `speed · cos(heading error)`, and at the goal
/// turn round for the start again when `shuttle` is set. Like IR-SIM's, it steers by the
/// robot's true pose: it is a scripted peer behaviour, not a navigator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dash {
    /// Top forward speed, m/s.
    pub speed: f32,
    /// Turn rate while turning, rad/s.
    pub turn_rate: f32,
    /// Heading error under which the robot stops turning, rad.
    pub angle_tolerance: f32,
    /// Distance at which a goal counts as reached, m.
    pub goal_threshold: f32,
    /// Whether to shuttle between the start and the goal for ever.
    pub shuttle: bool,
}

impl Default for Dash {
    fn default() -> Self {
        Self {
            speed: 1.0,
            turn_rate: 3.0,
            angle_tolerance: 0.02,
            goal_threshold: 0.1,
            shuttle: true,
        }
    }
}

/// IR-SIM's motion models for a robot that is not pushed by its wheels: its pose follows the
/// model's equations each tick, as IR-SIM moves it (a kinematic body, stopped for good by its
/// first contact, as IR-SIM's `stop` collision mode stops it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// Moves in any direction without turning: commands are forward and lateral speeds.
    Omni,
    /// Moves in any direction and turns: forward and lateral speeds and a yaw rate.
    OmniAngular,
    /// A car: a speed and a steering angle, turning at `speed · tan(steer) / wheelbase`.
    Acker,
    /// A differential drive as IR-SIM moves it (not pushed by wheels): a speed along the
    /// heading and a yaw rate.
    Diff,
}

/// A robot moved by one of IR-SIM's kinematic models with IR-SIM's `dash` behaviour for it; the
/// goal threshold, angle tolerance and shuttling are the robot's [`Dash`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Kinematic {
    /// The motion model.
    pub model: Model,
    /// The largest command of each component: forward m/s, lateral m/s (the steering angle,
    /// rad, for `acker`) and yaw rate rad/s (`omni-angular` only); zeros stand still.
    pub vel_max: [f32; 3],
    /// The smallest command of each component, in the same units (IR-SIM's `vel_min`).
    pub vel_min: [f32; 3],
    /// Distance between the axles, m (`acker` only).
    #[serde(default)]
    pub wheelbase: f32,
    /// The largest change of each component per second (IR-SIM's `acce`), if limited.
    #[serde(default)]
    pub acce: Option<[f32; 3]>,
    /// Steered by IR-SIM's `rvo` (avoiding the other robots and the obstacles) instead of
    /// `dash`, if set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rvo: Option<Rvo>,
    /// At each goal reached, a new one drawn uniformly in this box (IR-SIM's `wander`), if set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wander: Option<Wander>,
}

/// Where IR-SIM's `wander` draws a robot's goals: uniformly between two corners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wander {
    /// The corner of the smallest x and y, m.
    pub low: [f32; 2],
    /// The corner of the largest, m.
    pub high: [f32; 2],
}

/// Another robot in the world: the same body, configuration, sensors and controller as the
/// first, with its own start and route (and its own `dash` or motion model, if given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraRobot {
    /// Start position and heading.
    #[serde(default)]
    pub start: StartPose,
    /// Intermediary waypoints, m.
    #[serde(default)]
    pub waypoints: Vec<Point>,
    /// Final goal, m.
    pub goal: Point,
    /// Its own `dash` parameters instead of the scenario's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dash: Option<Dash>,
    /// Moved by an IR-SIM kinematic model instead of its wheels (whatever the first robot's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic: Option<Kinematic>,
}

/// A start pose in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartPose {
    /// m.
    pub x: f32,
    /// m.
    pub y: f32,
    /// rad.
    pub heading: f32,
}
