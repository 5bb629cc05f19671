//! The motion guard: how fast the robot may drive and which way it may turn without its body
//! meeting anything it remembers, and the slide along what it is pressed against.

use super::*;
use crate::footprint::Zone;

/// Margin kept between the body and anything when turning in place, m (what is remembered of
/// an obstacle is where a beam met it, not always its nearest point).
pub(super) const TURN_MARGIN: f32 = 0.04;

/// A turn in place must be clear this far ahead of where the body is, rad: as far as a turn at
/// full rate goes on while the ramp stops it (about 0.17 rad), and some.
pub(super) const TURN_LOOKAHEAD: f32 = 0.25;

/// Points this near the footprint are the ones the arc about to be driven is checked against,
/// m (or farther, if cruise speed goes farther in the arc check's horizon).
pub(super) const ARC_REACH: f32 = 0.25;

/// The motion guard stops the robot this far short of what is ahead, m...
pub(super) const STOP_GAP: f32 = 0.03;

/// ...and lets it drive at this many m/s per metre of room beyond that, 1/s.
pub(super) const APPROACH_RATE: f32 = 1.2;

/// Obstacles beside the path ahead slow the robot as if they were this much farther, m.
pub(super) const CORNER_ALLOWANCE: f32 = 0.15;

/// An away direction this far off the heading needs a turn, rad.
pub(super) const SLIDE_BEARING: f32 = 0.2;

/// Away from something more nearly behind than this, rad, the robot does not slide on: ahead
/// is where it came too close.
pub(super) const SLIDE_AWAY_MAX: f32 = 2.1;

/// Pressed against something beside it and unable to turn away (the turn would swing the body
/// into it, or into something on the other side), the robot slides on straight ahead, slowly,
/// while the way ahead is open: turning the other way round, or standing still, gets it nowhere.
pub(super) fn slide(plan: &Plan, limits: &MotionLimits) -> Option<Plan> {
    let bearing = plan.bearing?;
    let blocked = bearing.abs() > SLIDE_BEARING && !limits.turn_allowed(bearing);
    let open = limits.forward >= plan.speed;
    (blocked && open && bearing.abs() < SLIDE_AWAY_MAX)
        .then_some(Plan { bearing: Some(0.0), ..*plan })
}

/// The motion guard: how fast the robot may drive and which way it may turn without its body
/// meeting anything it remembers, or any of the `folded` points (robot frame): the near
/// obstacles the corner sensors read folded lately ([`FoldWatch::points`]), which the memory
/// does not hold.
pub(super) fn motion_limits(
    around: &Surroundings,
    folded: impl Iterator<Item = Vec2>,
    c: &Config,
) -> MotionLimits {
    let f = &c.footprint;
    let (mut front, mut corner) = (around.nearest.front, around.nearest.corner);
    let mut turn_left = !around.turn_blocked(f, 1.0, TURN_MARGIN, TURN_LOOKAHEAD);
    let mut turn_right = !around.turn_blocked(f, -1.0, TURN_MARGIN, TURN_LOOKAHEAD);
    let mut arc_points =
        around.nearest_points(f, ARC_REACH.max(c.cruise_speed * ARC_HORIZON + ARC_MARGIN));
    for p in folded {
        let (zone, clearance) = f.locate(p);
        match zone {
            Zone::Ahead => front = front.min(clearance),
            Zone::Corner => corner = corner.min(clearance),
            _ => {}
        }
        turn_left &= !f.turn_hits(p, 1.0, TURN_MARGIN, TURN_LOOKAHEAD);
        turn_right &= !f.turn_hits(p, -1.0, TURN_MARGIN, TURN_LOOKAHEAD);
        arc_points.offer(p, clearance);
    }
    let room = front.min(corner + CORNER_ALLOWANCE);
    MotionLimits {
        forward: APPROACH_RATE * (room - STOP_GAP).max(0.0),
        backward: APPROACH_RATE * (around.nearest_behind - STOP_GAP).max(0.0),
        turn_left,
        turn_right,
        arc_points,
    }
}
