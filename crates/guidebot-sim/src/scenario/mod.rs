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
mod robots;
mod validate;

use std::path::Path;
use std::sync::Arc;

use guidebot_core::{Config, Pose2, Route, SensorKind, Vec2};
use serde::{Deserialize, de::DeserializeOwned};
use toml::{Table, Value};

pub use document::Override;
pub use error::{Problem, ScenarioError, line_column, locate_nearest, printable};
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

/// The file's layout, before presets are applied.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: Option<String>,
    #[serde(default)]
    description: String,
    #[serde(default = "default_duration")]
    duration: f32,
    #[serde(default = "default_control_period")]
    control_period: f32,
    #[serde(default = "default_substeps")]
    physics_substeps: u32,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    start: StartPose,
    route: RouteFile,
    #[serde(default)]
    world: WorldFile,
    #[serde(default)]
    robot: Table,
    #[serde(default)]
    config: Table,
    #[serde(default)]
    obstacles: Vec<Obstacle>,
    #[serde(default)]
    people: Vec<Person>,
    #[serde(default)]
    faults: Faults,
    #[serde(default)]
    lidar: Option<Lidar>,
    #[serde(default)]
    dash: Option<Dash>,
    #[serde(default)]
    kinematic: Option<Kinematic>,
    #[serde(default)]
    robots: Vec<ExtraRobot>,
    #[serde(default)]
    link: Option<SerialLink>,
    #[serde(default)]
    fixes: Fixes,
    #[serde(default)]
    success: Success,
    #[serde(default)]
    excitation: Option<Excitation>,
}

fn default_duration() -> f32 {
    120.0
}

fn default_control_period() -> f32 {
    0.01
}

fn default_substeps() -> u32 {
    2
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RouteFile {
    #[serde(default)]
    waypoints: Vec<Point>,
    goal: Point,
}

#[derive(Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct WorldFile {
    hall: Option<Hall>,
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

/// Reads, overrides, types and checks a source; every problem is located in the text.
fn resolve(source: Source) -> Result<Scenario, ScenarioError> {
    #[cfg(feature = "irsim")]
    let source = reseeded(source)?;
    let fail = |problems: Vec<Problem>| Err(locate_all(&source, problems));
    let mut doc: Table = match toml::from_str(&source.text) {
        Ok(doc) => doc,
        Err(e) => {
            let mut p = Problem::new("", format!("invalid TOML: {}", e.message()));
            if !source.translated {
                p.location = e.span().map(|s| error::line_column(&source.text, s.start));
            }
            return Err(ScenarioError::single(source.origin.clone(), p));
        }
    };
    for o in &source.overrides {
        if let Err(p) = document::apply(&mut doc, o) {
            return fail(vec![p]);
        }
    }
    let mut too_many = limits::check(&doc);
    too_many.extend(limits::beyond_f32(&doc));
    if !too_many.is_empty() {
        return fail(too_many);
    }
    let file: ScenarioFile = match typed(Value::Table(doc), "") {
        Ok(file) => file,
        Err(p) => return fail(vec![p]),
    };
    let mut problems = Vec::new();
    let mut robot = file.robot;
    let preset = preset(&mut robot, &mut problems);
    let config = over_preset(&Config::paper_robot(), &file.config, "config", &mut problems);
    let body = config
        .as_ref()
        .and_then(|c| over_preset(&Body::matching(c), &robot, "robot", &mut problems));
    let (Some(config), Some(body), true) = (config, body, problems.is_empty()) else {
        return fail(problems);
    };
    let scenario = Scenario {
        name: file.name.unwrap_or_else(|| default_name(&source.origin)),
        description: file.description,
        duration: file.duration,
        control_period: file.control_period,
        physics_substeps: file.physics_substeps,
        seed: file.seed,
        start: Pose2 { x: file.start.x, y: file.start.y, heading: file.start.heading },
        waypoints: file.route.waypoints,
        goal: file.route.goal,
        hall: file.world.hall,
        obstacles: file.obstacles,
        people: file.people,
        preset,
        config,
        body,
        faults: file.faults,
        lidar: file.lidar,
        dash: file.dash,
        kinematic: file.kinematic,
        robots: file.robots,
        link: file.link,
        fixes: file.fixes,
        success: file.success,
        excitation: file.excitation,
        source: source.clone(),
    };
    let problems = validate::check(&scenario);
    if problems.is_empty() { Ok(scenario) } else { fail(problems) }
}

/// The `[robot]` table's preset, taken out of it (`paper` if none is named), with a problem
/// for a preset that is not a name or not one of [`PRESETS`].
fn preset(robot: &mut Table, problems: &mut Vec<Problem>) -> String {
    let preset = match robot.remove("preset") {
        None => "paper".to_owned(),
        Some(Value::String(name)) => name,
        Some(other) => {
            problems
                .push(Problem::new("robot.preset", format!("must be a preset name, not {other}")));
            "paper".to_owned()
        }
    };
    if !PRESETS.contains(&preset.as_str()) {
        problems.push(Problem::new(
            "robot.preset",
            format!("unknown preset `{preset}`; presets: {}", PRESETS.join(", ")),
        ));
    }
    preset
}

/// The source with its IR-SIM world translated again if an override sets the seed: the world's
/// random placements are drawn from the seed, so another seed places it anew, as a seeded
/// IR-SIM does.
#[cfg(feature = "irsim")]
fn reseeded(mut source: Source) -> Result<Source, ScenarioError> {
    if let Some(yaml) = &source.irsim {
        let seed = source.overrides.iter().rev().find(|o| o.key == "seed");
        let seed = seed.and_then(|o| o.value.as_integer()).and_then(|s| u64::try_from(s).ok());
        if let Some(seed) = seed {
            source.text = irsim::to_toml(yaml, &source.origin, seed)?.0.into();
        }
    }
    Ok(source)
}

/// `preset` with the file's partial table merged over it, typed; problems are collected.
fn over_preset<T>(preset: &T, over: &Table, field: &str, problems: &mut Vec<Problem>) -> Option<T>
where
    T: serde::Serialize + DeserializeOwned,
{
    let mut base = match Table::try_from(preset) {
        Ok(base) => base,
        Err(e) => {
            problems.push(Problem::new(field, format!("internal: cannot encode the preset: {e}")));
            return None;
        }
    };
    let unknown = document::merge(&mut base, over, field);
    if !unknown.is_empty() {
        problems.extend(unknown);
        return None;
    }
    typed(Value::Table(base), field).map_err(|p| problems.push(p)).ok()
}

/// The text of an input file named by a user, or the error they are shown, naming the file:
/// `kind` is what the file holds (`scenario`, `venue`), and a file that is not there lists the
/// built-in ones of that kind, since the name may have meant one.
pub fn read_input<'a>(
    path: &Path,
    kind: &str,
    builtins: impl Iterator<Item = &'a str>,
) -> Result<String, ScenarioError> {
    crate::input::read_to_string(path).map_err(|e| {
        let message = if e.kind() == std::io::ErrorKind::NotFound {
            let names = builtins.collect::<Vec<_>>().join(", ");
            format!("no such file (nor a built-in {kind}: those are {names})")
        } else {
            format!("cannot read the file: {e}")
        };
        ScenarioError::single(path.display().to_string(), Problem::new("", message))
    })
}

