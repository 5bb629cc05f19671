//! Routes between places: a venue's routes all start at home, so they form a tree, and a trip
//! from one place to another goes back along the robot's branch to where it meets the
//! destination's, then out along that.
//!
//! Where the robot is on the tree is its *trail*: the waypoints from home up to the last one it
//! passed going out (empty at home). The robot is somewhere beyond the trail's last point.

use crate::venue::{Point, same_point};

/// A planned trip: its points in order, the last the destination, and the trail the robot is on
/// once it has reached each.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The navigator's route, m.
    pub points: Vec<Point>,
    /// `trails[k]`: the trail once `points[k]` is reached.
    pub trails: Vec<Vec<Point>>,
}

/// The route from a robot on `trail` to a place reached from home through `waypoints`.
///
/// Back along the trail to the last waypoint it shares with the destination's route (that
/// junction included, when the robot was beyond it on another branch), then out along the rest
/// of the destination's waypoints, then the destination.
pub fn plan(trail: &[Point], waypoints: &[Point], destination: Point) -> Plan {
    let shared = trail.iter().zip(waypoints).take_while(|(a, b)| same_point(**a, **b)).count();
    let mut plan = Plan { points: Vec::new(), trails: Vec::new() };
    // Reaching trail[j] going back leaves the robot beyond trail[j - 1].
    for j in (shared..trail.len()).rev() {
        plan.points.push(trail[j]);
        plan.trails.push(trail[..j].to_vec());
    }
    let went_back = shared < trail.len();
    let first_out = if went_back && shared > 0 { shared - 1 } else { shared };
    for (j, point) in waypoints.iter().enumerate().skip(first_out) {
        plan.points.push(*point);
        plan.trails.push(waypoints[..=j].to_vec());
    }
    plan.points.push(destination);
    plan.trails.push(waypoints.to_vec());
    plan
}

/// The length of a polyline from `from` through `points`, m.
pub fn length(from: Point, points: &[Point]) -> f32 {
    let mut last = from;
    let mut total = 0.0;
    for p in points {
        total += distance(last, *p);
        last = *p;
    }
    total
}

/// The distance between two points, m.
pub fn distance(a: Point, b: Point) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: Point = [1.0, 0.0];
    const B: Point = [2.0, 0.0];
    const C: Point = [3.0, 0.0];
    const D: Point = [2.0, 1.0];

    #[test]
    fn from_home_the_route_is_the_destinations() {
        let p = plan(&[], &[A, B], C);
        assert_eq!(p.points, [A, B, C]);
        assert_eq!(p.trails, [vec![A], vec![A, B], vec![A, B]]);
    }

    #[test]
    fn home_is_the_trail_reversed() {
        let home = [0.0, 0.0];
        let p = plan(&[A, B], &[], home);
        assert_eq!(p.points, [B, A, home]);
        assert_eq!(p.trails, [vec![A], vec![], vec![]]);
    }

    #[test]
    fn another_branch_goes_back_through_the_junction() {
        // The robot is beyond B (on A, B, C's branch); the destination is through A then D.
        let goal = [2.0, 2.0];
        let p = plan(&[A, B, C], &[A, D], goal);
        assert_eq!(p.points, [C, B, A, D, goal]);
        assert_eq!(p.trails.last(), Some(&vec![A, D]));
        assert_eq!(p.trails[2], vec![A], "out again from the junction");
    }

    #[test]
    fn further_along_the_same_branch_goes_straight_on() {
        let p = plan(&[A], &[A, B], C);
        assert_eq!(p.points, [B, C]);
        // Two places behind the same waypoint: straight from one to the other.
        let p = plan(&[A, B], &[A, B], D);
        assert_eq!(p.points, [D]);
    }

    #[test]
    fn lengths_add_up() {
        assert_eq!(length([0.0, 0.0], &[A, B, D]), 3.0);
        assert_eq!(length(A, &[]), 0.0);
    }
}
