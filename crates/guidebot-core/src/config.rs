//! Every threshold, gain and limit of the navigator, with the paper's robot as the default.

use core::fmt;

use crate::footprint::Footprint;
use crate::kinematics::{DiffDrive, MotorLimits};
use crate::pid::PidGains;
use crate::sensors::{GroupRanges, SensorKind, SensorLayout};

/// The paper's fixes for its two field problems, each of which can be switched off to measure
/// what it buys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Mitigations {
    /// Ramp wheel set-points at `wheel_acceleration` instead of stepping them (skid).
    pub ramp: bool,
    /// Correct the wheel-speed difference with the crooked-drive PID (crooked drive).
    pub crooked_drive: bool,
    /// Correct the heading estimate from the compass, and on straight moves from a wall seen
    /// by the side ultrasonic pair (crooked drive; skid). Off means odometry alone.
    pub heading_hold: bool,
}

/// The navigator's configuration: robot, sensors, behaviors, automaton and tracker.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Config {
    /// Wheel radius and axle length, m.
    pub drive: DiffDrive,
    /// Encoder counts per wheel revolution, ticks/rev.
    pub ticks_per_rev: f32,
    /// Top and stall wheel speeds, rad/s.
    pub motors: MotorLimits,
    /// The range sensors, in frame order.
    pub sensors: SensorLayout,
    /// The robot's outline, from which clearances are measured.
    pub footprint: Footprint,
    /// Forward speed when the way is clear, m/s.
    pub cruise_speed: f32,
    /// Near the final goal the speed is at most `approach_gain · distance`, 1/s.
    pub approach_gain: f32,
    /// Forward speed in the unsafe behavior, m/s.
    pub unsafe_speed: f32,
    /// `d_0` (eq. 13): at-goal radius of the final goal, m.
    pub goal_radius: f32,
    /// An intermediary waypoint counts as passed within this distance, m.
    pub pass_radius: f32,
    /// `SR_AOE`: an obstacle nearer the footprint than this raises at-obstacle, m per zone
    /// (`front`: in the path ahead; `corner`: ahead, outside the path; `side`: beside the body).
    pub at_obstacle: GroupRanges,
    /// `SR_UE`: an obstacle nearer than this raises unsafe, m per zone.
    pub unsafe_range: GroupRanges,
    /// `SR_DUE`: an obstacle nearer than this raises double-unsafe, m per zone.
    pub double_unsafe_range: GroupRanges,
    /// Each of the three events above ends only once everything is this much farther than the
    /// range that raised it, m: a reading at a threshold cannot flip the mode each tick.
    pub hysteresis: f32,
    /// Obstacles nearer the footprint than this push the avoid vector (eq. 6), the more the
    /// nearer, m.
    pub avoid_range: f32,
    /// How long a remembered obstacle point is kept when not seen again, s.
    pub memory_time: f32,
    /// `d_FW` (eqs. 11-12): distance kept from a followed wall, from the robot centre, m.
    pub wall_distance: f32,
    /// `α` (eq. 7): weight of go-to-goal in the blended behavior, 0-1.
    pub alpha: f32,
    /// `ε` (eq. 14): how much nearer the goal counts as progress, m.
    pub progress_margin: f32,
    /// Zeno guard: ticks a behavior is held before an ordinary switch, ticks.
    pub min_dwell: u32,
    /// Width of the lane from the robot towards the goal that the clear-shot and blocked
    /// guards look along, m (the robot's width and a margin).
    pub lane_width: f32,
    /// The goal is a clear shot when no obstacle is seen in the lane nearer than this (or
    /// than the goal), m from the robot centre.
    pub clear_distance: f32,
    /// When leaving a followed boundary, the free way towards the goal counts this far at
    /// most: the reach of the sensors, m.
    pub leave_horizon: f32,
    /// Back within this of where a boundary was met, having gone round it, m.
    pub loop_radius: f32,
    /// No net progress (moving `stall_distance`, or that much nearer the goal) for this long
    /// starts the escape manoeuvre, s.
    pub stall_time: f32,
    /// The distance that counts as progress for the stall watchdog, m.
    pub stall_distance: f32,
    /// How far the escape manoeuvre drives towards the most open direction, m.
    pub escape_distance: f32,
    /// Escapes in a row that get the robot nowhere before it reports itself boxed in.
    pub max_escapes: u32,
    /// A followed wall no sensor has seen for this many ticks in a row is given up, ticks.
    pub wall_lost_ticks: u32,
    /// Ramp limit of the wheel set-points, rad/s².
    pub wheel_acceleration: f32,
    /// Heading PID (eq. 17): turn rate in rad/s from heading error in rad.
    pub heading_pid: PidGains,
    /// Crooked-drive PID: wheel-speed difference correction in rad/s from its error in rad/s.
    pub crooked_pid: PidGains,
    /// Time constant of the compass's heading fusion, s.
    pub compass_time_constant: f32,
    /// Ticks held at rest at the start to average the compass's offset (0: use the first
    /// reading), ticks.
    pub compass_calibration_ticks: u32,
    /// Time constant of the side-wall heading fusion on straight moves, s.
    pub wall_time_constant: f32,
    /// A go-to-goal move is straight while its heading error is under this, rad.
    pub straight_tolerance: f32,
    /// Farthest wall the side ultrasonic pair may hold the heading against, m.
    pub wall_hold_range: f32,
    /// Which of the paper's fixes are on.
    pub mitigations: Mitigations,
}

