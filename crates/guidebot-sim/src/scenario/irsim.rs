//! IR-SIM world files (YAML) read as guidebot scenarios, so IR-SIM's worlds run here as they
//! are: circles, rectangles and polygons; differential-drive robots (circles or rectangles)
//! with IR-SIM's `dash` behaviour; a `lidar2d` sensor.
//!
//! The world is translated into a guidebot scenario's TOML and read through the usual path,
//! so overrides (`--set dash.speed=0.5`) and checks work on it as on any scenario. Keys guidebot
//! does not model (plotting, `collision_mode`, noise models other than a range's standard
//! deviation) are ignored; a robot kinematics, shape or behaviour it cannot run is an error.

use std::fmt::Write as _;

use serde::Deserialize;

use super::error::{Problem, ScenarioError};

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
    name: String,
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

/// The guidebot scenario TOML for an IR-SIM world file's text.
pub(crate) fn to_toml(yaml: &str, origin: &str) -> Result<String, ScenarioError> {
    let fail = |field: String, message: String, location: Option<(usize, usize)>| {
        let mut p = Problem::new(field, message);
        p.location = location;
        ScenarioError::single(origin.to_owned(), p)
    };
    let file: File = serde_yaml_ng::from_str(yaml).map_err(|e| {
        let location = e.location().map(|l| (l.line(), l.column()));
        fail(String::new(), format!("invalid IR-SIM world: {e}"), location)
    })?;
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
    let _ = writeln!(t, "# Converted from the IR-SIM world {origin}.");
    let _ = writeln!(
        t,
        "name = {:?}\ncontrol_period = {step}\nphysics_substeps = 1\nduration = 200.0\n",
        stem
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
        if s.name != "lidar2d" {
            return Err(fail(
                format!("{field}.sensors"),
                format!("sensor `{}` is not supported; only `lidar2d`", s.name),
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
    Ok(t)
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
        let text = to_toml(WORLD, "w.yaml").unwrap_or_else(|e| panic!("{e}"));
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
    fn unsupported_parts_are_named() {
        let bad = WORLD.replace("name: 'dash'", "name: 'rvo'");
        let e = to_toml(&bad, "w.yaml").expect_err("rvo");
        assert!(
            e.to_string().contains("robot[0].behavior.name: behaviour `rvo` is not supported"),
            "{e}"
        );
        let e = to_toml("robot: [", "w.yaml").expect_err("bad yaml");
        assert!(e.to_string().starts_with("w.yaml:2:1: invalid IR-SIM world"), "{e}");
    }
}
