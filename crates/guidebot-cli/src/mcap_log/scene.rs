//! The world and the robot as `foxglove.SceneUpdate` entities: what the 3D panel draws.
//!
//! The world goes on `/scene` once and the people on `/scene/people` every tick: a player that
//! seeks shows the latest message of each topic, so the world stays drawn.
//!
//! Entity ids name what each one is (`hall-wall-0`, `obstacle-2`, `goal`, `waypoint-0`,
//! `robot`, `person-1`), and each entity's `kind` and `field` metadata say what it came
//! from, so `guidebot plot` (or anyone) can read the world back from a log.

use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, KeyValuePair, LinePrimitive, Point3,
    Pose, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive, Timestamp,
    TriangleListPrimitive,
};
use guidebot_core::Pose2;
use guidebot_sim::world::Point;
use guidebot_sim::{BodyShape, Obstacle, Scenario};

use super::convert::{pose, rgba, vec3};

/// Frame of everything fixed.
pub(crate) const WORLD: &str = "world";
/// Frame of the robot: x forward, y left, origin at the axle centre.
pub(crate) const BASE_LINK: &str = "base_link";

const WALL_HEIGHT: f64 = 0.6;
const OBSTACLE_HEIGHT: f64 = 0.5;
const ROBOT_HEIGHT: f64 = 0.3;
const PERSON_HEIGHT: f64 = 1.7;
const MARKER_SIZE: f64 = 0.12;

const WALL: Color = rgba(0.55, 0.57, 0.62, 1.0);
const OBSTACLE: Color = rgba(0.80, 0.50, 0.25, 0.95);
const GOAL: Color = rgba(0.20, 0.75, 0.30, 0.9);
const WAYPOINT: Color = rgba(0.95, 0.65, 0.15, 0.9);
const ROBOT: Color = rgba(0.20, 0.45, 0.90, 0.7);
const PERSON: Color = rgba(0.60, 0.35, 0.80, 0.9);
const TEXT: Color = rgba(1.0, 1.0, 1.0, 1.0);

/// The scene as two updates: the fixed world (walls, obstacles, goal, waypoints and the
/// robot's footprint), sent once, and the people, sent every tick. Both are built once and
/// restamped in place, so a tick allocates nothing.
pub(crate) struct Scene {
    world: SceneUpdate,
    people: SceneUpdate,
    /// The robots after the first, sent every tick of a world with several.
    robots: SceneUpdate,
}

impl Scene {
    /// The scene of a scenario, the people at their starting points.
    pub(crate) fn new(scenario: &Scenario, reach: LinePrimitive) -> Self {
        let mut fixed = Vec::new();
        if let Some(hall) = &scenario.hall {
            for (i, wall) in hall.walls().iter().enumerate() {
                fixed.extend(obstacle(format!("hall-wall-{i}"), "world.hall", wall, WALL));
            }
        }
        for (i, o) in scenario.obstacles.iter().enumerate() {
            let colour = if matches!(o, Obstacle::Wall { .. }) { WALL } else { OBSTACLE };
            fixed.extend(obstacle(format!("obstacle-{i}"), &format!("obstacles[{i}]"), o, colour));
        }
        let config = &scenario.config;
        for (i, p) in scenario.waypoints.iter().enumerate() {
            let label = format!("waypoint {}", i + 1);
            let field = format!("route.waypoints[{i}]");
            fixed.push(marker(
                format!("waypoint-{i}"),
                &field,
                &label,
                *p,
                config.pass_radius,
                WAYPOINT,
            ));
        }
        fixed.push(marker(
            "goal".into(),
            "route.goal",
            "goal",
            scenario.goal,
            config.goal_radius,
            GOAL,
        ));
        let mut first = robot(scenario);
        // A robot without range sensors (a lidar only) has no reach: an empty line list is no
        // drawing, and some viewers warn of it.
        if !reach.points.is_empty() {
            first.lines.push(reach);
        }
        fixed.push(first);
        let people = scenario
            .people
            .iter()
            .enumerate()
            .map(|(i, person)| {
                let diameter = 2.0 * f64::from(person.radius);
                let at = person.position_after(0.0);
                SceneEntity {
                    id: format!("person-{i}"),
                    frame_id: WORLD.into(),
                    metadata: meta("person", &format!("people[{i}]")),
                    cylinders: vec![CylinderPrimitive {
                        pose: Some(pose(at[0], at[1], PERSON_HEIGHT / 2.0, 0.0)),
                        size: Some(vec3(diameter, diameter, PERSON_HEIGHT)),
                        bottom_scale: 1.0,
                        top_scale: 1.0,
                        color: Some(PERSON),
                    }],
                    ..SceneEntity::default()
                }
            })
            .collect();
        let robots = (1..=scenario.robots.len())
            .map(|i| SceneEntity {
                id: format!("robot-{i}"),
                frame_id: WORLD.into(),
                frame_locked: false,
                metadata: meta("robot", &format!("robots[{}]", i - 1)),
                ..robot(scenario)
            })
            .collect();
        Self {
            world: SceneUpdate { deletions: Vec::new(), entities: fixed },
            people: SceneUpdate { deletions: Vec::new(), entities: people },
            robots: SceneUpdate { deletions: Vec::new(), entities: robots },
        }
    }

