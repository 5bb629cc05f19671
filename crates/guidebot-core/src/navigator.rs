//! The navigator: the whole per-tick pipeline a robot runs, over a fixed-capacity route.
//!
//! odometry (eq. 3) + heading fusion -> sensor points -> events -> automaton transition ->
//! the active behavior's vector -> tracker (eqs. 16-18) -> motor limits -> ramp -> crooked-drive
//! compensation -> wheel command.

use crate::automaton::{Behavior, Blockage, Events, Mode, Supervisor, Transition};
use crate::behaviors::{blended, follow_wall, go_to_goal, sliding, wall_points};
use crate::config::{Config, ConfigError};
use crate::geometry::{
    Pose2, Side, Vec2, heading_of, heading_with_norm, length, normalize_with_norm,
};
use crate::heading::{CompassOffset, HeadingFusion};
use crate::kinematics::{Unicycle, WheelSpeeds};
use crate::odometry::{Odometry, WheelTravel};
use crate::pid::PidOutput;
use crate::sensors::{Scan, SensorFrame, SensorGeometry};
use crate::survey::Survey;
use crate::tracker::{HeadingHold, Tracker};

/// How many points a route can hold (waypoints plus the final goal).
pub const MAX_WAYPOINTS: usize = 64;

/// Longest control period the navigator integrates over, s; a longer `dt` is clamped.
pub const MAX_DT: f32 = 1.0;

/// In double-unsafe, the robot crawls away only once it faces within this of away, rad.
const DOUBLE_UNSAFE_ALIGNED: f32 = 0.3;

/// The points to visit, in order: intermediary waypoints, then the final goal (world frame, m).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct Route {
    points: heapless::Vec<Vec2, MAX_WAYPOINTS>,
}

/// The route already holds [`MAX_WAYPOINTS`] points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RouteFull;

impl core::fmt::Display for RouteFull {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "a route holds at most {MAX_WAYPOINTS} points")
    }
}

impl core::error::Error for RouteFull {}

impl Route {
    /// An empty route.
    pub const fn new() -> Self {
        Self { points: heapless::Vec::new() }
    }

    /// A route through `points`, the last being the final goal.
    pub fn from_points(points: &[Vec2]) -> Result<Self, RouteFull> {
        let mut route = Self::new();
        for &p in points {
            route.push(p).map_err(|_| RouteFull)?;
        }
        Ok(route)
    }

    /// Appends a point; a full route hands it back.
    pub fn push(&mut self, point: Vec2) -> Result<(), Vec2> {
        self.points.push(point)
    }