impl Default for Config {
    fn default() -> Self {
        Self::paper_robot()
    }
}

impl Config {
    /// The paper's robot with guidebot's default parameters (docs/design.md, "Default
    /// parameters", gives each one's source).
    pub fn paper_robot() -> Self {
        Self {
            drive: DiffDrive { wheel_radius: 0.05, axle_length: 0.30 },
            ticks_per_rev: 8400.0,
            motors: MotorLimits { max_speed: 9.0, stall_speed: 0.7 },
            sensors: SensorLayout::paper_robot(),
            footprint: Footprint::PAPER_ROBOT,
            cruise_speed: 0.35,
            approach_gain: 1.0,
            unsafe_speed: 0.08,
            goal_radius: 0.05,
            pass_radius: 0.25,
            at_obstacle: GroupRanges { front: 0.60, corner: 0.45, side: 0.25 },
            unsafe_range: GroupRanges { front: 0.22, corner: 0.12, side: 0.08 },
            double_unsafe_range: GroupRanges { front: 0.10, corner: 0.06, side: 0.04 },
            hysteresis: 0.05,
            avoid_range: 0.5,
            memory_time: 4.0,
            wall_distance: 0.45,
            alpha: 0.3,
            progress_margin: 0.10,
            min_dwell: 3,
            lane_width: 0.56,
            clear_distance: 1.0,
            leave_horizon: 1.5,
            loop_radius: 0.6,
            stall_time: 5.0,
            stall_distance: 0.25,
            escape_distance: 0.4,
            max_escapes: 4,
            wall_lost_ticks: 150,
            wheel_acceleration: 20.0,
            heading_pid: PidGains {
                kp: 3.0,
                ki: 0.3,
                kd: 0.15,
                output_limit: 1.5,
                integral_limit: 0.5,
                derivative_filter: 0.03,
            },
            crooked_pid: PidGains {
                kp: 0.3,
                ki: 3.0,
                kd: 0.0,
                output_limit: 1.5,
                integral_limit: 1.0,
                derivative_filter: 0.0,
            },
            compass_time_constant: 0.3,
            compass_calibration_ticks: 50,
            wall_time_constant: 0.2,
            straight_tolerance: 0.1,
            wall_hold_range: 1.5,
            mitigations: Mitigations { ramp: true, crooked_drive: true, heading_hold: true },
        }
    }

