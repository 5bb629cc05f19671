//! The four behaviors of section 3.2.1 as pure functions: each turns what the robot knows into
//! a reference vector for the tracker.
//!
//! Every vector here is in the robot frame (x forward, y left, origin at the axle centre), so
//! none depends on where the robot is in the world — the reference MATLAB code mixed the world
//! position into a direction and got a different answer in a different place.

use crate::geometry::{
    Pose2, Side, Vec2, cross, length, normalize_or_zero, normalize_with_norm, rotate,
};
use crate::sensors::{Ray, Scan, SensorGeometry};

/// Go-to-goal (eq. 5): the vector from the robot to the goal, in the robot frame.
pub fn go_to_goal(robot: &Pose2, goal: Vec2) -> Vec2 {
    robot.to_local(goal)
}

/// Avoid-obstacles (eq. 6): the normalized weighted sum of one vector per sensor; unit or zero.
///
/// Sensor i contributes `α_i (p_i - p_i,max)`: from where its ray would end with nothing in
/// view to where it ended. Free space adds nothing, a near obstacle adds a long vector pointing
/// back at the robot, so the sum points away from what the sensors see and is zero when they
/// see nothing. (Summing the points `p_i` themselves, as Sim.I.am does, gives the same turns
/// but a vector that points forward even at a wall ahead, which defeats the `u_GTG · u_AO`
/// clear-shot test.)
pub fn avoid_obstacles(sensors: &SensorGeometry, scan: &Scan) -> Vec2 {
    let sum = sensors.rays().iter().zip(scan.readings()).map(|(ray, r)| avoid_term(ray, *r)).sum();
    normalize_or_zero(sum)
}

/// Sensor i's term of the avoid-obstacles sum: `α_i (p_i - p_i,max)`, zero without a reading.
pub(crate) fn avoid_term(ray: &Ray, reading: Option<f32>) -> Vec2 {
    match reading {
        // p_i - p_i,max, without computing either point.
        Some(range) if ray.weight > 0.0 => ray.direction * ((range - ray.max_range) * ray.weight),
        _ => Vec2::zeros(),
    }
}

/// The two points nearest the robot centre among those offered.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NearestTwo {
    /// How many points are held (0, 1 or 2).
    len: u8,
    /// Their squared distances from the robot centre, nearest first.
    d: [f32; 2],
    /// The points, nearest first.
    points: [Vec2; 2],
}

impl NearestTwo {
    pub(crate) fn offer(&mut self, point: Vec2) {
        self.offer_with(point.norm_squared(), point);
    }

    /// [`offer`](Self::offer) with the point's squared norm already computed.
    #[inline]
    fn offer_with(&mut self, d: f32, point: Vec2) {
        if self.len == 0 {
            (self.len, self.d[0], self.points[0]) = (1, d, point);
        } else if d < self.d[0] {
            self.d = [d, self.d[0]];
            self.points = [point, self.points[0]];
            self.len = 2;
        } else if self.len == 1 || d < self.d[1] {
            (self.len, self.d[1], self.points[1]) = (2, d, point);
        }
    }

    pub(crate) fn pair(&self) -> Option<(Vec2, Vec2)> {
        (self.len == 2).then_some((self.points[0], self.points[1]))
    }
}

/// Blended (eq. 7): `α û_GTG + (1 - α) u_AO`, normalized; unit or zero.
///
/// The go-to-goal vector is normalized first: its length is the distance to the goal, which
/// would otherwise drown the unit avoid vector whenever the goal is far.
pub fn blended(go_to_goal: Vec2, avoid: Vec2, alpha: f32) -> Vec2 {
    normalize_or_zero(
        normalize_or_zero(go_to_goal) * alpha + normalize_or_zero(avoid) * (1.0 - alpha),
    )
}

/// The two obstacle points that estimate the wall on `side`: the nearest two seen (or not
/// seen: a sensor without a reading offers its max-range point) by the infrared or laser
/// sensors looking out of that side. Ultrasonic cones are too wide to place a point on a wall.
/// `None` if fewer than two such sensors look that way.
pub fn wall_points(sensors: &SensorGeometry, scan: &Scan, side: Side) -> Option<(Vec2, Vec2)> {
    nearest_wall_points(sensors, scan, side).pair()
}

