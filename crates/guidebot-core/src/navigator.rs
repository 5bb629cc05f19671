//! The navigator: the whole per-tick pipeline a robot runs, over a fixed-capacity route, in
//! the three phases of the paper's architecture (figs. 10 and 15):
//!
//! - **estimate**: odometry (eq. 3) with the heading fused from the compass or a wall, and
//!   the obstacle memory brought up to date with this tick's readings;
//! - **decide**: the events (eqs. 13-15, with the Bug algorithms' leave and loop tests and
//!   the stall watchdog) and the automaton's transition;
//! - **act**: the active behavior's vector, the motion guard, the tracker (eqs. 16-18), motor
//!   limits, ramp and crooked-drive compensation, giving the wheel command.
//!
//! Each phase has its module (`estimate`, `decide`, `act`); `boundary` holds boundary
//! following's choices, `guard` the motion guard, `escape` the escape manoeuvre and `route`
//! the route and the set-up errors.

use core::f32::consts::TAU;

use crate::automaton::{
    Behavior, BlockReason, Blockage, Entries, EscapeStage, EscapeState, Events, Mode, Supervisor,
    Transition, WallState,
};
use crate::behaviors::go_to_goal;
use crate::config::{Config, ConfigError};
use crate::footprint::{PATH_MARGIN, TURN_STEP};
use crate::free_space::FreeSpace;
use crate::geometry::{
    Pose2, Side, Vec2, angle_between, cross, heading_of, length, normalize_or_zero, rotate, unit,
    wrap_angle,
};
use crate::heading::{
    CompassGate, CompassOffset, HeadingDoubt, HeadingFusion, HeadingHold, KnownWalls, WallSurvey,
    WheelScaleLearner, wall_lines,
};
use crate::kinematics::{Unicycle, WheelSpeeds};
use crate::memory::ObstacleMemory;
use crate::odometry::{Odometry, WheelTravel};
use crate::perception::{Boundary, Surroundings};
use crate::pid::PidOutput;
use crate::planner;
use crate::sensors::{FoldWatch, GroupRanges, Scan, SensorFrame, SensorGeometry};
use crate::tracker::{ARC_HORIZON, ARC_MARGIN, COMMIT_ABOVE, MotionLimits, Tracker, TrackerOutput};
use crate::wall_map::{WallLine, WallMap};
use crate::watchdog::Watchdog;

mod act;
mod boundary;
mod decide;
mod escape;
mod estimate;
mod fix;
mod guard;
mod route;

use boundary::{best_leave, choose_side, follow, side_of};
use escape::{BACK_SPEED, ESCAPE_SPEED, plan_escape};
pub use fix::{FixOutcome, HeadingFix, PositionFix};
use guard::{SLIDE_BEARING, motion_limits, slide};
pub use route::{MAX_WAYPOINTS, NavigatorError, Route, RouteFull};
use route::{check_route, check_start};

/// Points kept of the way the robot came, and their spacing, m.
const TRAIL_POINTS: usize = 8;
const TRAIL_SPACING: f32 = 0.05;

/// Longest control period the navigator integrates over, s; a longer `dt` is clamped.
pub(crate) const MAX_DT: f32 = 1.0;

/// What the navigator commands for one tick, and what it saw and decided on the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Wheel set-points, rad/s: each zero or within `[stall, max]` in magnitude.
    pub wheels: WheelSpeeds,
    /// The behavior that produced them.
    pub behavior: Behavior,
    /// The events that fired this tick.
    pub events: Events,
    /// The behavior change this tick, if any.
    pub transition: Option<Transition>,
    /// The pose estimate after this tick's odometry and heading fusion.
    pub pose: Pose2,
    /// Index in the route of the point being driven to.
    pub target: usize,
    /// Distance from the pose estimate to that point, m.
    pub dist_to_goal: f32,
    /// `φ_d`, rad.
    pub desired_heading: f32,
    /// `wrap(φ_d - φ)`, rad.
    pub heading_error: f32,
    /// The unicycle velocity asked of the tracker, before motor limits.
    pub requested: Unicycle,
    /// Wheel speeds measured by the encoders over the last tick, rad/s.
    pub measured: Option<WheelSpeeds>,
    /// The heading PID's contributions.
    pub heading_pid: PidOutput,
    /// The crooked-drive PID's contributions.
    pub crooked_pid: PidOutput,
}