    /// Checks every field; the error names the first bad field and what is wrong with it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let mut first = None;
        self.for_each_problem(|e| {
            first.get_or_insert(e);
        });
        first.map_or(Ok(()), Err)
    }

    /// Calls `found` with every bad field and what is wrong with it, in field order (the
    /// sensors' fields sensor by sensor), so a user can fix them all in one go.
    pub fn for_each_problem(&self, found: impl FnMut(ConfigError)) {
        let mut c = Checks(found);
        self.check_drive(&mut c);
        self.check_sensors(&mut c);
        c.check("footprint", self.footprint.is_valid(), "every extent must be a positive number");
        c.positive("cruise_speed", self.cruise_speed);
        c.positive("approach_gain", self.approach_gain);
        c.non_negative("unsafe_speed", self.unsafe_speed);
        c.positive("goal_radius", self.goal_radius);
        c.positive("pass_radius", self.pass_radius);
        self.check_ranges(&mut c);
        c.non_negative("hysteresis", self.hysteresis);
        c.positive("avoid_range", self.avoid_range);
        c.check(
            "memory_time",
            self.memory_time.is_finite() && (0.0..=600.0).contains(&self.memory_time),
            "must be between 0 and 600 s",
        );
        c.positive("wall_distance", self.wall_distance);
        c.check("alpha", (0.0..=1.0).contains(&self.alpha), "must be between 0 and 1");
        c.non_negative("progress_margin", self.progress_margin);
        c.positive("lane_width", self.lane_width);
        c.positive("clear_distance", self.clear_distance);
        c.positive("leave_horizon", self.leave_horizon);
        c.positive("loop_radius", self.loop_radius);
        c.positive("stall_time", self.stall_time);
        c.positive("stall_distance", self.stall_distance);
        c.positive("escape_distance", self.escape_distance);
        c.check("max_escapes", self.max_escapes >= 1, "must be at least 1");
        c.check("wall_lost_ticks", self.wall_lost_ticks >= 1, "must be at least 1");
        c.positive("wheel_acceleration", self.wheel_acceleration);
        c.gains(&pid_fields!("heading_pid"), &self.heading_pid);
        c.gains(&pid_fields!("crooked_pid"), &self.crooked_pid);
        c.non_negative("compass_time_constant", self.compass_time_constant);
        c.non_negative("wall_time_constant", self.wall_time_constant);
        c.check(
            "straight_tolerance",
            (0.0..=core::f32::consts::PI).contains(&self.straight_tolerance),
            "must be between 0 and π",
        );
        c.non_negative("wall_hold_range", self.wall_hold_range);
    }

    /// The drive's, the encoders' and the motors' checks.
    fn check_drive<F: FnMut(ConfigError)>(&self, c: &mut Checks<F>) {
        c.positive("drive.wheel_radius", self.drive.wheel_radius);
        c.positive("drive.axle_length", self.drive.axle_length);
        c.check(
            "ticks_per_rev",
            self.ticks_per_rev.is_finite() && self.ticks_per_rev >= 1.0,
            "must be at least 1",
        );
        c.positive("motors.max_speed", self.motors.max_speed);
        c.non_negative("motors.stall_speed", self.motors.stall_speed);
        c.check(
            "motors.stall_speed",
            self.motors.stall_speed < self.motors.max_speed / 3.0,
            "must be under a third of motors.max_speed",
        );
    }

    /// Each sensor's checks.
    fn check_sensors<F: FnMut(ConfigError)>(&self, c: &mut Checks<F>) {
        let positive = |x: f32| x.is_finite() && x > 0.0;
        let non_negative = |x: f32| x.is_finite() && x >= 0.0;
        for (i, s) in self.sensors.sensors().iter().enumerate() {
            let mut c = Sensor(c, i);
            c.check("sensors.pose", s.pose.is_finite(), "must be finite");
            c.check("sensors.min_range", non_negative(s.min_range), NON_NEGATIVE);
            c.check("sensors.max_range", positive(s.max_range), POSITIVE);
            c.check("sensors.max_range", s.max_range > s.min_range, "must exceed min_range");
            c.check("sensors.weight", non_negative(s.weight), NON_NEGATIVE);
            c.check("sensors.cone", non_negative(s.cone), NON_NEGATIVE);
            if let SensorKind::Infrared(k) = &s.kind {
                c.check("sensors.kind.infrared.scale", positive(k.scale), POSITIVE);
                c.check("sensors.kind.infrared.exponent", positive(k.exponent), POSITIVE);
                let peak = non_negative(k.peak_range);
                c.check("sensors.kind.infrared.peak_range", peak, NON_NEGATIVE);
            }
        }
    }

    /// The range thresholds' checks: each is zero or more, and each zone nests in the next.
    fn check_ranges<F: FnMut(ConfigError)>(&self, c: &mut Checks<F>) {
        let ranges = [
            ("at_obstacle", self.at_obstacle),
            ("unsafe_range", self.unsafe_range),
            ("double_unsafe_range", self.double_unsafe_range),
        ];
        for (field, r) in ranges {
            c.check(
                field,
                [r.front, r.corner, r.side].iter().all(|x| x.is_finite() && *x >= 0.0),
                "every range must be zero or more",
            );
        }
        let nested = |inner: GroupRanges, outer: GroupRanges| {
            inner.front <= outer.front && inner.corner <= outer.corner && inner.side <= outer.side
        };
        c.check(
            "unsafe_range",
            nested(self.unsafe_range, self.at_obstacle),
            "must not exceed at_obstacle",
        );
        c.check(
            "double_unsafe_range",
            nested(self.double_unsafe_range, self.unsafe_range),
            "must not exceed unsafe_range",
        );
    }
}