/// The nearest two points offered by the rays that read the walls on `side`, in frame order.
pub(crate) fn nearest_wall_points(sensors: &SensorGeometry, scan: &Scan, side: Side) -> NearestTwo {
    let (rays, readings) = (sensors.rays(), scan.readings());
    let mut nearest = NearestTwo::default();
    let mut wall_rays = sensors.wall_rays(side);
    while wall_rays != 0 {
        let i = wall_rays.trailing_zeros() as usize;
        wall_rays &= wall_rays - 1;
        if let (Some(ray), Some(reading)) = (rays.get(i), readings.get(i)) {
            nearest.offer(ray.point_at(reading.unwrap_or(ray.max_range)));
        }
    }
    nearest
}

/// Follow-wall (eqs. 8-12 as corrected in docs/design.md, "Corrections and deviations"),
/// keeping the wall on `side` at `wall_distance` m from the robot centre.
///
/// With wall points p1, p2: tangent `t = p2 - p1`, oriented so the wall is on `side` of the
/// direction of travel; perpendicular `p = p1 - (p1·t̂) t̂` (the robot is the origin);
/// `p' = p - d_FW p̂`; `u_FW = d_FW t̂ + p'`. On the wall line at `d_FW` the vector is parallel
/// to the wall; nearer, `p'` points away from it; farther, towards it.
pub fn follow_wall(p1: Vec2, p2: Vec2, side: Side, wall_distance: f32) -> Vec2 {
    let mut tangent = p2 - p1;
    let mut tangent_length = length(tangent);
    if tangent_length < 1.0e-6 {
        // Both points coincide: take the wall as perpendicular to the line of sight.
        tangent = rotate(p1, -side.sign() * core::f32::consts::FRAC_PI_2);
        tangent_length = length(tangent);
    }
    if cross(tangent, p1) * side.sign() < 0.0 {
        // `length` depends only on the magnitudes of the components: unchanged.
        tangent = -tangent;
    }
    let t_hat = normalize_with_norm(tangent, tangent_length);
    let perpendicular = p1 - t_hat * p1.dot(&t_hat);
    let p_hat = normalize_or_zero(perpendicular);
    let offset = perpendicular - p_hat * wall_distance;
    let u = t_hat * wall_distance + offset;
    if u.x.is_finite() && u.y.is_finite() { u } else { Vec2::zeros() }
}

