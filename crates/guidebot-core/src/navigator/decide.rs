//! The decide phase: this tick's events (eqs. 13-15, with the Bug algorithms' leave and loop
//! tests, the look-ahead and the stall watchdog) and the automaton's transition.

use super::*;

/// Turning along a followed boundary that counts as having gone round it, rad (a little under
/// a full turn, for the turns a robot cuts when it meets and leaves a boundary).
const FULL_TURN: f32 = 5.8;

/// After going round a boundary once, d_followed is relaxed to the best leave seen on the way
/// round plus ε and this, m: the leave is taken at (about) that point the next time round.
const LOOP_SLACK: f32 = 0.05;

/// Following a boundary the first way round that leads this much farther from the goal than
/// where it was met turns back to try the other way, m.
const DETOUR: f32 = 3.0;

/// A boundary met again within this of where it was left is followed on, on the same side,
/// with what was learnt of it, m: a leave that turned out wrong does not start over.
const RESUME_DISTANCE: f32 = 1.0;

/// The followed boundary counts as seen while its nearest point is within this, m.
const WALL_SEEN_RANGE: f32 = 1.2;

/// The look-ahead runs every this many ticks while there is something in the lane.
const PLAN_EVERY: u32 = 10;

/// While the robot turns in place by more than this towards its way (rad), the way is kept:
/// what the turn sweeps into view would otherwise flip it from side to side, and the robot
/// spins between ways without going either.
const TURNING_TO_WAY: f32 = 1.0;

/// A way kept through a turn is planned afresh after this many ticks all the same.
const PLAN_AT_LEAST: u32 = 60;

/// The look-ahead keeps the robot's centre this much farther than its half-width from
/// anything remembered, m.
const WAY_MARGIN: f32 = 0.05;

/// The robot heads for the point this far along the look-ahead's way, m.
const WAY_LOOKAHEAD: f32 = 0.7;

/// A way to the goal this much longer than the shortest seen since the robot began heading
/// for it is a local minimum: the obstacle is followed instead, m.
const WAY_SLACK: f32 = 1.0;

/// Heading for the goal this many stall times without getting `stall_distance` nearer than
/// before counts as a local minimum too (15 s by default).
const DITHER_STALLS: f32 = 3.0;

/// Escapes in a row without progress after which the look-ahead's way counts as leading
/// nowhere: with the lane blocked, the robot follows the boundary instead (Bug's way out of a
/// local minimum the look-ahead cannot see, a pocket whose gaps are narrower than they look).
const WALL_AFTER_ESCAPES: u32 = 3;

/// Where the robot is heading and how far it has to go this tick.
#[derive(Debug, Clone, Copy)]
struct Target {
    /// The waypoint being driven to, odometry frame.
    goal: Vec2,
    /// Distance to it, m.
    dist: f32,
    /// Go-to-goal (eq. 5), robot frame.
    gtg: Vec2,
    /// `gtg` as a unit vector (zero at the goal).
    goal_dir: Vec2,
    /// How far the lane towards the goal is free, m.
    free_goal: f32,
    /// Whether the waypoint is the route's last.
    final_goal: bool,
}

impl Navigator {
    /// Decide: this tick's events and the automaton's transition.
    ///
    /// In order: the route (a waypoint passed), the range events (eqs. 13, with hysteresis),
    /// the look-ahead's way round what is in the lane and whether it leads anywhere, the
    /// bookkeeping of a followed boundary (eqs. 14-15, Bug's loop test), the side a boundary
    /// would be entered on, the stall watchdog and escape, and the transition.
    pub(super) fn decide(
        &mut self,
        estimate: &Estimate,
        around: &Surroundings,
        dt: f32,
    ) -> Decision {
        let pose = &estimate.pose;
        let mut events = Events::empty();
        let target = self.advance_route(pose, around, &mut events);
        let mode = *self.supervisor.mode();
        let clear = self.range_events(&mode, around, &target, &mut events);

        // The free-space histogram, only where something is near enough to matter.
        let following = matches!(mode, Mode::FollowWall(_));
        let near = events.contains(Events::AT_OBSTACLE);
        let lane = self.config.lane_width / 2.0;
        let space = (!clear || following || near).then(|| FreeSpace::new(around.points(), lane));
        let heading_to_goal = matches!(mode, Mode::GoToGoal | Mode::Blended);
        self.track_goal_progress(heading_to_goal, target.dist, dt);
        let gap = self.look_ahead(pose, around, &target, clear, near);
        let minimum = self.local_minimum(heading_to_goal, clear, target.dist);
        let dead_end = self.watchdog.escapes() >= WALL_AFTER_ESCAPES;
        events.set(Events::BLOCKED, !clear && (gap.is_none() || minimum || dead_end));

        let mut boundary = match (mode, &space) {
            (Mode::FollowWall(wall), Some(space)) => {
                Some(self.follow_boundary(wall, space, estimate, around, &target, &mut events))
            }
            _ => None,
        };
        let entry = self.wall_entry(&mode, pose, around, &target, &mut events, &mut boundary);

        let here = pose.position();
        let limits = motion_limits(around, self.folds.points(pose, self.clock_ms), &self.config);
        let escape =
            self.stall_and_escape(&mode, estimate, around, &limits, &target, dt, &mut events);
        let blockage = Blockage { reason: BlockReason::Boxed, position: here, target: self.target };
        let entries = Entries { wall: entry, escape, blockage };
        let transition = self.transition(&mut events, &entries, here, target.dist);
        Decision {
            events,
            transition,
            gtg: target.gtg,
            gap,
            dist: target.dist,
            final_goal: target.final_goal,
            limits,
            boundary,
        }
    }

