//! The escape manoeuvre run when the robot makes no net progress: turn to the most open
//! direction it can turn to, drive out, back off a little first when boxed in.

use super::guard::{STOP_GAP, TURN_LOOKAHEAD, TURN_MARGIN};
use super::*;

/// A turn counts as possible only this much short of where the guard would stop it, rad: the
/// guard looks [`TURN_LOOKAHEAD`] and one more check step ahead, and an escape turn ends
/// [`ESCAPE_ALIGNED`] short.
pub(super) const TURN_SLACK: f32 = TURN_LOOKAHEAD + TURN_STEP - ESCAPE_ALIGNED;

/// Backing off in an escape: the speed, m/s, and the most it backs before turning, m.
pub(super) const BACK_SPEED: f32 = 0.06;
pub(super) const BACK_DISTANCE: f32 = 0.2;

/// Backing off goes only where the robot has been: a point of its path at least this far
/// straight behind it, m, and at most [`BACK_LANE`] off its axis, m.
const BACK_KNOWN: f32 = 0.15;
const BACK_LANE: f32 = 0.06;

/// An escape stage that has not finished within this is over, s.
pub(super) const ESCAPE_STAGE_TIME: f32 = 5.0;

/// An escape's turn is done within this of the heading it wants, rad.
pub(super) const ESCAPE_ALIGNED: f32 = 0.2;

/// Directions the escape compares, evenly round the robot.
pub(super) const ESCAPE_DIRECTIONS: usize = 12;

/// An escape drives at this many times the unsafe speed.
pub(super) const ESCAPE_SPEED: f32 = 2.0;

/// Room beyond the unsafe range ahead a direction needs to be worth an escape when none is
/// open for the whole escape distance, m (the escape's drive stops at the unsafe range).
pub(super) const ESCAPE_ROOM: f32 = 0.1;

impl Navigator {
    /// Whether the way the robot came lies straight behind it (there are no rear sensors):
    /// a point of its trail [`BACK_KNOWN`] or more behind, within [`BACK_LANE`] of its axis.
    pub(super) fn came_from_behind(&self, pose: &Pose2) -> bool {
        let back = -unit(pose.heading);
        self.trail.iter().any(|p| {
            let d = p - pose.position();
            d.dot(&back) >= BACK_KNOWN && cross(back, d).abs() <= BACK_LANE
        })
    }

    /// Moves an escape on by one tick; returns its next state and whether it is done.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn advance_escape(
        &self,
        mut escape: EscapeState,
        pose: &Pose2,
        around: &Surroundings,
        limits: &MotionLimits,
        goal_dir: Vec2,
        moved: f32,
        dt: f32,
    ) -> (EscapeState, bool) {
        let c = &self.config;
        escape.elapsed += dt;
        escape.travelled += moved;
        let timed_out = escape.elapsed > ESCAPE_STAGE_TIME;
        match escape.stage {
            EscapeStage::Turn => {
                if angle_between(pose.heading, escape.heading).abs() < ESCAPE_ALIGNED {
                    escape.stage = EscapeStage::Drive;
                    escape.elapsed = 0.0;
                    escape.travelled = 0.0;
                } else if !limits.turn_left && !limits.turn_right {
                    // Pinned: no turn either way clears the body. Back off first.
                    escape.stage = EscapeStage::Back;
                    escape.elapsed = 0.0;
                    escape.travelled = 0.0;
                } else if !TurnReach::of(around, c)
                    .reaches(angle_between(pose.heading, escape.heading))
                {
                    // What the turn swept into view stops it short: choose again from here.
                    let next = plan_escape(around, limits, c, pose, goal_dir);
                    let elapsed = escape.elapsed;
                    return (EscapeState { wall: escape.wall, elapsed, ..next }, timed_out);
                }
                (escape, timed_out)
            }
            EscapeStage::Drive => {
                // The way is blocked once something is within the unsafe range ahead, or the
                // arc guard will not let the robot drive on at the escape's speed.
                let speed = ESCAPE_SPEED * c.unsafe_speed;
                let guarded = limits.admit(&c.footprint, speed, 0.0).0 < speed;
                let blocked = around.nearest.front < c.unsafe_range.front || guarded;
                (escape, timed_out || blocked || escape.travelled >= c.escape_distance)
            }
            EscapeStage::Back => {
                // With no known way behind, the stage is over at once: standing in it would
                // only wait out its time.
                let backed = escape.travelled >= BACK_DISTANCE
                    || around.nearest_behind < STOP_GAP
                    || !self.came_from_behind(pose);
                if !(backed || timed_out) {
                    return (escape, false);
                }
                let next = plan_escape(around, limits, c, pose, goal_dir);
                let done = next.stage == EscapeStage::Back;
                (EscapeState { wall: escape.wall, ..next }, done)
            }
        }
    }
}