/// The sliding test (eq. 15): solves `[u_GTG u_AO] σ = u_FW` on unit vectors, so only
/// directions matter. `None` when the matrix is near-singular (go-to-goal and avoid nearly
/// parallel: the obstacle is dead ahead on the goal line or right behind).
pub fn sliding(go_to_goal: Vec2, avoid: Vec2, follow_wall: Vec2) -> Option<(f32, f32)> {
    /// |sin| of the angle between u_GTG and u_AO below which the solve is not trusted (≈3°).
    const SINGULAR: f32 = 0.05;
    let (g, a, f) =
        (normalize_or_zero(go_to_goal), normalize_or_zero(avoid), normalize_or_zero(follow_wall));
    let det = cross(g, a);
    if det.is_nan() || det.abs() < SINGULAR || f == Vec2::zeros() {
        return None;
    }
    Some((cross(f, a) / det, cross(g, f) / det))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{SensorFrame, SensorLayout};

    /// `NearestTwo::offer` as first written, on a pair of options.
    fn offer_reference(points: &mut [Option<(f32, Vec2)>; 2], point: Vec2) {
        let d = point.norm_squared();
        match *points {
            [None, _] => points[0] = Some((d, point)),
            [Some(a), _] if d < a.0 => *points = [Some((d, point)), Some(a)],
            [Some(_), None] => points[1] = Some((d, point)),
            [Some(_), Some(b)] if d < b.0 => points[1] = Some((d, point)),
            _ => {}
        }
    }

    #[test]
    fn nearest_two_matches_the_options_it_replaced() {
        let values: heapless::Vec<f32, 320> = crate::math::awkward_f32s().collect();
        // Runs of up to 8 offers, from points built of the awkward values (ties included).
        for start in 0..values.len() {
            let mut nearest = NearestTwo::default();
            let mut reference = [None; 2];
            for k in 0..8 {
                let x = values[(start + 3 * k) % values.len()];
                let y = values[(start * 7 + k) % values.len()];
                let point = if k % 3 == 2 { Vec2::new(y, x) } else { Vec2::new(x, y) };
                nearest.offer(point);
                offer_reference(&mut reference, point);
                let expected = match reference {
                    [Some(a), Some(b)] => Some((a.1, b.1)),
                    _ => None,
                };
                let bits = |p: Option<(Vec2, Vec2)>| {
                    p.map(|(a, b)| [a.x, a.y, b.x, b.y].map(f32::to_bits))
                };
                assert_eq!(bits(nearest.pair()), bits(expected), "{start} {k}");
            }
        }
    }

    #[test]
    fn gtg_points_at_goal_in_robot_frame() {
        let robot = Pose2::new(1.0, 1.0, core::f32::consts::FRAC_PI_2);
        let u = go_to_goal(&robot, Vec2::new(1.0, 3.0));
        assert!((u - Vec2::new(2.0, 0.0)).norm() < 1e-5);
    }

    #[test]
    fn ao_is_zero_in_free_space_and_points_away_from_an_obstacle() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let free = Scan::new(&sensors, &SensorFrame::empty());
        assert_eq!(avoid_obstacles(&sensors, &free), Vec2::zeros());
        let mut frame = SensorFrame::empty();
        frame.ranges[3] = 0.4; // front-left
        frame.ranges[4] = 0.4;
        let u = avoid_obstacles(&sensors, &Scan::new(&sensors, &frame));
        assert!((u.norm() - 1.0).abs() < 1e-5);
        assert!(u.x < 0.0 && u.y < 0.0, "away from a front-left obstacle: {u:?}");
    }

    #[test]
    fn blended_weighs_gtg_by_alpha() {
        let u = blended(Vec2::new(10.0, 0.0), Vec2::new(0.0, 1.0), 0.5);
        assert!((u - Vec2::new(1.0, 1.0).normalize()).norm() < 1e-5);
        assert_eq!(blended(Vec2::zeros(), Vec2::zeros(), 0.3), Vec2::zeros());
    }

    #[test]
    fn follow_wall_parallel_at_distance() {
        // Wall on the left along y = 0.45.
        let u = follow_wall(Vec2::new(-0.1, 0.45), Vec2::new(0.1, 0.45), Side::Left, 0.45);
        assert!(u.y.abs() < 1e-5 && u.x > 0.0, "{u:?}");
        // Points given in the other order: same direction of travel.
        let v = follow_wall(Vec2::new(0.1, 0.45), Vec2::new(-0.1, 0.45), Side::Left, 0.45);
        assert!((u - v).norm() < 1e-5);
    }

    #[test]
    fn follow_wall_closer_points_away_farther_points_towards() {
        let near = follow_wall(Vec2::new(-0.1, 0.3), Vec2::new(0.1, 0.3), Side::Left, 0.45);
        assert!(near.y < 0.0 && near.x > 0.0, "{near:?}");
        let far = follow_wall(Vec2::new(-0.1, 0.6), Vec2::new(0.1, 0.6), Side::Left, 0.45);
        assert!(far.y > 0.0 && far.x > 0.0, "{far:?}");
        // Right side: a wall along y = -0.3 is too close, so move left.
        let right = follow_wall(Vec2::new(0.1, -0.3), Vec2::new(-0.1, -0.3), Side::Right, 0.45);
        assert!(right.y > 0.0 && right.x > 0.0, "{right:?}");
    }

    #[test]
    fn sliding_picks_the_direction_between() {
        let g = Vec2::new(1.0, 0.0);
        let a = Vec2::new(-1.0, 1.0);
        let (s1, s2) = sliding(g, a, Vec2::new(0.0, 1.0)).expect("not singular");
        assert!(s1 > 0.0 && s2 > 0.0);
        let (s1, s2) = sliding(g, a, Vec2::new(0.0, -1.0)).expect("not singular");
        assert!(s1 < 0.0 || s2 < 0.0);
        assert!(sliding(g, Vec2::new(-1.0, 1.0e-4), Vec2::new(0.0, 1.0)).is_none());
    }

    #[test]
    fn wall_points_take_the_nearest_two() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let mut frame = SensorFrame::empty();
        frame.ranges[0] = 0.3;
        frame.ranges[1] = 0.25;
        frame.ranges[2] = 1.2;
        let (a, b) =
            wall_points(&sensors, &Scan::new(&sensors, &frame), Side::Left).expect("left sensors");
        assert!((a - Vec2::new(0.10, 0.43)).norm() < 1e-5, "{a:?}");
        assert!((b - Vec2::new(-0.10, 0.48)).norm() < 1e-5, "{b:?}");
    }
}
