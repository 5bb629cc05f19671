//! IR-SIM world files (YAML) read as guidebot scenarios, so IR-SIM's worlds run here as they
//! are: circles, rectangles, polygons and line strings; differential-drive robots (circles or
//! rectangles) and omni, omni-angular and ackermann ones, with IR-SIM's `dash` behaviour or
//! none (standing still); obstacles moving with `dash`; a `lidar2d` sensor; `manual`, `random`
//! and `circle` placement.
//!
//! The world is translated into a guidebot scenario's TOML and read through the usual path,
//! so overrides (`--set dash.speed=0.5`) and checks work on it as on any scenario. Each object
//! of a group of `number` takes its own value of every key by IR-SIM's rule ([`yaml::per_object`]),
//! then is translated. Nothing is dropped silently: a key that only changes how IR-SIM draws
//! the world (`plot`, `color`, `gui`) is read past with a warning, keyboard control runs as
//! IR-SIM's auto mode with a warning, and any other key guidebot does not model is an error
//! naming its field, as are kinematics, shapes and behaviours it cannot run and names given
//! twice.

mod behavior;
mod fields;
mod keys;
mod map;
mod object;
mod place;
mod yaml;

use std::fmt::Write as _;

use serde_yaml_ng::Value;

use super::error::{Problem, ScenarioError};
use super::limits::{MAX_OBSTACLES, MAX_ROBOTS};
use object::{Drive, Object, Shape};
use place::{Extent, Placer};
use yaml::{MAX_NESTING, list, nesting_within, per_object, unwritable_number};

#[cfg(test)]
use keys::DISPLAY_ONLY;

/// IR-SIM's robots reach 1 m/s; guidebot's wheels of this radius at 10 rad/s do the same.
const WHEEL_RADIUS: f32 = 0.1;
const AXLE_LENGTH: f32 = 0.3;

/// A field and what is wrong with it.
type Refusal = (String, String);

/// Every object of the world's `part` (`robot` or `obstacle`), each with the field of its
/// group, placed and given its own value of every key, or the first that cannot be read.
fn objects(
    value: &Value,
    part: &str,
    extent: Extent,
    placer: &mut Placer,
    limit: usize,
) -> Result<Vec<(String, Object)>, Refusal> {
    let mut out = Vec::new();
    let Some(groups) = value.get(part) else { return Ok(out) };
    for (i, group) in list(groups).iter().enumerate() {
        let at = format!("{part}[{i}]");
        let number = match group.get("number") {
            None => 1,
            Some(n) => n
                .as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| (format!("{at}.number"), "must be a whole number".to_owned()))?,
        };
        if out.len().saturating_add(number) > limit {
            let total = out.len().saturating_add(number);
            let what = if part == "robot" { "robots" } else { "obstacles" };
            return Err((
                format!("{at}.number"),
                format!("a world holds at most {limit} {what}, not {total}"),
            ));
        }
        let placed = placer.place(group.get("distribution"), number, extent, &at)?;
        let mut each: Vec<serde_yaml_ng::Mapping> = vec![serde_yaml_ng::Mapping::new(); number];
        for (key, v) in group.as_mapping().into_iter().flatten() {
            let name = key.as_str().unwrap_or_default();
            if matches!(name, "number" | "distribution") {
                continue;
            }
            // A robot's sensors are a list of sensors, every robot's (IR-SIM's
            // `convert_list_length_dict`).
            let values =
                if name == "sensors" { vec![v.clone(); number] } else { per_object(v, number) };
            for (m, v) in each.iter_mut().zip(values) {
                m.insert(key.clone(), v);
            }
        }
        if let Some((states, goals)) = placed {
            for ((m, s), g) in each.iter_mut().zip(states).zip(goals) {
                m.insert("state".into(), s);
                m.insert("goal".into(), g);
            }
        }
        for m in each {
            let object = Object::read(&Value::Mapping(m), &at, placer)?;
            out.push((at.clone(), object));
        }
    }
    Ok(out)
}

