//! The robot's instruments as the simulator produces their readings, all from the world's
//! geometry: infrared and ultrasonic range sensors from ray casts, the compass from the true
//! heading, the encoders from the true wheel rotation.
//!
//! Each reading comes from a clean model of its sensor ([`Physics::report`]); the scenario's
//! faults perturb the sensor's own signal on the way in (the infrared's voltage before its
//! ADC, the echo's range), then drop or bias what it reports.

use guidebot_core::sensors::IrCurve;
use guidebot_core::{EncoderCounts, SensorFrame, SensorKind, SensorLayout, wrap_angle};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier2d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::faults::{CompassFaults, Faults, SensorFaults};
use crate::raycast::{Neighbourhood, RayIndex, Shape};

/// A 2D lidar at the robot's centre: `beams` rays spread evenly over `angle_range` centred on
/// the heading (one beam points straight ahead), as IR-SIM's `lidar2d`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Lidar {
    /// Number of rays.
    pub beams: u32,
    /// Nearest valid range, m.
    pub range_min: f32,
    /// Farthest range, m; a ray that hits nothing nearer reads this.
    pub range_max: f32,
    /// Angle from the first ray to the last, rad.
    pub angle_range: f32,
    /// Standard deviation of range noise, m.
    pub noise: f32,
    /// Where the lidar sits on the robot: forward and left of its centre, m, and the angle its
    /// middle ray makes with the heading, rad (IR-SIM's sensor `offset`).
    #[serde(skip_serializing_if = "is_zero")]
    pub offset: [f32; 3],
}

fn is_zero(offset: &[f32; 3]) -> bool {
    *offset == [0.0; 3]
}

impl Default for Lidar {
    fn default() -> Self {
        Self {
            beams: 16,
            range_min: 0.0,
            range_max: 1.5,
            angle_range: 5.890486,
            noise: 0.0,
            offset: [0.0; 3],
        }
    }
}

impl Lidar {
    /// The direction of each ray relative to the heading, rad.
    pub fn angles(&self) -> impl Iterator<Item = f32> + '_ {
        let n = self.beams.max(1);
        (0..n).map(move |i| {
            if n == 1 {
                0.0
            } else {
                -self.angle_range / 2.0 + self.angle_range * i as f32 / (n - 1) as f32
            }
        })
    }
}

/// Full-scale voltage of the 10-bit ADC the infrared sensors are read through, V.
const ADC_FULL_SCALE: f32 = 5.0;
/// Steps of the 10-bit ADC.
const ADC_STEPS: f32 = 1023.0;
/// How far past its max range a ray is cast: a reading may be noisy past the edge.
const CAST_MARGIN: f32 = 1.25;

/// One range sensor as the simulator sees it.
#[derive(Debug, Clone)]
struct RangeSensor {
    origin: Vector,
    /// Ray directions in the robot frame (one for infrared and laser, several across an
    /// ultrasonic cone).
    rays: Vec<Vector>,
    max_range: f32,
    physics: Physics,
}

/// How a range sensor turns a true range into what it reports.
#[derive(Debug, Clone, Copy)]
enum Physics {
    /// A Sharp-style infrared sensor: a voltage by its curve, read through a 10-bit ADC.
    Infrared(IrCurve),
    /// An ultrasonic echo: the range itself, or nothing when no echo comes back.
    Echo,
}

impl Physics {
    /// The clean model: what the sensor reports for the true range `truth` (m) with `signal`
    /// added to its own signal (V for the infrared, m for the echo).
    fn report(self, truth: f32, signal: f32) -> f32 {
        match self {
            Physics::Infrared(curve) => {
                let volts = curve.volts_at_range(truth) + signal;
                let code = (volts.clamp(0.0, ADC_FULL_SCALE) / ADC_FULL_SCALE * ADC_STEPS).round();
                curve.range_from_volts(code * ADC_FULL_SCALE / ADC_STEPS)
            }
            Physics::Echo if truth.is_finite() => truth + signal,
            // No echo comes back: the sensor times out.
            Physics::Echo => f32::NAN,
        }
    }
}

