//! One IR-SIM object (a robot or an obstacle) with its own values, read with IR-SIM's defaults,
//! and what it becomes in a guidebot scenario: a robot's start, route and drive, an obstacle's
//! fixed shapes, or a walking obstacle.

use serde_yaml_ng::Value;

use super::Refusal;
use super::behavior::{Steering, steering};
use super::fields::{flag, goals, lidar, number, numbers, shape};
use super::place::Placer;

/// A line string's walls are this thick, m: IR-SIM's lines have no thickness.
const LINE_THICKNESS: f32 = 0.01;

/// An object's outline, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Shape {
    /// A circle, its centre `center` from the object's position (in the object's frame).
    Circle { radius: f32, center: [f32; 2] },
    /// A rectangle centred on the object, its length along the heading.
    Rectangle { length: f32, width: f32 },
    /// A polygon's vertices.
    Polygon { vertices: Vec<[f32; 2]> },
    /// An open line through the vertices.
    Linestring { vertices: Vec<[f32; 2]> },
    /// A polygon star-shaped about `center` (IR-SIM's random polygon), in world coordinates.
    Star { center: [f32; 2], vertices: Vec<[f32; 2]> },
}

impl Shape {
    /// IR-SIM's name for the shape.
    pub(super) fn name(&self) -> &'static str {
        match self {
            Shape::Circle { .. } => "circle",
            Shape::Rectangle { .. } => "rectangle",
            Shape::Polygon { .. } => "polygon",
            Shape::Linestring { .. } => "linestring",
            Shape::Star { .. } => "polygon",
        }
    }
}

/// IR-SIM's `dash` parameters for one object; speed and turn rate 0 stand it still.
#[derive(Debug, Clone, Copy)]
pub(super) struct DashParams {
    pub speed: f32,
    turn_rate: f32,
    angle_tolerance: f32,
    goal_threshold: f32,
    shuttle: bool,
}

/// A kinematic model's name (as the scenario spells it) and limits.
#[derive(Debug, Clone, Copy)]
pub(super) struct Model {
    name: &'static str,
    vel_max: [f32; 3],
    vel_min: [f32; 3],
    wheelbase: f32,
    acce: Option<[f32; 3]>,
    /// `rvo` and `wander`, if it steers by them.
    steering: Steering,
}

/// How a robot moves.
#[derive(Debug, Clone, Copy)]
pub(super) enum Drive {
    /// Pushed by its wheels (IR-SIM's `diff`), steered by `dash`.
    Wheels(DashParams),
    /// Moved by a kinematic model, steered by `dash`.
    Kinematic(DashParams, Model),
}

impl Drive {
    /// Its `[dash]` table's lines, and its `[kinematic]` table's if it has a model.
    pub(super) fn tables(&self) -> (String, Option<String>) {
        let (Drive::Wheels(d) | Drive::Kinematic(d, _)) = self;
        let dash = format!(
            "speed = {}\nturn_rate = {}\nangle_tolerance = {}\ngoal_threshold = {}\nshuttle = {}",
            d.speed, d.turn_rate, d.angle_tolerance, d.goal_threshold, d.shuttle
        );
        let model = match self {
            Drive::Wheels(_) => None,
            Drive::Kinematic(_, m) => {
                let triple = |xs: [f32; 3]| format!("[{}, {}, {}]", xs[0], xs[1], xs[2]);
                let mut text = format!(
                    "model = \"{}\"\nvel_max = {}\nvel_min = {}\nwheelbase = {}",
                    m.name,
                    triple(m.vel_max),
                    triple(m.vel_min),
                    m.wheelbase
                );
                if let Some(a) = m.acce {
                    text.push_str(&format!("\nacce = {}", triple(a)));
                }
                if let Some(r) = m.steering.rvo {
                    let mode = match r.mode {
                        crate::rvo::RvoMode::Rvo => "rvo",
                        crate::rvo::RvoMode::Hrvo => "hrvo",
                        crate::rvo::RvoMode::Vo => "vo",
                    };
                    text.push_str(&format!(
                        "\nrvo = {{ vxmax = {}, vymax = {}, acce = {}, factor = {}, mode = \"{mode}\", neighbor_threshold = {} }}",
                        r.vxmax, r.vymax, r.acce, r.factor, r.neighbor_threshold
                    ));
                }
                if let Some([[lx, ly], [hx, hy]]) = m.steering.wander {
                    text.push_str(&format!(
                        "\nwander = {{ low = [{lx}, {ly}], high = [{hx}, {hy}] }}"
                    ));
                }
                Some(text)
            }
        };
        (dash, model)
    }
}

