//! The runner: robots' bodies in a rapier2d world, each driven only through its controller's
//! `Command` and sensed only through its `SensorFrame`, as a real robot's firmware would be.
//!
//! Each control tick: every robot's instruments read the world and its controller decides;
//! the motors take the set-points; then the physics advances in substeps, each wheel pushing
//! its body at its contact point with a traction-limited force. The first robot is the one a
//! run reports: its trace, its metrics.

use guidebot_core::{Blockage, Command, ConfigError, Navigator, Pose2, SensorFrame, WheelSpeeds};
use rapier2d::prelude::{ColliderBuilder, PhysicsWorld, Pose, Vector};

use crate::avoidance::Avoidance;
use crate::chassis::Chassis;
use crate::crowd::Crowd;
use crate::excitation::ExcitationSignal;
use crate::fixes::FixTally;
use crate::judge::Judge;
use crate::linked::Linked;
use crate::metrics::Metrics;
use crate::raycast::{RayIndex, Shape};
use crate::robot::Robot;
use crate::scenario::Scenario;
use crate::serial::LinkTally;
use crate::tally::Tally;
use crate::trace::Trace;

/// How long the run goes on after the navigator reaches its goal or gives up, so the robot
/// comes to rest, s.
const SETTLE_TIME: f32 = 0.5;

/// The result of a run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Every control tick.
    pub trace: Trace,
    /// The numbers.
    pub metrics: Metrics,
}

/// A simulation of one scenario.
pub struct Simulation {
    scenario: Scenario,
    world: PhysicsWorld,
    chassis: Chassis,
    robots: Vec<Robot>,
    crowd: Crowd,
    rays: RayIndex,
    /// What the sensors see move: the people, then every robot's footprint.
    moving: Vec<Shape>,
    tick: u64,
    max_ticks: u64,
    /// When the first robot's navigator believed it reached its goal.
    finished_tick: Option<u64>,
    /// Where and why it gave up, if it did.
    blockage: Option<Blockage>,
    /// When the run's end came: the navigator finished or gave up, or the judge's goal was met.
    end_tick: Option<u64>,
    done: bool,
    /// Scratch for the robots' poses each tick (kept to spare an allocation a tick).
    poses: Vec<Pose>,
    /// Scratch for where each kinematic robot goes this tick, from where it is.
    paths: Vec<Option<(Pose2, Pose2)>>,
    /// What IR-SIM's `rvo` robots avoid, if any robot steers by it: the fixed obstacles, the
    /// people and the robots (as each decides, where it goes, as IR-SIM steps them in turn).
    avoidance: Option<Avoidance>,
    record: bool,
    /// The trace is cleared before each tick ([`Simulation::latest_tick_only`]).
    latest_only: bool,
    trace: Trace,
    tally: Tally,
    judge: Judge,
    /// What drives the first robot's wheels instead of its controller, if anything.
    excitation: Option<ExcitationSignal>,
}

impl Simulation {
    /// Builds the world of a scenario with the robots at their start poses.
    ///
    /// Fails only if the scenario's configuration is rejected by the navigator (a scenario
    /// read through [`Scenario`]'s loaders has already been checked).
    pub fn new(scenario: &Scenario) -> Result<Self, ConfigError> {
        let s = scenario.clone();
        let body = s.body;
        let h = s.control_period / s.physics_substeps as f32;

        let mut world = physics_world(h);
        let obstacles = s.all_obstacles();
        for (_, obstacle) in &obstacles {
            if let Some((pose, shape)) = obstacle.shape() {
                world.insert_collider(
                    ColliderBuilder::new(shape).position(pose).friction(0.5),
                    None,
                );
            }
        }
        let rays = RayIndex::new(obstacles.iter().filter_map(|(_, o)| Shape::of(o)).collect());

        let chassis = Chassis::of(&s);
        let mut robots = s
            .all_robots()
            .into_iter()
            .zip(s.all_drives())
            .enumerate()
            .map(|(i, (at, drive))| Robot::new(&s, i, &chassis, &mut world, at, drive))
            .collect::<Result<Vec<_>, _>>()?;
        let avoidance = Avoidance::prepare(&mut robots, &obstacles, body.swept_radius(), s.seed);
        let crowd = Crowd::new(&s.people, &mut world);
        let mut moving = crowd.shapes();
        moving.extend(
            robots.iter().map(|r| chassis.footprint_shape(world.bodies[r.body].position())),
        );
        // Colliders become visible to queries once a step has built the broad phase.
        world.step();

        let max_ticks = (f64::from(s.duration) / f64::from(s.control_period)).round() as u64;
        // The navigator stands still by design while it calibrates its compass.
        let calibrates = s.dash.is_none() && s.config.mitigations.heading_hold;
        let calibration_ticks =
            if calibrates { u64::from(s.config.compass_calibration_ticks) } else { 0 };
        let judge = Judge::new(s.success, &s.waypoints, s.goal, calibration_ticks);
        let trace = Trace {
            sensor_names: s.sensor_names(),
            n_people: s.people.len(),
            lidar_beams: s.lidar.map_or(0, |l| l.beams as usize),
            ..Trace::default()
        };
        Ok(Self {
            world,
            chassis,
            robots,
            crowd,
            rays,
            moving,
            tick: 0,
            max_ticks,
            finished_tick: None,
            blockage: None,
            end_tick: None,
            done: false,
            poses: Vec::new(),
            paths: Vec::new(),
            avoidance,
            record: true,
            latest_only: false,
            trace,
            tally: Tally::new(Vector::new(s.start.x, s.start.y)),
            judge,
            excitation: s
                .excitation
                .clone()
                .map(|e| ExcitationSignal::new(e, s.seed, s.control_period)),
            scenario: s,
        })
    }

