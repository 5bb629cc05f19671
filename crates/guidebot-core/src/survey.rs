//! One pass over a tick's scan gathering everything the events and behaviors need, so the
//! control loop walks the sensors once rather than once per question.

use crate::behaviors::{NearestTwo, avoid_term};
use crate::geometry::{Side, Vec2, cross, normalize_or_zero};
use crate::sensors::{GroupRanges, Scan, SensorGeometry, SensorGroup};

/// What one tick's scan says, in the robot frame.
#[derive(Debug, Clone, Copy)]
pub struct Survey {
    /// The nearest valid reading of each sensor group, m (infinite where none reads).
    pub nearest: GroupRanges,
    /// The avoid-obstacles sum of eq. 6, not yet normalized.
    pub avoid_sum: Vec2,
    /// The nearest point any sensor sees.
    pub nearest_point: Option<Vec2>,
    /// Squared distance of the nearest point seen by each side's wall-following sensors
    /// (left, right).
    pub side_seen: [Option<f32>; 2],
    /// The two nearest wall points of each side (seen, or a silent sensor's max-range point).
    walls: [NearestTwo; 2],
    /// Distance along the lane to the nearest seen point inside it, m (infinite if none).
    pub lane_nearest: f32,
}

const fn slot(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

impl Survey {
    /// Surveys the scan; the lane runs from the robot centre along `lane` (any length) and is
    /// `2 · half_width` wide.
    pub fn new(sensors: &SensorGeometry, scan: &Scan, lane: Vec2, half_width: f32) -> Self {
        let along = normalize_or_zero(lane);
        let mut s = Survey {
            nearest: GroupRanges {
                front: f32::INFINITY,
                corner: f32::INFINITY,
                side: f32::INFINITY,
            },
            avoid_sum: Vec2::zeros(),
            nearest_point: None,
            side_seen: [None; 2],
            walls: [NearestTwo::default(); 2],
            lane_nearest: f32::INFINITY,
        };
        let mut nearest_point_d = f32::INFINITY;
        for (ray, reading) in sensors.rays().iter().zip(scan.readings()) {
            let point = ray.point_at(reading.unwrap_or(ray.max_range));
            let wall_side = match ray.side {
                Some(side) if ray.follows_walls(side) => Some(slot(side)),
                _ => None,
            };
            if let Some(i) = wall_side {
                s.walls[i].offer(point);
            }
            let Some(range) = *reading else { continue };
            let group = match ray.group {
                SensorGroup::Front => &mut s.nearest.front,
                SensorGroup::Corner => &mut s.nearest.corner,
                SensorGroup::Side => &mut s.nearest.side,
            };
            if range < *group {
                *group = range;
            }
            s.avoid_sum += avoid_term(ray, *reading);
            let d = point.norm_squared();
            if d < nearest_point_d {
                nearest_point_d = d;
                s.nearest_point = Some(point);
            }
            if let Some(i) = wall_side
                && s.side_seen[i].is_none_or(|seen| d < seen)
            {
                s.side_seen[i] = Some(d);
            }
            let ahead = point.dot(&along);
            if ahead > 0.0 && ahead < s.lane_nearest && cross(along, point).abs() < half_width {
                s.lane_nearest = ahead;
            }
        }
        s
    }

    /// The avoid-obstacles vector (eq. 6): unit or zero.
    pub fn avoid(&self) -> Vec2 {
        normalize_or_zero(self.avoid_sum)
    }

    /// The two wall points of `side`, as [`wall_points`](crate::behaviors::wall_points).
    pub fn wall_points(&self, side: Side) -> Option<(Vec2, Vec2)> {
        self.walls[slot(side)].pair()
    }

    /// Squared distance of the nearest point seen on `side` by the wall-following sensors.
    pub fn seen_on(&self, side: Side) -> Option<f32> {
        self.side_seen[slot(side)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviors::{avoid_obstacles, wall_points};
    use crate::sensors::{SensorFrame, SensorLayout};

    #[test]
    fn agrees_with_the_separate_passes() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let mut frame = SensorFrame::empty();
        for (i, r) in [(0, 0.3), (1, 0.25), (3, 0.9), (6, 0.5), (9, 0.7), (10, 0.2), (13, 1.0)] {
            frame.ranges[i] = r;
        }
        let scan = Scan::new(&sensors, &frame);
        let survey = Survey::new(&sensors, &scan, Vec2::new(1.0, 0.0), 0.28);
        assert_eq!(survey.nearest, scan.nearest_by_group(&sensors));
        assert!((survey.avoid() - avoid_obstacles(&sensors, &scan)).norm() < 1e-6);
        for side in [Side::Left, Side::Right] {
            assert_eq!(survey.wall_points(side), wall_points(&sensors, &scan, side));
        }
        // The front sensor at -5° sees a point 0.7 m ahead, inside the lane.
        assert!((survey.lane_nearest - (0.2 + 0.5 * 5f32.to_radians().cos())).abs() < 1e-4);
        assert!(survey.seen_on(Side::Left).is_some() && survey.seen_on(Side::Right).is_some());
    }
}