/// An obstacle that moves by `dash`: its speed, goal threshold and kinematics.
#[derive(Debug, Clone)]
struct Moving {
    kinematics: String,
    vel_max: Vec<f32>,
    goal_threshold: f32,
    shuttle: bool,
}

/// One object, read.
#[derive(Debug, Clone)]
pub(super) struct Object {
    /// Position and heading.
    pub state: [f32; 3],
    /// Its goals in order (IR-SIM's default `[1, 9]` if it gives none).
    pub goals: Vec<[f32; 2]>,
    pub shape: Shape,
    /// How it moves, as a robot.
    pub drive: Drive,
    /// Its lidar's `[lidar]` table lines, if it has one.
    pub lidar: Option<String>,
    /// Nothing collides with it and no sensor sees it.
    unobstructed: bool,
    /// Its behaviour, as an obstacle.
    moving: Option<Moving>,
}

impl Object {
    /// Whether it steers by `rvo`.
    pub(super) fn avoids(&self) -> bool {
        matches!(self.drive, Drive::Kinematic(_, m) if m.steering.rvo.is_some())
    }

    /// Reads one object's mapping; `at` names its group (`robot[0]`, `obstacle[2]`).
    pub(super) fn read(v: &Value, at: &str, placer: &mut Placer) -> Result<Self, Refusal> {
        let robot = at.starts_with("robot");
        if v.get("arrive_mode").is_some_and(|m| m.as_str() != Some("position")) {
            let why = "only `position` is supported (a goal is reached at its position)";
            return Err((format!("{at}.arrive_mode"), why.into()));
        }
        let shape = shape(v.get("shape"), at, placer)?;
        // Vertices without a state stand where they are given (IR-SIM's default state [1, 1,
        // 0] for the others).
        let vertices =
            matches!(shape, Shape::Polygon { .. } | Shape::Linestring { .. } | Shape::Star { .. });
        let default = if vertices { vec![0.0, 0.0, 0.0] } else { vec![1.0, 1.0, 0.0] };
        let state = numbers(v, "state", at)?.unwrap_or(default);
        let [x, y, rest @ ..] = state.as_slice() else {
            return Err((format!("{at}.state"), "needs [x, y] or [x, y, heading]".into()));
        };
        let heading = rest.first().copied().unwrap_or(0.0);
        let unobstructed = flag(v, "unobstructed", at)?;
        let still = flag(v, "static", at)?;
        let kinematics = kinematics_name(v, at, robot)?;
        let behavior = behavior_of(v, at, robot)?;
        let steer = steering(behavior, at)?;
        if !robot && steer.wander.is_some() {
            let why = "a wandering obstacle is not supported (robots wander)";
            return Err((format!("{at}.behavior.wander"), why.into()));
        }
        let (shuttle, tolerance) = dash_options(behavior, at)?;
        let goal_threshold = number(v, "goal_threshold", at)?.unwrap_or(0.1);
        let mut goals = goals(v.get("goal"), at)?;
        // A wandering robot's first goal is drawn too, as IR-SIM draws it.
        if let Some([low, high]) = steer.wander {
            let mut draw = |i: usize| placer.uniform(f64::from(low[i]), f64::from(high[i])) as f32;
            goals = vec![[draw(0), draw(1)]];
        }
        if shuttle && goals.len() > 1 {
            let why = "looping over several goals is not supported (one goal shuttles)";
            return Err((format!("{at}.behavior.loop"), why.into()));
        }
        let dims = match kinematics.as_deref() {
            Some("omni_angular") => 3,
            _ => 2,
        };
        let vel_max = numbers(v, "vel_max", at)?.unwrap_or_else(|| vec![1.0; dims]);
        let vel_min = numbers(v, "vel_min", at)?.unwrap_or_else(|| vec![-1.0; dims]);
        // A robot without a behaviour, or a static one, stands still, as in IR-SIM.
        let moves = behavior.is_some() && !still;
        let dash = DashParams {
            speed: if moves { component(&vel_max, 0, 1.0) } else { 0.0 },
            turn_rate: if moves { component(&vel_max, 1, 1.0) } else { 0.0 },
            angle_tolerance: tolerance,
            goal_threshold,
            shuttle,
        };
        let motion = Motion {
            robot,
            kinematics: kinematics.as_deref(),
            dims,
            vel: if moves { Some((&vel_max, &vel_min)) } else { None },
            steering: steer,
            starting_steer: rest.get(1).copied(),
        };
        let drive = motion.drive(v, at, dash)?;
        if robot {
            refuse_robot_parts(v, at, &shape, unobstructed)?;
        }
        let lidar = lidar(v.get("sensors"), at)?;
        let moving = behavior.filter(|_| !robot && !still).map(|_| Moving {
            kinematics: kinematics.clone().unwrap_or_default(),
            vel_max: vel_max.clone(),
            goal_threshold,
            shuttle,
        });
        if !robot && moving.is_some() && kinematics.is_none() {
            let why = "an obstacle with a behaviour needs its `kinematics`";
            return Err((format!("{at}.kinematics"), why.into()));
        }
        Ok(Self { state: [*x, *y, heading], goals, shape, drive, lidar, unobstructed, moving })
    }

