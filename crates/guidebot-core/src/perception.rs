//! What the robot knows of its surroundings this tick: the remembered obstacle points in the
//! robot frame, and the questions the events and behaviors ask of them — how near is the
//! nearest point in each zone round the footprint, which way is away, how far is a lane free,
//! where is the boundary on one side.

use crate::footprint::{Footprint, Zone};
use crate::geometry::{Pose2, Side, Vec2, cross, length, normalize_or_zero, rotate};
use crate::memory::{MEMORY_POINTS, ObstacleMemory};
use crate::sensors::GroupRanges;

/// The nearer of two points on a followed boundary must be within this of the other for the
/// boundary to be taken as the straight piece between them, m.
const BOUNDARY_JOIN: f32 = 0.35;

/// Points ahead this far either side of the axis count as part of a boundary followed on
/// either side (a wall ahead in a corner), as a fraction of the half-width: beyond it, a point
/// ahead on the other side is that side's (the far post of a door).
const AHEAD_BAND: f32 = 0.5;

/// The remembered obstacle points in the robot frame, and what they say.
#[derive(Debug, Clone)]
pub struct Surroundings {
    points: [Vec2; MEMORY_POINTS],
    len: usize,
    /// The least clearance from the footprint in each zone that raises events (ahead, corner,
    /// beside), m; infinite where nothing is remembered.
    pub nearest: GroupRanges,
    /// The least clearance of anything behind the rear face, m.
    pub nearest_behind: f32,
    /// Away from what is near: the sum over points of `-p̂ (1 - c / influence)²` for points
    /// with clearance `c` under `influence`, capped at unit length (zero in free space).
    pub avoid: Vec2,
}

impl Surroundings {
    /// The memory's points as seen from `pose`, with obstacles nearer than `influence` m
    /// pushing the avoid vector.
    pub fn new(
        memory: &ObstacleMemory,
        pose: &Pose2,
        footprint: &Footprint,
        influence: f32,
    ) -> Self {
        let mut points = [Vec2::zeros(); MEMORY_POINTS];
        let mut len = 0;
        let mut nearest = [f32::INFINITY; 3];
        let mut nearest_behind = f32::INFINITY;
        let mut avoid = Vec2::zeros();
        let influence = if influence.is_finite() && influence > 0.0 { influence } else { 1.0 };
        let frame = LocalFrame::of(pose);
        for world in memory.points() {
            let p = frame.to_local(world);
            if !(p.x.is_finite() && p.y.is_finite()) {
                continue;
            }
            if let Some(slot) = points.get_mut(len) {
                *slot = p;
                len += 1;
            }
            let (zone, clearance) = footprint.locate(p);
            let slot = match zone {
                Zone::Ahead => Some(0),
                Zone::Corner => Some(1),
                Zone::Beside => Some(2),
                Zone::Behind => None,
            };
            match slot {
                Some(i) => nearest[i] = nearest[i].min(clearance),
                None => nearest_behind = nearest_behind.min(clearance),
            }
            if clearance < influence {
                let push = 1.0 - clearance / influence;
                avoid -= normalize_or_zero(p) * (push * push);
            }
        }
        let norm = length(avoid);
        if norm > 1.0 {
            avoid /= norm;
        }
        let [front, corner, side] = nearest;
        Self { points, len, nearest: GroupRanges { front, corner, side }, nearest_behind, avoid }
    }

    /// The points, robot frame.
    pub fn points(&self) -> &[Vec2] {
        &self.points[..self.len]
    }

    /// How far from the robot centre along the unit direction `along` the lane of half-width
    /// `half_width` is free: the distance to the first point in it, m (infinite if none).
    pub fn free_along(&self, along: Vec2, half_width: f32) -> f32 {
        let mut free = f32::INFINITY;
        for p in self.points() {
            let ahead = p.dot(&along);
            if ahead > 0.0 && ahead < free && cross(along, *p).abs() < half_width {
                free = ahead;
            }
        }
        free
    }

