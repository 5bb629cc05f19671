//! Scenario files: the world, the robot and what it must do, read from TOML with errors that
//! name the file, line, field and problem.
//!
//! Every field and its unit is documented in the workspace's `scenarios/README.md`. A file is
//! read in four steps: TOML syntax; `key=value` overrides applied to the document; typed
//! fields (unknown or mistyped fields are errors), with the `[robot]` and `[config]` tables
//! merged over the chosen preset; then the values checked (negative radii, a goal inside an
//! obstacle, a start pose in collision, ...). All problems found are reported together.

mod builtin;
mod document;
mod error;
#[cfg(feature = "irsim")]
mod irsim;
pub mod limits;
mod read;
mod robots;
mod validate;

use std::path::Path;
use std::sync::Arc;

use guidebot_core::{Config, Pose2, Route, SensorKind, Vec2};

pub use document::Override;
pub use error::{Problem, ScenarioError, line_column, locate_nearest, printable};
use read::resolve;
pub use read::{read_input, typed};
pub use robots::{ExtraRobot, StartPose};

use crate::body::Body;
use crate::controller::Dash;
use crate::excitation::Excitation;
use crate::faults::Faults;
use crate::fixes::Fixes;
use crate::instruments::Lidar;
use crate::judge::Success;
use crate::kinematic::Kinematic;
use crate::serial::SerialLink;
use crate::world::{Hall, Obstacle, Person, Point};

/// The robot presets a scenario may start from (`[robot] preset = "..."`).
pub const PRESETS: &[&str] = &["paper"];

/// A scenario, resolved and checked: everything a simulation needs.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// What the scenario shows.
    pub description: String,
    /// Longest simulated time, s.
    pub duration: f32,
    /// The navigator's control period, s.
    pub control_period: f32,
    /// Physics steps per control period.
    pub physics_substeps: u32,
    /// Seed of every random draw (sensor, compass and lidar noise, dropout).
    pub seed: u64,
    /// The robot's start pose, world frame.
    pub start: Pose2,
    /// Intermediary waypoints, in order, m.
    pub waypoints: Vec<Point>,
    /// The final goal, m.
    pub goal: Point,
    /// Walls all round, if any.
    pub hall: Option<Hall>,
    /// Fixed obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Moving obstacles.
    pub people: Vec<Person>,
    /// The robot preset's name.
    pub preset: String,
    /// The navigator's configuration: the preset with the file's `[config]` over it.
    pub config: Config,
    /// The robot's physical body: the preset with the file's `[robot]` over it.
    pub body: Body,
    /// Faults switched on.
    pub faults: Faults,
    /// A lidar on every robot, if any.
    pub lidar: Option<Lidar>,
    /// IR-SIM's dash controller instead of the navigator, if set.
    pub dash: Option<Dash>,
    /// An IR-SIM kinematic model moving the first robot instead of its wheels, if set (with
    /// `dash`, which it needs).
    pub kinematic: Option<Kinematic>,
    /// More robots, after the first (whose trace and metrics a run reports).
    pub robots: Vec<ExtraRobot>,
    /// A serial line between each robot's wheel board and navigator board, if any; without
    /// one the navigator reads the sensors and drives the wheels directly.
    pub link: Option<SerialLink>,
    /// Position fix sources (markers, an indoor positioning system) for every robot; none
    /// by default.
    pub fixes: Fixes,
    /// How a run is judged, on the robot's true position.
    pub success: Success,
    /// A set-point signal that drives the first robot's wheels instead of its navigator, for
    /// system identification (`docs/sysid.md`); none by default.
    pub excitation: Option<Excitation>,
    source: Source,
}

#[derive(Debug, Clone)]
struct Source {
    origin: String,
    text: Arc<str>,
    overrides: Vec<Override>,
    /// The text is guidebot's translation of another format (an IR-SIM world): its lines are
    /// not the file's, so errors name fields only.
    translated: bool,
    /// What of the file was left out without changing what happens in it.
    warnings: Arc<[Problem]>,
    /// The IR-SIM world the text was translated from, if any: a `seed` override translates it
    /// again, since its random placements are drawn from the seed.
    #[cfg_attr(not(feature = "irsim"), allow(dead_code))]
    irsim: Option<Arc<str>>,
}

