//! The runner: the robot's body in a rapier2d world, driven only through the navigator's
//! `Command` and sensed only through its `SensorFrame`, as a real robot's firmware would be.
//!
//! Each control tick: the instruments read the world; the navigator steps; the motors take
//! the set-points; then the physics advances in substeps, each wheel pushing the body at its
//! contact point with a traction-limited force.

use guidebot_core::{
    Behavior, Command, ConfigError, Navigator, Pose2, SensorFrame, SensorKind, WheelSpeeds,
};
use rapier2d::parry::bounding_volume::BoundingVolume;
use rapier2d::parry::query;
use rapier2d::parry::shape::SharedShape;
use rapier2d::prelude::{
    ColliderBuilder, ColliderHandle, MassProperties, PhysicsWorld, Pose, RigidBodyBuilder,
    RigidBodyHandle, Vector,
};

use crate::instruments::Instruments;
use crate::metrics::Metrics;
use crate::motor::Motor;
use crate::raycast::{RayIndex, Shape};
use crate::scenario::Scenario;
use crate::trace::Trace;
use crate::world::{PathMode, Person, vector};

/// Standard gravity, m/s², for the wheels' normal loads.
const GRAVITY: f32 = 9.81;
/// How long the run goes on after the goal is reached, so the robot comes to rest, s.
const SETTLE_TIME: f32 = 0.5;
/// Obstacles farther than this from the robot are not measured for clearance, m.
const CLEARANCE_HORIZON: f32 = 2.0;
/// A yielding person waits rather than step within this distance of the robot, m...
const PERSONAL_SPACE: f32 = 0.5;
/// ...for at most this long, then turns back (walking back and forth) or walks on past it, s...
const PATIENCE: f32 = 3.0;
/// ...though never nearer than this, m (more than a turning footprint sweeps).
const MIN_GAP: f32 = 0.25;

/// A powered wheel: where it touches the floor and which way it rolls, in the robot frame.
#[derive(Debug, Clone, Copy)]
struct Wheel {
    contact: Vector,
    forward: Vector,
    radius: f32,
    friction: f32,
    load: f32,
}

/// A person and the rapier body that carries them.
#[derive(Debug, Clone)]
struct Walker {
    person: Person,
    body: RigidBodyHandle,
    walked: f32,
    waited: f32,
    shape: SharedShape,
}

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
    robot: RigidBodyHandle,
    robot_collider: ColliderHandle,
    footprint: SharedShape,
    wheels: [Wheel; 2],
    motors: [Motor; 2],
    caster_load: f32,
    caster_resistance: f32,
    mass: f32,
    walkers: Vec<Walker>,
    rays: RayIndex,
    moving: Vec<Shape>,
    instruments: Instruments,
    navigator: Navigator,
    tick: u64,
    max_ticks: u64,
    finished_tick: Option<u64>,
    done: bool,
    touching: Vec<ColliderHandle>,
    record: bool,
    trace: Trace,
    tally: Tally,
}

/// Running totals behind [`Metrics`].
#[derive(Debug, Clone)]
struct Tally {
    path_length: f32,
    min_clearance: f32,
    collisions: u32,
    time_in: [f64; Behavior::ALL.len()],
    last_position: Vector,
    waypoints_passed: usize,
}

impl Simulation {
    /// Builds the world of a scenario with the robot at its start pose.
    ///
    /// Fails only if the scenario's configuration is rejected by the navigator (a scenario
    /// read through [`Scenario`]'s loaders has already been checked).
    pub fn new(scenario: &Scenario) -> Result<Self, ConfigError> {
        let s = scenario.clone();
        let navigator = Navigator::new(s.config.clone(), s.start, s.route())?;
        let body = s.body;
        let h = s.control_period / s.physics_substeps as f32;

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = h;
        // One body pushed by wheel forces, contacts only in accidents: one solver iteration
        // and no CCD (the robot moves millimetres a step) cost a quarter of the defaults.
        world.integration_parameters.num_solver_iterations = 1;
        world.integration_parameters.max_ccd_substeps = 0;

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

        let crooked = s.faults.crooked.unwrap_or_default();
        let com = Vector::new(crooked.com_offset[0], crooked.com_offset[1]);
        let inertia = body.mass * (body.length.powi(2) + body.width.powi(2)) / 12.0;
        let start = Pose::new(Vector::new(s.start.x, s.start.y), s.start.heading);
        let (robot, robot_collider) = world.insert(
            RigidBodyBuilder::dynamic()
                .pose(start)
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(com, body.mass, inertia)),
            ColliderBuilder::cuboid(body.length / 2.0, body.width / 2.0).density(0.0).friction(0.3),
        );

