//! What the robot knows of its surroundings this tick: the remembered obstacle points in the
//! robot frame, and the questions the events and behaviors ask of them — how near is the
//! nearest point in each zone round the footprint, which way is away, how far is a lane free,
//! where is the boundary on one side.

use crate::footprint::{FREE_TURN, Footprint, Zone};
use crate::geometry::{Pose2, Side, Vec2, cross, length, normalize_or_zero, rotate};
use crate::memory::{MEMORY_POINTS, ObstacleMemory};
use crate::sensors::GroupRanges;

/// Two near points closer together than this may hide an obstacle's corner between them, m.
pub(crate) const CORNER_GAP: f32 = 0.12;

/// How many of the points nearest the body the arc check looks at.
pub(crate) const NEAR_POINTS: usize = 8;

/// The few remembered points nearest the body, robot frame: all the next fraction of a second's
/// driving can reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NearPoints {
    points: [Vec2; NEAR_POINTS],
    /// Their clearances from the footprint, m, in ascending order.
    clearances: [f32; NEAR_POINTS],
    len: usize,
}

impl NearPoints {
    /// No points.
    pub(crate) const NONE: Self =
        Self { points: [Vec2::new(0.0, 0.0); NEAR_POINTS], clearances: [0.0; NEAR_POINTS], len: 0 };

    /// The points, nearest first.
    pub(crate) fn points(&self) -> &[Vec2] {
        &self.points[..self.len]
    }

    /// The points, and between each two of them closer together than [`CORNER_GAP`] the
    /// corner an obstacle may have there, unseen: the beams see two faces of a box, not the
    /// corner between them. The corner is taken half their distance apart from the middle of
    /// the two, towards the robot (a right angle's corner, seen from across it).
    pub(crate) fn with_corners(&self) -> impl Iterator<Item = Vec2> + '_ {
        let points = self.points();
        let pairs = points.iter().enumerate().flat_map(move |(i, a)| {
            points[i + 1..].iter().filter_map(move |b| {
                let apart = b - a;
                let gap = length(apart);
                if !(gap > 0.0 && gap < CORNER_GAP) {
                    return None;
                }
                let middle = (a + b) / 2.0;
                let normal = Vec2::new(-apart.y, apart.x) / gap;
                let towards = if normal.dot(&middle) > 0.0 { -normal } else { normal };
                Some(middle + towards * (gap / 2.0))
            })
        });
        points.iter().copied().chain(pairs)
    }

    /// Takes in a point `clearance` m from the body, keeping the nearest.
    pub(crate) fn offer(&mut self, p: Vec2, clearance: f32) {
        let at = self.clearances[..self.len].partition_point(|c| *c <= clearance);
        if at >= NEAR_POINTS {
            return;
        }
        let end = (self.len + 1).min(NEAR_POINTS);
        self.points.copy_within(at..end - 1, at + 1);
        self.clearances.copy_within(at..end - 1, at + 1);
        self.points[at] = p;
        self.clearances[at] = clearance;
        self.len = end;
    }
}

/// The nearer of two points on a followed boundary must be within this of the other for the
/// boundary to be taken as the straight piece between them, m.
const BOUNDARY_JOIN: f32 = 0.35;

/// Points ahead this far either side of the axis count as part of a boundary followed on
/// either side (a wall ahead in a corner), as a fraction of the half-width: beyond it, a point
/// ahead on the other side is that side's (the far post of a door).
const AHEAD_BAND: f32 = 0.5;

