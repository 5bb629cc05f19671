//! What drives a simulated robot: guidebot's navigator, or IR-SIM's `dash` for peer worlds.
//! Either sees only the robot's sensor frame and answers with a core `Command`.

use guidebot_core::{
    Behavior, Command, Config, ConfigError, Events, FixOutcome, Navigator, NavigatorError, Pose2,
    PositionFix, Route, SensorFrame, Unicycle, Vec2, wrap_angle,
};
use serde::{Deserialize, Serialize};

use crate::kinematic::{Kinematic, KinematicDrive};

/// IR-SIM's `dash` behaviour instead of the navigator: turn towards the goal at `turn_rate`
/// until within `angle_tolerance` of it, drive at `speed · cos(heading error)`, and at the goal
/// turn round for the start again when `shuttle` is set. Like IR-SIM's, it steers by the
/// robot's true pose: it is a scripted peer behaviour, not a navigator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dash {
    /// Top forward speed, m/s.
    pub speed: f32,
    /// Turn rate while turning, rad/s.
    pub turn_rate: f32,
    /// Heading error under which the robot stops turning, rad.
    pub angle_tolerance: f32,
    /// Distance at which a goal counts as reached, m.
    pub goal_threshold: f32,
    /// Whether to shuttle between the start and the goal for ever.
    pub shuttle: bool,
}

impl Default for Dash {
    fn default() -> Self {
        Self {
            speed: 1.0,
            turn_rate: 3.0,
            angle_tolerance: 0.02,
            goal_threshold: 0.1,
            shuttle: true,
        }
    }
}

/// A robot's controller.
#[derive(Debug, Clone)]
pub(crate) enum Controller {
    /// guidebot's navigation core.
    Navigator(Box<Navigator>),
    /// IR-SIM's dash behaviour.
    Dash(Box<DashDriver>),
    /// IR-SIM's dash behaviour for a robot moved by a kinematic model.
    Kinematic(Box<KinematicDrive>),
}

impl Controller {
    /// The scenario's controller for a robot starting at `start` on `route`.
    pub(crate) fn new(
        config: &Config,
        dash: Option<Dash>,
        kinematic: Option<Kinematic>,
        start: Pose2,
        route: Route,
    ) -> Result<Self, ConfigError> {
        Ok(match (dash, kinematic) {
            // Validation gives every kinematic robot a `dash`.
            (Some(params), Some(model)) => {
                Controller::Kinematic(Box::new(KinematicDrive::new(model, params, start, &route)))
            }
            (None, _) => {
                let navigator =
                    Navigator::new(config.clone(), start, route).map_err(|e| match e {
                        NavigatorError::Config(e) => e,
                        e => ConfigError { field: e.field(), problem: e.problem(), sensor: None },
                    })?;
                Controller::Navigator(Box::new(navigator))
            }
            (Some(params), None) => {
                Controller::Dash(Box::new(DashDriver::new(config, params, start, &route)))
            }
        })
    }

    /// One control tick. The navigator sees only the frame; `dash`, like IR-SIM's, steers
    /// by the robot's true pose.
    pub(crate) fn decide(&mut self, frame: &SensorFrame, truth: Pose2, dt: f32) -> Command {
        match self {
            Controller::Navigator(nav) => nav.step(frame, dt),
            Controller::Dash(dash) => dash.step(frame, truth),
            Controller::Kinematic(drive) => drive.decide(truth, dt),
        }
    }

    /// Hands the navigator a position fix; `dash` steers by the true pose and takes none.
    pub(crate) fn observe_fix(&mut self, fix: &PositionFix) -> FixOutcome {
        match self {
            Controller::Navigator(nav) => nav.observe_fix(fix),
            Controller::Dash(_) | Controller::Kinematic(_) => FixOutcome::Invalid,
        }
    }

    /// Whether the robot has reached its final goal and stopped.
    pub(crate) fn is_finished(&self) -> bool {
        match self {
            Controller::Navigator(nav) => nav.is_finished(),
            Controller::Dash(dash) => dash.finished,
            Controller::Kinematic(drive) => drive.finished,
        }
    }

    /// Behavior changes so far.
    pub(crate) fn switches(&self) -> u32 {
        match self {
            Controller::Navigator(nav) => nav.switches(),
            Controller::Dash(_) | Controller::Kinematic(_) => 0,
        }
    }

    /// The controller's pose estimate.
    pub(crate) fn pose(&self) -> Pose2 {
        match self {
            Controller::Navigator(nav) => nav.pose(),
            Controller::Dash(dash) => dash.pose,
            Controller::Kinematic(drive) => drive.pose,
        }
    }

    /// The navigator, if this is one.
    pub(crate) fn navigator(&self) -> Option<&Navigator> {
        match self {
            Controller::Navigator(nav) => Some(nav),
            Controller::Dash(_) | Controller::Kinematic(_) => None,
        }
    }

    /// The kinematic drive, if the robot is moved by a kinematic model.
    pub(crate) fn kinematic(&mut self) -> Option<&mut KinematicDrive> {
        match self {
            Controller::Kinematic(drive) => Some(drive),
            _ => None,
        }
    }
}

/// IR-SIM's `DiffDash`: `v = speed · cos(e)` (never backwards), and `ω = ±turn_rate` unless
/// `|e| < angle_tolerance`, where `e` is the heading error to the goal from the true pose.
#[derive(Debug, Clone)]
pub(crate) struct DashDriver {
    params: Dash,
    config: Config,
    pose: Pose2,
    /// The start, then the route's points.
    points: Vec<Vec2>,
    target: usize,
    forward: bool,
    finished: bool,
}

impl DashDriver {
    fn new(config: &Config, params: Dash, start: Pose2, route: &Route) -> Self {
        let points =
            std::iter::once(start.position()).chain(route.points().iter().copied()).collect();
        Self {
            params,
            config: config.clone(),
            pose: start,
            points,
            target: 1,
            forward: true,
            finished: false,
        }
    }

    fn step(&mut self, _frame: &SensorFrame, truth: Pose2) -> Command {
        self.pose = truth;
        let pose = truth;
        let mut events = Events::empty();
        let mut goal = self.points[self.target];
        if !self.finished && (goal - pose.position()).norm() < self.params.goal_threshold {
            let last = self.points.len() - 1;
            let at_end = if self.forward { self.target == last } else { self.target == 0 };
            if at_end && !self.params.shuttle {
                self.finished = true;
                events |= Events::AT_GOAL;
            } else {
                if at_end {
                    self.forward = !self.forward;
                }
                self.target = if self.forward { self.target + 1 } else { self.target - 1 };
                events |= Events::WAYPOINT;
                goal = self.points[self.target];
            }
        }
        let to_goal = goal - pose.position();
        let error = wrap_angle(to_goal.y.atan2(to_goal.x) - pose.heading);
        let (v, omega) = if self.finished {
            (0.0, 0.0)
        } else {
            let turn = if error.abs() < self.params.angle_tolerance {
                0.0
            } else {
                self.params.turn_rate.copysign(error)
            };
            ((self.params.speed * error.cos()).max(0.0), turn)
        };
        let requested = Unicycle::new(v, omega);
        Command {
            wheels: self.config.motors.realize(&self.config.drive, requested),
            behavior: if self.finished { Behavior::AtGoal } else { Behavior::GoToGoal },
            events,
            transition: None,
            pose,
            target: self.target,
            dist_to_goal: to_goal.norm(),
            desired_heading: wrap_angle(pose.heading + error),
            heading_error: error,
            requested,
            measured: None,
            heading_pid: Default::default(),
            crooked_pid: Default::default(),
        }
    }
}
