//! What is in the world besides the robot: the hall's walls, fixed obstacles and people walking
//! scripted paths. Shapes convert to rapier colliders here, at the boundary between guidebot's
//! plain arrays and rapier's glam types.

use rapier2d::parry::query;
use rapier2d::parry::shape::SharedShape;
use rapier2d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

/// A point in the world frame, m.
pub type Point = [f32; 2];

pub(crate) fn vector(p: Point) -> Vector {
    Vector::new(p[0], p[1])
}

fn default_wall_thickness() -> f32 {
    0.1
}

/// A fixed obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Obstacle {
    /// A straight wall from one end to the other.
    Wall {
        /// One end of the wall's centre line, m.
        from: Point,
        /// The other end, m.
        to: Point,
        /// Thickness, m.
        #[serde(default = "default_wall_thickness")]
        thickness: f32,
    },
    /// A rectangle, e.g. a box or a table.
    Box {
        /// Centre, m.
        centre: Point,
        /// Length along its heading and width across it, m.
        size: [f32; 2],
        /// Heading of its length, rad.
        #[serde(default)]
        heading: f32,
    },
    /// A circle, e.g. a pillar or a bin.
    Circle {
        /// Centre, m.
        centre: Point,
        /// Radius, m.
        radius: f32,
    },
    /// A convex polygon, vertices in order.
    Polygon {
        /// Vertices, m.
        points: Vec<Point>,
    },
}

impl Obstacle {
    /// Its collision shape and pose, or `None` if the geometry is degenerate.
    pub fn shape(&self) -> Option<(Pose, SharedShape)> {
        match self {
            Obstacle::Wall { from, to, thickness } => {
                let (a, b) = (vector(*from), vector(*to));
                let along = b - a;
                let length = along.length();
                (length > 0.0 && *thickness > 0.0).then(|| {
                    let pose = Pose::new((a + b) / 2.0, along.y.atan2(along.x));
                    (pose, SharedShape::cuboid(length / 2.0, thickness / 2.0))
                })
            }
            Obstacle::Box { centre, size, heading } => {
                (size[0] > 0.0 && size[1] > 0.0).then(|| {
                    (
                        Pose::new(vector(*centre), *heading),
                        SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0),
                    )
                })
            }
            Obstacle::Circle { centre, radius } => (*radius > 0.0)
                .then(|| (Pose::new(vector(*centre), 0.0), SharedShape::ball(*radius))),
            Obstacle::Polygon { points } => {
                let vertices: Vec<Vector> = points.iter().map(|p| vector(*p)).collect();
                SharedShape::convex_polyline(vertices).map(|s| (Pose::identity(), s))
            }
        }
    }

    /// A short name for the kind of obstacle.
    pub fn kind(&self) -> &'static str {
        match self {
            Obstacle::Wall { .. } => "wall",
            Obstacle::Box { .. } => "box",
            Obstacle::Circle { .. } => "circle",
            Obstacle::Polygon { .. } => "polygon",
        }
    }
}

/// Walls all round a rectangular hall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hall {
    /// Inner corner with the smallest x and y, m.
    pub min: Point,
    /// Inner corner with the largest x and y, m.
    pub max: Point,
    /// Wall thickness, m.
    #[serde(default = "default_hall_wall")]
    pub wall_thickness: f32,
}

fn default_hall_wall() -> f32 {
    0.2
}

impl Hall {
    /// The four walls, their inner faces on the hall's bounds.
    pub fn walls(&self) -> [Obstacle; 4] {
        let t = self.wall_thickness;
        let ([x0, y0], [x1, y1]) = (self.min, self.max);
        let (xa, xb, ya, yb) = (x0 - t / 2.0, x1 + t / 2.0, y0 - t / 2.0, y1 + t / 2.0);
        let wall = |from, to| Obstacle::Wall { from, to, thickness: t };
        [
            wall([x0 - t, ya], [x1 + t, ya]),
            wall([x0 - t, yb], [x1 + t, yb]),
            wall([xa, y0], [xa, y1]),
            wall([xb, y0], [xb, y1]),
        ]
    }

    /// Whether a point is inside the hall.
    pub fn contains(&self, p: Point) -> bool {
        p[0] > self.min[0] && p[0] < self.max[0] && p[1] > self.min[1] && p[1] < self.max[1]
    }
}

/// How a person walks their path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathMode {
    /// To the end, then stand there.
    Once,
    /// To the end, then straight back to the start and round again.
    Loop,
    /// To the end and back along the same path, over and over.
    #[default]
    BackAndForth,
}

fn default_person_radius() -> f32 {
    0.25
}

fn yes() -> bool {
    true
}

/// A person walking a scripted path: a moving obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Person {
    /// Body radius, m.
    #[serde(default = "default_person_radius")]
    pub radius: f32,
    /// Walking speed, m/s.
    pub speed: f32,
    /// Points walked through in order, m.
    pub path: Vec<Point>,
    /// What happens at the end of the path.
    #[serde(default)]
    pub mode: PathMode,
    /// Seconds stood at the start before walking.
    #[serde(default)]
    pub start_delay: f32,
    /// Whether the person waits rather than walk into the robot, as people do.
    #[serde(default = "yes")]
    pub yields: bool,
}

impl Person {
    /// Length of the path, m.
    pub fn path_length(&self) -> f32 {
        self.path.windows(2).map(|w| (vector(w[1]) - vector(w[0])).length()).sum()
    }