impl Scenario {
    /// Reads a scenario from TOML text; `origin` names it in errors (a path, say).
    pub fn from_toml(text: &str, origin: impl Into<String>) -> Result<Self, ScenarioError> {
        let overrides = Vec::new();
        let origin = origin.into();
        let warnings = Arc::from([]);
        let text = text.into();
        resolve(Source { origin, text, overrides, translated: false, warnings, irsim: None })
    }

    /// Reads an IR-SIM world (YAML) as a scenario: its obstacles and obstacle map, its robots
    /// with IR-SIM's `dash` behaviour or standing still, their kinematics, placement and
    /// `lidar2d` (`docs/irsim.md` says what is read). An obstacle map is looked for beside
    /// `origin`, taken as the world's path.
    ///
    /// Without the crate's `irsim` feature (on by default) every world is an error saying so.
    pub fn from_irsim(yaml: &str, origin: impl Into<String>) -> Result<Self, ScenarioError> {
        let origin = origin.into();
        #[cfg(feature = "irsim")]
        {
            let (text, warnings) = irsim::to_toml(yaml, &origin, 0)?;
            let (text, warnings) = (text.into(), warnings.into());
            let (overrides, irsim) = (Vec::new(), Some(yaml.into()));
            resolve(Source { origin, text, overrides, translated: true, warnings, irsim })
        }
        #[cfg(not(feature = "irsim"))]
        {
            let _ = yaml;
            let message = "IR-SIM worlds need guidebot-sim's `irsim` feature, which this build \
                           leaves out";
            Err(ScenarioError::single(origin, Problem::new("", message)))
        }
    }