        let weight = body.mass * GRAVITY;
        let half_axle = body.axle_length / 2.0;
        // The powered wheels share their load by the centre of mass's lateral offset.
        let left_share = (0.5 + com.y / body.axle_length).clamp(0.05, 0.95);
        let drive_weight = weight * body.drive_load;
        let friction = s.faults.skid.map_or(body.friction, |skid| skid.friction);
        let yaw = crooked.axle_yaw;
        let wheels = [
            Wheel {
                contact: Vector::new(0.0, half_axle),
                forward: Vector::X,
                radius: body.wheel_radius,
                friction,
                load: drive_weight * left_share,
            },
            Wheel {
                contact: Vector::new(0.0, -half_axle),
                forward: Vector::new(yaw.cos(), yaw.sin()),
                radius: body.wheel_radius * (1.0 + crooked.wheel_radius_mismatch),
                friction,
                load: drive_weight * (1.0 - left_share),
            },
        ];
        let tau = s.faults.skid.map_or(body.motor_time_constant, |skid| skid.motor_time_constant);
        let motor = |gain| {
            Motor::new(body.motor_model, tau, body.motor_max_speed, body.motor_stall_speed, gain)
        };
        let motors = [motor(1.0), motor(1.0 + crooked.motor_gain_mismatch)];

        let walkers: Vec<Walker> = s
            .people
            .iter()
            .map(|p| {
                let at = vector(p.position_after(0.0));
                let shape = SharedShape::ball(p.radius);
                let (body, _) = world.insert(
                    RigidBodyBuilder::kinematic_position_based().translation(at),
                    ColliderBuilder::new(shape.clone()).friction(0.3),
                );
                Walker { person: p.clone(), body, walked: 0.0, waited: 0.0, shape }
            })
            .collect();

        let instruments = Instruments::new(
            &s.config.sensors,
            body.ultrasonic_rays,
            body.compass_zero,
            body.ticks_per_rev,
            &s.faults,
            s.seed,
        );
        // Ray casts see nothing until a step has built the broad phase; nothing moves in it.
        world.step();