/// The navigation core: call [`step`](Self::step) once per control tick.
#[derive(Debug, Clone)]
pub struct Navigator {
    config: Config,
    sensors: SensorGeometry,
    route: Route,
    target: usize,
    odometry: Odometry,
    supervisor: Supervisor,
    tracker: Tracker,
    hold: HeadingHold,
    compass: CompassOffset,
    compass_gate: CompassGate,
    wheel_scale: WheelScaleLearner,
    /// Walls whose direction is known, and how sure the heading is.
    walls: KnownWalls,
    /// The lines of the walls surveyed at rest, by which sightings fix the position across.
    wall_map: WallMap,
    /// How far the robot has driven since a surveyed wall last fixed its position, m.
    unfixed: f32,
    /// The surveyed walls' shift of the position, smoothed, m.
    across: Vec2,
    /// How sure the position is: the variance on each axis, m² (see `fix`).
    position_variance: f32,
    doubt: HeadingDoubt,
    /// The walls seen while standing still for the compass calibration.
    survey: WallSurvey,
    memory: ObstacleMemory,
    /// Which corner sensors read folded back from a near obstacle, and the near obstacles they
    /// saw lately, for the motion guard.
    folds: FoldWatch,
    watchdog: Watchdog,
    /// The boundary last left and where it was left: met again nearby, it is followed on.
    left_wall: Option<(WallState, Vec2)>,
    /// Where the robot was last tick, odometry frame.
    last_position: Vec2,
    /// The way the robot came: points of its path a few centimetres apart, newest first,
    /// odometry frame. Backing off is safe only along it (there are no rear sensors).
    trail: [Vec2; TRAIL_POINTS],
    /// Its heading estimate then, rad.
    last_heading: f32,
    /// The navigator's clock, ms (wraps after 49 days; only differences are used).
    clock_ms: u32,
    /// The part of a millisecond the clock has not counted yet, s.
    clock_rest: f32,
    ticks: u32,
    last_heading_error: f32,
    /// The look-ahead's last way round what is in the lane to the goal.
    way: Option<PlannedWay>,
    /// The shortest way to the goal since the robot last began heading for it, m.
    way_best: f32,
    /// Heading for the goal: its distance when the robot last got `stall_distance` nearer to
    /// it, m, and the time since, s.
    goal_progress: (f32, f32),
    /// The side of the line to the target that the leg driven to the waypoint before it
    /// points to: of two ways round about as long, the look-ahead keeps to it whenever it has
    /// no way of its own to keep to, for the whole leg (on through a door, not back out).
    arrival: Option<Side>,
}

/// A way found by the look-ahead, kept for a few ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PlannedWay {
    /// The point to head for, odometry frame.
    towards: Vec2,
    /// The way's length to the goal, m.
    length: f32,
    /// The tick it was found on.
    planned: u32,
}

/// The estimate phase's result: where the robot believes it is and what its wheels did.
#[derive(Debug, Clone, Copy)]
struct Estimate {
    pose: Pose2,
    /// Wheel speeds measured by the encoders over the last tick.
    measured: Option<WheelSpeeds>,
    /// Distance driven this tick by the estimate, m.
    moved: f32,
    /// How far the heading estimate turned this tick, rad (counter-clockwise positive).
    turned: f32,
}