/// The remembered obstacle points in the robot frame, and what they say.
#[derive(Debug, Clone)]
pub(crate) struct Surroundings {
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
    pub(crate) fn new(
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

    /// Surroundings of just these robot-frame points, nothing near counted (for tests).
    #[cfg(test)]
    pub(crate) fn of_points(points: &[(f32, f32)]) -> Self {
        let mut s = Self {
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
        for (slot, (x, y)) in s.points.iter_mut().zip(points) {
            *slot = Vec2::new(*x, *y);
            s.len += 1;
        }
        s
    }

    /// The points, robot frame.
    pub(crate) fn points(&self) -> &[Vec2] {
        &self.points[..self.len]
    }

    /// How far from the robot centre along the unit direction `along` the lane of half-width
    /// `half_width` is free: the distance to the first point in it, m (infinite if none).
    pub(crate) fn free_along(&self, along: Vec2, half_width: f32) -> f32 {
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
    pub(crate) fn lateral(&self, side: Side, reach: f32) -> f32 {
        let sign = side.sign();
        self.points()
            .iter()
            .filter(|p| p.y * sign > 0.0 && p.x.abs() < reach)
            .fold(f32::INFINITY, |room, p| room.min(p.y.abs()))
    }

    /// Whether a turn in place of up to `angle` rad towards `sign` (+1 counter-clockwise)
    /// would bring the body within `margin` m of a remembered point.
    pub(crate) fn turn_blocked(
        &self,
        footprint: &Footprint,
        sign: f32,
        margin: f32,
        angle: f32,
    ) -> bool {
        self.points().iter().any(|p| footprint.turn_hits(*p, sign, margin, angle))
    }

    /// How far the robot may turn in place towards `sign` (+1 counter-clockwise) before its
    /// body comes within `margin` m of a remembered point, rad (a whole turn if nothing is in
    /// the way).
    pub(crate) fn turn_room(&self, footprint: &Footprint, sign: f32, margin: f32) -> f32 {
        self.points()
            .iter()
            .fold(FREE_TURN, |room, p| room.min(footprint.turn_room(*p, sign, margin)))
    }

    /// The [`NEAR_POINTS`] points nearest the footprint among those within `reach` m of it.
    pub(crate) fn nearest_points(&self, footprint: &Footprint, reach: f32) -> NearPoints {
        let mut near = NearPoints::NONE;
        for p in self.points() {
            let clearance = footprint.clearance(*p);
            if clearance < reach {
                near.offer(*p, clearance);
            }
        }
        near
    }

    /// The nearest point of the boundary on `side` (robot frame), and the direction along it
    /// that keeps it on that side: the boundary a follow-wall behavior follows.
    ///
    /// The boundary is made of the points on that side of the robot, behind included, and
    /// those ahead in its path. Where the two nearest are close together, the boundary is the
    /// piece between them and the nearest point is the foot of the perpendicular on it; else
    /// it is the nearest point alone, and the direction is square to the line of sight (round
    /// the end of a wall, round a post).
    pub(crate) fn boundary(&self, side: Side, footprint: &Footprint) -> Option<Boundary> {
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
pub(crate) struct Boundary {
    /// Its nearest point, robot frame, m.
    pub foot: Vec2,
    /// Unit direction along it with the boundary on the followed side.
    pub tangent: Vec2,
}

impl Boundary {
    /// Distance from the robot centre, m.
    pub(crate) fn distance(&self) -> f32 {
        length(self.foot)
    }

    /// The follow-wall vector (eqs. 8-12 as corrected in docs/design.md, "Corrections and
    /// deviations") keeping `wall_distance` from the boundary: `d t̂ + (|p| - d) p̂`, with `p`
    /// the foot of the perpendicular.
    pub(crate) fn follow(&self, wall_distance: f32) -> Vec2 {
        let distance = self.distance();
        let towards = normalize_or_zero(self.foot);
        self.tangent * wall_distance + towards * (distance - wall_distance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{Scan, SensorFrame, SensorGeometry, SensorLayout};

    #[test]
    fn the_turn_room_is_the_least_over_the_points() {
        let f = Footprint::PAPER_ROBOT;
        let s = Surroundings::of_points(&[(0.0, 0.25), (0.0, -0.30), (3.0, 0.0)]);
        let left = s.turn_room(&f, 1.0, 0.04);
        let nearer = f.turn_room(Vec2::new(0.0, 0.25), 1.0, 0.04);
        assert_eq!(left, nearer);
        assert!(left < f.turn_room(Vec2::new(0.0, -0.30), 1.0, 0.04));
        assert_eq!(Surroundings::of_points(&[(3.0, 0.0)]).turn_room(&f, -1.0, 0.04), FREE_TURN);
    }

    #[test]
    fn the_near_points_are_the_nearest_in_reach() {
        let f = Footprint::PAPER_ROBOT;
        let mut points = [(0.0, 0.0); 12];
        for (i, p) in points.iter_mut().enumerate() {
            *p = (0.25 + 0.05 * (11 - i) as f32, 0.0);
        }
        let near = Surroundings::of_points(&points).nearest_points(&f, 0.5);
        assert_eq!(near.points().len(), NEAR_POINTS);
        let xs: [f32; NEAR_POINTS] = core::array::from_fn(|i| near.points()[i].x);
        let nearest_first = xs.windows(2).all(|w| w[0] < w[1]);
        assert!(nearest_first && (xs[0] - 0.25).abs() < 1e-6, "{xs:?}");
        assert!(Surroundings::of_points(&points).nearest_points(&f, 0.01).points().is_empty());
    }

    #[test]
    fn a_corner_between_two_faces_is_assumed() {
        // Two points on the faces of a box corner pointing at the robot: the corner is taken
        // between them, nearer the robot; points far apart hide nothing.
        let f = Footprint::PAPER_ROBOT;
        let near = Surroundings::of_points(&[(0.36, -0.30), (0.30, -0.36), (0.4, 0.9)])
            .nearest_points(&f, 1.0);
        assert_eq!(near.with_corners().count(), 4);
        let corner = near.with_corners().last().unwrap_or_default();
        assert!((corner.x - 0.30).abs() < 1e-3 && (corner.y + 0.30).abs() < 1e-3, "{corner:?}");
    }

    #[test]
    fn free_along_a_lane() {
        let s = Surroundings::of_points(&[(1.0, 0.1), (0.5, 0.4), (-0.5, 0.0)]);
        assert_eq!(s.free_along(Vec2::new(1.0, 0.0), 0.25), 1.0);
        assert_eq!(s.free_along(Vec2::new(0.0, 1.0), 0.25), f32::INFINITY);
        assert_eq!(s.free_along(Vec2::new(-1.0, 0.0), 0.25), 0.5);
    }

    #[test]
    fn a_wall_on_the_left_is_followed_forwards() {
        let f = Footprint::PAPER_ROBOT;
        let s = Surroundings::of_points(&[(0.1, 0.45), (-0.05, 0.45), (0.3, -0.6)]);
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
        let s = Surroundings::of_points(&[(-0.3, 0.45), (-0.5, 0.45)]);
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