/// The guidebot scenario TOML for an IR-SIM world file's text, and a warning for each key it
/// reads past (display only, or keyboard control run as auto). Random placements are drawn
/// from `seed`.
pub(crate) fn to_toml(
    yaml: &str,
    origin: &str,
    seed: u64,
) -> Result<(String, Vec<Problem>), ScenarioError> {
    let fail = |field: String, message: String, location: Option<(usize, usize)>| {
        let mut p = Problem::new(field, message);
        p.location = location;
        ScenarioError::single(origin.to_owned(), p)
    };
    let refuse = |(field, message): Refusal| fail(field, message, None);
    if let Err(line) = nesting_within(yaml, MAX_NESTING) {
        let message = format!("invalid IR-SIM world: nested more than {MAX_NESTING} levels deep");
        return Err(fail(String::new(), message, Some((line, 1))));
    }
    let value: Value = serde_yaml_ng::from_str(yaml).map_err(|e| {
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
            *entry = Value::Sequence(vec![std::mem::take(entry)]);
        }
    }
    let mut read_past = Vec::new();
    if let Some(problem) = keys::refused(&value, &mut read_past) {
        return Err(refuse(problem));
    }
    let warnings = read_past.into_iter().map(|(field, why)| Problem::new(field, why)).collect();
    let world = value.get("world");
    let text = |key: &str| world.and_then(|w| w.get(key)).and_then(Value::as_str);
    let collision = text("collision_mode").unwrap_or("stop");
    if !matches!(collision, "stop" | "unobstructed_obstacles") {
        let why = format!(
            "`{collision}` (nothing collides) is not supported; only `stop` and \
             `unobstructed_obstacles`"
        );
        return Err(fail("world.collision_mode".into(), why, None));
    }
    if let Some(mode) = text("control_mode").filter(|m| !matches!(*m, "auto" | "keyboard")) {
        let why = format!("`{mode}` is not supported; only `auto` (and `keyboard`, read as auto)");
        return Err(fail("world.control_mode".into(), why, None));
    }
    let step = match world.and_then(|w| w.get("step_time")) {
        None => 0.01,
        Some(v) => v.as_f64().ok_or_else(|| {
            fail("world.step_time".into(), "must be a number of seconds".into(), None)
        })? as f32,
    };
    let extent = Extent::of(world);
    let mut placer = Placer::new(seed);
    let robots = objects(&value, "robot", extent, &mut placer, MAX_ROBOTS).map_err(refuse)?;
    let obstacles =
        objects(&value, "obstacle", extent, &mut placer, MAX_OBSTACLES).map_err(refuse)?;
    let Some((field, first)) = robots.first() else {
        return Err(fail("robot".into(), "the world has no robot".into(), None));
    };

    let mut t = String::new();
    let stem = std::path::Path::new(origin)
        .file_stem()
        .map_or("irsim".into(), |s| s.to_string_lossy().into_owned());
    let _ = writeln!(t, "# Converted from the IR-SIM world {}.", origin.escape_debug());
    let _ = writeln!(
        t,
        "name = {}\ncontrol_period = {step}\nphysics_substeps = 1\nduration = 200.0\nseed = {seed}\n",
        toml::Value::String(stem)
    );
    let route = |points: &[[f32; 2]]| {
        let (goal, waypoints) = points.split_last().map_or(([0.0; 2], &[][..]), |(g, w)| (*g, w));
        let waypoints: Vec<String> = waypoints.iter().map(|[x, y]| format!("[{x}, {y}]")).collect();
        format!("waypoints = [{}]\ngoal = [{}, {}]", waypoints.join(", "), goal[0], goal[1])
    };
    let _ = writeln!(
        t,
        "[start]\nx = {}\ny = {}\nheading = {}\n",
        first.state[0], first.state[1], first.state[2]
    );
    let _ = writeln!(t, "[route]\n{}\n", route(&first.goals));

    // The body and lidar of the first robot serve them all.
    let body = match first.shape {
        Shape::Circle { radius, .. } => {
            format!("shape = \"disc\"\nwidth = {}\nlength = {}", 2.0 * radius, 2.0 * radius)
        }
        Shape::Rectangle { length, width } => {
            format!("shape = \"box\"\nlength = {length}\nwidth = {width}")
        }
        _ => {
            return Err(fail(
                format!("{field}.shape"),
                format!(
                    "a robot shape `{}` is not supported (only circles and rectangles)",
                    first.shape.name()
                ),
                None,
            ));
        }
    };
    for (field, r) in &robots[1..] {
        if r.shape != first.shape {
            let why = "robots of different shapes are not supported: every robot takes the \
                       first's body";
            return Err(fail(format!("{field}.shape"), why.into(), None));
        }
    }
    // The wheels turn fast enough for the fastest wheeled robot.
    let fastest = robots
        .iter()
        .filter_map(|(_, r)| match r.drive {
            Drive::Wheels(d) => Some(d.speed),
            Drive::Kinematic(..) => None,
        })
        .fold(0.0f32, f32::max);
    let wheel_speed = (fastest / WHEEL_RADIUS).max(1.0);
    let _ = writeln!(
        t,
        "[robot]\n{body}\nwheel_radius = {WHEEL_RADIUS}\naxle_length = {AXLE_LENGTH}\nmotor_max_speed = {wheel_speed}\nmotor_stall_speed = 0.0\n"
    );
    let _ = writeln!(
        t,
        "[config]\nsensors = []\ndrive = {{ wheel_radius = {WHEEL_RADIUS}, axle_length = {AXLE_LENGTH} }}\nmotors = {{ max_speed = {wheel_speed}, stall_speed = 0.0 }}\n"
    );
    let (dash, kinematic) = first.drive.tables();
    let _ = writeln!(t, "[dash]\n{dash}\n");
    if let Some(k) = kinematic {
        let _ = writeln!(t, "[kinematic]\n{k}\n");
    }
    if let Some(lidar) = &first.lidar {
        let _ = writeln!(t, "[lidar]\n{lidar}\n");
    }
    for (_, r) in &robots[1..] {
        let (dash, kinematic) = r.drive.tables();
        let _ = writeln!(
            t,
            "[[robots]]\nstart = {{ x = {}, y = {}, heading = {} }}\n{}\ndash = {{ {} }}",
            r.state[0],
            r.state[1],
            r.state[2],
            route(&r.goals),
            dash.replace('\n', ", ")
        );
        if let Some(k) = kinematic {
            let _ = writeln!(t, "kinematic = {{ {} }}", k.replace('\n', ", "));
        }
        let _ = writeln!(t);
    }
    if let Some(image) = world.and_then(|w| w.get("obstacle_map")).filter(|m| !m.is_null()) {
        let downsample = world.and_then(|w| w.get("mdownsample")).map_or(Some(1), Value::as_u64);
        let downsample =
            downsample.and_then(|d| usize::try_from(d).ok()).filter(|d| *d >= 1).ok_or_else(
                || fail("world.mdownsample".into(), "must be a whole number from 1".into(), None),
            )?;
        if let Some((field, _)) = robots.iter().find(|(_, r)| r.avoids()) {
            // IR-SIM's `rvo` takes a whole map for one disc round its centre.
            let why = "`rvo` beside an obstacle map is not supported";
            return Err(fail(format!("{field}.behavior.name"), why.into(), None));
        }
        let cells = map::obstacles(image, origin, extent, downsample).map_err(refuse)?;
        if cells.len().saturating_add(obstacles.len()) > MAX_OBSTACLES {
            let why = format!(
                "its occupied cells make {} rectangles; a world holds at most {MAX_OBSTACLES} obstacles",
                cells.len()
            );
            return Err(fail("world.obstacle_map".into(), why, None));
        }
        for text in cells {
            let _ = writeln!(t, "[[obstacles]]\n{text}\n");
        }
    }
    let unobstructed_obstacles = collision == "unobstructed_obstacles";
    for (field, o) in &obstacles {
        if let Some(person) = o.walker(field, step, unobstructed_obstacles).map_err(refuse)? {
            let _ = writeln!(t, "[[people]]\n{person}\n");
            continue;
        }
        for text in o.fixed(field).map_err(refuse)? {
            let _ = writeln!(t, "[[obstacles]]\n{text}\n");
        }
    }
    Ok((t, warnings))
}

#[cfg(test)]
mod tests;
