//! The guide: one trip at a time to a venue's destinations or home, judged on where the robot
//! really is, and told in words.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

use guidebot_core::{Behavior, BlockReason};

use crate::robot::{Drive, Report, Robot, RobotError};
use crate::routes::{self, Plan};
use crate::status::{Outcome, Phase, Status};
use crate::venue::{Point, Venue};

/// A trip's time limit: this much, s, ...
const LIMIT_BASE: f64 = 30.0;
/// ... plus this many times the route's length at the navigator's cruise speed.
const LIMIT_FACTOR: f64 = 3.0;
/// The path so far keeps a point every this many metres.
const PATH_SPACING: f32 = 0.1;
/// The path so far keeps at most this many points (thinned by half when full).
const PATH_POINTS: usize = 600;
/// A person this near the robot's centre, m, while it is held up, is "in the way".
const IN_THE_WAY: f32 = 1.4;
/// Slower than this, m/s, the robot is held up.
const HELD_UP_SPEED: f32 = 0.05;
/// A trip with less than this left along its route, m, ...
const NEARLY_THERE_DISTANCE: f32 = 1.5;
/// ... or this much of its route behind it is nearly there.
const NEARLY_THERE_PROGRESS: f32 = 0.85;

/// The slowest a guide runs its robot, robot seconds per real second.
pub const MIN_SPEED: f64 = 0.1;
/// The fastest a guide runs its robot, robot seconds per real second.
pub const MAX_SPEED: f64 = 100.0;

/// Where a trip goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The robot's base.
    Home,
    /// The venue's destination of this index.
    Destination(usize),
}

/// Why a trip cannot start.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GuideError {
    /// No destination has this id.
    #[error("no destination `{id}`; the destinations are: {known}")]
    UnknownDestination {
        /// The id asked for.
        id: String,
        /// The venue's ids.
        known: String,
    },
    /// A trip is under way.
    #[error("the robot is on its way to {to}; one trip at a time: press Stop first")]
    Busy {
        /// Where it is going.
        to: String,
    },
    /// The robot refused the route.
    #[error("the robot cannot start: {0}")]
    Robot(#[from] RobotError),
}

/// A trip under way.
#[derive(Debug, Clone)]
struct Trip {
    target: Target,
    plan: Plan,
    start_time: f64,
    limit: f64,
    length: f32,
    /// The trail before the trip: where the robot is if it reaches none of the plan's points.
    trail: Vec<Point>,
    /// How many of the plan's points the robot has reached.
    reached: usize,
    /// Whether the robot has said it is driving this trip's route: until it has, an idle or
    /// finished report is taken as one from before the trip.
    driving: bool,
}

/// The guide of one venue and one robot.
pub struct Guide {
    venue: Arc<Venue>,
    robot: Box<dyn Robot>,
    /// Robot seconds per real second, for the times visitors are told.
    speed: f64,
    trail: Vec<Point>,
    phase: Phase,
    /// The current or last trip.
    trip: Option<Trip>,
    /// Where the robot went on the current or last trip.
    path: Vec<Point>,
    report: Report,
    /// Why the robot is out of order: it panicked. It is asked nothing more.
    fault: Option<String>,
    /// Whether that ended a trip.
    fault_ended_trip: bool,
}

impl std::fmt::Debug for Guide {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Guide").field("phase", &self.phase).finish_non_exhaustive()
    }
}

impl Guide {
    /// A guide for a robot standing at the venue's home; `speed` is how many robot seconds pass
    /// in a real one, clamped to [`MIN_SPEED`]..=[`MAX_SPEED`] (0.1 to 100, as `guidebot
    /// serve --speed` takes it; not a number: 1).
    pub fn new(venue: Arc<Venue>, robot: Box<dyn Robot>, speed: f64) -> Self {
        let report = robot.report();
        let speed = if speed.is_nan() { 1.0 } else { speed.clamp(MIN_SPEED, MAX_SPEED) };
        Self {
            venue,
            robot,
            speed,
            trail: Vec::new(),
            phase: Phase::Ready,
            trip: None,
            path: Vec::new(),
            report,
            fault: None,
            fault_ended_trip: false,
        }
    }