    /// As a walking obstacle (a scenario's `[[people]]` entry): an omni obstacle dashing for
    /// its goal walks there in a straight line at its speed, and stops where IR-SIM's stops,
    /// the first step within its goal threshold. `None` if it does not move.
    pub(super) fn walker(
        &self,
        at: &str,
        step: f32,
        unobstructed_obstacles: bool,
    ) -> Result<Option<String>, Refusal> {
        let Some(m) = &self.moving else { return Ok(None) };
        if self.unobstructed {
            return Ok(None);
        }
        let refuse = |key: &str, why: &str| Err((format!("{at}.{key}"), why.to_owned()));
        if !unobstructed_obstacles {
            return refuse(
                "behavior",
                "a moving obstacle stops at its first contact in IR-SIM's `stop` collision mode; \
                 guidebot's moving obstacles walk on (use `unobstructed_obstacles`)",
            );
        }
        if m.kinematics != "omni" {
            return refuse("kinematics.name", "only `omni` obstacles move (in a straight line)");
        }
        let Shape::Circle { radius, center: [0.0, 0.0] } = self.shape else {
            return refuse("shape", "only a circle centred on the obstacle moves");
        };
        let speed = m.vel_max.first().copied().unwrap_or(1.0);
        if m.vel_max.get(1).copied().unwrap_or(1.0) != speed || self.state[2] != 0.0 {
            let why = "a moving obstacle needs the same top speed forward and sideways and a \
                       heading of 0 (else it does not go straight)";
            return refuse("vel_max", why);
        }
        if m.shuttle || self.goals.len() > 1 {
            return refuse("behavior", "a moving obstacle heads for one goal (no `loop`)");
        }
        let (from, goal) = ([self.state[0], self.state[1]], self.goals[0]);
        let length = (goal[0] - from[0]).hypot(goal[1] - from[1]);
        // It moves a full step at a time while farther than the threshold.
        let stride = speed * step;
        let travel = if length <= m.goal_threshold || stride <= 0.0 {
            0.0
        } else {
            ((length - m.goal_threshold) / stride).ceil() * stride
        };
        let t = if length > 0.0 { travel / length } else { 0.0 };
        let to = [from[0] + (goal[0] - from[0]) * t, from[1] + (goal[1] - from[1]) * t];
        Ok(Some(format!(
            "radius = {radius}\nspeed = {speed}\npath = [[{}, {}], [{}, {}]]\nmode = \"once\"\nyields = false",
            from[0], from[1], to[0], to[1]
        )))
    }

