//! The act phase: the active behavior's vector through the motion guard and the tracker
//! (eqs. 16-18), giving the wheel command.

use super::*;

/// In double-unsafe, the robot crawls away only once it faces within this of away, rad.
const DOUBLE_UNSAFE_ALIGNED: f32 = 0.3;

/// In the unsafe mode the robot turns in place until it faces its way within this, rad: a
/// turn while creeping on swings the front corners through space the beams have not seen.
const UNSAFE_ALIGNED: f32 = 0.5;

impl Navigator {
    /// Act: the active behavior's vector through the motion guard and the tracker.
    pub(super) fn act(
        &mut self,
        estimate: &Estimate,
        around: &Surroundings,
        decision: &Decision,
        dt: f32,
    ) -> TrackerOutput {
        let c = &self.config;
        let pose = &estimate.pose;
        let goal_dir = normalize_or_zero(decision.gtg);
        let cruise = c.cruise_speed;
        let away = || {
            if around.avoid != Vec2::zeros() { around.avoid } else { goal_dir }
        };
        let plan = match *self.supervisor.mode() {
            Mode::GoToGoal => towards(decision.gtg, cruise),
            // Eq. 7, with the avoid vector kept to its part across the gap: it may steer the
            // robot off an obstacle beside the way, but never turn it back from the gap.
            Mode::Blended => {
                let gap = decision.gap.unwrap_or(goal_dir);
                let across = around.avoid - gap * around.avoid.dot(&gap);
                towards(gap * c.alpha + across * (1.0 - c.alpha), cruise)
            }
            Mode::AvoidObstacles => towards(away(), cruise),
            Mode::FollowWall(wall) => {
                let boundary = match decision.boundary {
                    Some((side, boundary)) if side == wall.side => boundary,
                    _ => around.boundary(wall.side, &c.footprint),
                };
                towards(follow(around, c, wall.side, boundary), cruise)
            }
            Mode::Unsafe(wall) => self.creep(wall.is_none(), pose, decision, away()),
            // Far too close: turn in place to face away, and only then crawl away.
            Mode::DoubleUnsafe(_) => {
                let facing_away = self.last_heading_error.abs() < DOUBLE_UNSAFE_ALIGNED;
                let plan = towards(away(), if facing_away { c.unsafe_speed } else { 0.0 });
                slide(&Plan { speed: c.unsafe_speed, ..plan }, &decision.limits).unwrap_or(plan)
            }
            Mode::Escape(escape) => self.escape_plan(&escape, pose),
            Mode::AtGoal | Mode::Blocked(_) => {
                return self.tracker.stop(&self.config, pose.heading, dt);
            }
        };
        let speed = if decision.final_goal {
            plan.speed.min(c.approach_gain * decision.dist)
        } else {
            plan.speed
        };
        self.tracker.track_bearing(
            &self.config,
            pose.heading,
            plan.bearing,
            speed,
            plan.reverse,
            &decision.limits,
            estimate.measured,
            dt,
        )
    }

    /// The unsafe mode's plan. Heading for the goal (`to_goal`: no wall followed), creep along
    /// the look-ahead's way — it keeps clear of what is near — rather than straight `away`
    /// from the nearest thing, which turns the robot off its way and back, over and over.
    fn creep(&self, to_goal: bool, pose: &Pose2, decision: &Decision, away: Vec2) -> Plan {
        let c = &self.config;
        let along_way = decision.gap.filter(|gap| {
            to_goal
                && heading_of(*gap).is_some_and(|b| {
                    let turn = angle_between(pose.heading, b);
                    turn.abs() < SLIDE_BEARING || decision.limits.turn_allowed(turn)
                })
        });
        let aligned = self.last_heading_error.abs() < UNSAFE_ALIGNED;
        let speed = if aligned { c.unsafe_speed } else { 0.0 };
        let plan = towards(along_way.unwrap_or(away), speed);
        slide(&Plan { speed: c.unsafe_speed, ..plan }, &decision.limits).unwrap_or(plan)
    }

    /// An escape's plan: turn in place to its heading, drive along it, or back off along the
    /// way the robot came (only where it came from straight behind).
    fn escape_plan(&self, escape: &EscapeState, pose: &Pose2) -> Plan {
        let c = &self.config;
        let bearing = Some(angle_between(pose.heading, escape.heading));
        match escape.stage {
            EscapeStage::Turn => Plan { bearing, speed: 0.0, reverse: false },
            EscapeStage::Drive => {
                Plan { bearing, speed: ESCAPE_SPEED * c.unsafe_speed, reverse: false }
            }
            EscapeStage::Back => Plan {
                bearing: Some(core::f32::consts::PI),
                speed: if self.came_from_behind(pose) { BACK_SPEED } else { 0.0 },
                reverse: true,
            },
        }
    }
}

/// A plan to head along `direction` (robot frame) at up to `speed`, forwards.
fn towards(direction: Vec2, speed: f32) -> Plan {
    Plan { bearing: heading_of(direction), speed, reverse: false }
}