/// The escape: face the most open of a ring of directions (the nearer the goal's the better)
/// and drive that way; with nowhere open, or no turn possible, back off a little first.
pub(super) fn plan_escape(
    around: &Surroundings,
    limits: &MotionLimits,
    c: &Config,
    pose: &Pose2,
    goal_dir: Vec2,
) -> EscapeState {
    let lane = c.footprint.half_width + PATH_MARGIN;
    let needed = c.footprint.front + c.escape_distance;
    let pinned = !limits.turn_left && !limits.turn_right;
    // How far the body can turn each way: a direction it cannot turn to face is no way out,
    // however open (else it rocks between the two obstacles that stop the turn).
    let reach = TurnReach::of(around, c);
    let room = c.footprint.front + c.unsafe_range.front + ESCAPE_ROOM;
    // The best direction open for the whole escape distance, or failing that the most open
    // one with some room at all.
    let mut best: Option<(f32, f32)> = None;
    let mut roomiest: Option<(f32, f32)> = None;
    for k in 0..ESCAPE_DIRECTIONS {
        let angle = wrap_angle(k as f32 * TAU / ESCAPE_DIRECTIONS as f32);
        // Straight ahead needs no turn, however little room there is to turn.
        if k > 0 && !reach.reaches(angle) {
            continue;
        }
        let direction = unit(angle);
        let free = around.free_along(direction, lane);
        if free < needed {
            if free > room && roomiest.is_none_or(|(f, _)| free > f) {
                roomiest = Some((free, angle));
            }
            continue;
        }
        let score = free.min(2.0) + 0.5 * direction.dot(&goal_dir);
        if best.is_none_or(|(s, _)| score > s) {
            best = Some((score, angle));
        }
    }
    let best = best.or(roomiest);
    let (stage, heading) = match best {
        // Pinned, the robot can still drive straight on if that is the way.
        Some((_, angle)) if !pinned || angle == 0.0 => {
            (EscapeStage::Turn, wrap_angle(pose.heading + angle))
        }
        _ => (EscapeStage::Back, pose.heading),
    };
    EscapeState { stage, heading, travelled: 0.0, elapsed: 0.0, wall: None }
}

/// How far the body can turn in place each way, rad, short of where the turn guard would stop
/// it.
pub(super) struct TurnReach {
    pub(super) left: f32,
    pub(super) right: f32,
}

impl TurnReach {
    pub(super) fn of(around: &Surroundings, c: &Config) -> Self {
        Self {
            left: around.turn_room(&c.footprint, 1.0, TURN_MARGIN) - TURN_SLACK,
            right: around.turn_room(&c.footprint, -1.0, TURN_MARGIN) - TURN_SLACK,
        }
    }

    /// Whether the robot can turn to face `angle` (robot frame, rad) the way the tracker
    /// turns: the shorter way round, or either way for a direction nearly behind, where the
    /// tracker commits to one way and takes the other if that one is blocked.
    pub(super) fn reaches(&self, angle: f32) -> bool {
        let angle = wrap_angle(angle);
        let (left, right) = if angle >= 0.0 { (angle, TAU - angle) } else { (TAU + angle, -angle) };
        if angle.abs() > COMMIT_ABOVE {
            left <= self.left || right <= self.right
        } else if angle >= 0.0 {
            left <= self.left
        } else {
            right <= self.right
        }
    }
}