/// Produces a [`SensorFrame`] from the world, tick by tick.
#[derive(Debug, Clone)]
pub(crate) struct Instruments {
    sensors: Vec<RangeSensor>,
    sensor_faults: SensorFaults,
    compass: CompassFaults,
    compass_zero: f32,
    ticks_per_rev: f64,
    quantum: i64,
    lidar: Option<(Lidar, Vec<Vector>)>,
    /// How far from the robot's centre any of its rays can reach, m.
    reach: f32,
    near: Neighbourhood,
    rng: ChaCha8Rng,
    readings: Readings,
}

/// What the instruments read in one tick, and the truth behind the ranges.
#[derive(Debug, Clone)]
pub(crate) struct Readings {
    pub frame: SensorFrame,
    /// True distance along each sensor's axis (nearest over its cone), m; infinite if none.
    pub true_ranges: Vec<f32>,
    /// The lidar's ranges, m (its max range where nothing is hit); empty without a lidar.
    pub lidar: Vec<f32>,
}

impl Instruments {
    pub(crate) fn new(
        layout: &SensorLayout,
        ultrasonic_rays: u32,
        compass_zero: f32,
        ticks_per_rev: f32,
        faults: &Faults,
        lidar: Option<Lidar>,
        seed: u64,
    ) -> Self {
        let sensors = layout
            .sensors()
            .iter()
            .map(|s| {
                let (physics, rays) = match s.kind {
                    SensorKind::Infrared(curve) => (Physics::Infrared(curve), vec![s.pose.heading]),
                    SensorKind::Laser => (Physics::Echo, vec![s.pose.heading]),
                    SensorKind::Ultrasonic => {
                        let n = ultrasonic_rays.max(1);
                        let spread = |i: u32| {
                            if n == 1 { 0.0 } else { s.cone * (i as f32 / (n - 1) as f32 - 0.5) }
                        };
                        (Physics::Echo, (0..n).map(|i| s.pose.heading + spread(i)).collect())
                    }
                };
                RangeSensor {
                    origin: Vector::new(s.pose.x, s.pose.y),
                    rays: rays.into_iter().map(|a| Vector::new(a.cos(), a.sin())).collect(),
                    max_range: s.max_range,
                    physics,
                }
            })
            .collect::<Vec<RangeSensor>>();
        let reach = sensors
            .iter()
            .map(|s| s.origin.length() + s.max_range * CAST_MARGIN)
            .chain(lidar.map(|l| l.offset[0].hypot(l.offset[1]) + l.range_max))
            .fold(0.0, f32::max);
        Self {
            sensors,
            reach,
            near: Neighbourhood::default(),
            sensor_faults: faults.sensors.unwrap_or_default(),
            compass: faults.compass.clone().unwrap_or_default(),
            compass_zero,
            ticks_per_rev: f64::from(ticks_per_rev),
            quantum: i64::from(faults.encoders.map_or(1, |e| e.quantum.max(1))),
            // The rays in the robot's frame: the lidar's mounting angle is added to each.
            lidar: lidar.map(|l| {
                let rays = l.angles().map(|a| a + l.offset[2]);
                (l, rays.map(|a| Vector::new(a.cos(), a.sin())).collect())
            }),
            rng: ChaCha8Rng::seed_from_u64(seed),
            readings: Readings {
                frame: SensorFrame::empty(),
                true_ranges: Vec::with_capacity(layout.len()),
                lidar: Vec::with_capacity(lidar.map_or(0, |l| l.beams as usize)),
            },
        }
    }

