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
    /// The paper's robot: 0.40 m long and 0.36 m wide, centred on the axle (docs/design.md,
    /// "Default parameters").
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

    /// Whether a turn in place of up to `angle` rad in the direction of `sign` (+1
    /// counter-clockwise) would bring the body within `margin` m of `p`, nearer than it is now.
    ///
    /// The turn is checked in steps of [`TURN_STEP`]: as the body turns, `p` turns the other
    /// way about the axle centre in the robot frame. A turn that only takes a face away from a
    /// point already near is allowed: that is the way out.
    pub fn turn_hits(&self, p: Vec2, sign: f32, margin: f32, angle: f32) -> bool {
        // A NaN or huge angle saturates the cast; the cap keeps the `+ 1` from overflowing.
        let steps = ((angle.max(0.0) / TURN_STEP) as usize).min(63) + 1;
        self.first_turn_hit(p, sign, margin, steps).is_some()
    }

    /// How far the body may turn in place towards `sign` (+1 counter-clockwise) before it comes
    /// within `margin` m of `p`, nearer than it is now, rad; [`FREE_TURN`] if the whole turn
    /// clears it.
    pub fn turn_room(&self, p: Vec2, sign: f32, margin: f32) -> f32 {
        self.first_turn_hit(p, sign, margin, TURN_STEPS).map_or(FREE_TURN, |k| k as f32 * TURN_STEP)
    }

    /// Whether driving at `v` m/s and `omega` rad/s for `horizon` s would bring the body within
    /// `margin` m of `p`, nearer than it is now; checked at [`ARC_STEPS`] instants along the
    /// arc (as the body moves, `p` moves the other way in the robot frame).
    pub fn arc_hits(&self, p: Vec2, v: f32, omega: f32, horizon: f32, margin: f32) -> bool {
        let now = self.clearance(p);
        // NaN compares false: an unknown point or velocity blocks nothing.
        let known = now.is_finite() && (v * omega * horizon).is_finite();
        if !known {
            return false;
        }
        (1..=ARC_STEPS).any(|k| {
            let t = horizon * k as f32 / ARC_STEPS as f32;
            let turned = omega * t;
            let (sin, cos) = math::sin_cos(turned);
            // Where the unicycle is after `t`, in the frame it started in.
            let moved = if turned.abs() < 1e-3 {
                Vec2::new(v * t, v * t * turned / 2.0)
            } else {
                Vec2::new(v / omega * sin, v / omega * (1.0 - cos))
            };
            let d = p - moved;
            let q = Vec2::new(cos * d.x + sin * d.y, cos * d.y - sin * d.x);
            let clearance = self.clearance(q);
            clearance < margin && clearance < now
        })
    }

    /// The first of `steps` turn steps towards `sign` after which the body is within `margin`
    /// of `p` and nearer than it is now (0 for the first step), if any.
    fn first_turn_hit(&self, p: Vec2, sign: f32, margin: f32, steps: usize) -> Option<usize> {
        let reach = self.swept_radius() + margin;
        // NaN compares false: an unknown point blocks nothing.
        let within = p.norm_squared() <= reach * reach;
        if !within {
            return None;
        }
        let now = self.clearance(p);
        let (sin, cos) = math::sin_cos(-sign * TURN_STEP);
        let mut q = p;
        (0..steps).find(|_| {
            q = Vec2::new(cos * q.x - sin * q.y, sin * q.x + cos * q.y);
            let clearance = self.clearance(q);
            clearance < margin && clearance < now
        })
    }
}

/// The step a turn in place is checked in, rad (about 3°: a corner moves under 1.5 cm a step).
pub const TURN_STEP: f32 = 0.05;

/// Instants an arc is checked at.
pub const ARC_STEPS: usize = 4;

/// Steps in a whole turn, rounded up.
const TURN_STEPS: usize = 126;