    /// Whether there are robots after the first to send.
    pub(crate) fn has_other_robots(&self) -> bool {
        !self.robots.entities.is_empty()
    }

    /// The robots after the first where they are now, stamped `at`: each entity's primitives
    /// are placed as they are in the first robot's frame, turned and moved to its pose.
    pub(crate) fn other_robots(&mut self, at: Timestamp, poses: &[Pose2]) -> &SceneUpdate {
        for (e, p) in self.robots.entities.iter_mut().zip(poses) {
            e.timestamp = Some(at);
            let place = |primitive: Option<&mut Pose>, z: f64| {
                if let Some(primitive) = primitive {
                    *primitive = pose(p.x, p.y, z, p.heading);
                }
            };
            for cube in &mut e.cubes {
                place(cube.pose.as_mut(), ROBOT_HEIGHT / 2.0);
            }
            for cylinder in &mut e.cylinders {
                place(cylinder.pose.as_mut(), ROBOT_HEIGHT / 2.0);
            }
            for arrow in &mut e.arrows {
                place(arrow.pose.as_mut(), ROBOT_HEIGHT + 0.02);
            }
        }
        &self.robots
    }

    /// The fixed world, stamped `at`.
    pub(crate) fn world(&mut self, at: Timestamp) -> &SceneUpdate {
        for e in &mut self.world.entities {
            e.timestamp = Some(at);
        }
        &self.world
    }

    /// Whether there are people to send.
    pub(crate) fn has_people(&self) -> bool {
        !self.people.entities.is_empty()
    }

    /// The people where they are now, stamped `at`.
    pub(crate) fn people(&mut self, at: Timestamp, positions: &[[f32; 2]]) -> &SceneUpdate {
        for (e, p) in self.people.entities.iter_mut().zip(positions) {
            e.timestamp = Some(at);
            if let Some(position) =
                e.cylinders[0].pose.as_mut().and_then(|pose| pose.position.as_mut())
            {
                (position.x, position.y) = (f64::from(p[0]), f64::from(p[1]));
            }
        }
        &self.people
    }
}

fn meta(kind: &str, field: &str) -> Vec<KeyValuePair> {
    vec![
        KeyValuePair { key: "kind".into(), value: kind.into() },
        KeyValuePair { key: "field".into(), value: field.into() },
    ]
}

