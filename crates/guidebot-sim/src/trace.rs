//! What happened at every control tick of a run, column by column.

use guidebot_core::{Behavior, Command, EncoderCounts, Events, Pose2, Transition, WheelSpeeds};
use rapier2d::prelude::Pose;

use crate::instruments::Readings;

/// A run's record: one entry per control tick in every column (ranges and people are
/// flattened row-major: `ranges[tick * n_sensors + sensor]`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Names of the range sensors, in frame order (`ir0`, ..., `us0`, ...).
    pub sensor_names: Vec<String>,
    /// Number of people in the scenario.
    pub n_people: usize,
    /// Simulation time at the tick, s.
    pub time: Vec<f64>,
    /// Where the robot really was.
    pub true_pose: Vec<Pose2>,
    /// Where the navigator believed it was.
    pub estimated_pose: Vec<Pose2>,
    /// Wheel set-points commanded, rad/s.
    pub setpoints: Vec<WheelSpeeds>,
    /// Wheel speeds the motors really turned at, rad/s.
    pub wheel_speeds: Vec<WheelSpeeds>,
    /// Active behavior.
    pub behavior: Vec<Behavior>,
    /// Events that fired.
    pub events: Vec<Events>,
    /// The behavior change of the tick, if any.
    pub transitions: Vec<Option<Transition>>,
    /// Index of the route point being driven to.
    pub target: Vec<u8>,
    /// Navigator's distance to that point, m.
    pub dist_to_goal: Vec<f32>,
    /// Navigator's heading error, rad.
    pub heading_error: Vec<f32>,
    /// Range readings as the navigator received them, m (NaN = no reading).
    pub ranges: Vec<f32>,
    /// True ranges along the sensors' axes, m (infinite = nothing within reach).
    pub true_ranges: Vec<f32>,
    /// Compass readings, rad.
    pub compass: Vec<f32>,
    /// Encoder counts.
    pub encoders: Vec<EncoderCounts>,
    /// Positions of the people, m (`n_people` per tick).
    pub people: Vec<[f32; 2]>,
    /// Contacts between the robot and anything else that began during the tick.
    pub collisions: Vec<u32>,
    /// Rays of the lidar, if the scenario has one.
    pub lidar_beams: usize,
    /// Lidar ranges, m (`lidar_beams` per tick).
    pub lidar: Vec<f32>,
}

impl Trace {
    /// Number of ticks recorded.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Forgets every tick, keeping the layout (sensor names, people, lidar beams) and the
    /// columns' capacity.
    pub fn clear(&mut self) {
        // Destructured, so a column added to the trace cannot be forgotten here.
        let Self {
            sensor_names: _,
            n_people: _,
            lidar_beams: _,
            time,
            true_pose,
            estimated_pose,
            setpoints,
            wheel_speeds,
            behavior,
            events,
            transitions,
            target,
            dist_to_goal,
            heading_error,
            ranges,
            true_ranges,
            compass,
            encoders,
            people,
            collisions,
            lidar,
        } = self;
        time.clear();
        true_pose.clear();
        estimated_pose.clear();
        setpoints.clear();
        wheel_speeds.clear();
        behavior.clear();
        events.clear();
        transitions.clear();
        target.clear();
        dist_to_goal.clear();
        heading_error.clear();
        ranges.clear();
        true_ranges.clear();
        compass.clear();
        encoders.clear();
        people.clear();
        collisions.clear();
        lidar.clear();
    }

    /// Number of range sensors.
    pub fn n_sensors(&self) -> usize {
        self.sensor_names.len()
    }

    /// The range readings of one tick.
    pub fn ranges_at(&self, tick: usize) -> &[f32] {
        let n = self.n_sensors();
        &self.ranges[tick * n..(tick + 1) * n]
    }

    /// The people's positions at one tick.
    pub fn people_at(&self, tick: usize) -> &[[f32; 2]] {
        &self.people[tick * self.n_people..(tick + 1) * self.n_people]
    }

    /// Appends one control tick of the robot: its true pose at `tick` (`dt` s each), what it
    /// commanded, what its sensors read and how fast its wheels turned.
    pub(crate) fn record_tick(
        &mut self,
        tick: u64,
        dt: f32,
        pose: &Pose,
        command: &Command,
        readings: &Readings,
        wheel_speeds: WheelSpeeds,
    ) {
        self.time.push(tick as f64 * f64::from(dt));
        self.true_pose.push(Pose2::new(
            pose.translation.x,
            pose.translation.y,
            pose.rotation.angle(),
        ));
        self.estimated_pose.push(command.pose);
        self.setpoints.push(command.wheels);
        self.wheel_speeds.push(wheel_speeds);
        self.behavior.push(command.behavior);
        self.events.push(command.events);
        self.transitions.push(command.transition);
        self.target.push(command.target.min(u8::MAX as usize) as u8);
        self.dist_to_goal.push(command.dist_to_goal);
        self.heading_error.push(command.heading_error);
        let n = self.sensor_names.len();
        self.ranges.extend_from_slice(&readings.frame.ranges[..n]);
        self.true_ranges.extend_from_slice(&readings.true_ranges[..n]);
        self.compass.push(readings.frame.compass.unwrap_or(f32::NAN));
        self.encoders.push(readings.frame.encoders.unwrap_or_default());
        self.lidar.extend_from_slice(&readings.lidar);
    }

    /// A 64-bit FNV-1a hash of every bit of every column: equal for bit-identical traces.
    pub fn fingerprint(&self) -> u64 {
        let mut h = Fnv::default();
        for name in &self.sensor_names {
            h.bytes(name.as_bytes());
        }
        for t in &self.time {
            h.bytes(&t.to_bits().to_le_bytes());
        }
        for p in self.true_pose.iter().chain(&self.estimated_pose) {
            h.floats(&[p.x, p.y, p.heading]);
        }
        for w in self.setpoints.iter().chain(&self.wheel_speeds) {
            h.floats(&[w.left, w.right]);
        }
        for (b, e) in self.behavior.iter().zip(&self.events) {
            h.bytes(&[b.index() as u8]);
            h.bytes(&e.bits().to_le_bytes());
        }
        h.bytes(&self.target);
        h.floats(&self.dist_to_goal);
        h.floats(&self.heading_error);
        h.floats(&self.ranges);
        h.floats(&self.true_ranges);
        h.floats(&self.compass);
        for e in &self.encoders {
            h.bytes(&e.left.to_le_bytes());
            h.bytes(&e.right.to_le_bytes());
        }
        for p in &self.people {
            h.floats(p);
        }
        for c in &self.collisions {
            h.bytes(&c.to_le_bytes());
        }
        h.floats(&self.lidar);
        h.0
    }
}

/// FNV-1a, 64 bit: simple, stable across platforms and releases.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn floats(&mut self, xs: &[f32]) {
        for x in xs {
            self.bytes(&x.to_bits().to_le_bytes());
        }
    }
}
