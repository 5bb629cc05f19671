//! One pass over a tick's scan gathering everything the events and behaviors need, so the
//! control loop walks the sensors once rather than once per question.

use crate::behaviors::avoid_term;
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
    /// Distance along the lane to the nearest seen point inside it, m (infinite if none).
    pub lane_nearest: f32,
}

const fn group_slot(group: SensorGroup) -> usize {
    match group {
        SensorGroup::Front => 0,
        SensorGroup::Corner => 1,
        SensorGroup::Side => 2,
    }
}

const fn slot(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

impl Survey {
    /// Surveys the scan; the lane runs from the robot centre along `lane` (any length) and is
    /// `2 · half_width` wide. (The wall points are not gathered here: the navigator asks for
    /// them, [`wall_points`](crate::behaviors::wall_points), only on the ticks that need them.)
    pub fn new(sensors: &SensorGeometry, scan: &Scan, lane: Vec2, half_width: f32) -> Self {
        Self::along(sensors, scan, normalize_or_zero(lane), half_width)
    }

    /// [`new`](Self::new) given the lane's direction already normalized (unit or zero).
    pub(crate) fn along(
        sensors: &SensorGeometry,
        scan: &Scan,
        along: Vec2,
        half_width: f32,
    ) -> Self {
        // Locals rather than the struct's fields, so the loop keeps them in registers.
        let mut nearest = [f32::INFINITY; 3];
        let mut avoid_sum = Vec2::zeros();
        let mut nearest_point = None;
        let mut nearest_point_d = f32::INFINITY;
        let mut side_seen = [None; 2];
        let mut lane_nearest = f32::INFINITY;
        let (rays, readings) = (sensors.rays(), scan.readings());
        let n = rays.len().min(readings.len());
        let (rays, readings, wall_slots) = (&rays[..n], &readings[..n], &sensors.wall_slots()[..n]);
        for i in 0..n {
            let (ray, reading) = (&rays[i], &readings[i]);
            let Some(range) = *reading else { continue };
            let point = ray.point_at(range);
            let d = point.norm_squared();
            let group = &mut nearest[group_slot(ray.group)];
            if range < *group {
                *group = range;
            }
            avoid_sum += avoid_term(ray, *reading);
            if d < nearest_point_d {
                nearest_point_d = d;
                nearest_point = Some(point);
            }
            // The side's slot for a wall-following ray, past both slots if not.
            if let Some(seen) = side_seen.get_mut(usize::from(wall_slots[i]))
                && seen.is_none_or(|seen| d < seen)
            {
                *seen = Some(d);
            }
            let ahead = point.dot(&along);
            if ahead > 0.0 && ahead < lane_nearest && cross(along, point).abs() < half_width {
                lane_nearest = ahead;
            }
        }
        let [front, corner, side] = nearest;
        Survey {
            nearest: GroupRanges { front, corner, side },
            avoid_sum,
            nearest_point,
            side_seen,
            lane_nearest,
        }
    }

    /// The avoid-obstacles vector (eq. 6): unit or zero.
    pub fn avoid(&self) -> Vec2 {
        normalize_or_zero(self.avoid_sum)
    }

    /// Squared distance of the nearest point seen on `side` by the wall-following sensors.
    pub fn seen_on(&self, side: Side) -> Option<f32> {
        self.side_seen[slot(side)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviors::avoid_obstacles;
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
        // The front sensor at -5° sees a point 0.7 m ahead, inside the lane.
        assert!((survey.lane_nearest - (0.2 + 0.5 * 5f32.to_radians().cos())).abs() < 1e-4);
        assert!(survey.seen_on(Side::Left).is_some() && survey.seen_on(Side::Right).is_some());
    }
}
