//! Reading a scenario file: the TOML document, its overrides, the typed file with the
//! `[robot]` and `[config]` tables merged over their preset, then the checks, every problem
//! located in the text.

use std::path::Path;

use guidebot_core::{Config, Pose2};
use serde::{Deserialize, de::DeserializeOwned};
use toml::{Table, Value};

#[cfg(feature = "irsim")]
use super::irsim;
use super::{
    ExtraRobot, PRESETS, Problem, Scenario, ScenarioError, Source, StartPose, document, error,
    limits, validate,
};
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

/// Reads, overrides, types and checks a source; every problem is located in the text.
pub(super) fn resolve(source: Source) -> Result<Scenario, ScenarioError> {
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
