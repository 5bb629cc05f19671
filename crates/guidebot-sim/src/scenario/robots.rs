//! The other robots a scenario may hold beside the first.

use serde::{Deserialize, Serialize};

use crate::controller::Dash;
use crate::kinematic::Kinematic;
use crate::world::Point;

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