    /// The distance along their routine at which a back-and-forth walker who turns round at
    /// `distance` finds themself: the same point, walking the other way. Other modes walk on.
    pub fn turned_back(&self, distance: f32) -> f32 {
        let length = self.path_length();
        if self.mode != PathMode::BackAndForth || length <= 0.0 {
            return distance;
        }
        let cycle = 2.0 * length;
        let phase = distance.max(0.0) % cycle;
        distance - phase + (cycle - phase)
    }

    /// Where the person stands after walking `distance` m along their routine.
    pub fn position_after(&self, distance: f32) -> Point {
        let length = self.path_length();
        if self.path.len() < 2 || length <= 0.0 {
            return self.path.first().copied().unwrap_or([0.0, 0.0]);
        }
        let distance = distance.max(0.0);
        let along = match self.mode {
            PathMode::Once => distance.min(length),
            PathMode::BackAndForth => {
                let phase = distance % (2.0 * length);
                if phase <= length { phase } else { 2.0 * length - phase }
            }
            PathMode::Loop => {
                let closing =
                    (vector(self.path[0]) - vector(self.path[self.path.len() - 1])).length();
                let cycle = length + closing;
                let phase = distance % cycle;
                if phase > length {
                    // Walking straight back from the last point to the first.
                    let t = (phase - length) / closing.max(1e-9);
                    let (a, b) = (vector(self.path[self.path.len() - 1]), vector(self.path[0]));
                    let p = a + (b - a) * t;
                    return [p.x, p.y];
                }
                phase
            }
        };
        let mut left = along;
        for w in self.path.windows(2) {
            let (a, b) = (vector(w[0]), vector(w[1]));
            let segment = (b - a).length();
            if left <= segment {
                let p = a + (b - a) * (left / segment.max(1e-9));
                return [p.x, p.y];
            }
            left -= segment;
        }
        self.path[self.path.len() - 1]
    }
}

/// Distance between two shapes, m (0 when they touch or overlap).
pub(crate) fn separation(a: (&Pose, &SharedShape), b: (&Pose, &SharedShape)) -> f32 {
    query::distance(a.0, a.1.as_ref(), b.0, b.1.as_ref()).map_or(0.0, |d| d.distance)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walker(mode: PathMode) -> Person {
        Person {
            radius: 0.25,
            speed: 1.0,
            path: vec![[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]],
            mode,
            start_delay: 0.0,
            yields: false,
        }
    }

    #[test]
    fn walks_the_polyline() {
        let p = walker(PathMode::Once);
        assert_eq!(p.path_length(), 7.0);
        assert_eq!(p.position_after(1.5), [1.5, 0.0]);
        assert_eq!(p.position_after(5.0), [3.0, 2.0]);
        assert_eq!(p.position_after(100.0), [3.0, 4.0]);
    }

    #[test]
    fn back_and_forth_and_loop() {
        let p = walker(PathMode::BackAndForth);
        assert_eq!(p.position_after(8.0), [3.0, 3.0]);
        assert_eq!(p.position_after(14.0), [0.0, 0.0]);
        let p = walker(PathMode::Loop);
        // 7 m of path, then 5 m straight back from (3, 4) to (0, 0).
        let q = p.position_after(9.5);
        assert!((q[0] - 1.5).abs() < 1e-5 && (q[1] - 2.0).abs() < 1e-5, "{q:?}");
        assert_eq!(p.position_after(12.0 + 1.0), [1.0, 0.0]);
    }

    #[test]
    fn turning_back_keeps_the_place_and_flips_the_way() {
        let p = walker(PathMode::BackAndForth);
        let d = p.turned_back(2.0);
        assert_eq!(p.position_after(d), p.position_after(2.0));
        // Walking on from the turned-back distance heads back towards the start.
        assert_eq!(p.position_after(d + 1.0), [1.0, 0.0]);
        let once = walker(PathMode::Once);
        assert_eq!(once.turned_back(2.0), 2.0);
    }

    #[test]
    fn shapes() {
        let wall = Obstacle::Wall { from: [0.0, 0.0], to: [2.0, 0.0], thickness: 0.1 };
        let (pose, shape) = wall.shape().expect("valid");
        assert_eq!(pose.translation, Vector::new(1.0, 0.0));
        assert!(shape.as_cuboid().is_some());
        assert!(Obstacle::Circle { centre: [0.0, 0.0], radius: -1.0 }.shape().is_none());
        let poly = Obstacle::Polygon { points: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]] };
        assert!(poly.shape().is_some());
    }

    #[test]
    fn hall_walls_face_inwards_on_the_bounds() {
        let hall = Hall { min: [-2.0, -7.0], max: [25.0, 15.0], wall_thickness: 0.2 };
        let ball = SharedShape::ball(0.01);
        for wall in hall.walls() {
            let (pose, shape) = wall.shape().expect("valid");
            let inside = Pose::new(Vector::new(0.0, 0.0), 0.0);
            assert!(separation((&pose, &shape), (&inside, &ball)) > 1.0);
        }
        let (pose, shape) = hall.walls()[0].shape().expect("valid");
        let near = Pose::new(Vector::new(0.0, -6.9), 0.0);
        assert!((separation((&pose, &shape), (&near, &ball)) - 0.09).abs() < 1e-4);
    }
}