/// What [`Footprint::turn_room`] reports for a turn that clears a point all the way round,
/// rad: a whole turn.
pub const FREE_TURN: f32 = TURN_STEPS as f32 * TURN_STEP;

const _: () = assert!(FREE_TURN >= core::f32::consts::TAU);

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
    fn an_arc_that_swings_a_corner_into_a_post_hits_it() {
        // A post 7 cm beside the left face, near its front: driving straight past it clears
        // it, curving left swings the front-left corner into it, curving right takes it away.
        let post = Vec2::new(0.15, 0.25);
        assert!(!F.arc_hits(post, 0.2, 0.0, 0.4, 0.03));
        assert!(F.arc_hits(post, 0.2, 1.2, 0.4, 0.03));
        assert!(!F.arc_hits(post, 0.2, -1.2, 0.4, 0.03));
        // Straight at a post ahead hits it; standing still, or unknown values, do not.
        let ahead = Vec2::new(0.30, 0.0);
        assert!(F.arc_hits(ahead, 0.3, 0.0, 0.4, 0.03));
        assert!(!F.arc_hits(ahead, 0.0, 0.0, 0.4, 0.03));
        assert!(!F.arc_hits(ahead, f32::NAN, 0.0, 0.4, 0.03));
        assert!(!F.arc_hits(Vec2::new(f32::INFINITY, 0.0), 0.3, 0.0, 0.4, 0.03));
    }

    #[test]
    fn the_turn_room_ends_where_a_turn_would_hit() {
        // A point 7 cm beside the left face: a turn either way brings a corner to it after
        // about half a radian; the turn check agrees on either side of that angle.
        let p = Vec2::new(0.0, 0.25);
        for sign in [1.0, -1.0] {
            let room = F.turn_room(p, sign, 0.04);
            assert!((0.35..0.55).contains(&room), "{room}");
            assert!(!F.turn_hits(p, sign, 0.04, room - 2.0 * TURN_STEP));
            assert!(F.turn_hits(p, sign, 0.04, room + TURN_STEP));
        }
        // Out of reach of any corner, or not a number: the whole turn is free.
        assert_eq!(F.turn_room(Vec2::new(0.5, 0.0), 1.0, 0.04), FREE_TURN);
        // An infinite or NaN turn is checked as far as a turn is ever checked (no overflow).
        assert!(F.turn_hits(p, 1.0, 0.04, f32::INFINITY));
        assert!(!F.turn_hits(p, 1.0, 0.04, f32::NAN));
        assert_eq!(F.turn_room(Vec2::new(f32::NAN, 0.0), 1.0, 0.04), FREE_TURN);
    }

    #[test]
    fn turning_sweeps_the_corners() {
        // Just off the front-left corner's path: a left turn swings the front into it, a right
        // turn takes the front away.
        let front_left = Vec2::new(0.17, 0.20);
        assert!(F.turn_hits(front_left, 1.0, 0.03, 0.3));
        assert!(!F.turn_hits(front_left, -1.0, 0.03, 0.3));
        // Behind the rear-left corner: a right turn swings the rear into it.
        let rear_left = Vec2::new(-0.17, 0.20);
        assert!(F.turn_hits(rear_left, -1.0, 0.03, 0.3));
        assert!(!F.turn_hits(rear_left, 1.0, 0.03, 0.3));
        // Out of reach of any corner, however far it turns.
        assert!(!F.turn_hits(Vec2::new(0.0, 0.4), 1.0, 0.02, 3.0));
        assert!(!F.turn_hits(Vec2::new(0.35, 0.0), -1.0, 0.02, 3.0));
        // Beside the middle of a side: a corner meets it only after a larger turn.
        let beside = Vec2::new(0.0, 0.25);
        assert!(!F.turn_hits(beside, 1.0, 0.02, 0.2));
        assert!(F.turn_hits(beside, 1.0, 0.02, 1.2));
        assert!(!F.turn_hits(Vec2::new(f32::NAN, 0.0), 1.0, 0.02, 1.0));
    }
}