    /// The least distance sideways to a point on `side` beside the body (within `reach` m
    /// fore and aft of the axle), m: how much room there is on that side.
    pub fn lateral(&self, side: Side, reach: f32) -> f32 {
        let sign = side.sign();
        self.points()
            .iter()
            .filter(|p| p.y * sign > 0.0 && p.x.abs() < reach)
            .fold(f32::INFINITY, |room, p| room.min(p.y.abs()))
    }

    /// Whether a turn in place of up to `angle` rad towards `sign` (+1 counter-clockwise)
    /// would bring the body within `margin` m of a remembered point.
    pub fn turn_blocked(&self, footprint: &Footprint, sign: f32, margin: f32, angle: f32) -> bool {
        self.points().iter().any(|p| footprint.turn_hits(*p, sign, margin, angle))
    }

    /// The nearest point of the boundary on `side` (robot frame), and the direction along it
    /// that keeps it on that side: the boundary a follow-wall behavior follows.
    ///
    /// The boundary is made of the points on that side of the robot, behind included, and
    /// those ahead in its path. Where the two nearest are close together, the boundary is the
    /// piece between them and the nearest point is the foot of the perpendicular on it; else
    /// it is the nearest point alone, and the direction is square to the line of sight (round
    /// the end of a wall, round a post).
    pub fn boundary(&self, side: Side, footprint: &Footprint) -> Option<Boundary> {
        let sign = side.sign();
        let band = footprint.half_width * AHEAD_BAND;
        let mut first: Option<(f32, Vec2)> = None;
        let mut second: Option<(f32, Vec2)> = None;
        for p in self.points() {
            let on_side = p.y * sign > 0.0 || (p.x > footprint.front && p.y.abs() < band);
            if !on_side {
                continue;
            }
            let d = p.norm_squared();
            if first.is_none_or(|(d1, _)| d < d1) {
                second = first;
                first = Some((d, *p));
            } else if second.is_none_or(|(d2, _)| d < d2) {
                second = Some((d, *p));
            }
        }
        let (_, p1) = first?;
        let tangent_of_sight =
            |foot: Vec2| normalize_or_zero(rotate(foot, -sign * core::f32::consts::FRAC_PI_2));
        let joined =
            second.filter(|(_, p2)| (p2 - p1).norm_squared() < BOUNDARY_JOIN * BOUNDARY_JOIN);
        let (foot, tangent) = match joined {
            Some((_, p2)) => {
                let piece = p2 - p1;
                let t = (-p1).dot(&piece) / piece.norm_squared().max(1.0e-12);
                if t > 0.0 && t < 1.0 {
                    let foot = p1 + piece * t;
                    let mut tangent = normalize_or_zero(piece);
                    // Keep the boundary on `side` of the direction of travel.
                    if cross(tangent, foot) * sign < 0.0 {
                        tangent = -tangent;
                    }
                    (foot, tangent)
                } else {
                    (p1, tangent_of_sight(p1))
                }
            }
            None => (p1, tangent_of_sight(p1)),
        };
        (tangent != Vec2::zeros()).then_some(Boundary { foot, tangent })
    }
}

/// A pose's world-to-robot transform with its trigonometry done once, for many points.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LocalFrame {
    origin: Vec2,
    sin: f32,
    cos: f32,
}

impl LocalFrame {
    pub(crate) fn of(pose: &Pose2) -> Self {
        let (sin, cos) = crate::math::sin_cos(pose.heading);
        Self { origin: pose.position(), sin, cos }
    }

    /// [`Pose2::to_local`].
    #[inline]
    pub(crate) fn to_local(self, world: Vec2) -> Vec2 {
        let d = world - self.origin;
        Vec2::new(self.cos * d.x + self.sin * d.y, -self.sin * d.x + self.cos * d.y)
    }

    /// [`Pose2::to_world`].
    #[inline]
    pub(crate) fn to_world(self, local: Vec2) -> Vec2 {
        self.origin
            + Vec2::new(
                self.cos * local.x - self.sin * local.y,
                self.sin * local.x + self.cos * local.y,
            )
    }
}