/// The decide phase's result: the events, the transition and the goal they were decided for.
#[derive(Debug, Clone, Copy)]
struct Decision {
    events: Events,
    transition: Option<Transition>,
    /// Go-to-goal (eq. 5), robot frame.
    gtg: Vec2,
    /// The free direction nearest the goal's, unit (robot frame), if any.
    gap: Option<Vec2>,
    dist: f32,
    final_goal: bool,
    /// What the motion guard allows this tick.
    limits: MotionLimits,
    /// The boundary on a side, where deciding already looked for it this tick (act follows
    /// it rather than looking again).
    boundary: Option<(Side, Option<Boundary>)>,
}

/// The act phase's plan for the tracker.
#[derive(Debug, Clone, Copy)]
struct Plan {
    /// Which way to go, rad in the robot frame; `None` holds the heading.
    bearing: Option<f32>,
    /// How fast, m/s.
    speed: f32,
    /// Whether a direction behind is to be backed along.
    reverse: bool,
}

impl Navigator {
    /// A navigator for a robot at `start` that will drive `route`.
    ///
    /// Fails if the configuration is invalid or the route is empty or not finite.
    pub fn new(config: Config, start: Pose2, route: Route) -> Result<Self, NavigatorError> {
        config.validate()?;
        check_start(&start)?;
        check_route(&route)?;
        let odometry = Odometry::new(start, &config.drive, config.ticks_per_rev);
        let first = route.points().first().copied().unwrap_or(start.position());
        Ok(Self {
            sensors: SensorGeometry::new(&config.sensors),
            folds: FoldWatch::new(&config.sensors),
            supervisor: Supervisor::new(config.min_dwell, config.wall_lost_ticks),
            tracker: Tracker::new(&config),
            config,
            route,
            target: 0,
            odometry,
            hold: HeadingHold::default(),
            compass: CompassOffset::default(),
            compass_gate: CompassGate::default(),
            wheel_scale: WheelScaleLearner::default(),
            walls: KnownWalls::default(),
            wall_map: WallMap::default(),
            unfixed: 0.0,
            across: Vec2::zeros(),
            position_variance: fix::START_VARIANCE,
            doubt: HeadingDoubt::default(),
            survey: WallSurvey::default(),
            memory: ObstacleMemory::new(),
            watchdog: Watchdog::new(start.position(), length(first - start.position())),
            left_wall: None,
            last_position: start.position(),
            trail: [start.position(); TRAIL_POINTS],
            last_heading: start.heading,
            clock_ms: 0,
            clock_rest: 0.0,
            ticks: 0,
            last_heading_error: 0.0,
            way: None,
            way_best: f32::INFINITY,
            goal_progress: (f32::INFINITY, 0.0),
            arrival: None,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The route being driven.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// Index in the route of the point being driven to.
    pub fn target(&self) -> usize {
        self.target
    }

    /// The pose estimate.
    pub fn pose(&self) -> Pose2 {
        self.odometry.pose()
    }

    /// The automaton's current mode.
    pub fn mode(&self) -> &Mode {
        self.supervisor.mode()
    }

    /// Behavior changes so far.
    pub fn switches(&self) -> u32 {
        self.supervisor.switches()
    }

    /// Encoder readings rejected as glitches so far.
    pub fn encoder_glitches(&self) -> u32 {
        self.odometry.glitches()
    }

    /// The right wheel's radius over the left's, as learnt from the heading corrections.
    pub fn wheel_scale(&self) -> f32 {
        self.odometry.right_scale()
    }

    /// The obstacle points remembered now, odometry frame, m.
    pub fn remembered_points(&self) -> impl Iterator<Item = Vec2> + '_ {
        self.memory.points()
    }

    /// Whether the final goal has been reached.
    pub fn is_finished(&self) -> bool {
        *self.supervisor.mode() == Mode::AtGoal
    }

    /// Where and why the navigator gave up on its goal, if it has.
    pub fn blockage(&self) -> Option<Blockage> {
        match self.supervisor.mode() {
            Mode::Blocked(blockage) => Some(*blockage),
            _ => None,
        }
    }

    /// Replaces the route and starts it from its first point (the pose estimate and what the
    /// robot remembers of its surroundings are kept).
    pub fn set_route(&mut self, route: Route) -> Result<(), NavigatorError> {
        check_route(&route)?;
        self.route = route;
        self.target = 0;
        self.supervisor.restart();
        self.hold = HeadingHold::default();
        let pose = self.odometry.pose();
        let (_, dist) = self.target_and_distance(&pose);
        self.retarget(&pose, dist);
        Ok(())
    }

    /// Overrides the pose estimate (e.g. from a beacon at the goal) and calibrates the
    /// compass offset again (the robot is held at rest for `compass_calibration_ticks`).
    /// The obstacle memory, kept in the old estimate's frame, is forgotten.
    pub fn set_pose(&mut self, pose: Pose2) -> Result<(), NavigatorError> {
        check_start(&pose)?;
        self.odometry.set_pose(pose);
        self.compass = CompassOffset::default();
        self.compass_gate = CompassGate::default();
        self.ticks = 0;
        self.hold = HeadingHold::default();
        // The walls' directions are the world's: kept, and the heading is sure again.
        self.doubt = HeadingDoubt::default();
        self.survey = WallSurvey::default();
        // So are the surveyed walls' lines; the position is known again.
        self.across = Vec2::zeros();
        self.unfixed = 0.0;
        self.position_variance = fix::START_VARIANCE;
        self.memory.clear();
        self.folds.clear();
        self.last_position = pose.position();
        self.last_heading = pose.heading;
        let (_, dist) = self.target_and_distance(&pose);
        self.retarget(&pose, dist);
        Ok(())
    }

    /// Runs one control tick on this tick's sensor frame; `dt` is the time since the last
    /// tick, s. Never panics; every output is finite and within the motor limits.
    #[must_use = "the command holds the wheel set-points to drive"]
    pub fn step(&mut self, frame: &SensorFrame, dt: f32) -> Command {
        let dt = if dt.is_finite() && dt > 0.0 { dt.min(MAX_DT) } else { 0.0 };
        let scan = Scan::new(&self.sensors, frame);
        let travel = frame.encoders.and_then(|counts| self.odometry.update(counts));
        let measured = travel.and_then(|travel| self.odometry.wheel_speeds(travel, dt));
        self.ticks = self.ticks.saturating_add(1);
        self.advance_clock(dt);
        if self.calibrating() {
            if let Some(compass) = frame.compass {
                self.compass.collect(compass, self.odometry.pose().heading);
            }
            if self.config.mitigations.heading_hold {
                let range = self.config.wall_hold_range;
                self.survey.observe(wall_lines(&self.sensors, &scan, range));
            }
            return self.hold_still(measured, dt);
        }
        let estimate = self.estimate(frame, &scan, travel, measured, dt);
        let around = Surroundings::new(
            &self.memory,
            &estimate.pose,
            &self.config.footprint,
            self.config.avoid_range,
        );
        let decision = self.decide(&estimate, &around, dt);
        let out = self.act(&estimate, &around, &decision, dt);
        self.last_heading_error = out.heading_error;
        Command {
            wheels: out.wheels,
            behavior: self.supervisor.mode().behavior(),
            events: decision.events,
            transition: decision.transition,
            pose: estimate.pose,
            target: self.target,
            dist_to_goal: decision.dist,
            desired_heading: out.desired_heading,
            heading_error: out.heading_error,
            requested: out.requested,
            measured,
            heading_pid: out.heading_pid,
            crooked_pid: out.crooked_pid,
        }
    }

    /// A new target `dist` m away: progress towards it is measured afresh.
    fn retarget(&mut self, pose: &Pose2, dist: f32) {
        self.watchdog.retarget(pose.position(), dist);
        self.way = None;
        self.way_best = f32::INFINITY;
        self.goal_progress = (f32::INFINITY, 0.0);
        self.arrival = None;
        self.left_wall = None;
        if let Some(wall) = self.supervisor.mode_mut().wall_mut() {
            wall.followed_dist = dist;
        }
    }

    fn advance_clock(&mut self, dt: f32) {
        let ms = self.clock_rest + dt * 1000.0;
        let whole = ms as u32;
        self.clock_rest = ms - whole as f32;
        self.clock_ms = self.clock_ms.wrapping_add(whole);
    }

    /// Whether the start-up compass calibration window is still open.
    fn calibrating(&self) -> bool {
        self.config.mitigations.heading_hold
            && self.ticks <= self.config.compass_calibration_ticks
            && matches!(self.compass, CompassOffset::Collecting { .. })
    }

    /// The command of a calibration tick: wheels held at zero, nothing decided.
    fn hold_still(&mut self, measured: Option<WheelSpeeds>, dt: f32) -> Command {
        let pose = self.odometry.pose();
        let out = self.tracker.stop(&self.config, pose.heading, dt);
        let (_, dist) = self.target_and_distance(&pose);
        Command {
            wheels: out.wheels,
            behavior: self.supervisor.mode().behavior(),
            events: Events::CALIBRATING,
            transition: None,
            pose,
            target: self.target,
            dist_to_goal: dist,
            desired_heading: out.desired_heading,
            heading_error: 0.0,
            requested: out.requested,
            measured,
            heading_pid: out.heading_pid,
            crooked_pid: out.crooked_pid,
        }
    }

    fn target_and_distance(&self, pose: &Pose2) -> (Vec2, f32) {
        // `check_route` guarantees a non-empty route and `target` stays within it.
        let goal = self.route.points().get(self.target).copied().unwrap_or(pose.position());
        (goal, length(goal - pose.position()))
    }
}

#[cfg(test)]
mod tests {
    use super::escape::TurnReach;
    use super::*;
    use crate::odometry::EncoderCounts;

    /// The paper robot without the start-up compass calibration, so the first tick moves.
    fn config() -> Config {
        Config { compass_calibration_ticks: 0, ..Config::paper_robot() }
    }

    fn navigator(goal: Vec2) -> Navigator {
        let route = Route::from_points(&[goal]).expect("one point fits");
        Navigator::new(config(), Pose2::default(), route).expect("valid")
    }

    #[test]
    fn pressed_against_a_side_it_cannot_turn_from_it_slides_on() {
        let plan = Plan { bearing: Some(-1.2), speed: 0.08, reverse: false };
        let open = MotionLimits { forward: 0.3, turn_right: false, ..MotionLimits::FREE };
        assert_eq!(slide(&plan, &open).and_then(|p| p.bearing), Some(0.0));
        // A turn that is allowed is taken; with no room ahead it stays; away behind it is not
        // slid towards; a plan already on its way needs no slide.
        assert!(slide(&plan, &MotionLimits { turn_right: true, ..open }).is_none());
        assert!(slide(&plan, &MotionLimits { forward: 0.02, ..open }).is_none());
        assert!(slide(&Plan { bearing: Some(-2.8), ..plan }, &open).is_none());
        assert!(slide(&Plan { bearing: Some(0.1), ..plan }, &open).is_none());
    }

    #[test]
    fn a_near_obstacle_read_folded_stops_what_would_hit_it() {
        let c = config();
        let f = c.footprint;
        // A post 2 cm beside the left face, near its front corner: a left turn (or a curve
        // to the left) swings the corner into it, a right turn takes the corner away.
        let post = Vec2::new(f.front - 0.03, f.half_width + 0.02);
        let open = Surroundings::of_points(&[]);
        let limits = motion_limits(&open, [post].into_iter(), &c);
        assert!(!limits.turn_left && limits.turn_right, "{limits:?}");
        assert!(limits.admit(&f, 0.2, 1.2).0 < 0.2);
        assert_eq!(limits.admit(&f, 0.2, -1.2).0, 0.2);
        // Just ahead of the front, it stops driving on.
        let limits = motion_limits(&open, [Vec2::new(f.front + 0.02, 0.1)].into_iter(), &c);
        assert_eq!(limits.forward, 0.0);
        // Nothing seen folded leaves the limits as they were.
        let free = motion_limits(&open, core::iter::empty(), &c);
        assert_eq!(free, MotionLimits::FREE);
    }

    #[test]
    fn an_escape_faces_only_a_way_the_body_can_turn_to() {
        let c = config();
        let pose = Pose2::default();
        // A dead end: a wall 0.37 m ahead of the body and walls 0.27 m beside it; behind,
        // all open.
        let mut wall = [(0.0, 0.0); 25];
        for (i, p) in wall.iter_mut().enumerate() {
            let t = i as f32 * 0.1;
            *p = match i {
                0..=8 => (0.57, -0.4 + t),
                9..=16 => (0.57 - (t - 0.9), 0.45),
                _ => (0.57 - (t - 1.7), -0.45),
            };
        }
        let around = Surroundings::of_points(&wall);
        let free = MotionLimits::FREE;
        let escape = plan_escape(&around, &free, &c, &pose, Vec2::new(1.0, 0.0));
        assert_eq!(escape.stage, EscapeStage::Turn);
        assert!(angle_between(pose.heading, escape.heading).abs() > 2.0, "{escape:?}");
        // Posts close beside both sides stop any turn past half a radian: turning round is no
        // way out, however open behind; ahead, short as it is, is the way it can take.
        let mut pinned = wall.to_vec();
        pinned.extend([(0.0, 0.25), (0.0, -0.25)]);
        let around = Surroundings::of_points(&pinned);
        let escape = plan_escape(&around, &free, &c, &pose, Vec2::new(1.0, 0.0));
        assert_eq!(escape.stage, EscapeStage::Turn);
        assert!(angle_between(pose.heading, escape.heading).abs() < 0.5, "{escape:?}");
        // The turn guard refusing both turns does not stop it driving straight on.
        let no_turn = MotionLimits { turn_left: false, turn_right: false, ..MotionLimits::FREE };
        let escape = plan_escape(&around, &no_turn, &c, &pose, Vec2::new(1.0, 0.0));
        assert_eq!((escape.stage, escape.heading), (EscapeStage::Turn, pose.heading));
        // Nearer still, ahead is no way either: back off.
        let closer: [(f32, f32); 9] = core::array::from_fn(|i| (0.45, -0.4 + 0.1 * i as f32));
        let mut pinned = closer.to_vec();
        pinned.extend([(0.0, 0.25), (0.0, -0.25)]);
        let around = Surroundings::of_points(&pinned);
        let escape = plan_escape(&around, &free, &c, &pose, Vec2::new(1.0, 0.0));
        assert_eq!(escape.stage, EscapeStage::Back);
    }

    #[test]
    fn a_back_off_with_no_known_way_behind_is_over_at_once() {
        let nav = navigator(Vec2::new(5.0, 0.0));
        let c = config();
        let pose = Pose2::default();
        // Pinned as above, a wall just ahead and posts beside: only backing off is left.
        let closer: [(f32, f32); 9] = core::array::from_fn(|i| (0.45, -0.4 + 0.1 * i as f32));
        let mut pinned = closer.to_vec();
        pinned.extend([(0.0, 0.25), (0.0, -0.25)]);
        let around = Surroundings::of_points(&pinned);
        let free = MotionLimits::FREE;
        let back = plan_escape(&around, &free, &c, &pose, Vec2::new(1.0, 0.0));
        assert_eq!(back.stage, EscapeStage::Back);
        // Just started, nothing is known behind: the stage does not wait out its time, it
        // plans again, and with nowhere else to go the escape is done (it counts as fruitless).
        let (next, done) =
            nav.advance_escape(back, &pose, &around, &free, Vec2::new(1.0, 0.0), 0.0, 0.01);
        assert!(done, "{next:?}");
        // Having come along +x, it backs off as before.
        let mut came = nav.clone();
        for (k, p) in came.trail.iter_mut().enumerate() {
            *p = Vec2::new(-TRAIL_SPACING * k as f32, 0.0);
        }
        let (next, done) =
            came.advance_escape(back, &pose, &around, &free, Vec2::new(1.0, 0.0), 0.0, 0.01);
        assert!(!done && next.stage == EscapeStage::Back, "{next:?}");
    }

    #[test]
    fn a_turn_reaches_the_way_the_tracker_turns() {
        let reach = TurnReach { left: 0.5, right: 2.0 };
        // Left up to half a radian, right up to two; short of behind, only the shorter way
        // counts (the tracker turns that way); nearly behind, either.
        assert!(reach.reaches(0.4) && !reach.reaches(0.6));
        assert!(reach.reaches(-1.9) && !reach.reaches(-2.1));
        assert!(!reach.reaches(1.5), "1.5 rad left is 4.8 rad right, and not the tracker's way");
        assert!(!reach.reaches(-2.9) && !TurnReach { left: 0.5, right: 0.5 }.reaches(3.0));
        assert!(TurnReach { left: 3.5, right: 0.0 }.reaches(-2.9), "the long way, committed");
    }

    #[test]
    fn a_leg_through_a_door_prefers_going_on_through() {
        // Driven west through a door, the next stop north: the way on is to the left of the
        // line to it, back out to the right.
        let north = Vec2::new(0.0, 1.0);
        assert_eq!(side_of(north, Vec2::new(-1.0, 0.0)), Some(Side::Left));
        assert_eq!(side_of(north, Vec2::new(1.0, 0.0)), Some(Side::Right));
        assert_eq!(side_of(north, Vec2::new(f32::NAN, 0.0)), None);
        assert_eq!(side_of(north, Vec2::zeros()), None, "two stops at one place");
    }

    #[test]
    fn it_backs_off_only_along_the_way_it_came() {
        let mut nav = navigator(Vec2::new(5.0, 0.0));
        // Just started: nothing is known behind.
        assert!(!nav.came_from_behind(&Pose2::default()));
        // Came along +x to the origin.
        for (k, p) in nav.trail.iter_mut().enumerate() {
            *p = Vec2::new(-TRAIL_SPACING * k as f32, 0.0);
        }
        assert!(nav.came_from_behind(&Pose2::default()));
        // A quarter turn in place since: behind is where no sensor looked.
        assert!(!nav.came_from_behind(&Pose2::new(0.0, 0.0, 1.57)));
        assert!(!nav.came_from_behind(&Pose2::new(0.0, 0.0, 0.5)));
    }

    #[test]
    fn rejects_empty_route_bad_points_poses_and_config() {
        let start = Pose2::default();
        let e = Navigator::new(Config::paper_robot(), start, Route::new()).expect_err("empty");
        assert_eq!(e, NavigatorError::EmptyRoute);
        assert_eq!(e.field(), "route");
        let bad = Route::from_points(&[Vec2::new(1.0, 0.0), Vec2::new(f32::NAN, 0.0)]);
        let e = Navigator::new(Config::paper_robot(), start, bad.expect("fits")).expect_err("NaN");
        assert_eq!(e, NavigatorError::RoutePoint(1));
        let route = Route::from_points(&[Vec2::new(1.0, 0.0)]).expect("fits");
        let nowhere = Pose2::new(f32::INFINITY, 0.0, 0.0);
        let e = Navigator::new(Config::paper_robot(), nowhere, route.clone()).expect_err("inf");
        assert_eq!(e, NavigatorError::Pose);
        let mut c = Config::paper_robot();
        c.cruise_speed = 0.0;
        let e = Navigator::new(c, start, route.clone()).expect_err("bad");
        assert!(matches!(e, NavigatorError::Config(ConfigError { field: "cruise_speed", .. })));
        let mut nav = Navigator::new(Config::paper_robot(), start, route).expect("valid");
        assert_eq!(nav.set_pose(nowhere), Err(NavigatorError::Pose));
        assert_eq!(nav.set_route(Route::new()), Err(NavigatorError::EmptyRoute));
        assert_eq!(nav.pose(), start, "a refused pose changes nothing");
    }

    #[test]
    fn route_capacity() {
        let points = [Vec2::zeros(); MAX_WAYPOINTS + 1];
        assert_eq!(Route::from_points(&points), Err(RouteFull));
        assert!(Route::from_points(&points[..MAX_WAYPOINTS]).is_ok());
    }

    #[test]
    fn free_space_drives_forward_in_go_to_goal() {
        let mut nav = navigator(Vec2::new(2.0, 0.0));
        let mut frame = SensorFrame::empty();
        frame.encoders = Some(EncoderCounts::new(0, 0));
        let cmd = nav.step(&frame, 0.01);
        assert_eq!(cmd.behavior, Behavior::GoToGoal);
        assert!(cmd.wheels.left > 0.0 && cmd.wheels.left == cmd.wheels.right);
        assert!((cmd.dist_to_goal - 2.0).abs() < 1e-6);
    }

    #[test]
    fn a_wall_ahead_on_the_goal_line_is_gone_round() {
        let mut nav = navigator(Vec2::new(3.0, 0.0));
        let mut frame = SensorFrame::empty();
        // A wall 0.5 m ahead of the front sensors, across all of them and both corners.
        for i in 3..=8 {
            frame.ranges[i] = 0.5 + 0.01 * (8 - i) as f32;
        }
        frame.ranges[2] = 0.72;
        frame.ranges[9] = 0.70;
        let mut cmd = nav.step(&frame, 0.01);
        for _ in 0..5 {
            cmd = nav.step(&frame, 0.01);
        }
        assert!(cmd.events.contains(Events::AT_OBSTACLE));
        assert!(!cmd.events.contains(Events::CLEAR_SHOT));
        // Round one end of it: turning well aside, not on into it.
        assert_eq!(cmd.behavior, Behavior::Blended, "{cmd:?}");
        assert!(cmd.heading_error.abs() > 0.5, "{cmd:?}");
    }

    #[test]
    fn waypoints_are_passed_then_the_goal_reached() {
        let route = Route::from_points(&[Vec2::new(0.1, 0.0), Vec2::new(0.04, 0.0)]).expect("fits");
        let mut nav = Navigator::new(config(), Pose2::default(), route).expect("valid");
        let cmd = nav.step(&SensorFrame::empty(), 0.01);
        assert!(cmd.events.contains(Events::WAYPOINT));
        assert_eq!(cmd.target, 1);
        assert!(cmd.events.contains(Events::AT_GOAL));
        assert_eq!(cmd.behavior, Behavior::AtGoal);
        assert!(nav.is_finished());
    }

    #[test]
    fn compass_offset_is_averaged_at_rest() {
        let route = Route::from_points(&[Vec2::new(2.0, 0.0)]).expect("fits");
        let mut nav =
            Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid");
        let mut frame = SensorFrame::empty();
        // Noisy readings around 1.3 rad while the robot is held still.
        for i in 0..nav.config().compass_calibration_ticks {
            frame.compass = Some(1.3 + if i % 2 == 0 { 0.05 } else { -0.05 });
            let c = nav.step(&frame, 0.01);
            assert!(c.events.contains(Events::CALIBRATING));
            assert_eq!(c.wheels, WheelSpeeds::ZERO);
        }
        frame.compass = Some(1.3);
        let c = nav.step(&frame, 0.01);
        assert!(!c.events.contains(Events::CALIBRATING));
        assert!(nav.pose().heading.abs() < 1e-3, "{:?}", nav.pose());
        // The compass says the robot turned 0.5 rad; with no odometry the estimate follows it.
        frame.compass = Some(1.8);
        for _ in 0..1000 {
            let _ = nav.step(&frame, 0.01);
        }
        assert!((nav.pose().heading - 0.5).abs() < 1e-3, "{:?}", nav.pose());
    }
}