    /// As fixed obstacles (`[[obstacles]]` entries): none if nothing collides with it.
    pub(super) fn fixed(&self, at: &str) -> Result<Vec<String>, Refusal> {
        if self.unobstructed {
            return Ok(Vec::new());
        }
        let [x, y, heading] = self.state;
        let (c, s) = (heading.cos(), heading.sin());
        let place = |[vx, vy]: [f32; 2]| [x + c * vx - s * vy, y + s * vx + c * vy];
        Ok(match &self.shape {
            Shape::Circle { radius, center } => {
                let [cx, cy] = place(*center);
                vec![format!("kind = \"circle\"\ncentre = [{cx}, {cy}]\nradius = {radius}")]
            }
            Shape::Rectangle { length, width } => vec![format!(
                "kind = \"box\"\ncentre = [{x}, {y}]\nsize = [{length}, {width}]\nheading = {heading}"
            )],
            Shape::Polygon { vertices } => {
                let points: Vec<String> = vertices
                    .iter()
                    .map(|v| place(*v))
                    .map(|[a, b]| format!("[{a}, {b}]"))
                    .collect();
                vec![format!("kind = \"polygon\"\npoints = [{}]", points.join(", "))]
            }
            Shape::Star { center, vertices } => {
                // A fan of triangles about the centre: guidebot's polygons are convex.
                let (c, n) = (place(*center), vertices.len());
                (0..n)
                    .map(|i| (place(vertices[i]), place(vertices[(i + 1) % n])))
                    .filter(|(a, b)| {
                        let area = (a[0] - c[0]) * (b[1] - c[1]) - (a[1] - c[1]) * (b[0] - c[0]);
                        area.abs() > 1e-6
                    })
                    .map(|([ax, ay], [bx, by])| {
                        format!(
                            "kind = \"polygon\"\npoints = [[{}, {}], [{ax}, {ay}], [{bx}, {by}]]",
                            c[0], c[1]
                        )
                    })
                    .collect()
            }
            Shape::Linestring { vertices } => {
                if vertices.len() < 2 {
                    return Err((
                        format!("{at}.shape.vertices"),
                        "needs two points or more".into(),
                    ));
                }
                vertices
                    .windows(2)
                    .map(|w| {
                        let ([ax, ay], [bx, by]) = (place(w[0]), place(w[1]));
                        format!(
                            "kind = \"wall\"\nfrom = [{ax}, {ay}]\nto = [{bx}, {by}]\nthickness = {LINE_THICKNESS}"
                        )
                    })
                    .collect()
            }
        })
    }
}

/// The `i`th of `xs`, or `default` where it has none.
fn component(xs: &[f32], i: usize, default: f32) -> f32 {
    xs.get(i).copied().unwrap_or(default)
}

/// `dash`'s options in the `behavior` mapping: whether it shuttles (`loop`) and its
/// `angle_tolerance` (IR-SIM's 0.1 rad by default).
fn dash_options(behavior: Option<&Value>, at: &str) -> Result<(bool, f32), Refusal> {
    let at = format!("{at}.behavior");
    let shuttle = behavior.map(|b| flag(b, "loop", &at)).transpose()?.unwrap_or(false);
    let tolerance = behavior.map(|b| number(b, "angle_tolerance", &at)).transpose()?.flatten();
    Ok((shuttle, tolerance.unwrap_or(0.1)))
}

/// The object's kinematics by IR-SIM's name (a robot's is `diff` unless given; an obstacle has
/// none unless given); refused: an ackermann mode other than `steer`.
fn kinematics_name(v: &Value, at: &str, robot: bool) -> Result<Option<String>, Refusal> {
    let kinematics = match v.get("kinematics").filter(|k| !k.is_null()) {
        None => robot.then(|| "diff".to_owned()),
        Some(k) => Some(k.get("name").and_then(Value::as_str).unwrap_or("diff").to_owned()),
    };
    if let Some(mode) = v.get("kinematics").and_then(|k| k.get("mode")).and_then(Value::as_str)
        && mode != "steer"
    {
        let why = format!("ackermann mode `{mode}` is not supported; only `steer`");
        return Err((format!("{at}.kinematics.mode"), why));
    }
    Ok(kinematics)
}

/// The object's `behavior` mapping, if it has one: `dash`, or `rvo` for a robot; any other is
/// refused.
fn behavior_of<'v>(v: &'v Value, at: &str, robot: bool) -> Result<Option<&'v Value>, Refusal> {
    let Some(b) = v.get("behavior").filter(|b| !b.is_null()) else { return Ok(None) };
    match b.get("name").and_then(Value::as_str) {
        Some("dash") => Ok(Some(b)),
        Some("rvo") if robot => Ok(Some(b)),
        Some("rvo") => {
            let why = "an obstacle steered by `rvo` is not supported (robots are)";
            Err((format!("{at}.behavior.name"), why.into()))
        }
        other => {
            let name = other.unwrap_or("(none)");
            let why = format!("behaviour `{name}` is not supported; only `dash` and `rvo`");
            Err((format!("{at}.behavior.name"), why))
        }
    }
}