/// The nearest piece of a boundary being followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundary {
    /// Its nearest point, robot frame, m.
    pub foot: Vec2,
    /// Unit direction along it with the boundary on the followed side.
    pub tangent: Vec2,
}

impl Boundary {
    /// Distance from the robot centre, m.
    pub fn distance(&self) -> f32 {
        length(self.foot)
    }

    /// The follow-wall vector (eqs. 8-12 as corrected in DESIGN.md) keeping `wall_distance`
    /// from the boundary: `d t̂ + (|p| - d) p̂`, with `p` the foot of the perpendicular.
    pub fn follow(&self, wall_distance: f32) -> Vec2 {
        let distance = self.distance();
        let towards = normalize_or_zero(self.foot);
        self.tangent * wall_distance + towards * (distance - wall_distance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{Scan, SensorFrame, SensorGeometry, SensorLayout};

    fn surroundings_of(points: &[(f32, f32)]) -> Surroundings {
        let mut s = Surroundings {
            points: [Vec2::zeros(); MEMORY_POINTS],
            len: 0,
            nearest: GroupRanges {
                front: f32::INFINITY,
                corner: f32::INFINITY,
                side: f32::INFINITY,
            },
            nearest_behind: f32::INFINITY,
            avoid: Vec2::zeros(),
        };
        for (i, (x, y)) in points.iter().enumerate() {
            s.points[i] = Vec2::new(*x, *y);
            s.len += 1;
        }
        s
    }

    #[test]
    fn free_along_a_lane() {
        let s = surroundings_of(&[(1.0, 0.1), (0.5, 0.4), (-0.5, 0.0)]);
        assert_eq!(s.free_along(Vec2::new(1.0, 0.0), 0.25), 1.0);
        assert_eq!(s.free_along(Vec2::new(0.0, 1.0), 0.25), f32::INFINITY);
        assert_eq!(s.free_along(Vec2::new(-1.0, 0.0), 0.25), 0.5);
    }

    #[test]
    fn a_wall_on_the_left_is_followed_forwards() {
        let f = Footprint::PAPER_ROBOT;
        let s = surroundings_of(&[(0.1, 0.45), (-0.05, 0.45), (0.3, -0.6)]);
        let b = s.boundary(Side::Left, &f).expect("a wall on the left");
        assert!((b.foot - Vec2::new(0.0, 0.45)).norm() < 1e-5, "{b:?}");
        assert!((b.tangent - Vec2::new(1.0, 0.0)).norm() < 1e-5, "{b:?}");
        let u = b.follow(0.45);
        assert!(u.y.abs() < 1e-5 && u.x > 0.0);
        // On the right there is only the far point: it is circled clockwise.
        let r = s.boundary(Side::Right, &f).expect("a point on the right");
        assert!(cross(r.tangent, r.foot) < 0.0);
    }

    #[test]
    fn the_end_of_a_wall_is_circled() {
        let f = Footprint::PAPER_ROBOT;
        // A wall on the left that ended behind the robot: its end point is the boundary.
        let s = surroundings_of(&[(-0.3, 0.45), (-0.5, 0.45)]);
        let b = s.boundary(Side::Left, &f).expect("the wall's end");
        assert!((b.foot - Vec2::new(-0.3, 0.45)).norm() < 1e-5);
        let u = b.follow(0.45);
        // Turning left round the end.
        assert!(u.y > 0.0, "{u:?}");
    }

    #[test]
    fn zones_and_avoid_from_memory() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let mut memory = ObstacleMemory::new();
        let mut frame = SensorFrame::empty();
        frame.ranges[5] = 0.3; // front, ahead
        memory.update(&sensors, &Scan::new(&sensors, &frame), &Pose2::default(), 0, 1000);
        let s = Surroundings::new(&memory, &Pose2::default(), &Footprint::PAPER_ROBOT, 0.6);
        assert!(s.nearest.front < 0.31 && s.nearest.side.is_infinite());
        assert!(s.avoid.x < 0.0, "{:?}", s.avoid);
    }
}