    /// The points in order.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// The final goal.
    pub fn goal(&self) -> Option<Vec2> {
        self.points.last().copied()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the route has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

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
    ticks: u32,
    last_heading_error: f32,
}

impl Navigator {
    /// A navigator for a robot at `start` that will drive `route`.
    ///
    /// Fails if the configuration is invalid or the route is empty or not finite.
    pub fn new(config: Config, start: Pose2, route: Route) -> Result<Self, ConfigError> {
        config.validate()?;
        check_start(&start)?;
        check_route(&route)?;
        let odometry = Odometry::new(start, &config.drive, config.ticks_per_rev);
        Ok(Self {
            sensors: SensorGeometry::new(&config.sensors),
            supervisor: Supervisor::new(config.min_dwell, config.wall_lost_ticks),
            tracker: Tracker::new(&config),
            config,
            route,
            target: 0,
            odometry,
            hold: HeadingHold::default(),
            compass: CompassOffset::default(),
            ticks: 0,
            last_heading_error: 0.0,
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

    /// Replaces the route and starts it from its first point (the pose estimate is kept).
    pub fn set_route(&mut self, route: Route) -> Result<(), ConfigError> {
        check_route(&route)?;
        self.route = route;
        self.target = 0;
        self.supervisor = Supervisor::new(self.config.min_dwell, self.config.wall_lost_ticks);
        self.hold = HeadingHold::default();
        Ok(())
    }

    /// Overrides the pose estimate (e.g. from a beacon at the goal) and calibrates the
    /// compass offset again (the robot is held at rest for `compass_calibration_ticks`).
    pub fn set_pose(&mut self, pose: Pose2) -> Result<(), ConfigError> {
        check_start(&pose)?;
        self.odometry.set_pose(pose);
        self.compass = CompassOffset::default();
        self.ticks = 0;
        self.hold = HeadingHold::default();
        Ok(())
    }

    /// Runs one control tick on this tick's sensor frame; `dt` is the time since the last
    /// tick, s. Never panics; every output is finite and within the motor limits.
    pub fn step(&mut self, frame: &SensorFrame, dt: f32) -> Command {
        let dt = if dt.is_finite() && dt > 0.0 { dt.min(MAX_DT) } else { 0.0 };
        let travel = frame.encoders.and_then(|counts| self.odometry.update(counts));
        let measured = travel.and_then(|travel| self.odometry.wheel_speeds(travel, dt));
        let scan = Scan::new(&self.sensors, frame);
        self.ticks = self.ticks.saturating_add(1);
        if self.calibrating() {
            if let Some(compass) = frame.compass {
                self.compass.collect(compass, self.odometry.pose().heading);
            }
            return self.hold_still(measured, dt);
        }
        self.fuse_heading(frame, &scan, travel, dt);
        let pose = self.odometry.pose();

        let mut events = Events::empty();
        let (mut goal, mut dist) = self.target_and_distance(&pose);
        if self.target + 1 < self.route.len() && dist <= self.config.pass_radius {
            self.target += 1;
            events |= Events::WAYPOINT;
            (goal, dist) = self.target_and_distance(&pose);
            self.supervisor.retarget(dist);
        }
        let final_goal = self.target + 1 == self.route.len();

        let gtg = go_to_goal(&pose, goal);
        // |u_GTG|, computed once: the lane, the guards and the tracker all ask for it.
        let gtg_norm = length(gtg);
        let lane = normalize_with_norm(gtg, gtg_norm);
        let half_width = self.config.lane_width / 2.0;
        let survey = Survey::along(&self.sensors, &scan, lane, half_width);
        // The goal's bearing, only if the clear-shot guard looks at it (the lane is free that
        // far); go-to-goal computes it below if not.
        let lane_open = survey.lane_nearest >= self.config.clear_distance.min(gtg_norm);
        let gtg_bearing = lane_open.then(|| heading_with_norm(gtg, gtg_norm));
        let mut walls =
            self.observe(&scan, &survey, gtg, gtg_norm, gtg_bearing, dist, final_goal, &mut events);
        let transition = self.supervisor.update(&mut events, dist);

        let cruise = self.config.cruise_speed;
        // The avoid vector weighs only some sensors; when none of those sees anything (an
        // ultrasonic sensor alone does, say), back away from the nearest point seen at all.
        // Only the avoiding modes and the sliding test use u_AO: go-to-goal and follow-wall
        // ticks skip its normalization.
        let away = || {
            let ao = survey.avoid();
            if ao != Vec2::zeros() { ao } else { survey.nearest_point.map_or(gtg, |p| -p) }
        };
        let plan = match *self.supervisor.mode() {
            Mode::GoToGoal => {
                let bearing = gtg_bearing.unwrap_or_else(|| heading_with_norm(gtg, gtg_norm));
                Some((gtg, Some(bearing), cruise, false))
            }
            Mode::Blended => {
                Some((blended(gtg, survey.avoid(), self.config.alpha), None, cruise, false))
            }
            Mode::AvoidObstacles => Some((away(), None, cruise, false)),
            Mode::FollowWall(wall) => {
                let u = walls.for_side(&self.sensors, &scan, wall.side, self.config.wall_distance);
                Some((u, None, cruise, false))
            }
            // Too close: back out if the way out is behind.
            Mode::Unsafe(_) => Some((away(), None, self.config.unsafe_speed, false)),
            // Far too close: turn in place to face away, and only then crawl away.
            Mode::DoubleUnsafe(_) => {
                let facing_away = self.last_heading_error.abs() < DOUBLE_UNSAFE_ALIGNED;
                let speed = if facing_away { self.config.unsafe_speed } else { 0.0 };
                Some((away(), None, speed, false))
            }
            Mode::AtGoal | Mode::Blocked(_) => None,
        };
        let out = match plan {
            Some((direction, bearing, speed, reverse)) => {
                let speed =
                    if final_goal { speed.min(self.config.approach_gain * dist) } else { speed };
                let heading = pose.heading;
                let bearing = bearing.unwrap_or_else(|| heading_of(direction));
                self.tracker.track_bearing(
                    &self.config,
                    heading,
                    bearing,
                    speed,
                    reverse,
                    measured,
                    dt,
                )
            }
            None => self.tracker.stop(&self.config, pose.heading, dt),
        };
        self.last_heading_error = out.heading_error;

        Command {
            wheels: out.wheels,
            behavior: self.supervisor.mode().behavior(),
            events,
            transition,
            pose,
            target: self.target,
            dist_to_goal: dist,
            desired_heading: out.desired_heading,
            heading_error: out.heading_error,
            requested: out.requested,
            measured,
            heading_pid: out.heading_pid,
            crooked_pid: out.crooked_pid,
        }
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

    /// Corrects the odometry heading from the wall (on straight moves) or the compass.
    fn fuse_heading(
        &mut self,
        frame: &SensorFrame,
        scan: &Scan,
        travel: Option<WheelTravel>,
        dt: f32,
    ) {
        if !self.config.mitigations.heading_hold {
            return;
        }
        let heading = self.odometry.pose().heading;
        let straight = *self.supervisor.mode() == Mode::GoToGoal
            && self.last_heading_error.abs() < self.config.straight_tolerance;
        let (measured, time_constant) =
            match self.hold.observe(&self.config, &self.sensors, scan, heading, travel, straight) {
                Some(from_wall) => (Some(from_wall), self.config.wall_time_constant),
                None => (self.compass_heading(frame, heading), self.config.compass_time_constant),
            };
        if let Some(measured) = measured {
            let fused = HeadingFusion { time_constant }.fuse(heading, measured, dt);
            self.odometry.set_heading(fused);
        }
    }

    /// The compass reading in the world frame. The offset between the compass's zero and the
    /// world's +x is the mean of the calibration window, or, if no reading came during it, the
    /// offset of the first reading after it.
    fn compass_heading(&mut self, frame: &SensorFrame, heading: f32) -> Option<f32> {
        let raw = frame.compass.filter(|c| c.is_finite())?;
        Some(raw + self.compass.fix(raw, heading))
    }

    /// Raises this tick's obstacle events and makes ready the follow-wall vectors they need.
    #[allow(clippy::too_many_arguments)]
    fn observe(
        &self,
        scan: &Scan,
        survey: &Survey,
        gtg: Vec2,
        gtg_norm: f32,
        gtg_bearing: Option<Option<f32>>,
        dist: f32,
        final_goal: bool,
        events: &mut Events,
    ) -> WallVectors {
        let c = &self.config;
        events.set(Events::AT_GOAL, final_goal && dist <= c.goal_radius);
        let nearest = survey.nearest;
        events.set(Events::AT_OBSTACLE, nearest.any_below(&c.at_obstacle));
        events.set(Events::UNSAFE, nearest.any_below(&c.unsafe_range));
        events.set(Events::DOUBLE_UNSAFE, nearest.any_below(&c.double_unsafe_range));
        let (clear, blocked) = lane_guards(survey.lane_nearest, gtg_norm, gtg_bearing, c);
        events.set(Events::CLEAR_SHOT, clear);
        events.set(Events::BLOCKED, blocked);
        events.set(Events::PROGRESS, self.supervisor.progress(dist, c.progress_margin));

        let following = match self.supervisor.mode() {
            Mode::FollowWall(wall) => Some(wall.side),
            _ => None,
        };
        if let Some(side) = following {
            events.set(Events::WALL_UNSEEN, survey.seen_on(side).is_none());
        }
        if !(events.contains(Events::AT_OBSTACLE) || following.is_some()) {
            return WallVectors::NONE;
        }
        // Seen this tick; each side's vector is computed when first asked for.
        let mut walls = WallVectors::SEEN;
        if following.is_some() || !events.contains(Events::BLOCKED) {
            return walls;
        }
        // A side that sees nothing has no wall to follow, only max-range placeholders.
        let (near_left, near_right) = (survey.seen_on(Side::Left), survey.seen_on(Side::Right));
        let (s, d, ao) = (&self.sensors, c.wall_distance, survey.avoid());
        let (wall_left, wall_right) =
            (walls.for_side(s, scan, Side::Left, d), walls.for_side(s, scan, Side::Right, d));
        let slides = |seen: Option<f32>, wall: Vec2| {
            seen.is_some() && matches!(sliding(gtg, ao, wall), Some((a, b)) if a > 0.0 && b > 0.0)
        };
        let (left, right) = (slides(near_left, wall_left), slides(near_right, wall_right));
        let singular =
            sliding(gtg, ao, wall_left).is_none() && sliding(gtg, ao, wall_right).is_none();
        let nearer = match (near_left, near_right) {
            (Some(l), Some(r)) => Some(if l <= r { Side::Left } else { Side::Right }),
            (Some(_), None) => Some(Side::Left),
            (None, Some(_)) => Some(Side::Right),
            (None, None) => None,
        };
        let chosen = match (left, right) {
            (true, false) => Some(Side::Left),
            (false, true) => Some(Side::Right),
            // Both, or a near-singular [u_GTG u_AO] (obstacle dead ahead on the goal line):
            // follow the side whose sensors see the obstacle nearer, as Sim.I.am does.
            (true, true) => nearer,
            (false, false) if singular => nearer,
            (false, false) => None,
        };
        if let Some(side) = chosen {
            events.insert(Events::sliding(side));
        }
        walls
    }
}

/// This tick's follow-wall vectors for both sides, computed on first use: a tick that follows
/// a wall needs only that side's, and most ticks near an obstacle need none.
#[derive(Debug, Clone, Copy)]
struct WallVectors {
    /// Whether the walls were looked at this tick; if not, every vector is zero.
    seen: bool,
    left: Option<Vec2>,
    right: Option<Vec2>,
}

impl WallVectors {
    /// Not looked at this tick: zero on both sides.
    const NONE: Self = Self { seen: false, left: None, right: None };
    /// Looked at this tick, nothing computed yet.
    const SEEN: Self = Self { seen: true, left: None, right: None };

    /// The follow-wall vector for `side` (zero where the side has no wall points).
    fn for_side(
        &mut self,
        sensors: &SensorGeometry,
        scan: &Scan,
        side: Side,
        wall_distance: f32,
    ) -> Vec2 {
        if !self.seen {
            return Vec2::zeros();
        }
        let slot = match side {
            Side::Left => &mut self.left,
            Side::Right => &mut self.right,
        };
        *slot.get_or_insert_with(|| {
            wall_points(sensors, scan, side)
                .map_or(Vec2::zeros(), |(p1, p2)| follow_wall(p1, p2, side, wall_distance))
        })
    }
}

/// Whether the lane towards the goal is clear, and whether it is blocked, given the nearest
/// point seen in it (`lane_width` wide, from the robot centre towards the goal), the goal's
/// distance `dist` and its bearing (inner `None` for a goal under the robot; outer `None` when
/// the lane is not open as far as `clear_distance`, so the bearing was not needed).
///
/// A seen point in the lane nearer than `clear_distance` spoils the clear shot, one nearer
/// than `blocked_distance` blocks the goal (both capped at the goal's distance). The shot is
/// clear only when the goal is within `clear_bearing` of straight ahead, where the sensors
/// look. DESIGN.md states the clear shot as `u_GTG · u_AO > 0`; with sensors that look ahead,
/// a wall running alongside the lane pulls `u_AO` backwards and that test calls a free lane
/// blocked, so the lane itself is tested.
fn lane_guards(
    lane_nearest: f32,
    dist: f32,
    bearing: Option<Option<f32>>,
    c: &Config,
) -> (bool, bool) {
    let (clear_to, blocked_to) = (c.clear_distance.min(dist), c.blocked_distance.min(dist));
    // `bearing` is `Some` exactly when the lane is open as far as `clear_to`.
    let in_view = |bearing: Option<f32>| bearing.is_some_and(|b| b.abs() <= c.clear_bearing);
    let clear = lane_nearest >= clear_to && bearing.is_some_and(in_view);
    (clear, lane_nearest < blocked_to)
}

fn check_start(pose: &Pose2) -> Result<(), ConfigError> {
    if pose.is_finite() {
        Ok(())
    } else {
        Err(ConfigError { field: "start", problem: "pose must be finite" })
    }
}

fn check_route(route: &Route) -> Result<(), ConfigError> {
    if route.is_empty() {
        return Err(ConfigError { field: "route", problem: "must hold at least one point" });
    }
    if !route.points().iter().all(|p| p.x.is_finite() && p.y.is_finite()) {
        return Err(ConfigError { field: "route", problem: "every point must be finite" });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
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
    fn rejects_empty_route_and_bad_config() {
        let e = Navigator::new(Config::paper_robot(), Pose2::default(), Route::new())
            .expect_err("empty");
        assert_eq!(e.field, "route");
        let mut c = Config::paper_robot();
        c.cruise_speed = 0.0;
        let route = Route::from_points(&[Vec2::new(1.0, 0.0)]).expect("fits");
        assert_eq!(
            Navigator::new(c, Pose2::default(), route).expect_err("bad").field,
            "cruise_speed"
        );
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
    fn wall_ahead_on_the_goal_line_chooses_a_side() {
        let mut nav = navigator(Vec2::new(3.0, 0.0));
        let mut frame = SensorFrame::empty();
        // A wall 0.5 m ahead of the front sensors, slightly nearer on the right.
        for i in 3..=8 {
            frame.ranges[i] = 0.5 + 0.01 * (8 - i) as f32;
        }
        let mut cmd = nav.step(&frame, 0.01);
        for _ in 0..5 {
            cmd = nav.step(&frame, 0.01);
        }
        assert!(cmd.events.contains(Events::AT_OBSTACLE));
        assert_eq!(cmd.behavior, Behavior::FollowWallRight, "{cmd:?}");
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
            nav.step(&frame, 0.01);
        }
        assert!((nav.pose().heading - 0.5).abs() < 1e-3, "{:?}", nav.pose());
    }
}