const POSITIVE: &str = "must be a positive number";
const NON_NEGATIVE: &str = "must be zero or more";

/// The dotted paths of a [`PidGains`]' fields under `$pid`, in [`Checks::gains`]' order.
macro_rules! pid_fields {
    ($pid:literal) => {
        [
            concat!($pid, ".kp"),
            concat!($pid, ".ki"),
            concat!($pid, ".kd"),
            concat!($pid, ".output_limit"),
            concat!($pid, ".integral_limit"),
            concat!($pid, ".derivative_filter"),
        ]
    };
}
use pid_fields;

/// The checks of [`Config::for_each_problem`], reporting each failure to `found`.
struct Checks<F>(F);

/// The checks of one sensor's fields, the `usize`-th of the layout.
struct Sensor<'c, F>(&'c mut Checks<F>, usize);

impl<F: FnMut(ConfigError)> Sensor<'_, F> {
    fn check(&mut self, field: &'static str, ok: bool, problem: &'static str) {
        if !ok {
            (self.0.0)(ConfigError { field, problem, sensor: Some(self.1) });
        }
    }
}

impl<F: FnMut(ConfigError)> Checks<F> {
    fn check(&mut self, field: &'static str, ok: bool, problem: &'static str) {
        if !ok {
            (self.0)(ConfigError { field, problem, sensor: None });
        }
    }

    fn positive(&mut self, field: &'static str, x: f32) {
        self.check(field, x.is_finite() && x > 0.0, POSITIVE);
    }

    fn non_negative(&mut self, field: &'static str, x: f32) {
        self.check(field, x.is_finite() && x >= 0.0, NON_NEGATIVE);
    }

