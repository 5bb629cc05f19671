//! The robot's outline as the navigator knows it: a rectangle about the axle centre, from which
//! every clearance the safety events and the motion guard compare with is measured.

use crate::geometry::Vec2;
use crate::math;
use crate::sensors::SensorGroup;

/// A rectangular footprint in the robot frame (x forward, y left, origin at the axle centre).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Footprint {
    /// Distance from the axle centre to the front face, m.
    pub front: f32,
    /// Distance from the axle centre to the rear face, m.
    pub rear: f32,
    /// Half the width, m.
    pub half_width: f32,
}

/// Where a point lies around the footprint, which sets the thresholds it is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zone {
    /// In the path swept by driving straight ahead.
    Ahead,
    /// Ahead of the front face, outside the straight path.
    Corner,
    /// Beside the body.
    Beside,
    /// Behind the rear face.
    Behind,
}

impl Zone {
    /// The sensor group whose thresholds apply to a point in this zone (behind, the side's:
    /// the robot never drives backwards faster than a crawl).
    pub const fn group(self) -> SensorGroup {
        match self {
            Zone::Ahead => SensorGroup::Front,
            Zone::Corner => SensorGroup::Corner,
            Zone::Beside | Zone::Behind => SensorGroup::Side,
        }
    }
}

/// How far the straight path ahead reaches beyond each side of the body, m: points this close
/// to the path count as in it.
pub const PATH_MARGIN: f32 = 0.03;

impl Footprint {
    /// The paper's robot: 0.40 m long and 0.36 m wide, centred on the axle (DESIGN.md).
    pub const PAPER_ROBOT: Footprint = Footprint { front: 0.20, rear: 0.20, half_width: 0.18 };

    /// Whether every extent is finite and positive.
    pub fn is_valid(&self) -> bool {
        [self.front, self.rear, self.half_width].iter().all(|x| x.is_finite() && *x > 0.0)
    }

    /// Distance from the axle centre to the farthest corner, m: the radius a turn in place
    /// sweeps.
    pub fn swept_radius(&self) -> f32 {
        math::hypot(self.front.max(self.rear), self.half_width)
    }

    /// The zone of a point and its clearance from the footprint, m (zero inside it).
    pub fn locate(&self, p: Vec2) -> (Zone, f32) {
        let lateral = p.y.abs() - self.half_width;
        if p.x > self.front {
            let ahead = p.x - self.front;
            if lateral <= PATH_MARGIN {
                (Zone::Ahead, ahead)
            } else {
                (Zone::Corner, math::hypot(ahead, lateral))
            }
        } else if p.x >= -self.rear {
            (Zone::Beside, lateral.max(0.0))
        } else {
            let behind = -self.rear - p.x;
            (Zone::Behind, math::hypot(behind, lateral.max(0.0)))
        }
    }

    /// The clearance of a point from the footprint, m (zero inside it).
    pub fn clearance(&self, p: Vec2) -> f32 {
        self.locate(p).1
    }

    /// Whether a turn in place in the direction of `sign` (+1 counter-clockwise) could sweep a
    /// corner of the body into `p`, with `margin` m to spare.
    ///
    /// A point within the swept radius and outside the body is met by the front corner on its
    /// side when the front swings towards it, and by the rear corner when the rear does: turning
    /// left swings the front left and the rear right.
    pub fn turn_hits(&self, p: Vec2, sign: f32, margin: f32) -> bool {
        let reach = self.swept_radius() + margin;
        if p.norm_squared() > reach * reach {
            return false;
        }
        // Near the axle line both corners on that side pass the point, whichever way it turns.
        let swings_into = p.x * p.y * sign > -(self.half_width * 0.25) * p.y.abs();
        swings_into || p.y.abs() < self.half_width + margin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: Footprint = Footprint::PAPER_ROBOT;

    #[test]
    fn zones_and_clearances() {
        assert_eq!(F.locate(Vec2::new(0.5, 0.0)), (Zone::Ahead, 0.3));
        let (zone, c) = F.locate(Vec2::new(0.5, 0.5));
        assert_eq!(zone, Zone::Corner);
        assert!((c - math::hypot(0.3, 0.32)).abs() < 1e-6);
        assert_eq!(F.locate(Vec2::new(0.0, -0.3)).0, Zone::Beside);
        assert!((F.clearance(Vec2::new(0.0, -0.3)) - 0.12).abs() < 1e-6);
        assert_eq!(F.locate(Vec2::new(-0.5, 0.0)), (Zone::Behind, 0.3));
        assert_eq!(F.clearance(Vec2::new(0.1, 0.1)), 0.0, "inside");
    }

    #[test]
    fn turning_sweeps_the_corners() {
        // Beside the front-left corner: a left turn swings the front into it.
        let front_left = Vec2::new(0.15, 0.23);
        assert!(F.turn_hits(front_left, 1.0, 0.02));
        // Beside the rear-left corner: a right turn swings the rear into it.
        let rear_left = Vec2::new(-0.15, 0.23);
        assert!(F.turn_hits(rear_left, -1.0, 0.02));
        // Out of reach of any corner.
        assert!(!F.turn_hits(Vec2::new(0.0, 0.4), 1.0, 0.02));
        assert!(!F.turn_hits(Vec2::new(0.35, 0.0), -1.0, 0.02));
    }
}
