//! The simulated robot: the venue's world in guidebot's simulator, driven by a navigator of the
//! kiosk's own through the simulator's sensor frames, as a robot's firmware would drive it.
//!
//! The world lives on between trips (the people keep walking); each trip gets a new navigator
//! that starts from the last one's pose estimate, as a robot that stays switched on would.

use guidebot_core::{Navigator, Pose2, Route, Vec2, WheelSpeeds};
use guidebot_sim::{Override, Scenario, Simulation};

use crate::robot::{Drive, Report, Robot, RobotError};
use crate::venue::{Point, Venue, vec2};

/// Robot time left before a world's duration runs out when it is made again, s.
const RENEW_MARGIN: f64 = 1.0;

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
    /// Time and contacts of the worlds before this one.
    time_before: f64,
    contacts_before: u32,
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
        })
    }

    /// One control tick.
    fn tick(&mut self) {
        let dt = self.scenario.control_period;
        if self.sim.time() + RENEW_MARGIN > f64::from(self.scenario.duration) {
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
                self.drive = end;
                self.estimate = navigator.pose();
                self.navigator = None;
            }
        }
        self.sim.advance(wheels);
        let after = self.sim.true_pose();
        let forward = Vec2::new(before.heading.cos(), before.heading.sin());
        self.speed = (after.position() - before.position()).dot(&forward) / dt;
    }

    /// The same world made again with the robot where it stands, before the simulator's
    /// duration runs out; the navigator drives on.
    fn renew(&mut self) {
        let pose = self.sim.true_pose();
        let start = [("start.x", pose.x), ("start.y", pose.y), ("start.heading", pose.heading)]
            .map(|(key, value)| Override::new(key, toml::Value::Float(f64::from(value))));
        // A robot touching something cannot be placed there again: it then stands where the
        // old world ends.
        if let Ok(sim) = self
            .scenario
            .with_overrides(start)
            .map_err(|e| RobotError(e.to_string()))
            .and_then(|s| world(&s))
        {
            self.time_before += self.sim.time();
            self.contacts_before += self.sim.collisions();
            self.sim = sim;
        }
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
        self.carry += dt.max(0.0);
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

impl SimRobot {
    /// The navigator's estimate if one is driving, else the last one's.
    fn current_estimate(&self) -> Pose2 {
        self.navigator.as_ref().map_or(self.estimate, |n| n.pose())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