    /// Reads a scenario file: TOML, or an IR-SIM world if it ends in `.yaml` or `.yml`.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = read_input(path, "scenario", Self::names())?;
        match path.extension().and_then(|e| e.to_str()) {
            Some("yaml" | "yml") => Self::from_irsim(&text, origin),
            _ => Self::from_toml(&text, origin),
        }
    }

    /// A built-in scenario by name (see [`Scenario::names`]).
    pub fn builtin(name: &str) -> Result<Self, ScenarioError> {
        let (_, text) = builtin::BUILTINS.iter().find(|(n, _)| *n == name).ok_or_else(|| {
            let names = Self::names().collect::<Vec<_>>().join(", ");
            let problem = Problem::new(
                "",
                format!("no built-in scenario `{name}`; the built-ins are: {names}"),
            );
            ScenarioError::single(name.to_owned(), problem)
        })?;
        Self::from_toml(text, format!("builtin:{name}"))
    }

    /// A file path if one exists there (or the argument ends in `.toml`, `.yaml` or `.yml`, or
    /// holds a `/`), else a built-in name.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        let path = Path::new(name_or_path);
        let file_like = [".toml", ".yaml", ".yml"].iter().any(|e| name_or_path.ends_with(e))
            || name_or_path.contains(std::path::MAIN_SEPARATOR)
            || name_or_path.contains('/');
        if path.exists() || file_like { Self::from_file(path) } else { Self::builtin(name_or_path) }
    }

    /// Names of the built-in scenarios.
    pub fn names() -> impl Iterator<Item = &'static str> {
        builtin::BUILTINS.iter().map(|(name, _)| *name)
    }

    /// The same source re-read with more `key=value` overrides applied (later ones win).
    pub fn with_overrides(
        &self,
        overrides: impl IntoIterator<Item = Override>,
    ) -> Result<Self, ScenarioError> {
        let mut source = self.source.clone();
        source.overrides.extend(overrides);
        resolve(source)
    }

    /// Where the scenario came from: a file path, `builtin:<name>` or the origin given.
    pub fn origin(&self) -> &str {
        &self.source.origin
    }

    /// The TOML text it was read from (before overrides).
    pub fn source_text(&self) -> &str {
        &self.source.text
    }

    /// What of the file was read past without changing what happens in the world (an IR-SIM
    /// world's `gui` section, colours and plot options), one entry per field: tell the user
    /// once, as a warning.
    pub fn warnings(&self) -> &[Problem] {
        &self.source.warnings
    }

    /// The overrides applied to the source, in order.
    pub fn overrides(&self) -> &[Override] {
        &self.source.overrides
    }

    /// Whether the seed changes a run: some sensor, compass or lidar noise, a dropout, bytes
    /// corrupted or lost on the link, or a position fix source (its noise) is on. Without,
    /// every seed gives the same run.
    pub fn is_random(&self) -> bool {
        let sensors = self
            .faults
            .sensors
            .is_some_and(|s| s.ir_noise != 0.0 || s.ultrasonic_noise != 0.0 || s.dropout != 0.0);
        let compass = self.faults.compass.as_ref().is_some_and(|c| c.noise != 0.0);
        let lidar = self.lidar.is_some_and(|l| l.noise != 0.0);
        let link = self.link.is_some_and(|l| l.is_random());
        let excitation = self.excitation.as_ref().is_some_and(Excitation::is_random);
        sensors || compass || lidar || link || excitation || !self.fixes.is_empty()
    }

    /// The range sensors' names in frame order, as traces and logs use them: `ir0`, `ir1`, ...,
    /// `us0`, ..., `laser0`, ..., numbered per kind.
    pub fn sensor_names(&self) -> Vec<String> {
        let mut counts = [0usize; 3];
        self.config
            .sensors
            .sensors()
            .iter()
            .map(|sensor| {
                let (kind, slot) = match sensor.kind {
                    SensorKind::Infrared(_) => ("ir", 0),
                    SensorKind::Ultrasonic => ("us", 1),
                    SensorKind::Laser => ("laser", 2),
                };
                counts[slot] += 1;
                format!("{kind}{}", counts[slot] - 1)
            })
            .collect()
    }

    /// The navigator's route: waypoints, then the goal.
    pub fn route(&self) -> Route {
        route_through(&self.waypoints, self.goal)
    }

    /// Every robot's start pose and route, the first robot first.
    pub fn all_robots(&self) -> Vec<(Pose2, Route)> {
        let first = (self.start, self.route());
        let others = self.robots.iter().map(|r| {
            let start = Pose2 { x: r.start.x, y: r.start.y, heading: r.start.heading };
            (start, route_through(&r.waypoints, r.goal))
        });
        std::iter::once(first).chain(others).collect()
    }

    /// Every robot's `dash` and kinematic model (if any), the first robot first: a robot of
    /// `[[robots]]` takes its own `dash` if it has one, else the scenario's.
    pub fn all_drives(&self) -> Vec<(Option<Dash>, Option<Kinematic>)> {
        let others = self.robots.iter().map(|r| (r.dash.or(self.dash), r.kinematic));
        std::iter::once((self.dash, self.kinematic)).chain(others).collect()
    }

    /// Every fixed obstacle, the hall's walls first, with the field each came from.
    pub fn all_obstacles(&self) -> Vec<(String, Obstacle)> {
        let hall =
            self.hall.iter().flat_map(|h| h.walls()).map(|w| ("the hall's walls".to_owned(), w));
        let rest = self
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| (format!("obstacles[{i}] ({})", o.kind()), o.clone()));
        hall.chain(rest).collect()
    }
}

fn route_through(waypoints: &[Point], goal: Point) -> Route {
    let points: Vec<Vec2> =
        waypoints.iter().chain([&goal]).map(|p| Vec2::new(p[0], p[1])).collect();
    // `limits` keeps the waypoints within MAX_WAYPOINTS - 1.
    Route::from_points(&points).unwrap_or_default()
}