    /// Reads every instrument with the robot at `pose` and its wheels turned `wheel_angles`
    /// (rad, left and right) since the start, among the static shapes of `index` and the
    /// `moving` ones (people, other robots) but the one at index `own` (this robot's).
    pub(crate) fn read(
        &mut self,
        index: &RayIndex,
        moving: &[Shape],
        own: Option<usize>,
        pose: &Pose,
        wheel_angles: [f64; 2],
    ) -> &Readings {
        index.prepare(&mut self.near, moving, own, pose.translation, self.reach);
        let cast = |near: &Neighbourhood, origin, dir, max| {
            index.cast_near(near, moving, origin, dir, max)
        };
        let mut frame = SensorFrame::empty();
        self.readings.true_ranges.clear();
        for (i, sensor) in self.sensors.iter().enumerate() {
            let origin = pose.transform_point(sensor.origin);
            let reach = sensor.max_range * CAST_MARGIN;
            let truth = sensor
                .rays
                .iter()
                .filter_map(|dir| cast(&self.near, origin, pose.rotation * *dir, reach))
                .fold(f32::INFINITY, f32::min);
            self.readings.true_ranges.push(truth);
            if i < frame.ranges.len() {
                frame.ranges[i] =
                    measure(&mut self.rng, &self.sensor_faults, sensor.physics, truth);
            }
        }
        frame.compass = Some(self.compass_reading(pose));
        frame.encoders = Some(self.encoder_counts(wheel_angles));
        self.readings.frame = frame;
        self.readings.lidar.clear();
        if let Some((lidar, rays)) = &self.lidar {
            let origin = pose.transform_point(Vector::new(lidar.offset[0], lidar.offset[1]));
            for dir in rays {
                let hit = cast(&self.near, origin, pose.rotation * *dir, lidar.range_max);
                let range = hit.map_or(lidar.range_max, |t| t.max(lidar.range_min));
                let noise =
                    if lidar.noise > 0.0 { lidar.noise * gaussian(&mut self.rng) } else { 0.0 };
                self.readings.lidar.push((range + noise).clamp(lidar.range_min, lidar.range_max));
            }
        }
        &self.readings
    }

    fn compass_reading(&mut self, pose: &Pose) -> f32 {
        let heading = pose.rotation.angle();
        let c = &self.compass;
        let position = pose.translation;
        let disturbance: f32 = c
            .disturbances
            .iter()
            .map(|d| {
                let r = (position - Vector::new(d.centre[0], d.centre[1])).length() / d.radius;
                d.deflection * (-r * r).exp()
            })
            .sum();
        let error = c.bias + c.hard_iron * heading.sin() + disturbance;
        let noise = if c.noise > 0.0 { c.noise * gaussian(&mut self.rng) } else { 0.0 };
        wrap_angle(heading - self.compass_zero + error + noise)
    }

    fn encoder_counts(&self, wheel_angles: [f64; 2]) -> EncoderCounts {
        let per_rad = self.ticks_per_rev / std::f64::consts::TAU;
        let count = |angle: f64| {
            let ticks = (angle * per_rad).floor() as i64;
            // A hardware counter wraps; `as i32` keeps the low 32 bits as it does.
            (ticks.div_euclid(self.quantum) * self.quantum) as i32
        };
        EncoderCounts::new(count(wheel_angles[0]), count(wheel_angles[1]))
    }
}

/// A range sensor's output for a true range: its clean model ([`Physics::report`]) with the
/// sensor faults applied — noise on its signal, a dropout, a bias.
fn measure(rng: &mut ChaCha8Rng, faults: &SensorFaults, physics: Physics, truth: f32) -> f32 {
    let signal = match physics {
        Physics::Infrared(_) => faults.ir_noise * gaussian(rng),
        Physics::Echo if truth.is_finite() => faults.ultrasonic_noise * gaussian(rng),
        Physics::Echo => 0.0,
    };
    let reading = physics.report(truth, signal);
    if faults.dropout > 0.0 && rng.random::<f32>() < faults.dropout {
        return f32::NAN;
    }
    reading + faults.bias
}

fn gaussian(rng: &mut ChaCha8Rng) -> f32 {
    rng.sample(StandardNormal)
}