/// Deserializes a TOML value into `T`; a failure is a [`Problem`] naming the failing field's
/// path as scenario errors do (`prefix` is the path of `value` itself), for files that embed
/// scenario fields in their own format, such as the kiosk's venues.
pub fn typed<T: DeserializeOwned>(value: Value, prefix: &str) -> Result<T, Problem> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let mut path = e.path().to_string();
        if path == "." {
            path.clear();
        }
        let message = e.inner().message().to_owned();
        // An unknown field is reported at the field itself in some places and at its parent in
        // others (inside flattened or untagged types): point at the field either way.
        if let Some(name) =
            message.strip_prefix("unknown field `").and_then(|m| m.split('`').next())
            && path != name
            && !path.ends_with(&format!(".{name}"))
        {
            path = if path.is_empty() { name.to_owned() } else { format!("{path}.{name}") };
        }
        let field = match (prefix.is_empty(), path.is_empty()) {
            (true, _) => path,
            (false, true) => prefix.to_owned(),
            (false, false) => format!("{prefix}.{path}"),
        };
        Problem::new(field, message)
    })
}

/// Adds file locations and the overrides responsible to every problem.
fn locate_all(source: &Source, mut problems: Vec<Problem>) -> ScenarioError {
    for p in &mut problems {
        if p.set_by.is_none() {
            p.set_by = source
                .overrides
                .iter()
                .rev()
                .find(|o| {
                    p.field == o.key
                        || p.field.starts_with(&format!("{}.", o.key))
                        || p.field.starts_with(&format!("{}[", o.key))
                })
                .map(|o| o.to_string());
        }
        if p.location.is_none() && !p.field.is_empty() && !source.translated {
            p.location = error::locate_nearest(&source.text, &p.field);
        }
    }
    problems.sort_by_key(|p| p.location.map_or(usize::MAX, |l| l.0));
    ScenarioError { origin: source.origin.clone(), problems }
}

fn default_name(origin: &str) -> String {
    let stem = origin.strip_prefix("builtin:").unwrap_or(origin);
    Path::new(stem)
        .file_stem()
        .map_or_else(|| stem.to_owned(), |s| s.to_string_lossy().into_owned())
}