/// An obstacle as a solid: walls and boxes as cubes, circles as cylinders, polygons as prisms
/// with their outline on the floor. `None` for degenerate geometry the simulator ignores too.
fn obstacle(id: String, field: &str, o: &Obstacle, colour: Color) -> Option<SceneEntity> {
    o.shape()?;
    let mut entity = SceneEntity {
        id,
        frame_id: WORLD.into(),
        metadata: meta(o.kind(), field),
        ..SceneEntity::default()
    };
    let height = if matches!(o, Obstacle::Wall { .. }) { WALL_HEIGHT } else { OBSTACLE_HEIGHT };
    match o {
        Obstacle::Wall { from, to, thickness } => {
            let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
            let centre = [(from[0] + to[0]) / 2.0, (from[1] + to[1]) / 2.0];
            let size = [dx.hypot(dy), *thickness];
            entity.cubes.push(cube(centre, size, dy.atan2(dx), height, colour));
        }
        Obstacle::Box { centre, size, heading } => {
            entity.cubes.push(cube(*centre, *size, *heading, height, colour));
        }
        Obstacle::Circle { centre, radius } => {
            let diameter = 2.0 * f64::from(*radius);
            entity.cylinders.push(CylinderPrimitive {
                pose: Some(pose(centre[0], centre[1], height / 2.0, 0.0)),
                size: Some(vec3(diameter, diameter, height)),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(colour),
            });
        }
        Obstacle::Polygon { points } => {
            entity.triangles.push(prism(points, height, colour));
            entity.lines.push(LinePrimitive {
                r#type: LineType::LineLoop as i32,
                pose: Some(pose(0.0, 0.0, 0.0, 0.0)),
                thickness: 0.02,
                points: points.iter().map(|p| point3(*p, 0.01)).collect(),
                color: Some(colour),
                ..LinePrimitive::default()
            });
        }
    }
    Some(entity)
}

fn cube(centre: Point, size: [f32; 2], heading: f32, height: f64, colour: Color) -> CubePrimitive {
    CubePrimitive {
        pose: Some(pose(centre[0], centre[1], height / 2.0, heading)),
        size: Some(vec3(f64::from(size[0]), f64::from(size[1]), height)),
        color: Some(colour),
    }
}

fn point3(p: Point, z: f64) -> Point3 {
    Point3 { x: f64::from(p[0]), y: f64::from(p[1]), z }
}

/// A convex polygon extruded to `height`: the top as a fan, the sides as two triangles each.
fn prism(points: &[Point], height: f64, colour: Color) -> TriangleListPrimitive {
    let mut triangles = Vec::new();
    for i in 1..points.len().saturating_sub(1) {
        triangles.extend([points[0], points[i], points[i + 1]].map(|p| point3(p, height)));
    }
    for (i, a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        let (a0, a1, b0, b1) =
            (point3(*a, 0.0), point3(*a, height), point3(b, 0.0), point3(b, height));
        triangles.extend([a0, b0, b1, a0, b1, a1]);
    }
    TriangleListPrimitive {
        pose: Some(pose(0.0, 0.0, 0.0, 0.0)),
        points: triangles,
        color: Some(colour),
        ..TriangleListPrimitive::default()
    }
}

/// A route point: a disc of the radius it counts as reached within, a ball and a label.
fn marker(
    id: String,
    field: &str,
    label: &str,
    at: Point,
    radius: f32,
    colour: Color,
) -> SceneEntity {
    let diameter = 2.0 * f64::from(radius);
    SceneEntity {
        id,
        frame_id: WORLD.into(),
        metadata: meta("route", field),
        cylinders: vec![CylinderPrimitive {
            pose: Some(pose(at[0], at[1], 0.005, 0.0)),
            size: Some(vec3(diameter, diameter, 0.01)),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(colour),
        }],
        spheres: vec![SpherePrimitive {
            pose: Some(pose(at[0], at[1], MARKER_SIZE, 0.0)),
            size: Some(vec3(MARKER_SIZE, MARKER_SIZE, MARKER_SIZE)),
            color: Some(colour),
        }],
        texts: vec![TextPrimitive {
            pose: Some(pose(at[0], at[1], 2.5 * MARKER_SIZE, 0.0)),
            billboard: true,
            font_size: 0.2,
            color: Some(TEXT),
            text: label.into(),
            ..TextPrimitive::default()
        }],
        ..SceneEntity::default()
    }
}