/// What a robot may not be: one nothing collides with, one whose state is not (x, y,
/// heading), one whose circle is off its centre.
fn refuse_robot_parts(
    v: &Value,
    at: &str,
    shape: &Shape,
    unobstructed: bool,
) -> Result<(), Refusal> {
    if unobstructed {
        let why = "a robot nothing collides with is not supported";
        return Err((format!("{at}.unobstructed"), why.into()));
    }
    if v.get("state_dim").is_some_and(|d| d.as_f64() != Some(3.0)) {
        return Err((format!("{at}.state_dim"), "only 3 (x, y, heading) is supported".into()));
    }
    if matches!(shape, Shape::Circle { center, .. } if *center != [0.0; 2]) {
        let why = "a robot's shape off its centre is not supported";
        return Err((format!("{at}.shape.center"), why.into()));
    }
    Ok(())
}

/// How an object was given to move, for choosing its [`Drive`].
struct Motion<'a> {
    /// Whether the object is a robot (an obstacle is never driven by wheels).
    robot: bool,
    /// IR-SIM's kinematics name, if it has one.
    kinematics: Option<&'a str>,
    /// Components of its velocity limits: 3 for `omni_angular`, else 2.
    dims: usize,
    /// Its `vel_max` and `vel_min` as given (or their defaults), `None` if it stands still.
    vel: Option<(&'a [f32], &'a [f32])>,
    /// Its `rvo` and `wander`, if it steers by them.
    steering: Steering,
    /// The steering angle its state starts with (an ackermann car's fourth component).
    starting_steer: Option<f32>,
}

impl Motion<'_> {
    /// Its drive: wheels for a `diff` robot that only dashes, else a kinematic model (IR-SIM
    /// moves `rvo` and wandering robots by their kinematics). Refused: `rvo` on a car or an
    /// `omni_angular` robot, acceleration limits on wheels, a car starting with its wheels
    /// turned, kinematics IR-SIM does not have.
    fn drive(&self, v: &Value, at: &str, dash: DashParams) -> Result<Drive, Refusal> {
        let acce = numbers(v, "acce", at)?;
        let modelled = self.robot && self.steering.needs_model();
        if self.steering.rvo.is_some() && matches!(self.kinematics, Some("acker" | "omni_angular"))
        {
            let why = "IR-SIM's `rvo` steers `diff` and `omni` robots only";
            return Err((format!("{at}.behavior.name"), why.into()));
        }
        let name = match self.kinematics {
            None | Some("diff") if !modelled => {
                if self.robot && acce.as_ref().is_some_and(|a| a.iter().any(|x| x.is_finite())) {
                    let why = "acceleration limits on a `diff` robot are not supported (only on \
                               omni, omni_angular and acker robots)";
                    return Err((format!("{at}.acce"), why.into()));
                }
                return Ok(Drive::Wheels(dash));
            }
            Some(name @ ("omni" | "omni_angular" | "acker" | "diff")) => name,
            None => "diff",
            Some(other) => {
                let why = format!(
                    "kinematics `{other}` is not supported; only `diff`, `omni`, `omni_angular` \
                     and `acker`"
                );
                return Err((format!("{at}.kinematics.name"), why));
            }
        };
        let dims = self.dims;
        let three = |xs: &[f32], default: f32| {
            [0, 1, 2].map(|i| if i < dims { component(xs, i, default) } else { 0.0 })
        };
        let (vel_max, vel_min) = match self.vel {
            Some((max, min)) => (three(max, 1.0), three(min, -1.0)),
            None => ([0.0; 3], [0.0; 3]),
        };
        let wheelbase = match v.get("shape").and_then(|s| s.get("wheelbase")) {
            Some(w) if name == "acker" => w.as_f64().map_or(1.0, |w| w as f32),
            _ => 1.0,
        };
        if name == "acker" && self.starting_steer.is_some_and(|steer| steer != 0.0) {
            let why = "a car starting with its wheels turned is not supported";
            return Err((format!("{at}.state"), why.into()));
        }
        let acce = acce
            .filter(|a| a.iter().any(|x| x.is_finite()))
            .map(|a| [0, 1, 2].map(|i| a.get(i).copied().filter(|x| x.is_finite()).unwrap_or(1e9)));
        let name = match name {
            "omni" => "omni",
            "omni_angular" => "omni-angular",
            "diff" => "diff",
            _ => "acker",
        };
        let model = Model { name, vel_max, vel_min, wheelbase, acce, steering: self.steering };
        Ok(Drive::Kinematic(dash, model))
    }
}
