//! IR-SIM world files (YAML) read as guidebot scenarios, so IR-SIM's worlds run here as they
//! are: circles, rectangles and polygons; differential-drive robots (circles or rectangles)
//! with IR-SIM's `dash` behaviour; a `lidar2d` sensor.
//!
//! The world is translated into a guidebot scenario's TOML and read through the usual path,
//! so overrides (`--set dash.speed=0.5`) and checks work on it as on any scenario. Nothing is
//! dropped silently: a key that only changes how IR-SIM draws the world (`plot`, `color`,
//! `gui`, the world's extent) is read past, and any other key guidebot does not model — a
//! moving obstacle, an obstacle map, a robot without a behaviour (which stands still in
//! IR-SIM), an unknown key — is an error naming its field, as are kinematics, shapes and
//! behaviours it cannot run and names given twice.

use std::fmt::Write as _;

use serde::Deserialize;

use super::error::{Problem, ScenarioError};
use super::limits::{MAX_OBSTACLES, MAX_POLYGON_POINTS, MAX_ROBOTS};

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct World {
    step_time: Option<f32>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<T: Clone> OneOrMany<T> {
    fn get(&self, i: usize) -> Option<T> {
        match self {
            OneOrMany::One(x) => Some(x.clone()),
            OneOrMany::Many(xs) => xs.get(i).or(xs.last()).cloned(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
struct Named {
    name: String,
    #[serde(default)]
    radius: Option<f32>,
    #[serde(default)]
    length: Option<f32>,
    #[serde(default)]
    width: Option<f32>,
    #[serde(default)]
    vertices: Option<Vec<[f32; 2]>>,
}

#[derive(Debug, Clone, Deserialize)]
struct Behavior {
    name: String,
    #[serde(default, rename = "loop")]
    shuttle: bool,
    #[serde(default)]
    angle_tolerance: Option<f32>,
}

#[derive(Debug, Clone, Deserialize)]
struct Sensor {
    /// The sensor's kind: IR-SIM reads `type`, else `name`, else takes `lidar2d`.
    #[serde(default, rename = "type")]
    kind: Option<String>,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    range_min: Option<f32>,
    #[serde(default)]
    range_max: Option<f32>,
    #[serde(default)]
    angle_range: Option<f32>,
    #[serde(default)]
    number: Option<u32>,
    #[serde(default)]
    std: Option<f32>,
    #[serde(default)]
    noise: Option<bool>,
}

#[derive(Debug, Deserialize)]
struct Robot {
    #[serde(default)]
    number: Option<usize>,
    #[serde(default)]
    kinematics: Option<Named>,
    shape: OneOrMany<Named>,
    state: OneOrMany<Vec<f32>>,
    goal: OneOrMany<Vec<f32>>,
    #[serde(default)]
    vel_max: Option<[f32; 2]>,
    #[serde(default)]
    goal_threshold: Option<f32>,
    #[serde(default)]
    behavior: Option<Behavior>,
    #[serde(default)]
    sensors: Vec<Sensor>,
}

#[derive(Debug, Deserialize)]
struct Obstacles {
    #[serde(default)]
    number: Option<usize>,
    shape: OneOrMany<Named>,
    state: OneOrMany<Vec<f32>>,
}

#[derive(Debug, Deserialize)]
struct File {
    #[serde(default)]
    world: World,
    #[serde(default)]
    robot: Vec<Robot>,
    #[serde(default)]
    obstacle: Vec<Obstacles>,
}

/// IR-SIM's robots reach 1 m/s; guidebot's wheels of this radius at 10 rad/s do the same.
const WHEEL_RADIUS: f32 = 0.1;
const AXLE_LENGTH: f32 = 0.3;

/// How deep a world's collections may nest. IR-SIM's own worlds nest five or six levels;
/// libyaml takes time quadratic in the depth of flow collections (`[[[[...`).
const MAX_NESTING: usize = 64;

/// `Err(line)` if the YAML nests collections deeper than `limit` (with the 1-based line where
/// it does). Flow collections count one level per bracket outside quotes and comments, block
/// collections one per indentation step and per `- ` that opens a line's entry: an upper
/// bound of the depth the parser will see, computed in one pass over the text.
fn nesting_within(yaml: &str, limit: usize) -> Result<(), usize> {
    let mut indents: Vec<usize> = Vec::new();
    let mut flow = 0usize;
    let mut quote: Option<char> = None;
    for (number, line) in yaml.lines().enumerate() {
        let mut block = 0;
        if flow == 0 && quote.is_none() {
            let body = line.trim_start_matches(' ');
            if body.is_empty() || body.starts_with('#') {
                continue;
            }
            let indent = line.len() - body.len();
            while indents.last().is_some_and(|&i| i > indent) {
                indents.pop();
            }
            if indents.last() != Some(&indent) {
                indents.push(indent);
            }
            let mut rest = body;
            while let Some(after) = rest.strip_prefix('-').filter(|r| r.starts_with([' ', '\t'])) {
                block += 1;
                rest = after.trim_start();
            }
            block += indents.len();
        }
        let mut previous = ' ';
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (quote, c) {
                (Some('"'), '\\') => {
                    chars.next();
                }
                (Some(q), c) if c == q => {
                    // '' inside a single-quoted scalar is a quote, not its end.
                    if q == '\'' && chars.peek() == Some(&'\'') {
                        chars.next();
                    } else {
                        quote = None;
                    }
                }
                (Some(_), _) => {}
                (None, '#') if previous.is_whitespace() => break,
                (None, '"' | '\'') if flow > 0 || previous.is_whitespace() || previous == ':' => {
                    quote = Some(c);
                }
                // Outside flow collections, a bracket inside a plain scalar is text.
                (None, '[' | '{') if flow > 0 || previous.is_whitespace() || previous == '-' => {
                    flow += 1;
                }
                (None, ']' | '}') if flow > 0 => flow -= 1,
                _ => {}
            }
            if block + flow > limit {
                return Err(number + 1);
            }
            previous = c;
        }
    }
    Ok(())
}

/// The first number the translation could not write as a TOML number (NaN, infinite, or too
/// large to print without an exponent), with its field.
fn unwritable_number(value: &serde_yaml_ng::Value, path: &mut String) -> Option<(String, f64)> {
    use serde_yaml_ng::Value;
    match value {
        Value::Number(n) => {
            let x = n.as_f64()?;
            (!x.is_finite() || x.abs() > 1e18).then(|| (path.clone(), x))
        }
        Value::Sequence(items) => items.iter().enumerate().find_map(|(i, item)| {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            let found = unwritable_number(item, path);
            path.truncate(len);
            found
        }),
        Value::Mapping(map) => map.iter().find_map(|(key, item)| {
            let len = path.len();
            let key = key.as_str().map_or_else(|| format!("{key:?}"), str::to_owned);
            path.push_str(&if len == 0 { key } else { format!(".{key}") });
            let found = unwritable_number(item, path);
            path.truncate(len);
            found
        }),
        Value::Tagged(tagged) => unwritable_number(&tagged.value, path),
        _ => None,
    }
}

/// What guidebot does with a key of an IR-SIM world.
#[derive(Clone, Copy)]
enum Key {
    /// Read into the scenario (its value is checked where it is read).
    Read,
    /// Only changes how IR-SIM draws or records the world, not what happens in it.
    Display,
    /// Would change what happens, and guidebot cannot do it: the world is refused.
    Refused(&'static str),
}

/// Why a placement other than the listed states is refused.
const MANUAL_ONLY: &str = "only `distribution: {name: manual}` is supported";

/// The keys of each part of a world IR-SIM reads, and what guidebot does with each; a key in
/// none of them is refused as unknown.
fn key_of(part: &str, key: &str) -> Option<Key> {
    use Key::{Display, Read, Refused};
    const MOVING: &str = "a moving obstacle (an obstacle with a behaviour) is not supported";
    const MAP: &str = "obstacle maps (images, Perlin grids) are not supported";
    const GROUP: &str = "group behaviours (flocking, formations) are not supported";
    Some(match (part, key) {
        ("top", "world" | "robot" | "obstacle") => Read,
        ("top", "gui") => Display,
        ("world", "step_time" | "collision_mode" | "control_mode") => Read,
        ("world", "height" | "width" | "offset" | "sample_time" | "plot" | "mdownsample") => {
            Display
        }
        ("world", "obstacle_map") => Refused(MAP),
        ("world", "fog_map") => Refused("a fog map (what the robot has seen) is not supported"),
        ("robot", "name" | "number" | "distribution" | "kinematics" | "shape" | "state")
        | ("robot", "goal" | "goal_threshold" | "vel_max" | "vel_min" | "behavior" | "sensors") => {
            Read
        }
        ("robot" | "obstacle", "color" | "plot") => Display,
        ("robot", "group_behavior") => Refused(GROUP),
        ("robot", "acce") => Refused("acceleration limits are not supported"),
        ("robot" | "obstacle", "fov" | "fov_radius") => {
            Refused("a field of view (who sees whom) is not supported")
        }
        // Their values are checked below: the one guidebot does is accepted.
        ("robot" | "obstacle", "arrive_mode" | "unobstructed" | "state_dim") => Read,
        ("robot" | "obstacle", "static") => Refused("`static` objects are not supported"),
        ("obstacle", "name" | "number" | "distribution" | "shape" | "state" | "kinematics") => Read,
        // A static obstacle's goal and speeds are its behaviour's, which it has none of.
        ("obstacle", "goal" | "goal_threshold" | "vel_max" | "vel_min") => Read,
        ("obstacle", "behavior") => Refused(MOVING),
        ("shape", "name" | "radius" | "length" | "width" | "vertices") => Read,
        ("shape", "center") => Refused("a shape's `center` offset is not supported"),
        ("shape", "parts") => Refused("compound shapes are not supported"),
        ("shape", "wheelbase") => Refused("a wheelbase (ackermann steering) is not supported"),
        ("kinematics", "name") => Read,
        ("kinematics", "alpha" | "noise") => Refused("motion noise is not supported"),
        ("behavior", "name" | "loop" | "angle_tolerance") => Read,
        ("sensor", "name" | "type" | "range_min" | "range_max" | "angle_range" | "number") => Read,
        ("sensor", "noise" | "std") => Read,
        ("sensor", "alpha" | "plot") => Display,
        // Checked below: angle noise matters only with `noise: true`, an offset only if not 0.
        ("sensor", "angle_std" | "offset") => Read,
        ("sensor", "motion_compensate") => Refused("not supported"),
        ("distribution", "name") => Read,
        ("distribution", _) => Refused(MANUAL_ONLY),
        _ => return None,
    })
}

/// What a world's display-only keys (`gui`, colours, plot options) are told, as a warning.
pub(crate) const DISPLAY_ONLY: &str =
    "ignored (display only: how IR-SIM draws or records the world)";

/// The first key or value of the world that guidebot would have to drop or change silently,
/// with its field: a feature it does not have, a key it does not know, or one that makes the
/// world mean something else here (a robot without a behaviour, which stands still in IR-SIM).
/// The display-only keys met on the way are added to `display`.
fn refused(value: &serde_yaml_ng::Value, display: &mut Vec<String>) -> Option<(String, String)> {
    use serde_yaml_ng::Value;
    // One of something, or a list of them (IR-SIM takes either almost everywhere).
    fn list(v: &Value) -> &[Value] {
        match v {
            Value::Sequence(items) => items,
            other => std::slice::from_ref(other),
        }
    }
    // Every key of a mapping against its part's table.
    let mut keys = |part: &str, v: &Value, at: &str| -> Option<(String, String)> {
        for (key, value) in v.as_mapping().into_iter().flatten() {
            let name = key.as_str().map_or_else(|| format!("{key:?}"), str::to_owned);
            let field = if at.is_empty() { name.clone() } else { format!("{at}.{name}") };
            // A feature given as `null` or `false` is off (`obstacle_map: null`).
            let off = value.is_null() || value.as_bool() == Some(false);
            match key_of(part, &name) {
                Some(Key::Read) => {}
                Some(Key::Display) => display.push(field),
                Some(Key::Refused(_)) if off => {}
                Some(Key::Refused(why)) => return Some((field, why.to_owned())),
                None => {
                    return Some((
                        field,
                        "is not supported (guidebot does not read it)".to_owned(),
                    ));
                }
            }
        }
        None
    };
    if let Some(problem) = keys("top", value, "") {
        return Some(problem);
    }
    if let Some(world) = value.get("world") {
        if let Some(problem) = keys("world", world, "world") {
            return Some(problem);
        }
        for (key, wanted) in [("collision_mode", "stop"), ("control_mode", "auto")] {
            if let Some(mode) = world.get(key).and_then(Value::as_str)
                && mode != wanted
            {
                let why = format!("`{mode}` is not supported; only `{wanted}`");
                return Some((format!("world.{key}"), why));
            }
        }
    }
    let mut names = std::collections::HashSet::new();
    for part in ["robot", "obstacle"] {
        let Some(entries) = value.get(part) else { continue };
        for (i, entry) in list(entries).iter().enumerate() {
            let at = format!("{part}[{i}]");
            if let Some(problem) = keys(part, entry, &at) {
                return Some(problem);
            }
            let checks = [
                (
                    "arrive_mode",
                    entry.get("arrive_mode").is_none_or(|m| m.as_str() == Some("position")),
                    "only `position` is supported (a goal is reached at its position)",
                ),
                (
                    "state_dim",
                    entry.get("state_dim").is_none_or(|d| d.as_f64() == Some(3.0)),
                    "only 3 (x, y, heading) is supported",
                ),
                (
                    "unobstructed",
                    entry.get("unobstructed").is_none_or(|u| u.as_bool() == Some(false)),
                    "an object nothing collides with is not supported",
                ),
            ];
            if let Some((key, _, why)) = checks.into_iter().find(|(_, fine, _)| !fine) {
                return Some((format!("{at}.{key}"), why.to_owned()));
            }
            if let Some(name) = entry.get("name").and_then(Value::as_str)
                && !names.insert(name)
            {
                return Some((format!("{at}.name"), format!("`{name}` names two objects")));
            }
            for shape in entry.get("shape").into_iter().flat_map(list) {
                if let Some(problem) = keys("shape", shape, &format!("{at}.shape")) {
                    return Some(problem);
                }
            }
            for part in ["kinematics", "distribution"] {
                if let Some(v) = entry.get(part)
                    && let Some(problem) = keys(part, v, &format!("{at}.{part}"))
                {
                    return Some(problem);
                }
            }
            if let Some(name) = entry.get("distribution").and_then(|d| d.get("name"))
                && name.as_str() != Some("manual")
            {
                return Some((format!("{at}.distribution.name"), MANUAL_ONLY.to_owned()));
            }
            let goals = entry.get("goal").map(list).unwrap_or_default();
            let count = entry.get("number").and_then(Value::as_u64).unwrap_or(1);
            let per_robot = goals.iter().all(Value::is_sequence);
            let nested = goals
                .iter()
                .any(|g| g.as_sequence().is_some_and(|g| g.iter().any(Value::is_sequence)));
            if nested || (per_robot && goals.len() as u64 > count) {
                let why = "several goals for one robot (a list of [x, y, heading] lists) are not \
                           supported yet; give each robot one goal";
                return Some((format!("{at}.goal"), why.to_owned()));
            }
            if part == "robot" {
                let behaviours = entry.get("behavior").map(list).unwrap_or_default();
                // `behavior: null` is none, as IR-SIM reads it.
                if behaviours.iter().all(Value::is_null) {
                    let why = "a robot without a behaviour stands still in IR-SIM; guidebot runs \
                               robots with the `dash` behaviour only";
                    return Some((format!("{at}.behavior"), why.to_owned()));
                }
                for b in behaviours {
                    // The translation names a behaviour other than `dash`.
                    if b.get("name").and_then(Value::as_str) == Some("dash")
                        && let Some(problem) = keys("behavior", b, &format!("{at}.behavior"))
                    {
                        return Some(problem);
                    }
                }
                for (k, sensor) in entry.get("sensors").into_iter().flat_map(list).enumerate() {
                    let at = format!("{at}.sensors[{k}]");
                    if let Some(problem) = keys("sensor", sensor, &at) {
                        return Some(problem);
                    }
                    let offset = sensor.get("offset").map(list).unwrap_or_default();
                    if offset.iter().any(|x| x.as_f64() != Some(0.0)) {
                        let why = "a sensor offset from the robot's centre is not supported";
                        return Some((format!("{at}.offset"), why.to_owned()));
                    }
                    let noisy = sensor.get("noise").and_then(Value::as_bool) == Some(true);
                    let angle_std = sensor.get("angle_std").and_then(Value::as_f64);
                    if noisy && angle_std.is_some_and(|a| a != 0.0) {
                        let why = "angle noise is not supported (only `std`, in range)";
                        return Some((format!("{at}.angle_std"), why.to_owned()));
                    }
                }
            }
        }
    }
    None
}

/// The field and problem of the first count past its limit, before anything is built.
fn too_many(file: &File) -> Option<(String, String)> {
    let mut robots = 0usize;
    for (i, r) in file.robot.iter().enumerate() {
        robots = robots.saturating_add(r.number.unwrap_or(1));
        if robots > MAX_ROBOTS {
            let message = format!("a world holds at most {MAX_ROBOTS} robots, not {robots}");
            return Some((format!("robot[{i}].number"), message));
        }
        if r.sensors.len() > 1 {
            let message = format!("a robot has at most one `lidar2d`, not {}", r.sensors.len());
            return Some((format!("robot[{i}].sensors"), message));
        }
    }
    let mut obstacles = 0usize;
    for (i, o) in file.obstacle.iter().enumerate() {
        obstacles = obstacles.saturating_add(o.number.unwrap_or(1));
        if obstacles > MAX_OBSTACLES {
            let message =
                format!("a world holds at most {MAX_OBSTACLES} obstacles, not {obstacles}");
            return Some((format!("obstacle[{i}].number"), message));
        }
        let shapes = match &o.shape {
            OneOrMany::One(shape) => std::slice::from_ref(shape),
            OneOrMany::Many(shapes) => shapes.as_slice(),
        };
        let longest = shapes.iter().filter_map(|s| s.vertices.as_ref()).map(Vec::len).max();
        if let Some(n) = longest.filter(|&n| n > MAX_POLYGON_POINTS) {
            let message = format!("at most {MAX_POLYGON_POINTS} points to a polygon, not {n}");
            return Some((format!("obstacle[{i}].shape.vertices"), message));
        }
    }
    None
}

/// The guidebot scenario TOML for an IR-SIM world file's text, and a warning for each key it
/// leaves out because it only changes how IR-SIM draws the world.
pub(crate) fn to_toml(yaml: &str, origin: &str) -> Result<(String, Vec<Problem>), ScenarioError> {
    let fail = |field: String, message: String, location: Option<(usize, usize)>| {
        let mut p = Problem::new(field, message);
        p.location = location;
        ScenarioError::single(origin.to_owned(), p)
    };
    if let Err(line) = nesting_within(yaml, MAX_NESTING) {
        let message = format!("invalid IR-SIM world: nested more than {MAX_NESTING} levels deep");
        return Err(fail(String::new(), message, Some((line, 1))));
    }
    let value: serde_yaml_ng::Value = serde_yaml_ng::from_str(yaml).map_err(|e| {
        let location = e.location().map(|l| (l.line(), l.column()));
        fail(String::new(), format!("invalid IR-SIM world: {e}"), location)
    })?;
    if let Some((field, x)) = unwritable_number(&value, &mut String::new()) {
        let message = format!("must be a finite number of at most 1e18 in size, not {x}");
        return Err(fail(field, message, None));
    }
    // IR-SIM takes one robot or obstacle as a mapping as well as a list of them.
    let mut value = value;
    for part in ["robot", "obstacle"] {
        if let Some(entry) = value.get_mut(part)
            && entry.is_mapping()
        {
            *entry = serde_yaml_ng::Value::Sequence(vec![std::mem::take(entry)]);
        }
    }
    let mut display = Vec::new();
    if let Some((field, message)) = refused(&value, &mut display) {
        return Err(fail(field, message, None));
    }
    let warnings = display.into_iter().map(|field| Problem::new(field, DISPLAY_ONLY)).collect();
    let file: File = serde_yaml_ng::from_value(value)
        .map_err(|e| fail(String::new(), format!("invalid IR-SIM world: {e}"), None))?;
    if let Some((field, message)) = too_many(&file) {
        return Err(fail(field, message, None));
    }
    let mut robots = Vec::new();
    for (i, r) in file.robot.iter().enumerate() {
        for k in 0..r.number.unwrap_or(1) {
            robots.push((format!("robot[{i}]"), r, k));
        }
    }
    let Some(&(_, first, _)) = robots.first() else {
        return Err(fail("robot".into(), "the world has no robot".into(), None));
    };
    let mut t = String::new();
    let stem = std::path::Path::new(origin)
        .file_stem()
        .map_or("irsim".into(), |s| s.to_string_lossy().into_owned());
    let step = file.world.step_time.unwrap_or(0.01);
    let _ = writeln!(t, "# Converted from the IR-SIM world {}.", origin.escape_debug());
    let _ = writeln!(
        t,
        "name = {}\ncontrol_period = {step}\nphysics_substeps = 1\nduration = 200.0\n",
        toml::Value::String(stem)
    );

    let pose_of =
        |field: &str, r: &Robot, k: usize| -> Result<([f32; 3], [f32; 2]), ScenarioError> {
            let state = r.state.get(k).unwrap_or_default();
            let goal = r.goal.get(k).unwrap_or_default();
            if state.len() < 2 || goal.len() < 2 {
                return Err(fail(
                    format!("{field}.state"),
                    "needs [x, y, heading] and a goal [x, y, ...]".into(),
                    None,
                ));
            }
            Ok(([state[0], state[1], state.get(2).copied().unwrap_or(0.0)], [goal[0], goal[1]]))
        };
    let (field, _, k) = &robots[0];
    let (start, goal) = pose_of(field, first, *k)?;
    let _ = writeln!(t, "[start]\nx = {}\ny = {}\nheading = {}\n", start[0], start[1], start[2]);
    let _ = writeln!(t, "[route]\ngoal = [{}, {}]\n", goal[0], goal[1]);

    // The body, configuration, controller and lidar of the first robot serve them all.
    if let Some(k) = &first.kinematics
        && k.name != "diff"
    {
        return Err(fail(
            format!("{field}.kinematics.name"),
            format!("kinematics `{}` is not supported; only `diff`", k.name),
            None,
        ));
    }
    let shape =
        first.shape.get(0).ok_or_else(|| fail(format!("{field}.shape"), "missing".into(), None))?;
    let body = match (shape.name.as_str(), shape.radius, shape.length, shape.width) {
        ("circle", Some(r), _, _) => {
            format!("shape = \"disc\"\nwidth = {}\nlength = {}", 2.0 * r, 2.0 * r)
        }
        ("rectangle", _, Some(l), Some(w)) => format!("shape = \"box\"\nlength = {l}\nwidth = {w}"),
        (name, ..) => {
            return Err(fail(
                format!("{field}.shape"),
                format!("a robot shape `{name}` with these fields is not supported"),
                None,
            ));
        }
    };
    let [speed, turn] = first.vel_max.unwrap_or([1.0, 1.0]);
    let wheel_speed = (speed / WHEEL_RADIUS).max(1.0);
    let _ = writeln!(
        t,
        "[robot]\n{body}\nwheel_radius = {WHEEL_RADIUS}\naxle_length = {AXLE_LENGTH}\nmotor_max_speed = {wheel_speed}\nmotor_stall_speed = 0.0\n"
    );
    let _ = writeln!(
        t,
        "[config]\nsensors = []\ndrive = {{ wheel_radius = {WHEEL_RADIUS}, axle_length = {AXLE_LENGTH} }}\nmotors = {{ max_speed = {wheel_speed}, stall_speed = 0.0 }}\n"
    );
    match &first.behavior {
        Some(b) if b.name == "dash" => {
            let tolerance = b.angle_tolerance.unwrap_or(0.1);
            let threshold = first.goal_threshold.unwrap_or(0.1);
            let _ = writeln!(
                t,
                "[dash]\nspeed = {speed}\nturn_rate = {turn}\nangle_tolerance = {tolerance}\ngoal_threshold = {threshold}\nshuttle = {}\n",
                b.shuttle
            );
        }
        Some(b) => {
            return Err(fail(
                format!("{field}.behavior.name"),
                format!("behaviour `{}` is not supported; only `dash`", b.name),
                None,
            ));
        }
        None => {}
    }
    for s in &first.sensors {
        let kind = s.kind.as_deref().or(s.name.as_deref()).unwrap_or("lidar2d");
        if kind != "lidar2d" {
            return Err(fail(
                format!("{field}.sensors"),
                format!("sensor `{kind}` is not supported; only `lidar2d`"),
                None,
            ));
        }
        let noise = if s.noise.unwrap_or(false) { s.std.unwrap_or(0.0) } else { 0.0 };
        let _ = writeln!(
            t,
            "[lidar]\nbeams = {}\nrange_min = {}\nrange_max = {}\nangle_range = {}\nnoise = {noise}\n",
            s.number.unwrap_or(100),
            s.range_min.unwrap_or(0.0),
            s.range_max.unwrap_or(10.0),
            s.angle_range.unwrap_or(std::f32::consts::PI),
        );
    }
    for (field, r, k) in &robots[1..] {
        let (start, goal) = pose_of(field, r, *k)?;
        let _ = writeln!(
            t,
            "[[robots]]\nstart = {{ x = {}, y = {}, heading = {} }}\ngoal = [{}, {}]\n",
            start[0], start[1], start[2], goal[0], goal[1]
        );
    }
    for (i, o) in file.obstacle.iter().enumerate() {
        let n = o.number.unwrap_or(1);
        for k in 0..n {
            let field = format!("obstacle[{i}]");
            let state = o.state.get(k).unwrap_or_default();
            let shape = o
                .shape
                .get(k)
                .ok_or_else(|| fail(format!("{field}.shape"), "missing".into(), None))?;
            let (x, y, heading) = (
                state.first().copied().unwrap_or(0.0),
                state.get(1).copied().unwrap_or(0.0),
                state.get(2).copied().unwrap_or(0.0),
            );
            let text = match (
                shape.name.as_str(),
                shape.radius,
                shape.length,
                shape.width,
                &shape.vertices,
            ) {
                ("circle", Some(r), ..) => {
                    format!("kind = \"circle\"\ncentre = [{x}, {y}]\nradius = {r}")
                }
                ("rectangle", _, Some(l), Some(w), _) => {
                    format!(
                        "kind = \"box\"\ncentre = [{x}, {y}]\nsize = [{l}, {w}]\nheading = {heading}"
                    )
                }
                ("polygon", _, _, _, Some(vertices)) => {
                    let (c, s) = (heading.cos(), heading.sin());
                    let points: Vec<String> = vertices
                        .iter()
                        .map(|[vx, vy]| {
                            format!("[{}, {}]", x + c * vx - s * vy, y + s * vx + c * vy)
                        })
                        .collect();
                    format!("kind = \"polygon\"\npoints = [{}]", points.join(", "))
                }
                (name, ..) => {
                    return Err(fail(
                        format!("{field}.shape"),
                        format!("an obstacle shape `{name}` with these fields is not supported"),
                        None,
                    ));
                }
            };
            let _ = writeln!(t, "[[obstacles]]\n{text}\n");
        }
    }
    Ok((t, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    const WORLD: &str = "
world: {height: 10, width: 10, step_time: 0.02}
robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [8, 8, 0]
    vel_max: [1, 3]
    behavior: {name: 'dash', loop: true, angle_tolerance: 0.05}
    sensors:
      - {name: 'lidar2d', range_max: 2.0, angle_range: 3.14, number: 8}
  - shape: {name: 'circle', radius: 0.2}
    state: [1, 3, 0]
    goal: [8, 6, 0]
    vel_max: [1, 3]
    behavior: {name: 'dash', loop: true}
obstacle:
  - number: 2
    distribution: {name: 'manual'}
    state: [[5, 5, 0], [3, 7, 0.5]]
    shape:
      - {name: 'circle', radius: 0.3}
      - {name: 'rectangle', length: 1.0, width: 0.4}
";

    #[test]
    fn a_world_becomes_a_scenario() {
        let (text, warnings) = to_toml(WORLD, "w.yaml").unwrap_or_else(|e| panic!("{e}"));
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        assert_eq!(fields, ["world.height", "world.width"]);
        let s = Scenario::from_toml(&text, "w.yaml").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(s.control_period, 0.02);
        assert_eq!((s.start.x, s.start.y, s.goal), (1.0, 1.0, [8.0, 8.0]));
        assert_eq!(s.robots.len(), 1);
        assert_eq!(s.obstacles.len(), 2);
        assert!(s.config.sensors.is_empty());
        let lidar = s.lidar.expect("a lidar");
        assert_eq!((lidar.beams, lidar.range_max), (8, 2.0));
        let dash = s.dash.expect("dash");
        assert!(dash.shuttle && (dash.angle_tolerance - 0.05).abs() < 1e-6);
        assert!((s.body.wheel_radius * s.body.motor_max_speed - 1.0).abs() < 1e-5, "1 m/s");
    }

    #[test]
    fn one_robot_may_be_a_mapping_as_in_irsim() {
        let one = "robot:\n  shape: {name: 'circle', radius: 0.2}\n  state: [1, 1, 0]\n  goal: [4, 1, 0]\n  behavior: {name: 'dash'}\n";
        let (text, _) = to_toml(one, "w.yaml").unwrap_or_else(|e| panic!("{e}"));
        let s = Scenario::from_toml(&text, "w.yaml").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!((s.start.x, s.goal), (1.0, [4.0, 1.0]));
    }

    #[test]
    fn deep_nesting_is_refused_before_parsing() {
        assert_eq!(nesting_within(WORLD, 8), Ok(()));
        let deep = format!("world: {}{}", "[".repeat(100_000), "]".repeat(100_000));
        let e = to_toml(&deep, "w.yaml").expect_err("too deep");
        assert_eq!(
            e.to_string(),
            "w.yaml:1:1: invalid IR-SIM world: nested more than 64 levels deep"
        );
        let block: String = (0..70).map(|i| format!("{}a:\n", " ".repeat(i))).collect();
        assert_eq!(nesting_within(&block, MAX_NESTING), Err(65));
        let quoted = format!("world: {{name: '{}'}} # {}", "[".repeat(100), "{".repeat(100));
        assert_eq!(nesting_within(&quoted, MAX_NESTING), Ok(()), "text is not nesting");
    }

    #[test]
    fn counts_are_checked_before_anything_is_built() {
        let many = WORLD.replace("  - number: 2\n", "  - number: 100000000000\n");
        let e = to_toml(&many, "w.yaml").expect_err("too many");
        assert_eq!(
            e.to_string(),
            "w.yaml: obstacle[0].number: a world holds at most 10000 obstacles, not 100000000000"
        );
        let robots = WORLD.replace("  - kinematics:", "  - number: 1000000\n    kinematics:");
        let e = to_toml(&robots, "w.yaml").expect_err("too many");
        assert!(e.to_string().contains("robot[0].number: a world holds at most 100 robots"), "{e}");
    }

    #[test]
    fn odd_numbers_and_file_names_are_named_not_mistranslated() {
        let nan = WORLD.replace("step_time: 0.02", "step_time: .nan");
        let e = to_toml(&nan, "w.yaml").expect_err("NaN");
        assert_eq!(
            e.to_string(),
            "w.yaml: world.step_time: must be a finite number of at most 1e18 in size, not NaN"
        );
        let huge = WORLD.replace("radius: 0.3", "radius: 1e30");
        let e = to_toml(&huge, "w.yaml").expect_err("huge");
        assert!(e.to_string().contains("obstacle[0].shape[0].radius: must be a finite"), "{e}");
        for name in ["odd\u{7f}name.yaml", "new\nline.yaml", "quote\"s.yaml"] {
            let (text, _) = to_toml(WORLD, name).unwrap_or_else(|e| panic!("{e}"));
            let s = Scenario::from_toml(&text, name).unwrap_or_else(|e| panic!("{name:?}: {e}"));
            assert_eq!(s.name, name.trim_end_matches(".yaml"));
        }
    }

    #[test]
    fn unsupported_parts_are_named() {
        let bad = WORLD.replace("name: 'dash'", "name: 'rvo'");
        let e = to_toml(&bad, "w.yaml").expect_err("rvo");
        assert!(
            e.to_string().contains("robot[0].behavior.name: behaviour `rvo` is not supported"),
            "{e}"
        );
        for (change, field, why) in [
            (
                (
                    "distribution: {name: 'manual'}",
                    "distribution: {name: 'manual'}\n    behavior: {name: 'dash'}",
                ),
                "obstacle[0].behavior",
                "moving obstacle",
            ),
            (
                ("world: {", "world: {obstacle_map: 'map.png', "),
                "world.obstacle_map",
                "obstacle maps",
            ),
            (
                ("    behavior: {name: 'dash', loop: true}\n", ""),
                "robot[1].behavior",
                "stands still in IR-SIM",
            ),
            (
                ("    behavior: {name: 'dash', loop: true}\n", "    behavior: null\n"),
                "robot[1].behavior",
                "stands still in IR-SIM",
            ),
            (
                (
                    "  - shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
                    "  - name: 'a'\n    shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
                ),
                "",
                "",
            ),
            (
                ("step_time: 0.02}", "step_time: 0.02, collision_mode: 'unobstructed'}"),
                "world.collision_mode",
                "`unobstructed` is not supported",
            ),
            (
                ("goal: [8, 6, 0]", "goal: [8, 6, 0]\n    wings: 2"),
                "robot[1].wings",
                "guidebot does not read it",
            ),
            (
                ("number: 8}", "number: 8, offset: [0.1, 0, 0]}"),
                "robot[0].sensors[0].offset",
                "sensor offset",
            ),
            (("number: 8}", "number: 8, offset: [0, 0, 0], noise: false, angle_std: 0.2}"), "", ""),
            (
                ("number: 8}", "number: 8, noise: true, angle_std: 0.2}"),
                "robot[0].sensors[0].angle_std",
                "angle noise",
            ),
            (("{name: 'lidar2d', range_max", "{type: 'lidar2d', range_max"), "", ""),
            (
                ("goal: [8, 6, 0]", "goal: [[[8, 6, 0], [2, 2, 0]]]"),
                "robot[1].goal",
                "several goals",
            ),
            (("goal: [8, 6, 0]", "goal: [[8, 6, 0], [2, 2, 0]]"), "robot[1].goal", "several goals"),
            (
                ("goal: [8, 6, 0]", "goal: [8, 6, 0]\n    arrive_mode: 'state'"),
                "robot[1].arrive_mode",
                "only `position`",
            ),
            (
                (
                    "goal: [8, 6, 0]",
                    "goal: [8, 6, 0]\n    arrive_mode: 'position'\n    state_dim: 3",
                ),
                "",
                "",
            ),
            (
                ("distribution: {name: 'manual'}", "distribution: {name: 'random'}"),
                "obstacle[0].distribution.name",
                "only `distribution: {name: manual}`",
            ),
        ] {
            let world = WORLD.replacen(change.0, change.1, 1);
            assert_ne!(world, WORLD, "{change:?}");
            match to_toml(&world, "w.yaml") {
                Err(e) => {
                    let e = e.to_string();
                    assert!(e.starts_with(&format!("w.yaml: {field}: ")) && e.contains(why), "{e}");
                }
                Ok(_) => assert!(field.is_empty(), "{field} was not refused"),
            }
        }
        let twice = WORLD
            .replace(
                "  - kinematics: {name: 'diff'}",
                "  - name: 'a'\n    kinematics: {name: 'diff'}",
            )
            .replace(
                "  - shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
                "  - name: 'a'\n    shape: {name: 'circle', radius: 0.2}\n    state: [1, 3, 0]",
            );
        let e = to_toml(&twice, "w.yaml").expect_err("two named a");
        assert_eq!(e.to_string(), "w.yaml: robot[1].name: `a` names two objects");
        // What only changes IR-SIM's drawing is read past, each key with a warning.
        let drawn = WORLD
            .replace(
                "world: {",
                "gui: {keyboard: {backend: 'pynput'}}\nworld: {plot: {show_title: true}, ",
            )
            .replace(
                "goal: [8, 6, 0]",
                "goal: [8, 6, 0]\n    color: 'royalblue'\n    plot: {show_trajectory: true}",
            );
        let (_, warnings) = to_toml(&drawn, "w.yaml").unwrap_or_else(|e| panic!("{e}"));
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        let drawing = ["gui", "world.plot", "world.height", "world.width"];
        assert_eq!(fields, [&drawing[..], &["robot[1].color", "robot[1].plot"]].concat());
        assert!(warnings.iter().all(|w| w.message == DISPLAY_ONLY));
        let e = to_toml("robot: [", "w.yaml").expect_err("bad yaml");
        assert!(e.to_string().starts_with("w.yaml:2:1: invalid IR-SIM world"), "{e}");
    }
}
