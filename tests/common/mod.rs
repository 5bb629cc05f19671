//! A kinematic robot for closed-loop tests of the core without the simulator: ideal wheels
//! with a first-order motor lag, exact encoders and compass, and infrared/ultrasonic ranges
//! ray-cast against circles.

#![allow(dead_code, unreachable_pub)]

use guidebot::core::geometry::unit;
use guidebot::core::{Config, EncoderCounts, Navigator, Pose2, SensorFrame, Vec2, WheelSpeeds};

/// A circular obstacle.
#[derive(Debug, Clone, Copy)]
pub struct Circle {
    pub centre: Vec2,
    pub radius: f32,
}

/// Footprint half-length and half-width of the paper's robot, m.
pub const HALF_LENGTH: f32 = 0.20;
pub const HALF_WIDTH: f32 = 0.18;

/// The ideal robot and the world around it.
pub struct KinematicRobot {
    pub pose: Pose2,
    pub wheels: WheelSpeeds,
    wheel_angle: [f64; 2],
    pub obstacles: Vec<Circle>,
    pub compass_offset: f32,
    /// Motor time constant, s.
    pub lag: f32,
}

impl KinematicRobot {
    pub fn new(pose: Pose2, obstacles: Vec<Circle>) -> Self {
        Self {
            pose,
            wheels: WheelSpeeds::ZERO,
            wheel_angle: [0.0; 2],
            obstacles,
            compass_offset: 0.4,
            lag: 0.059,
        }
    }

    /// What the robot's sensors report now.
    pub fn sense(&self, config: &Config) -> SensorFrame {
        let mut frame = SensorFrame::empty();
        let per_rad = config.ticks_per_rev as f64 / std::f64::consts::TAU;
        frame.encoders = Some(EncoderCounts::new(
            (self.wheel_angle[0] * per_rad).floor() as i32,
            (self.wheel_angle[1] * per_rad).floor() as i32,
        ));
        frame.compass = Some(guidebot::core::wrap_angle(self.pose.heading - self.compass_offset));
        for (i, sensor) in config.sensors.sensors().iter().enumerate() {
            let origin = self.pose.to_world(sensor.pose.position());
            let direction = unit(self.pose.heading + sensor.pose.heading);
            let range = self.cast(origin, direction);
            frame.ranges[i] = if range >= sensor.min_range && range <= sensor.max_range {
                range
            } else {
                f32::NAN
            };
        }
        frame
    }

    /// Distance along a ray to the nearest circle, or infinity.
    pub fn cast(&self, origin: Vec2, direction: Vec2) -> f32 {
        let mut best = f32::INFINITY;
        for c in &self.obstacles {
            let oc = origin - c.centre;
            let b = oc.dot(&direction);
            let disc = b * b - (oc.norm_squared() - c.radius * c.radius);
            if disc >= 0.0 {
                let t = -b - disc.sqrt();
                if t >= 0.0 && t < best {
                    best = t;
                }
            }
        }
        best
    }

    /// Moves the robot for `dt` s with the commanded wheel set-points.
    pub fn advance(&mut self, config: &Config, command: WheelSpeeds, dt: f32) {
        let a = dt / (self.lag + dt);
        self.wheels.left += a * (command.left - self.wheels.left);
        self.wheels.right += a * (command.right - self.wheels.right);
        self.wheel_angle[0] += (self.wheels.left * dt) as f64;
        self.wheel_angle[1] += (self.wheels.right * dt) as f64;
        // Sub-step the exact kinematics so the true path is smooth.
        let n = 4;
        let h = dt / n as f32;
        let u = config.drive.to_unicycle(self.wheels);
        for _ in 0..n {
            let mid = self.pose.heading + u.omega * h / 2.0;
            self.pose.x += u.v * h * mid.cos();
            self.pose.y += u.v * h * mid.sin();
            self.pose.heading = guidebot::core::wrap_angle(self.pose.heading + u.omega * h);
        }
    }

    /// Smallest gap between the footprint and any obstacle, m (negative means contact).
    pub fn clearance(&self) -> f32 {
        self.obstacles
            .iter()
            .map(|c| {
                let p = self.pose.to_local(c.centre);
                let dx = (p.x.abs() - HALF_LENGTH).max(0.0);
                let dy = (p.y.abs() - HALF_WIDTH).max(0.0);
                (dx * dx + dy * dy).sqrt() - c.radius
            })
            .fold(f32::INFINITY, f32::min)
    }
}

/// How a closed-loop run ended.
#[derive(Debug)]
pub struct Run {
    pub finished: bool,
    pub time: f32,
    pub true_error: f32,
    pub min_clearance: f32,
    pub switches: u32,
    pub path: Vec<Pose2>,
}

/// Drives the navigator and robot together until the goal is reached or `timeout` s pass.
pub fn drive(nav: &mut Navigator, robot: &mut KinematicRobot, goal: Vec2, timeout: f32) -> Run {
    let dt = 0.01;
    let config = nav.config().clone();
    let mut time = 0.0;
    let mut min_clearance = f32::INFINITY;
    let mut path = Vec::new();
    let mut settle = 0;
    while time < timeout {
        let frame = robot.sense(&config);
        let command = nav.step(&frame, dt);
        assert!(command.wheels.is_finite(), "non-finite command {command:?}");
        robot.advance(&config, command.wheels, dt);
        min_clearance = min_clearance.min(robot.clearance());
        time += dt;
        if path.len().is_multiple_of(10) {
            path.push(robot.pose);
        }
        if nav.is_finished() {
            // Let the ramp bring the wheels to rest before measuring.
            settle += 1;
            if settle > 100 {
                break;
            }
        }
    }
    Run {
        finished: nav.is_finished(),
        time,
        true_error: (robot.pose.position() - goal).norm(),
        min_clearance,
        switches: nav.switches(),
        path,
    }
}
