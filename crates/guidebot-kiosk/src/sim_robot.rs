//! The simulated robot: the venue's world in guidebot's simulator, driven by a navigator of the
//! kiosk's own through the simulator's sensor frames, as a robot's firmware would drive it.
//!
//! The world lives on between trips (the people walk on while the robot waits); each trip gets
//! a new navigator that starts from the last one's pose estimate, as a robot that stays switched
//! on would. Before the simulator's duration runs out the world is made again with the robot
//! where it stands (the people then start their walks again). Should that fail (a robot
//! touching something cannot be placed there again) the old world runs to its end, and then the
//! robot stands still, its clock going on, and any route it drives is blocked.

use guidebot_core::{BlockReason, Navigator, Pose2, Route, Vec2, WheelSpeeds};
use guidebot_sim::{Override, Scenario, Simulation};

use crate::robot::{Drive, Report, Robot, RobotError};
use crate::venue::{Point, Venue, vec2};

/// Robot time left before a world's duration runs out when it is made again, s (at most half
/// the duration).
const RENEW_MARGIN: f64 = 1.0;
/// After a world could not be made again, control ticks before the next try.
const RENEW_RETRY_TICKS: u32 = 20;

/// A simulated robot in a venue's world.
pub struct SimRobot {
    scenario: Scenario,
    sim: Simulation,
    navigator: Option<Box<Navigator>>,
    /// The pose the next navigator starts from: the last one's estimate.
    estimate: Pose2,
    drive: Drive,
    behavior: Option<guidebot_core::Behavior>,
    /// Robot time asked for but not yet stepped (less than a control period), s.
    carry: f64,
    speed: f32,
    /// Time and contacts of the worlds before this one, and the time that passed after this
    /// one's end, s.
    time_before: f64,
    contacts_before: u32,
    /// Control ticks until a world may be made again (after a failed try).
    renew_wait: u32,
    /// Tries at making the world again, successful or not.
    renewals: u32,
}

impl std::fmt::Debug for SimRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimRobot").field("drive", &self.drive).finish_non_exhaustive()
    }
}

impl SimRobot {
    /// The robot at home in the venue's world.
    pub fn new(venue: &Venue) -> Result<Self, RobotError> {
        let scenario = venue.world.clone();
        let sim = world(&scenario)?;
        Ok(Self {
            estimate: scenario.start,
            scenario,
            sim,
            navigator: None,
            drive: Drive::Idle,
            behavior: None,
            carry: 0.0,
            speed: 0.0,
            time_before: 0.0,
            contacts_before: 0,
            renew_wait: 0,
            renewals: 0,
        })
    }

    /// One control tick.
    fn tick(&mut self) {
        let dt = self.scenario.control_period;
        let duration = f64::from(self.scenario.duration);
        self.renew_wait = self.renew_wait.saturating_sub(1);
        if self.renew_wait == 0 && self.sim.time() + RENEW_MARGIN.min(duration / 2.0) > duration {
            self.renew();
        }
        let before = self.sim.true_pose();
        let mut wheels = WheelSpeeds::ZERO;
        if let Some(navigator) = self.navigator.as_mut() {
            let frame = self.sim.observe();
            let command = navigator.step(&frame, dt);
            wheels = command.wheels;
            self.behavior = Some(command.behavior);
            self.drive = Drive::Driving { target: command.target };
            let ended = if navigator.is_finished() {
                Some(Drive::Finished)
            } else {
                navigator.blockage().map(|b| Drive::Blocked(b.reason))
            };
            if let Some(end) = ended {
                self.end_route(end);
            }
        }
        if !self.sim.advance(wheels) {
            // The world has ended and could not be made again: the robot stands where it ends,
            // its clock goes on, and a route it was driving is blocked.
            self.time_before += f64::from(dt);
            if self.navigator.is_some() {
                self.end_route(Drive::Blocked(BlockReason::Boxed));
            }
        }
        let after = self.sim.true_pose();
        let forward = Vec2::new(before.heading.cos(), before.heading.sin());
        self.speed = (after.position() - before.position()).dot(&forward) / dt;
    }

    /// The navigator is done with its route, so: `end`.
    fn end_route(&mut self, end: Drive) {
        self.drive = end;
        self.estimate = self.current_estimate();
        self.navigator = None;
    }