    /// Robot seconds per real second.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The venue.
    pub fn venue(&self) -> &Arc<Venue> {
        &self.venue
    }

    /// Starts a trip to the destination with this id.
    pub fn go_to(&mut self, id: &str) -> Result<(), GuideError> {
        let (index, _) =
            self.venue.destination(id).ok_or_else(|| GuideError::UnknownDestination {
                id: guidebot_sim::scenario::printable(id).chars().take(60).collect(),
                known: self
                    .venue
                    .destinations
                    .iter()
                    .map(|d| d.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        self.start(Target::Destination(index))
    }

    /// Starts a trip home.
    pub fn go_home(&mut self) -> Result<(), GuideError> {
        self.start(Target::Home)
    }

    fn start(&mut self, target: Target) -> Result<(), GuideError> {
        if let (Phase::Going, Some(trip)) = (self.phase, &self.trip) {
            return Err(GuideError::Busy { to: self.name(trip.target) });
        }
        let (waypoints, goal) = match target {
            Target::Home => (&[][..], self.venue.home_position()),
            Target::Destination(i) => {
                let d = &self.venue.destinations[i];
                (&d.waypoints[..], d.position)
            }
        };
        let plan = routes::plan(&self.trail, waypoints, goal);
        match self.with_robot(|robot| robot.drive(&plan.points)) {
            Some(driving) => driving?,
            None => {
                let why = self.fault.as_deref().unwrap_or("a fault");
                return Err(RobotError(format!("it is out of order ({why})")).into());
            }
        }
        let here = [self.report.pose.x, self.report.pose.y];
        let length = routes::length(here, &plan.points);
        self.trip = Some(Trip {
            target,
            limit: LIMIT_BASE + LIMIT_FACTOR * f64::from(length) / self.cruise(),
            start_time: self.report.time,
            length,
            plan,
            trail: self.trail.clone(),
            reached: 0,
            driving: false,
        });
        self.path.clear();
        self.path.push(here);
        self.phase = Phase::Going;
        Ok(())
    }

    /// Stops the robot; a trip under way ends as stopped.
    pub fn stop(&mut self) {
        if let Some(report) = self.with_robot(|robot| {
            robot.stop();
            robot.report()
        }) {
            self.report = report;
        }
        if self.phase == Phase::Going {
            self.phase = Phase::Ended(Outcome::Stopped);
        }
    }

    /// Why the robot is out of order, if it is: it panicked, and is asked nothing more.
    pub fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }

    /// Runs `f` on the robot unless it is out of order; a panic puts it out of order, the
    /// phase [`Outcome::Fault`] (ending a trip under way), and gives `None`.
    fn with_robot<T>(&mut self, f: impl FnOnce(&mut dyn Robot) -> T) -> Option<T> {
        if self.fault.is_some() {
            return None;
        }
        match catch_unwind(AssertUnwindSafe(|| f(self.robot.as_mut()))) {
            Ok(value) => Some(value),
            Err(panic) => {
                let why = panic
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "it panicked".to_owned());
                self.fault = Some(why.chars().take(200).collect());
                self.fault_ended_trip = self.phase == Phase::Going;
                self.phase = Phase::Ended(Outcome::Fault);
                // Told to stop, should it still listen.
                let _ = catch_unwind(AssertUnwindSafe(|| self.robot.stop()));
                None
            }
        }
    }

    /// Lets `dt` seconds of robot time pass and follows the trip (none for a negative or
    /// non-finite `dt`).
    pub fn advance(&mut self, dt: f64) {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        let Some(report) = self.with_robot(|robot| {
            robot.advance(dt);
            robot.report()
        }) else {
            return;
        };
        self.report = report;
        let here = [self.report.pose.x, self.report.pose.y];
        if self.phase != Phase::Going {
            return;
        }
        self.record_path(here);
        let Some(trip) = self.trip.as_mut() else { return };
        // A robot reports driving once it took the route; an idle or finished report before
        // that is from before the trip.
        trip.driving |= matches!(self.report.drive, Drive::Driving { .. });
        let fresh = trip.driving;
        trip.reached = match self.report.drive {
            Drive::Driving { target } => target.max(trip.reached),
            Drive::Finished if fresh => trip.plan.points.len(),
            _ => trip.reached,
        };
        self.trail = match trip.reached.checked_sub(1) {
            Some(k) => trip.plan.trails[k.min(trip.plan.trails.len() - 1)].clone(),
            None => trip.trail.clone(),
        };
        let goal = trip.plan.points.last().copied().unwrap_or(here);
        let elapsed = self.report.time - trip.start_time;
        let outcome = match self.report.drive {
            Drive::Finished if fresh => {
                let off = routes::distance(here, goal);
                Some(if off <= self.venue.arrival_tolerance {
                    Outcome::Arrived
                } else {
                    Outcome::StoppedShort { distance: off }
                })
            }
            Drive::Blocked(reason) => Some(Outcome::Blocked(reason)),
            Drive::Idle if fresh => Some(Outcome::Stopped),
            _ if elapsed > trip.limit => Some(Outcome::TimedOut),
            _ => None,
        };
        if let Some(outcome) = outcome {
            self.phase = Phase::Ended(outcome);
            if outcome != Outcome::Arrived {
                self.with_robot(|robot| robot.stop());
            }
        }
    }

    fn record_path(&mut self, here: Point) {
        if self.path.last().is_some_and(|p| routes::distance(*p, here) < PATH_SPACING) {
            return;
        }
        if self.path.len() >= PATH_POINTS {
            let mut k = 0;
            self.path.retain(|_| {
                k += 1;
                k % 2 == 1
            });
        }
        self.path.push(here);
    }

    /// The navigator's cruise speed (at least 5 cm/s), m/s: what trips are timed by.
    fn cruise(&self) -> f64 {
        f64::from(self.venue.world.config.cruise_speed.max(0.05))
    }

    /// The name of a place, as visitors are told it.
    fn name(&self, target: Target) -> String {
        match target {
            Target::Home => self.venue.home.name.clone(),
            Target::Destination(i) => self.venue.destinations[i].name.clone(),
        }
    }

    fn id(&self, target: Target) -> String {
        match target {
            Target::Home => "home".to_owned(),
            Target::Destination(i) => self.venue.destinations[i].id.clone(),
        }
    }

    /// What the robot is doing, in numbers and in words.
    pub fn status(&self) -> Status {
        let r = &self.report;
        let here = [r.pose.x, r.pose.y];
        let people_radius = |i: usize| self.venue.world.people.get(i).map_or(0.25, |p| p.radius);
        let people: Vec<[f32; 3]> =
            r.people.iter().enumerate().map(|(i, p)| [p[0], p[1], people_radius(i)]).collect();
        let trip = self.trip.as_ref();
        let remaining = trip.map(|t| match self.phase {
            Phase::Ended(Outcome::Arrived) => 0.0,
            _ => routes::length(here, &t.plan.points[t.reached.min(t.plan.points.len())..]),
        });
        let progress = trip.zip(remaining).map(|(t, left)| {
            if t.length <= 0.0 { 1.0 } else { (1.0 - left / t.length).clamp(0.0, 1.0) }
        });
        let going = self.phase == Phase::Going;
        let eta =
            remaining.filter(|_| going).map(|left| f64::from(left) / self.cruise() / self.speed);
        let nearly_there = going
            && (remaining.is_some_and(|left| left < NEARLY_THERE_DISTANCE)
                || progress.is_some_and(|p| p >= NEARLY_THERE_PROGRESS));
        let wait = match eta {
            _ if nearly_there => Some(Wait::NearlyThere),
            Some(eta) => Some(Wait::About(about(eta))),
            None => None,
        };
        let nearest_person =
            r.people.iter().map(|p| routes::distance(*p, here)).fold(f32::INFINITY, f32::min);
        let held_up = r.speed.abs() < HELD_UP_SPEED
            || r.behavior.is_some_and(|b| b != Behavior::GoToGoal && b != Behavior::AtGoal);
        let starting = trip.is_some_and(|t| r.time - t.start_time < 1.0);
        let in_the_way = going && held_up && !starting && nearest_person < IN_THE_WAY;
        let message = self.message(in_the_way, wait.as_ref());
        let eta_text = wait.map(|w| match w {
            Wait::NearlyThere => "Nearly there.".to_owned(),
            Wait::About(time) => format!("About {time} to go."),
        });
        let at = match self.phase {
            Phase::Ready => Some("home".to_owned()),
            Phase::Ended(Outcome::Arrived) => trip.map(|t| self.id(t.target)),
            _ => None,
        };
        Status {
            phase: self.phase,
            failed: self.phase.failed(),
            message,
            destination: trip.map(|t| self.id(t.target)),
            destination_name: trip.map(|t| self.name(t.target)),
            at,
            time: r.time,
            x: r.pose.x,
            y: r.pose.y,
            heading: r.pose.heading,
            speed: r.speed,
            behavior: r.behavior.map(Behavior::name),
            people,
            progress,
            distance_to_go: remaining,
            eta,
            eta_text,
            someone_in_the_way: in_the_way,
            contacts: r.contacts,
            route: trip
                .map(|t| t.plan.points[t.reached.min(t.plan.points.len())..].to_vec())
                .unwrap_or_default(),
            path: self.path.clone(),
        }
    }

    fn message(&self, in_the_way: bool, wait: Option<&Wait>) -> String {
        if let (Some(why), false) = (&self.fault, self.fault_ended_trip) {
            return format!("The robot is out of order ({why}): please ask a member of staff");
        }
        let Some(trip) = &self.trip else {
            return format!("Ready at {} — choose where to go", self.venue.home.name);
        };
        let name = self.name(trip.target);
        let home = trip.target == Target::Home;
        match self.phase {
            Phase::Ready => format!("Ready at {} — choose where to go", self.venue.home.name),
            Phase::Going if in_the_way => "Someone is in the way — waiting".to_owned(),
            Phase::Going => {
                let verb = if home { "Going back to" } else { "Going to" };
                match wait {
                    Some(Wait::NearlyThere) => format!("{verb} {name} — nearly there"),
                    Some(Wait::About(time)) => format!("{verb} {name} — about {time}"),
                    None => format!("{verb} {name}"),
                }
            }
            Phase::Ended(Outcome::Arrived) if home => format!("Back at {name}"),
            Phase::Ended(Outcome::Arrived) => format!("Arrived at {name}"),
            Phase::Ended(Outcome::Stopped) => "Stopped — choose where to go".to_owned(),
            Phase::Ended(Outcome::Blocked(BlockReason::Unreachable)) => {
                format!("Cannot get to {name}: there is no way through")
            }
            Phase::Ended(Outcome::Blocked(BlockReason::Boxed)) => {
                format!("Cannot get to {name}: the robot is hemmed in")
            }
            Phase::Ended(Outcome::TimedOut) => {
                format!("Cannot get to {name}: it is taking too long")
            }
            Phase::Ended(Outcome::StoppedShort { distance }) => {
                format!("The robot stopped {distance:.1} m short of {name}")
            }
            Phase::Ended(Outcome::Fault) => {
                let why = self.fault.as_deref().unwrap_or("a fault");
                format!("Cannot get to {name}: the robot is out of order ({why})")
            }
        }
    }
}

/// How long until the robot gets there, as a visitor is told it.
#[derive(Debug, Clone, PartialEq)]
enum Wait {
    /// Little of the route is left (by distance or progress, whatever the time).
    NearlyThere,
    /// About this long, in words: `40 s`, `a minute`, `2.5 minutes`.
    About(String),
}

/// A waiting time as a visitor is told it: to 5 s (at least 5 s) under a minute, then to the
/// half minute; what would round to 60 s is "a minute".
fn about(seconds: f64) -> String {
    let fives = (seconds / 5.0).round() * 5.0;
    if fives < 60.0 {
        format!("{} s", fives.max(5.0) as u32)
    } else {
        let minutes = (seconds / 30.0).round() / 2.0;
        if minutes <= 1.0 { "a minute".to_owned() } else { format!("{minutes} minutes") }
    }
}

#[cfg(test)]
mod tests;
