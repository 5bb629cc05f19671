//! Boundary following's choices: the side to follow, where a leave can lead, the follow-wall
//! vector (eqs. 8-14 with TangentBug's leave test).

use super::*;

/// When the two sides' boundaries lead about equally towards the goal (their directions'
/// dot products with it within this), the side with more room towards the goal is followed.
pub(super) const SIDE_PREFERENCE: f32 = 0.25;

/// How far round from the goal's direction the room on each side is measured, rad.
pub(super) const ROOM_ANGLE: f32 = 1.0;

/// A leave from a boundary may head this many bins either side of the goal's direction (70°).
pub(super) const LEAVE_SPAN: usize = 14;

/// A leave may not head within this of straight at the followed boundary (cos 30°): where
/// memory has nothing, that is where the boundary goes on unseen.
pub(super) const LEAVE_NOT_AT_BOUNDARY: f32 = 0.87;

/// The side to follow a boundary met on the way to the goal (robot frame `goal_dir`), with
/// that side's boundary: the one whose direction along the boundary leads nearer the goal, or,
/// when both lead about as well, the one with more room towards the goal.
pub(super) fn choose_side(
    around: &Surroundings,
    c: &Config,
    goal_dir: Vec2,
) -> Option<(Side, Boundary)> {
    let left = around.boundary(Side::Left, &c.footprint);
    let right = around.boundary(Side::Right, &c.footprint);
    let leads = |b: Option<Boundary>| b.map(|b| b.tangent.dot(&goal_dir));
    let side = match (leads(left), leads(right)) {
        (None, None) => return None,
        (Some(_), None) => Side::Left,
        (None, Some(_)) => Side::Right,
        (Some(l), Some(r)) if (l - r).abs() > SIDE_PREFERENCE => {
            if l > r {
                Side::Left
            } else {
                Side::Right
            }
        }
        (Some(_), Some(_)) => {
            // Following on the left passes the obstacle on its right: room to the right.
            let lane = c.footprint.half_width + PATH_MARGIN;
            let room = |side: Side| {
                let turn = -side.sign() * ROOM_ANGLE;
                around.free_along(rotate(goal_dir, turn / 2.0), lane).min(c.leave_horizon)
                    + around.free_along(rotate(goal_dir, turn), lane).min(c.leave_horizon)
            };
            if room(Side::Left) >= room(Side::Right) { Side::Left } else { Side::Right }
        }
    };
    let boundary = match side {
        Side::Left => left,
        Side::Right => right,
    };
    boundary.map(|b| (side, b))
}

/// How near the goal a leave from the followed boundary can get: over the directions within
/// [`LEAVE_SPAN`] of the goal's whose lane is known free for `clear_distance` (or to the
/// goal), the least distance to the goal of the point the lane reaches within
/// `leave_horizon` (0 for a lane known free all the way to the goal). `None` if no direction
/// qualifies.
///
/// A lane is known free only as far as the sensors looking along it reach: beyond, and where
/// none looks, memory holds only what was seen there lately, and what it has forgotten (the
/// far side of a U the robot has turned its back on) is not free.
pub(super) fn best_leave(
    space: &FreeSpace,
    sensors: &SensorGeometry,
    gtg: Vec2,
    dist: f32,
    free_goal: f32,
    boundary: Option<Vec2>,
    c: &Config,
) -> Option<f32> {
    let goal_bin = FreeSpace::bin_of(heading_of(gtg).unwrap_or(0.0));
    let towards_boundary = boundary.map(normalize_or_zero);
    if free_goal >= dist && dist <= sensors.sensed_range(goal_bin) {
        return Some(0.0);
    }
    let needed = c.clear_distance.min(dist);
    FreeSpace::around(goal_bin, LEAVE_SPAN, 1.0)
        .filter_map(|bin| {
            let free = space.free(bin).min(sensors.sensed_range(bin));
            let direction = unit(FreeSpace::angle_of(bin));
            let at_boundary =
                towards_boundary.is_some_and(|b| direction.dot(&b) > LEAVE_NOT_AT_BOUNDARY);
            (free >= needed && !at_boundary)
                .then(|| length(gtg - direction * free.min(c.leave_horizon)))
        })
        .reduce(f32::min)
}

/// The follow-wall vector for `side`: along the boundary at `wall_distance`, or, in a passage
/// narrower than twice that, along its middle. With nothing remembered on that side, a turn
/// towards it to find the boundary again.
pub(super) fn follow(
    around: &Surroundings,
    c: &Config,
    side: Side,
    boundary: Option<Boundary>,
) -> Vec2 {
    match boundary {
        Some(boundary) => {
            let room = around.lateral(side.opposite(), c.footprint.front);
            let middle = (boundary.distance() + room) / 2.0;
            boundary.follow(c.wall_distance.min(middle))
        }
        None => unit(side.sign() * 0.6),
    }
}

/// Which side of a line along `line` the direction `towards` points to; `None` if it points
/// along it (or nowhere, as a leg between two stops at one place) or is not a number.
pub(super) fn side_of(line: Vec2, towards: Vec2) -> Option<Side> {
    let turn = cross(line, towards);
    (turn.is_finite() && turn != 0.0).then_some(if turn > 0.0 { Side::Left } else { Side::Right })
}