    /// The same world made again with the robot where it stands, before the simulator's
    /// duration runs out; the navigator drives on.
    fn renew(&mut self) {
        self.renewals += 1;
        let pose = self.sim.true_pose();
        let start = [("start.x", pose.x), ("start.y", pose.y), ("start.heading", pose.heading)]
            .map(|(key, value)| Override::new(key, toml::Value::Float(f64::from(value))));
        // A robot touching something cannot be placed there again: it then stands where the
        // old world ends, and the next try is a while later.
        match self
            .scenario
            .with_overrides(start)
            .map_err(|e| RobotError(e.to_string()))
            .and_then(|s| world(&s))
        {
            Ok(sim) => {
                self.time_before += self.sim.time();
                self.contacts_before += self.sim.collisions();
                self.sim = sim;
            }
            Err(_) => self.renew_wait = RENEW_RETRY_TICKS,
        }
    }

    /// The navigator's estimate if one is driving, else the last one's.
    fn current_estimate(&self) -> Pose2 {
        self.navigator.as_ref().map_or(self.estimate, |n| n.pose())
    }
}

fn world(scenario: &Scenario) -> Result<Simulation, RobotError> {
    Simulation::new(scenario)
        .map(Simulation::without_trace)
        .map_err(|e| RobotError(format!("the simulator rejects the venue's robot: {e}")))
}

impl Robot for SimRobot {
    fn drive(&mut self, route: &[Point]) -> Result<(), RobotError> {
        let points: Vec<Vec2> = route.iter().map(|p| vec2(*p)).collect();
        let route = Route::from_points(&points)
            .map_err(|_| RobotError(format!("a route of {} points is too long", points.len())))?;
        let config = self.scenario.config.clone();
        let navigator = Navigator::new(config, self.current_estimate(), route)
            .map_err(|e| RobotError(format!("{}: {}", e.field(), e.problem())))?;
        self.navigator = Some(Box::new(navigator));
        self.drive = Drive::Driving { target: 0 };
        Ok(())
    }

    fn stop(&mut self) {
        self.estimate = self.current_estimate();
        self.navigator = None;
        self.behavior = None;
        self.drive = Drive::Idle;
    }

    fn advance(&mut self, dt: f64) {
        let period = f64::from(self.scenario.control_period);
        // No time, or no sensible time, passes for a negative or non-finite `dt`.
        if dt.is_finite() && dt > 0.0 {
            self.carry += dt;
        }
        while self.carry >= period {
            self.carry -= period;
            self.tick();
        }
    }