/// The robot's footprint and heading, locked to its own frame so it moves with `/tf`
/// (the caller adds its sensors' reach, or moves it to another robot's pose).
fn robot(scenario: &Scenario) -> SceneEntity {
    let body = &scenario.body;
    let arrow_length = f64::from(body.length) * 0.8;
    SceneEntity {
        id: "robot".into(),
        frame_id: BASE_LINK.into(),
        frame_locked: true,
        metadata: meta("robot", "robot"),
        cubes: match body.shape {
            BodyShape::Box => {
                vec![cube([0.0, 0.0], [body.length, body.width], 0.0, ROBOT_HEIGHT, ROBOT)]
            }
            BodyShape::Disc => Vec::new(),
        },
        cylinders: match body.shape {
            BodyShape::Box => Vec::new(),
            BodyShape::Disc => vec![CylinderPrimitive {
                pose: Some(pose(0.0, 0.0, ROBOT_HEIGHT / 2.0, 0.0)),
                size: Some(vec3(f64::from(body.width), f64::from(body.width), ROBOT_HEIGHT)),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(ROBOT),
            }],
        },
        arrows: vec![ArrowPrimitive {
            pose: Some(pose(0.0, 0.0, ROBOT_HEIGHT + 0.02, 0.0)),
            shaft_length: arrow_length * 0.7,
            shaft_diameter: 0.03,
            head_length: arrow_length * 0.3,
            head_diameter: 0.08,
            color: Some(rgba(1.0, 1.0, 1.0, 0.9)),
        }],
        ..SceneEntity::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_test5_has_its_walls_obstacles_goal_robot_and_person() {
        let scenario = Scenario::builtin("table2-test5").expect("builtin");
        let mut scene = Scene::new(&scenario, LinePrimitive::default());
        let at = Timestamp::new(1, 0);
        let world = scene.world(at).clone();
        let ids: Vec<&str> = world.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "hall-wall-0",
                "hall-wall-1",
                "hall-wall-2",
                "hall-wall-3",
                "obstacle-0",
                "obstacle-1",
                "goal",
                "robot"
            ]
        );
        assert!(world.entities.iter().all(|e| e.timestamp == Some(at)));
        let robot = &world.entities[7];
        assert!(robot.frame_locked && robot.frame_id == BASE_LINK);
        // No sensors' reach (none given here): no empty line list.
        assert!(robot.lines.is_empty(), "{:?}", robot.lines);
        assert!(scene.has_people());
        let people = scene.people(at, &[[8.0, 2.0]]);
        assert_eq!(people.entities.len(), 1);
        assert_eq!(people.entities[0].id, "person-0");
        let centre =
            people.entities[0].cylinders[0].pose.and_then(|p| p.position).expect("position");
        assert_eq!((centre.x, centre.y), (8.0, 2.0));
    }

    #[test]
    fn polygons_are_prisms_with_an_outline() {
        let square =
            Obstacle::Polygon { points: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] };
        let e = obstacle("obstacle-0".into(), "obstacles[0]", &square, OBSTACLE).expect("valid");
        // Top: 2 triangles; sides: 4 quads of 2.
        assert_eq!(e.triangles[0].points.len(), 3 * (2 + 8));
        assert_eq!(e.lines[0].points.len(), 4);
        let flat = Obstacle::Circle { centre: [0.0, 0.0], radius: 0.0 };
        assert!(
            obstacle("x".into(), "x", &flat, OBSTACLE).is_none(),
            "the simulator ignores it too"
        );
    }
}