        let max_ticks = (f64::from(s.duration) / f64::from(s.control_period)).round() as u64;
        let trace =
            Trace { sensor_names: sensor_names(&s), n_people: s.people.len(), ..Trace::default() };
        Ok(Self {
            world,
            robot,
            robot_collider,
            footprint: SharedShape::cuboid(body.length / 2.0, body.width / 2.0),
            wheels,
            motors,
            caster_load: weight * (1.0 - body.drive_load),
            caster_resistance: body.caster_rolling_resistance,
            mass: body.mass,
            moving: walkers
                .iter()
                .map(|w: &Walker| Shape::Circle {
                    centre: vector(w.person.position_after(0.0)),
                    radius: w.person.radius,
                })
                .collect(),
            walkers,
            rays,
            instruments,
            navigator,
            tick: 0,
            max_ticks,
            finished_tick: None,
            done: false,
            touching: Vec::new(),
            record: true,
            trace,
            tally: Tally {
                path_length: 0.0,
                min_clearance: f32::INFINITY,
                collisions: 0,
                time_in: [0.0; Behavior::ALL.len()],
                last_position: Vector::new(s.start.x, s.start.y),
                waypoints_passed: 0,
            },
            scenario: s,
        })
    }

    /// Stops recording the trace (metrics are still kept): for long sweeps and benchmarks.
    pub fn without_trace(mut self) -> Self {
        self.record = false;
        self
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The navigator under test.
    pub fn navigator(&self) -> &Navigator {
        &self.navigator
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * f64::from(self.scenario.control_period)
    }

    /// Where the robot really is.
    pub fn true_pose(&self) -> Pose2 {
        let pose = self.world.bodies[self.robot].position();
        Pose2::new(pose.translation.x, pose.translation.y, pose.rotation.angle())
    }

    /// Where the people are now, m.
    pub fn people_positions(&self) -> Vec<[f32; 2]> {
        self.walkers
            .iter()
            .map(|w| {
                let t = self.world.bodies[w.body].translation();
                [t.x, t.y]
            })
            .collect()
    }

    /// Whether the run is over (goal reached and settled, or the duration spent).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Runs one control tick; returns the navigator's command, or `None` once the run is over.
    pub fn step(&mut self) -> Option<Command> {
        if self.done {
            return None;
        }
        let dt = self.scenario.control_period;
        let pose = *self.world.bodies[self.robot].position();
        let readings = self.read_instruments(&pose);
        let command = self.navigator.step(&readings.frame, dt);
        if self.record {
            self.record_tick(&pose, &command, &readings);
        }
        self.tally.time_in[command.behavior.index()] += f64::from(dt);
        if command.events.contains(guidebot_core::Events::WAYPOINT) {
            self.tally.waypoints_passed += 1;
        }
        let collisions_before = self.tally.collisions;
        self.advance_world(command.wheels);
        if self.record {
            self.trace.collisions.push(self.tally.collisions - collisions_before);
        }
        if self.finished_tick.is_none() && self.navigator.is_finished() {
            self.finished_tick = Some(self.tick);
        }
        let settle = (SETTLE_TIME / dt).round() as u64;
        let settled = self.finished_tick.is_some_and(|t| self.tick >= t + settle);
        self.done = settled || self.tick >= self.max_ticks;
        Some(command)
    }

    /// What the robot's sensors read now, for a controller other than the built-in
    /// navigator (a Python policy, a hardware-in-the-loop test). Each call draws sensor noise.
    pub fn observe(&mut self) -> SensorFrame {
        let pose = *self.world.bodies[self.robot].position();
        self.read_instruments(&pose).frame
    }

    /// Drives the robot one control tick with the given wheel set-points, bypassing the
    /// built-in navigator (pair with [`observe`](Self::observe)). The motors apply their own
    /// limits; nothing is recorded in the trace. Returns `false` once the duration is spent.
    pub fn advance(&mut self, wheels: WheelSpeeds) -> bool {
        if self.tick >= self.max_ticks {
            self.done = true;
            return false;
        }
        self.advance_world(wheels);
        self.done = self.tick >= self.max_ticks;
        true
    }

    /// Contacts between the robot and anything else so far.
    pub fn collisions(&self) -> u32 {
        self.tally.collisions
    }

    fn read_instruments(&mut self, pose: &Pose) -> crate::instruments::Readings {
        let angles = [self.motors[0].angle(), self.motors[1].angle()];
        for (shape, w) in self.moving.iter_mut().zip(&self.walkers) {
            if let Shape::Circle { centre, .. } = shape {
                *centre = self.world.bodies[w.body].translation();
            }
        }
        self.instruments.read(&self.rays, &self.moving, pose, angles)
    }

    /// One control tick of the world: motors, traction, people, physics, contacts, tallies.
    fn advance_world(&mut self, wheels: WheelSpeeds) {
        let dt = self.scenario.control_period;
        self.motors[0].command(wheels.left);
        self.motors[1].command(wheels.right);
        let substeps = self.scenario.physics_substeps;
        let h = dt / substeps as f32;
        let walked_before: Vec<f32> = self.walkers.iter().map(|w| w.walked).collect();
        self.advance_people(dt);
        for k in 1..=substeps {
            let speeds = [self.motors[0].advance(h), self.motors[1].advance(h)];
            self.push_wheels(speeds, h);
            self.move_people(&walked_before, k as f32 / substeps as f32);
            self.world.step();
            self.count_contacts();
        }
        let position = self.world.bodies[self.robot].translation();
        self.tally.path_length += (position - self.tally.last_position).length();
        self.tally.last_position = position;
        self.tally.min_clearance = self.tally.min_clearance.min(self.clearance());
        self.tick += 1;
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
        let estimate = self.navigator.pose();
        let metrics = Metrics {
            reached: self.finished_tick.is_some(),
            waypoints_passed: self.tally.waypoints_passed,
            time: self.finished_tick.unwrap_or(self.tick) as f64
                * f64::from(self.scenario.control_period),
            path_length: self.tally.path_length,
            final_error: ((final_pose.x - goal[0]).powi(2) + (final_pose.y - goal[1]).powi(2))
                .sqrt(),
            estimate_error: ((final_pose.x - estimate.x).powi(2)
                + (final_pose.y - estimate.y).powi(2))
            .sqrt(),
            min_clearance: self.tally.min_clearance,
            collisions: self.tally.collisions,
            behavior_switches: self.navigator.switches(),
            time_in: self.tally.time_in,
            ticks: self.tick,
        };
        Outcome { trace: self.trace, metrics }
    }

    fn record_tick(
        &mut self,
        pose: &Pose,
        command: &Command,
        readings: &crate::instruments::Readings,
    ) {
        let t = &mut self.trace;
        t.time.push(self.tick as f64 * f64::from(self.scenario.control_period));
        t.true_pose.push(Pose2::new(pose.translation.x, pose.translation.y, pose.rotation.angle()));
        t.estimated_pose.push(command.pose);
        t.setpoints.push(command.wheels);
        t.wheel_speeds.push(WheelSpeeds::new(self.motors[0].speed(), self.motors[1].speed()));
        t.behavior.push(command.behavior);
        t.events.push(command.events);
        t.transitions.push(command.transition);
        t.target.push(command.target.min(u8::MAX as usize) as u8);
        t.dist_to_goal.push(command.dist_to_goal);
        t.heading_error.push(command.heading_error);
        let n = t.sensor_names.len();
        t.ranges.extend_from_slice(&readings.frame.ranges[..n]);
        t.true_ranges.extend_from_slice(&readings.true_ranges[..n]);
        t.compass.push(readings.frame.compass.unwrap_or(f32::NAN));
        t.encoders.push(readings.frame.encoders.unwrap_or_default());
        for w in &self.walkers {
            let p = self.world.bodies[w.body].translation();
            t.people.push([p.x, p.y]);
        }
    }

    /// Applies each wheel's traction force and the casters' rolling drag for one substep.
    ///
    /// The force a wheel needs to make the ground at its contact match its rim speed within
    /// the substep (half the robot's mass per wheel) is capped by friction × normal load: a
    /// rim that outruns what the tyre can transmit slips, and the encoder, counting the
    /// wheel's turns, over-counts. Across the wheel the same cap bounds the lateral grip.
    fn push_wheels(&mut self, rim_speeds: [f32; 2], h: f32) {
        let body = &mut self.world.bodies[self.robot];
        body.reset_forces(false);
        body.reset_torques(false);
        let pose = *body.position();
        let share = self.mass / 2.0;
        for (wheel, omega) in self.wheels.iter().zip(rim_speeds) {
            let contact = pose.transform_point(wheel.contact);
            let forward = pose.rotation * wheel.forward;
            let lateral = forward.perp();
            let v = body.velocity_at_point(contact);
            let slip = omega * wheel.radius - v.dot(forward);
            let wanted = forward * (share * slip / h) - lateral * (share * v.dot(lateral) / h);
            let limit = wheel.friction * wheel.load;
            let force =
                if wanted.length() > limit { wanted * (limit / wanted.length()) } else { wanted };
            body.add_force_at_point(force, contact, false);
        }
        let velocity = body.linvel();
        let speed = velocity.length();
        if speed > 1e-6 {
            let drag = (self.caster_resistance * self.caster_load).min(self.mass * speed / h);
            body.add_force(-velocity * (drag / speed), false);
        }
    }

    /// Moves each person on by a tick's walk. A person who yields waits (up to their
    /// patience) rather than step into the robot's personal space, then turns back if they walk
    /// back and forth, or walks on past the robot, never nearer than a minimum gap.
    fn advance_people(&mut self, dt: f32) {
        let robot = *self.world.bodies[self.robot].position();
        for w in &mut self.walkers {
            let p = &w.person;
            let elapsed = self.tick as f32 * dt;
            if elapsed < p.start_delay {
                continue;
            }
            let next = w.walked + p.speed * dt;
            if p.yields {
                let gap = |walked: f32| {
                    let at = Pose::new(vector(p.position_after(walked)), 0.0);
                    query::distance(&robot, self.footprint.as_ref(), &at, w.shape.as_ref())
                        .map_or(0.0, |d| d.distance)
                };
                let (now, then) = (gap(w.walked), gap(next));
                let closing = then < now;
                if !(closing && then < PERSONAL_SPACE) {
                    w.waited = 0.0;
                } else if w.waited < PATIENCE {
                    w.waited += dt;
                    continue;
                } else if p.mode == PathMode::BackAndForth {
                    w.walked = p.turned_back(w.walked);
                    w.waited = 0.0;
                    continue;
                } else if then < MIN_GAP {
                    continue;
                }
            }
            w.walked = next;
        }
    }

    /// Places the people part-way (`fraction` of the tick) from where they were to where
    /// they are going (in a straight line: a person who turned back has not walked the
    /// routine's distance in between).
    fn move_people(&mut self, walked_before: &[f32], fraction: f32) {
        for (w, before) in self.walkers.iter().zip(walked_before) {
            let (from, to) = (
                vector(w.person.position_after(*before)),
                vector(w.person.position_after(w.walked)),
            );
            let at = from + (to - from) * fraction;
            if let Some(body) = self.world.bodies.get_mut(w.body) {
                body.set_next_kinematic_translation(at);
            }
        }
    }

    /// Counts contacts that began this substep.
    fn count_contacts(&mut self) {
        let robot = self.robot_collider;
        let now: Vec<ColliderHandle> = self
            .world
            .narrow_phase
            .contact_pairs_with(robot)
            .filter(|pair| pair.has_any_active_contact())
            .map(|pair| if pair.collider1 == robot { pair.collider2 } else { pair.collider1 })
            .collect();
        let new = now.iter().filter(|c| !self.touching.contains(c)).count();
        self.tally.collisions += new as u32;
        self.touching = now;
    }

    /// The gap between the footprint and the nearest collider within the horizon, m.
    fn clearance(&self) -> f32 {
        let pose = *self.world.bodies[self.robot].position();
        let aabb = self.footprint.compute_aabb(&pose).loosened(CLEARANCE_HORIZON);
        self.world
            .query_pipeline()
            .intersect_aabb_conservative(aabb)
            .filter(|(handle, _)| *handle != self.robot_collider)
            .filter_map(|(_, collider)| {
                query::distance(
                    &pose,
                    self.footprint.as_ref(),
                    collider.position(),
                    collider.shape(),
                )
                .ok()
                .map(|d| d.distance)
            })
            .fold(f32::INFINITY, f32::min)
    }
}

/// `ir0..`, `us0..`, `laser0..` in frame order.
fn sensor_names(s: &Scenario) -> Vec<String> {
    let mut counts = [0usize; 3];
    s.config
        .sensors
        .sensors()
        .iter()
        .map(|sensor| {
            let (kind, slot) = match sensor.kind {
                SensorKind::Infrared(_) => ("ir", 0),
                SensorKind::Ultrasonic => ("us", 1),
                SensorKind::Laser => ("laser", 2),
            };
            counts[slot] += 1;
            format!("{kind}{}", counts[slot] - 1)
        })
        .collect()
}