    fn report(&self) -> Report {
        Report {
            time: self.time_before + self.sim.time(),
            pose: self.sim.true_pose(),
            speed: self.speed,
            behavior: self.navigator.as_ref().and(self.behavior),
            drive: self.drive,
            people: self.sim.people_positions(),
            contacts: self.contacts_before + self.sim.collisions(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::status::{Outcome, Phase};

    #[test]
    fn the_world_is_made_again_before_its_duration_runs_out() {
        let mut venue = Venue::builtin("museum").expect("the museum");
        let short = "duration=3".parse().expect("an override");
        venue.world = venue.world.with_overrides([short]).expect("valid");
        let mut robot = SimRobot::new(&venue).expect("simulates");
        robot.drive(&[[7.0, 3.0]]).expect("drives");
        robot.advance(8.0);
        let r = robot.report();
        assert!((r.time - 8.0).abs() < 0.02, "the clock goes on across worlds: {}", r.time);
        assert!(r.pose.x > venue.home.pose.x + 1.5, "the robot drove on: {:?}", r.pose);
        assert!(matches!(r.drive, Drive::Driving { target: 0 }), "{:?}", r.drive);
        assert_eq!(r.people.len(), 3);
    }

    /// The museum's robot in a world of `duration` s that cannot be made again with the robot at
    /// home: its scenario gains a visitor standing there (and a start elsewhere), so a new world
    /// with the robot at home is refused, as one with a robot touching something is. Shorter
    /// than the navigator's compass calibration (0.5 s, standing still), the world ends with
    /// the robot at home.
    fn robot_that_cannot_renew(duration: f32) -> (Venue, SimRobot) {
        let mut venue = Venue::builtin("museum").expect("the museum");
        let short = Override::new("duration", toml::Value::Float(f64::from(duration)));
        venue.world = venue.world.with_overrides([short]).expect("valid");
        let mut robot = SimRobot::new(&venue).expect("simulates");
        let blocked = ["start.y=4.6", "people=[{path = [[1.5, 3.0], [1.5, 3.4]], speed = 0.1}]"]
            .map(|o| o.parse::<Override>().expect("an override"));
        robot.scenario = venue.world.with_overrides(blocked).expect("a valid scenario");
        let home = venue.world.start;
        let at_home = ["start.x", "start.y"]
            .into_iter()
            .zip([home.x, home.y])
            .map(|(k, v)| Override::new(k, toml::Value::Float(f64::from(v))));
        assert!(robot.scenario.with_overrides(at_home).is_err(), "a world at home is refused");
        (venue, robot)
    }

    #[test]
    fn a_world_that_cannot_be_made_again_ends_the_route_and_the_clock_goes_on() {
        let (_, mut robot) = robot_that_cannot_renew(0.4);
        robot.drive(&[[7.0, 3.0]]).expect("drives");
        robot.advance(10.0);
        let r = robot.report();
        assert!((r.time - 10.0).abs() < 0.02, "the clock goes on past the world's end: {}", r.time);
        assert_eq!(r.drive, Drive::Blocked(BlockReason::Boxed));
        assert_eq!((r.behavior, r.speed), (None, 0.0));
        assert!((r.pose.x - 1.5).abs() < 1e-3 && (r.pose.y - 3.0).abs() < 1e-3, "{:?}", r.pose);
        // A try at most every RENEW_RETRY_TICKS ticks, from 0.2 s on.
        let period = f64::from(robot.scenario.control_period);
        let most = (10.0 / period / f64::from(RENEW_RETRY_TICKS)).ceil() as u32 + 1;
        assert!(
            (1..=most).contains(&robot.renewals),
            "{} tries at a new world in 10 s",
            robot.renewals
        );
        // A new route is blocked at once: the robot cannot move.
        robot.drive(&[[7.0, 3.0]]).expect("drives");
        robot.advance(0.2);
        assert_eq!(robot.report().drive, Drive::Blocked(BlockReason::Boxed));
    }

    #[test]
    fn a_trip_in_a_world_that_cannot_be_made_again_ends_and_never_arrives() {
        let (venue, robot) = robot_that_cannot_renew(0.4);
        let mut guide = crate::Guide::new(std::sync::Arc::new(venue), Box::new(robot), 1.0);
        guide.go_to("ammonite").expect("a trip starts");
        // 600 s of robot time, in steps (a frozen clock must not make the loop endless).
        let mut phases = Vec::new();
        let mut steps = 0;
        while steps < 1200 && guide.status().phase == Phase::Going {
            guide.advance(0.5);
            steps += 1;
            phases.push(guide.status().phase);
        }
        let s = guide.status();
        assert_ne!(s.phase, Phase::Going, "still going at {} s: {}", s.time, s.message);
        assert!((s.time - 0.5 * f64::from(steps)).abs() < 0.02, "the clock went on: {}", s.time);
        assert!(s.time <= 1.0, "ended as the world did (at 0.4 s), not at {} s", s.time);
        assert!(!phases.contains(&Phase::Ended(Outcome::Arrived)), "{phases:?}");
        assert!(s.failed, "{:?}: {}", s.phase, s.message);
    }

    #[test]
    fn time_that_is_not_a_sensible_number_does_not_pass() {
        let venue = Venue::builtin("museum").expect("the museum");
        let mut robot = SimRobot::new(&venue).expect("simulates");
        for dt in [f64::INFINITY, f64::NAN, -1.0, f64::NEG_INFINITY] {
            robot.advance(dt);
        }
        assert_eq!(robot.report().time, 0.0);
        robot.advance(0.5);
        assert!((robot.report().time - 0.5).abs() < 0.02);
    }

    #[test]
    fn a_stop_forgets_the_route() {
        let venue = Venue::builtin("museum").expect("the museum");
        let mut robot = SimRobot::new(&venue).expect("simulates");
        robot.drive(&[[7.0, 3.0]]).expect("drives");
        robot.advance(2.0);
        assert!(robot.report().behavior.is_some());
        robot.stop();
        robot.advance(1.0);
        let r = robot.report();
        assert_eq!((r.drive, r.behavior), (Drive::Idle, None));
        assert!(r.speed.abs() < 0.01, "{}", r.speed);
        assert!(robot.drive(&[[1.0, 1.0]; 70]).is_err(), "a route longer than the navigator takes");
    }
}