    /// The waypoint to drive to, passing on to the next one within `pass_radius` of this one.
    fn advance_route(
        &mut self,
        pose: &Pose2,
        around: &Surroundings,
        events: &mut Events,
    ) -> Target {
        let (mut goal, mut dist) = self.target_and_distance(pose);
        if self.target + 1 < self.route.len() && dist <= self.config.pass_radius {
            self.target += 1;
            events.insert(Events::WAYPOINT);
            let passed = goal;
            (goal, dist) = self.target_and_distance(pose);
            self.retarget(pose, dist);
            let leg = match self.target.checked_sub(2) {
                Some(before) => passed - self.route.points()[before],
                None => unit(pose.heading),
            };
            self.arrival = side_of(goal - passed, leg);
        }
        let gtg = go_to_goal(pose, goal);
        let goal_dir = normalize_or_zero(gtg);
        let free_goal = if goal_dir == Vec2::zeros() {
            f32::INFINITY
        } else {
            around.free_along(goal_dir, self.config.lane_width / 2.0)
        };
        let final_goal = self.target + 1 == self.route.len();
        Target { goal, dist, gtg, goal_dir, free_goal, final_goal }
    }

    /// At-goal and the range events (eq. 13), each threshold widened by the hysteresis while
    /// its mode is on; and whether the lane to the goal is clear (returned, and CLEAR_SHOT).
    fn range_events(
        &self,
        mode: &Mode,
        around: &Surroundings,
        target: &Target,
        events: &mut Events,
    ) -> bool {
        let c = &self.config;
        let nearest = &around.nearest;
        let h = c.hysteresis;
        let widen = |r: GroupRanges, on: bool| {
            if on {
                GroupRanges { front: r.front + h, corner: r.corner + h, side: r.side + h }
            } else {
                r
            }
        };
        let near_obstacle = !matches!(mode, Mode::GoToGoal);
        let unsafe_now = matches!(mode, Mode::Unsafe(_) | Mode::DoubleUnsafe(_));
        let double_now = matches!(mode, Mode::DoubleUnsafe(_));
        events.set(Events::AT_GOAL, target.final_goal && target.dist <= c.goal_radius);
        events.set(Events::AT_OBSTACLE, nearest.any_below(&widen(c.at_obstacle, near_obstacle)));
        events.set(Events::UNSAFE, nearest.any_below(&widen(c.unsafe_range, unsafe_now)));
        events.set(
            Events::DOUBLE_UNSAFE,
            nearest.any_below(&widen(c.double_unsafe_range, double_now)),
        );
        let clear = target.free_goal >= c.clear_distance.min(target.dist);
        events.set(Events::CLEAR_SHOT, clear);
        clear
    }

    /// Keeps the time spent heading for the goal without getting `stall_distance` nearer.
    fn track_goal_progress(&mut self, heading_to_goal: bool, dist: f32, dt: f32) {
        if !heading_to_goal {
            self.way_best = f32::INFINITY;
            self.goal_progress = (f32::INFINITY, 0.0);
        } else if dist < self.goal_progress.0 - self.config.stall_distance
            || !self.goal_progress.0.is_finite()
        {
            self.goal_progress = (dist, 0.0);
        } else {
            self.goal_progress.1 += dt;
        }
    }