    /// Stops recording the trace (metrics are still kept): for long sweeps and benchmarks.
    pub fn without_trace(mut self) -> Self {
        self.record = false;
        self
    }

    /// Keeps only the latest tick in the trace, so memory stays the same however long the
    /// run: for a logger that reads each tick as it happens.
    pub fn latest_tick_only(mut self) -> Self {
        self.latest_only = true;
        self
    }

    /// What has been recorded so far, one entry per tick run (empty after
    /// [`without_trace`](Self::without_trace)): a logger can read each tick as it happens.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The first robot's navigator (`None` when the scenario drives robots with `dash`).
    pub fn navigator(&self) -> Option<&Navigator> {
        self.robots[0].controller.navigator()
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * f64::from(self.scenario.control_period)
    }

    /// Where the first robot really is.
    pub fn true_pose(&self) -> Pose2 {
        self.robot_pose(0)
    }

    /// Where every robot really is, the first first.
    pub fn robot_poses(&self) -> Vec<Pose2> {
        (0..self.robots.len()).map(|i| self.robot_pose(i)).collect()
    }

    /// Where the robots after the first really are, in the scenario's order; allocates nothing.
    pub fn other_robot_poses(&self) -> impl ExactSizeIterator<Item = Pose2> + '_ {
        (1..self.robots.len()).map(|i| self.robot_pose(i))
    }

    fn robot_pose(&self, i: usize) -> Pose2 {
        let pose = self.world.bodies[self.robots[i].body].position();
        Pose2::new(pose.translation.x, pose.translation.y, pose.rotation.angle())
    }

    /// Where the people are now, m.
    pub fn people_positions(&self) -> Vec<[f32; 2]> {
        self.crowd.positions(&self.world)
    }

    /// Whether the run is over: the navigator believes it reached its goal or gave up and the robot
    /// settled, the true position met the goal under `success.stop_at_goal = false`, or the
    /// duration is spent.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Runs one control tick; returns the first robot's command, or `None` once the run is
    /// over.
    pub fn step(&mut self) -> Option<Command> {
        if self.done {
            return None;
        }
        let dt = self.scenario.control_period;
        if self.latest_only {
            self.trace.clear();
        }
        self.update_moving();
        if let Some(a) = self.avoidance.as_mut() {
            a.gather(&self.crowd, &self.world, &mut self.robots, dt);
        }
        let now = self.time();
        let mut first = None;
        for i in 0..self.robots.len() {
            let command = self.tick_robot(i, now, dt);
            if i == 0 {
                first = Some(command);
            }
        }
        let command = first?;
        self.tally.time_in[command.behavior.index()] += f64::from(dt);
        if command.events.contains(guidebot_core::Events::WAYPOINT) {
            self.tally.waypoints_passed += 1;
        }
        let collisions_before = self.tally.collisions;
        self.advance_world();
        if self.record {
            self.trace.collisions.push(self.tally.collisions - collisions_before);
        }
        let controller = &self.robots[0].controller;
        if self.finished_tick.is_none() && controller.is_finished() {
            self.finished_tick = Some(self.tick);
        }
        if self.blockage.is_none() {
            self.blockage = controller.navigator().and_then(Navigator::blockage);
        }
        if self.excitation.is_some() {
            // An identification run is its signal for the whole duration.
            self.done = self.tick >= self.max_ticks;
            return Some(command);
        }
        let judged = self.judge.ends_run_at();
        if self.end_tick.is_none() {
            let stopped = self.finished_tick.is_some() || self.blockage.is_some();
            self.end_tick = judged.or(stopped.then_some(self.tick));
        }
        let settle = (SETTLE_TIME / dt).round() as u64;
        let settled = self.end_tick.is_some_and(|t| self.tick >= t + settle);
        self.done = judged.is_some() || settled || self.tick >= self.max_ticks;
        Some(command)
    }

    /// One control tick of robot `i` at time `now`: its instruments read the world, its
    /// controller decides; returns its command (recorded in the trace for the first robot).
    fn tick_robot(&mut self, i: usize, now: f64, dt: f32) -> Command {
        let pose = *self.world.bodies[self.robots[i].body].position();
        let own = Some(self.crowd.len() + i);
        let robot = &mut self.robots[i];
        let angles = [robot.motors[0].angle(), robot.motors[1].angle()];
        let readings = robot.instruments.read(&self.rays, &self.moving, own, &pose, angles);
        let truth = Pose2::new(pose.translation.x, pose.translation.y, pose.rotation.angle());
        if let Some(fixes) = &mut robot.fixes {
            let (controller, tally) = (&mut robot.controller, &mut robot.fix_tally);
            fixes.each_due(truth, dt, |fix| tally.count(controller.observe_fix(&fix)));
        }
        let avoidance = self.avoidance.as_ref();
        let drive = robot.controller.kinematic().filter(|d| d.avoids());
        if let (Some(a), Some(drive)) = (avoidance, drive) {
            a.fill(&mut drive.around, i);
        }
        let mut command = match &mut robot.link {
            None => robot.controller.decide(&readings.frame, truth, dt),
            Some(link) => link.decide(&mut robot.controller, &readings.frame, truth, now, dt),
        };
        // The robots after it see where it goes, as IR-SIM steps its objects in turn.
        if let (Some(a), Some(drive)) = (self.avoidance.as_mut(), robot.controller.kinematic()) {
            let next = drive.next_pose(truth, dt);
            a.moved(i, next, drive.velocity(next.heading));
        }
        if let Some(signal) = self.excitation.as_mut().filter(|_| i == 0) {
            command.wheels = signal.setpoints(self.tick);
        }
        robot.command = command.wheels;
        if i == 0 && self.record {
            let speeds = WheelSpeeds::new(robot.motors[0].speed(), robot.motors[1].speed());
            self.trace.record_tick(self.tick, dt, &pose, &command, readings, speeds);
            self.crowd.record(&self.world, &mut self.trace.people);
        }
        command
    }

    /// What the first robot's sensors read now, for a controller other than the built-in one
    /// (a Python policy, a hardware-in-the-loop test). Each call draws sensor noise.
    pub fn observe(&mut self) -> SensorFrame {
        self.update_moving();
        let pose = *self.world.bodies[self.robots[0].body].position();
        let own = Some(self.crowd.len());
        let robot = &mut self.robots[0];
        let angles = [robot.motors[0].angle(), robot.motors[1].angle()];
        robot.instruments.read(&self.rays, &self.moving, own, &pose, angles).frame
    }

    /// Drives the first robot one control tick with the given wheel set-points, bypassing its
    /// controller (pair with [`observe`](Self::observe)); other robots keep their last
    /// commands. The motors apply their own limits; nothing is recorded in the trace.
    /// Returns `false` once the duration is spent.
    pub fn advance(&mut self, wheels: WheelSpeeds) -> bool {
        if self.tick >= self.max_ticks {
            self.done = true;
            return false;
        }
        self.robots[0].command = wheels;
        self.advance_world();
        self.done = self.tick >= self.max_ticks;
        true
    }

    /// What the serial line did to the first robot's frames so far (`None` without a
    /// `[link]`).
    pub fn link_tally(&self) -> Option<LinkTally> {
        self.robots[0].link.as_ref().map(Linked::tally)
    }

    /// What became of the first robot's position fixes so far (`None` without `[fixes]`).
    pub fn fix_tally(&self) -> Option<FixTally> {
        self.robots[0].fixes.as_ref().map(|_| self.robots[0].fix_tally)
    }

    /// Contacts between the first robot and anything else so far.
    pub fn collisions(&self) -> u32 {
        self.tally.collisions
    }

    /// Runs to the end.
    pub fn run(mut self) -> Outcome {
        while self.step().is_some() {}
        self.finish()
    }

    /// The outcome so far (the trace and metrics of the ticks run).
    pub fn finish(self) -> Outcome {
        let final_pose = self.true_pose();
        let goal = self.scenario.goal;
        let controller = &self.robots[0].controller;
        let estimate = controller.pose();
        let distance =
            |x: f32, y: f32| ((final_pose.x - x).powi(2) + (final_pose.y - y).powi(2)).sqrt();
        let dt = f64::from(self.scenario.control_period);
        let believed_reached = self.finished_tick.is_some();
        let final_error = distance(goal[0], goal[1]);
        let metrics = Metrics {
            success: self.judge.passed(believed_reached, final_error) && self.tally.collisions == 0,
            reached: self.judge.reached(final_error),
            believed_reached,
            blocked: self.blockage,
            waypoints_passed: self.tally.waypoints_passed,
            waypoints_visited: self.judge.visited(),
            time: self.end_tick.unwrap_or(self.tick) as f64 * dt,
            path_length: self.tally.path_length,
            final_error,
            estimate_error: distance(estimate.x, estimate.y),
            min_clearance: self.tally.min_clearance,
            collisions: self.tally.collisions,
            behavior_switches: controller.switches(),
            longest_stop: self.judge.longest_stop_ticks() as f64 * dt,
            time_in: self.tally.time_in,
            ticks: self.tick,
        };
        Outcome { trace: self.trace, metrics }
    }

    /// Moves the shapes the sensors see to where the people and robots are now.
    fn update_moving(&mut self) {
        let people = self.crowd.len();
        self.crowd.update_shapes(&self.world, &mut self.moving[..people]);
        for (shape, robot) in self.moving[people..].iter_mut().zip(&self.robots) {
            self.chassis.place_footprint(shape, self.world.bodies[robot.body].position());
        }
    }

    /// One control tick of the world: motors, traction, people, physics, contacts, tallies.
    fn advance_world(&mut self) {
        let dt = self.scenario.control_period;
        for robot in &mut self.robots {
            robot.motors[0].command(robot.command.left);
            robot.motors[1].command(robot.command.right);
        }
        let substeps = self.scenario.physics_substeps;
        let h = dt / substeps as f32;
        let elapsed = self.tick as f32 * dt;
        self.poses.clear();
        self.poses.extend(self.robots.iter().map(|r| *self.world.bodies[r.body].position()));
        self.crowd.walk(dt, elapsed, &self.poses, &self.chassis.footprint);
        // Where each kinematic robot goes this tick, from where it is.
        let mut paths = std::mem::take(&mut self.paths);
        paths.clear();
        for robot in &mut self.robots {
            let path = robot.controller.kinematic().map(|drive| {
                let p = self.world.bodies[robot.body].position();
                let from = Pose2::new(p.translation.x, p.translation.y, p.rotation.angle());
                (from, drive.advance(from, dt))
            });
            paths.push(path);
        }
        for k in 1..=substeps {
            let fraction = k as f32 / substeps as f32;
            for (robot, path) in self.robots.iter_mut().zip(&paths) {
                let speeds = [robot.motors[0].advance(h), robot.motors[1].advance(h)];
                match path {
                    None => self.chassis.push_wheels(&mut self.world, robot.body, speeds, h),
                    Some((from, to)) => {
                        let turn = guidebot_core::wrap_angle(to.heading - from.heading);
                        let at = Pose::new(
                            Vector::new(
                                from.x + (to.x - from.x) * fraction,
                                from.y + (to.y - from.y) * fraction,
                            ),
                            from.heading + turn * fraction,
                        );
                        self.world.bodies[robot.body].set_next_kinematic_position(at);
                    }
                }
            }
            self.crowd.place(&mut self.world, k as f32 / substeps as f32);
            self.world.step();
            self.tally.count_contacts(&self.world, self.robots[0].collider);
        }
        self.paths = paths;
        // A kinematic robot in contact stops for good, as IR-SIM's `stop` collision mode has it.
        for robot in &mut self.robots {
            let collider = robot.collider;
            if let Some(drive) = robot.controller.kinematic() {
                let touching = self
                    .world
                    .narrow_phase
                    .contact_pairs_with(collider)
                    .any(|pair| pair.has_any_active_contact());
                if touching {
                    drive.stop();
                }
            }
        }
        let robot = &self.robots[0];
        let pose = *self.world.bodies[robot.body].position();
        let moved = self.tally.moved_to(pose.translation);
        self.tally.measure_clearance(&self.world, pose, &self.chassis.footprint, robot.collider);
        let position = pose.translation;
        self.tick += 1;
        if self.end_tick.is_none() {
            self.judge.observe(self.tick, [position.x, position.y], moved, dt);
        }
    }
}

/// An empty world stepping `h` s at a time, without gravity (the floor is the plane).
fn physics_world(h: f32) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = h;
    // Bodies pushed by wheel forces, contacts only in accidents: one solver iteration and
    // no CCD (a robot moves millimetres a step) cost a quarter of the defaults.
    world.integration_parameters.num_solver_iterations = 1;
    world.integration_parameters.max_ccd_substeps = 0;
    world
}