    fn gains(&mut self, fields: &[&'static str; 6], g: &PidGains) {
        let values = [g.kp, g.ki, g.kd, g.output_limit, g.integral_limit, g.derivative_filter];
        for (field, x) in fields.iter().zip(values) {
            if x.is_finite() {
                self.check(field, x >= 0.0, NON_NEGATIVE);
            } else {
                self.check(field, false, "must be finite");
            }
        }
    }
}

/// A configuration value the navigator cannot work with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConfigError {
    /// The field, as a dotted path inside `Config` (e.g. `"drive.wheel_radius"`).
    pub field: &'static str,
    /// What is wrong with it.
    pub problem: &'static str,
    /// For a `sensors.*` field, the sensor's index in the layout.
    pub sensor: Option<usize>,
}

impl ConfigError {
    /// The field's path with the sensor's index, if it has one: `sensors[17].max_range`.
    pub fn path(&self) -> impl fmt::Display + '_ {
        Path(self)
    }
}

/// [`ConfigError::path`].
struct Path<'e>(&'e ConfigError);

impl fmt::Display for Path<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.0;
        match (e.sensor, e.field.strip_prefix("sensors.")) {
            (Some(i), Some(rest)) => write!(f, "sensors[{i}].{rest}"),
            _ => f.write_str(e.field),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path(), self.problem)
    }
}

impl core::error::Error for ConfigError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_robot_is_valid() {
        assert_eq!(Config::paper_robot().validate(), Ok(()));
    }

    #[test]
    fn bad_fields_are_named() {
        let mut c = Config::paper_robot();
        c.drive.wheel_radius = -0.05;
        assert_eq!(c.validate().map_err(|e| e.field), Err("drive.wheel_radius"));
        let mut c = Config::paper_robot();
        c.alpha = f32::NAN;
        assert_eq!(c.validate().map_err(|e| e.field), Err("alpha"));
        let mut c = Config::paper_robot();
        c.unsafe_range.front = 0.9;
        assert_eq!(c.validate().map_err(|e| e.field), Err("unsafe_range"));
        let mut c = Config::paper_robot();
        c.heading_pid.output_limit = f32::INFINITY;
        let e = c.validate().expect_err("an infinite limit");
        assert_eq!((e.field, e.problem), ("heading_pid.output_limit", "must be finite"));
        c.heading_pid.output_limit = 1.0;
        c.crooked_pid.ki = -1.0;
        assert_eq!(c.validate().map_err(|e| e.field), Err("crooked_pid.ki"));
    }

    #[test]
    fn every_problem_is_found_in_field_order_each_once() {
        let mut c = Config::paper_robot();
        c.alpha = 3.0;
        c.cruise_speed = -1.0;
        c.wall_hold_range = f32::NAN;
        // The same problem at two sensors.
        for sensor in &mut c.sensors.sensors_mut()[2..4] {
            sensor.weight = -1.0;
        }
        let mut found = [None; 8];
        let mut n = 0;
        c.for_each_problem(|e| {
            found[n] = Some((e.field, e.sensor));
            n += 1;
        });
        let fields = [
            ("sensors.weight", Some(2)),
            ("sensors.weight", Some(3)),
            ("cruise_speed", None),
            ("alpha", None),
            ("wall_hold_range", None),
        ];
        assert_eq!(found[..n], fields.map(Some));
        assert_eq!(c.validate().map_err(|e| e.field), Err("sensors.weight"));
    }

    #[test]
    fn a_sensor_problem_names_the_sensor() {
        use core::fmt::Write;
        let mut c = Config::paper_robot();
        c.sensors.sensors_mut()[5].max_range = -1.0;
        let e = c.validate().expect_err("a bad range");
        assert_eq!(e.sensor, Some(5));
        let mut text = heapless::String::<64>::new();
        write!(text, "{e}").expect("fits");
        assert_eq!(text, "sensors[5].max_range: must be a positive number");
        let other =
            ConfigError { field: "alpha", problem: "must be between 0 and 1", sensor: None };
        text.clear();
        write!(text, "{}", other.path()).expect("fits");
        assert_eq!(text, "alpha");
    }
}