    /// The free direction to steer by (robot frame, unit): the goal's while the lane is clear
    /// and nothing is near, else the look-ahead's way round what is in the lane — refreshed
    /// every few ticks and kept in the odometry frame in between. `None`: no way is seen.
    fn look_ahead(
        &mut self,
        pose: &Pose2,
        around: &Surroundings,
        target: &Target,
        clear: bool,
        near: bool,
    ) -> Option<Vec2> {
        // Near obstacles the look-ahead steers even when the lane is clear for now: it sees a
        // way round what is beyond the lane's end, and steering by the lane until that blocks
        // and then by a way that may go round the other side weaves.
        if clear && !near {
            self.way = None;
            return Some(target.goal_dir);
        }
        let turning = self.last_heading_error.abs() > TURNING_TO_WAY;
        let stale = self.way.is_none_or(|w| {
            let age = self.ticks.wrapping_sub(w.planned);
            age >= PLAN_AT_LEAST || (age >= PLAN_EVERY && !turning)
        });
        if stale {
            let clearance = self.config.footprint.half_width + WAY_MARGIN;
            // Keep to the side of the goal line the last way went round.
            let side = self
                .way
                .and_then(|w| side_of(target.goal_dir, pose.to_local(w.towards)))
                .or(self.arrival);
            let found =
                planner::find_way(around.points(), target.gtg, clearance, WAY_LOOKAHEAD, side);
            self.way = found.map(|way| PlannedWay {
                towards: pose.to_world(way.towards),
                length: way.length,
                planned: self.ticks,
            });
        }
        self.way
            .map(|way| normalize_or_zero(pose.to_local(way.towards)))
            .or(clear.then_some(target.goal_dir))
    }

    /// Whether heading for the goal has run into a local minimum: TangentBug's switch to
    /// boundary following (the way round has grown longer than the shortest seen since the
    /// robot began heading for the goal — what the look-ahead could not see was a dead end),
    /// or a long while heading for the goal without getting nearer (the robot goes to and fro
    /// along something between, as the way flips from one end of it to the other, what it saw
    /// of the far end forgotten by the time it comes back).
    fn local_minimum(&mut self, heading_to_goal: bool, clear: bool, dist: f32) -> bool {
        let way_length = self.way.map_or(dist, |way| way.length);
        if heading_to_goal && !clear {
            self.way_best = self.way_best.min(way_length);
        }
        let dithering = self.goal_progress.1 > DITHER_STALLS * self.config.stall_time;
        heading_to_goal && !clear && (way_length > self.way_best + WAY_SLACK || dithering)
    }

    /// The Bug algorithms' bookkeeping while following a boundary: what was seen of it, the
    /// best leave, progress (eq. 14) and the loop test; returns the boundary looked at.
    fn follow_boundary(
        &mut self,
        mut wall: WallState,
        space: &FreeSpace,
        estimate: &Estimate,
        around: &Surroundings,
        target: &Target,
        events: &mut Events,
    ) -> (Side, Option<Boundary>) {
        let c = &self.config;
        let pose = &estimate.pose;
        let boundary = around.boundary(wall.side, &c.footprint);
        let seen = boundary.filter(|b| b.distance() < WALL_SEEN_RANGE);
        events.set(Events::WALL_UNSEEN, seen.is_none());
        let here = pose.position();
        wall.travelled += estimate.moved;
        let from_hit = (here - wall.hit).norm_squared();
        let loop_radius = c.loop_radius;
        if from_hit > 4.0 * loop_radius * loop_radius {
            wall.away = true;
        }
        if let Some(b) = seen {
            let foot = pose.to_world(b.foot);
            wall.followed_dist = wall.followed_dist.min(length(target.goal - foot));
        }
        let foot = seen.map(|b| b.foot);
        let leave =
            best_leave(space, &self.sensors, target.gtg, target.dist, target.free_goal, foot, c);
        if let Some(reach) = leave {
            wall.best_reach = wall.best_reach.min(reach);
        }
        wall.turning += estimate.turned;
        if wall.turning.abs() > FULL_TURN {
            // Round once: a full turn's worth of turning along the boundary since the
            // anchor (where it was met, at first).
            if wall.away && from_hit < loop_radius * loop_radius {
                if wall.relaxed {
                    events.insert(Events::LOOPED);
                } else {
                    // Bug1: having gone round without a leave, leave at the best point
                    // seen on the way round — wherever d_followed came from (another
                    // obstacle of a cluster, say), the next time round that point will do.
                    wall.followed_dist = wall.best_reach + c.progress_margin + LOOP_SLACK;
                    wall.relaxed = true;
                }
            }
            // Not back where it began: the boundary is another one (the follower went on
            // from one obstacle to the next). Count the turns from here.
            wall.hit = here;
            wall.turning = 0.0;
            wall.away = false;
            wall.best_reach = f32::INFINITY;
        }
        // A first way round that leads far from the goal is given up for the other way,
        // as the Bug variants that bound their search do.
        if !wall.turned && target.dist > wall.start_dist + DETOUR {
            events.insert(Events::LOOPED);
        }
        // TangentBug's progress (eq. 14): a free way leads to a point ε nearer the goal
        // than any point of the boundary followed so far.
        let progress = leave.is_some_and(|reach| reach < wall.followed_dist - c.progress_margin);
        events.set(Events::PROGRESS, progress);
        events.set(Events::CLEAR_SHOT, leave.is_some());
        if let Some(w) = self.supervisor.mode_mut().wall_mut() {
            *w = wall;
        }
        (wall.side, boundary)
    }

    /// The boundary to follow if one is entered this tick: on the side its sliding event
    /// names (eq. 15), chosen afresh, or resumed where a leave came to nothing.
    fn wall_entry(
        &self,
        mode: &Mode,
        pose: &Pose2,
        around: &Surroundings,
        target: &Target,
        events: &mut Events,
        boundary: &mut Option<(Side, Option<Boundary>)>,
    ) -> WallState {
        let here = pose.position();
        let mut entry = WallState::new(Side::Left, here, target.dist);
        let may_enter_wall = mode.wall().is_none()
            && events.contains(Events::AT_OBSTACLE)
            && events.contains(Events::BLOCKED);
        if !may_enter_wall {
            return entry;
        }
        let resumed = self
            .left_wall
            .filter(|(_, at)| (here - at).norm_squared() < RESUME_DISTANCE * RESUME_DISTANCE);
        let side = match resumed {
            Some((wall, _)) => {
                // A leave that came to nothing: go on round the same way, with what was
                // learnt of the boundary so far.
                entry = WallState {
                    followed_dist: wall.followed_dist.min(entry.followed_dist),
                    unseen_ticks: 0,
                    ..wall
                };
                Some(wall.side)
            }
            None => {
                let chosen = choose_side(around, &self.config, target.goal_dir);
                // d_followed starts at the goal distance of the nearest point of the
                // boundary about to be followed (not of whatever blocked the lane: that
                // may be another obstacle beyond it).
                if let Some((side, b)) = chosen {
                    entry.followed_dist =
                        length(target.goal - pose.to_world(b.foot)).min(target.dist);
                    *boundary = Some((side, Some(b)));
                }
                chosen.map(|(side, _)| side)
            }
        };
        if let Some(side) = side {
            events.insert(Events::sliding(side));
        }
        entry
    }

    /// The stall watchdog's verdict (STUCK, GIVE_UP), a running escape advanced (ESCAPED
    /// when done), and the escape to start if the robot is stuck.
    #[allow(clippy::too_many_arguments)]
    fn stall_and_escape(
        &mut self,
        mode: &Mode,
        estimate: &Estimate,
        around: &Surroundings,
        limits: &MotionLimits,
        target: &Target,
        dt: f32,
        events: &mut Events,
    ) -> EscapeState {
        let pose = &estimate.pose;
        let c = &self.config;
        let verdict = self.watchdog.observe(
            pose.position(),
            target.dist,
            dt,
            c.stall_time,
            c.stall_distance,
            c.max_escapes,
        );
        if verdict.give_up {
            events.insert(Events::GIVE_UP);
        } else if verdict.stuck && !matches!(mode, Mode::Escape(_)) {
            events.insert(Events::STUCK);
        }
        if let Mode::Escape(escape) = *mode {
            let (next, done) = self.advance_escape(
                escape,
                pose,
                around,
                limits,
                target.goal_dir,
                estimate.moved,
                dt,
            );
            if let Mode::Escape(e) = self.supervisor.mode_mut() {
                *e = next;
            }
            events.set(Events::ESCAPED, done);
        }
        if events.contains(Events::STUCK) {
            plan_escape(around, limits, &self.config, pose, target.goal_dir)
        } else {
            EscapeState {
                stage: EscapeStage::Turn,
                heading: pose.heading,
                travelled: 0.0,
                elapsed: 0.0,
                wall: None,
            }
        }
    }

    /// The automaton's transition, with what a change of mode starts: an escape's count, a
    /// left boundary remembered for resuming it.
    fn transition(
        &mut self,
        events: &mut Events,
        entries: &Entries,
        here: Vec2,
        dist: f32,
    ) -> Option<Transition> {
        let before = *self.supervisor.mode();
        let transition = self.supervisor.update(events, entries);
        let after = *self.supervisor.mode();
        if matches!(after, Mode::Escape(_)) && !matches!(before, Mode::Escape(_)) {
            self.watchdog.escape_started(here, dist);
        }
        if let (Mode::FollowWall(wall), Mode::GoToGoal | Mode::Blended) = (before, after) {
            self.left_wall = Some((wall, here));
        }
        transition
    }
}
