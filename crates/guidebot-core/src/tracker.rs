//! The tracker (eqs. 16-18): turns a behavior's reference vector into wheel set-points the
//! motors can follow, plus the paper's two field fixes — the set-point ramp against skid, and
//! the crooked-drive PID against a robot that will not drive straight (the straight-move
//! heading hold that goes with it reads the walls, and lives with the heading's other sources
//! in `heading::hold`).

use crate::config::Config;
use crate::footprint::Footprint;
use crate::geometry::{angle_between, wrap_angle};
use crate::kinematics::{MotorLimits, Unicycle, WheelSpeeds};
use crate::math;
use crate::perception::NearPoints;
use crate::pid::{Pid, PidOutput};
use crate::ramp::Ramp;

/// What the tracker commanded and why.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct TrackerOutput {
    /// Wheel set-points, rad/s: within the motor limits.
    pub wheels: WheelSpeeds,
    /// The unicycle velocity asked for, before motor limits.
    pub requested: Unicycle,
    /// `φ_d` (eq. 17, with atan2), rad in the world frame.
    pub desired_heading: f32,
    /// `wrap(φ_d - φ)`, rad.
    pub heading_error: f32,
    /// The heading PID's update.
    pub heading_pid: PidOutput,
    /// The crooked-drive PID's update (zero when off or stopped).
    pub crooked_pid: PidOutput,
}

/// What the surroundings allow the robot to do this tick: the motion guard's verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MotionLimits {
    /// Fastest forward speed that stops short of what is ahead, m/s.
    pub forward: f32,
    /// Fastest backward speed that stops short of what is remembered behind, m/s.
    pub backward: f32,
    /// Whether a turn to the left (counter-clockwise) sweeps the body clear of everything.
    pub turn_left: bool,
    /// Whether a turn to the right sweeps the body clear of everything.
    pub turn_right: bool,
    /// The remembered points the arc about to be driven is checked against.
    pub arc_points: NearPoints,
}

impl MotionLimits {
    #[cfg(test)]
    /// Nothing in the way.
    pub(crate) const FREE: Self = Self {
        forward: f32::INFINITY,
        backward: f32::INFINITY,
        turn_left: true,
        turn_right: true,
        arc_points: NearPoints::NONE,
    };

    /// Whether a turn towards `sign` (+1 counter-clockwise) is allowed.
    pub(crate) fn turn_allowed(&self, sign: f32) -> bool {
        if sign > 0.0 { self.turn_left } else { self.turn_right }
    }

    /// The velocity to drive instead of `v` m/s and `omega` rad/s: it, or at half the speed,
    /// or the turn alone, whichever first keeps the body clear of the arc points (and the
    /// corners they may hide) for [`ARC_HORIZON`]: a curve that swings a corner into a post is
    /// slowed, then made a turn in place, which the turn guard has checked against the points
    /// themselves.
    pub(crate) fn admit(&self, footprint: &Footprint, v: f32, omega: f32) -> (f32, f32) {
        let clear = |v: f32| {
            self.arc_points
                .with_corners()
                .all(|p| !footprint.arc_hits(p, v, omega, ARC_HORIZON, ARC_MARGIN))
        };
        if v == 0.0 || clear(v) {
            (v, omega)
        } else if clear(v / 2.0) {
            (v / 2.0, omega)
        } else {
            (0.0, omega)
        }
    }
}

/// How far ahead the arc about to be driven is checked, s: the time to brake from cruise at
/// the ramp's rate, and a little more.
pub(crate) const ARC_HORIZON: f32 = 0.4;

/// The least clearance the arc may leave from a near point it comes nearer to, m.
pub(crate) const ARC_MARGIN: f32 = 0.03;

/// A heading error beyond this (rad) commits the turn to one direction...
pub(crate) const COMMIT_ABOVE: f32 = 2.6;
/// ...until the error is back under this, rad.
const RELEASE_BELOW: f32 = 1.6;

/// Heading PID, speed rule, motor limits, ramp and crooked-drive compensation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tracker {
    heading_pid: Pid,
    crooked_pid: Pid,
    ramped: WheelSpeeds,
    /// The direction (+1 counter-clockwise, -1 clockwise) a turn of more than
    /// [`COMMIT_ABOVE`] keeps until it is nearly done; 0 when no turn is committed.
    turn_sign: f32,
}

impl Tracker {
    /// A tracker at rest.
    pub(crate) fn new(config: &Config) -> Self {
        Self {
            heading_pid: Pid::new(config.heading_pid),
            crooked_pid: Pid::new(config.crooked_pid),
            ramped: WheelSpeeds::ZERO,
            turn_sign: 0.0,
        }
    }

    /// [`track_bearing`](Self::track_bearing) given the direction itself (the tests steer by
    /// vectors).
    #[cfg(test)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn track(
        &mut self,
        config: &Config,
        heading: f32,
        direction: crate::geometry::Vec2,
        speed: f32,
        reverse: bool,
        limits: &MotionLimits,
        measured: Option<WheelSpeeds>,
        dt: f32,
    ) -> TrackerOutput {
        let bearing = crate::geometry::heading_of(direction);
        self.track_bearing(config, heading, bearing, speed, reverse, limits, measured, dt)
    }

    /// Tracks `bearing` (robot frame, rad; `None` means "hold the heading") at up to `speed`
    /// m/s.
    ///
    /// `φ_d = φ + atan2(u_y, u_x)` (the bearing); `ω = PID(wrap(φ_d - φ))`; the forward speed is `speed`
    /// scaled by `max(0, cos(φ_d - φ))`, so the robot turns towards a goal behind it before
    /// driving rather than sweeping a wide arc. A turn of more than about 150° keeps the
    /// direction it started in until it is nearly done (the wrapped error flips sign at ±π,
    /// which would turn the robot back and forth on the spot), unless `limits` forbid that way
    /// and allow the other. With `reverse`, a direction behind the robot is backed along
    /// instead (its rear turned to face it). `limits` then cap the speeds, forbid turns that
    /// would sweep the body into something, and slow or stop a curve whose arc would
    /// ([`MotionLimits::admit`]). Then eq. 18, the motor limits (turn first),
    /// the ramp, and the crooked-drive correction from the `measured` wheel speeds.
    #[allow(clippy::too_many_arguments)]
    // Inlined into `Navigator::step`, with `drive`, `MotorLimits::realize` and `Pid::step`,
    // so their outputs stay in registers: a few ns a tick.
    #[inline]
    pub(crate) fn track_bearing(
        &mut self,
        config: &Config,
        heading: f32,
        bearing: Option<f32>,
        speed: f32,
        reverse: bool,
        limits: &MotionLimits,
        measured: Option<WheelSpeeds>,
        dt: f32,
    ) -> TrackerOutput {
        let heading = wrap_angle(heading);
        let relative = bearing.unwrap_or(0.0);
        let backwards = reverse && math::cos(relative) < 0.0;
        let aim = if backwards { relative + core::f32::consts::PI } else { relative };
        let desired_heading = wrap_angle(heading + aim);
        let heading_error = self.committed(angle_between(heading, desired_heading), limits);
        // `update_angle(desired_heading, heading)`, sharing the error.
        let heading_pid = self.heading_pid.update_angle_error(heading_error, heading, dt);
        let speed = math::clamp(speed, 0.0, config.cruise_speed.max(0.0));
        let along = speed * math::cos(heading_error).max(0.0);
        let v = match bearing {
            None => 0.0,
            Some(_) if backwards => -along.min(limits.backward.max(0.0)),
            Some(_) => along.min(limits.forward.max(0.0)),
        };
        let omega = heading_pid.output;
        let omega = if omega != 0.0 && !limits.turn_allowed(omega) { 0.0 } else { omega };
        let (v, omega) = limits.admit(&config.footprint, v, omega);
        let requested = Unicycle::new(v, omega);
        let target = config.motors.realize(&config.drive, requested);
        // Going faster than the guard allows: stop first, turn with what is left.
        let moving = (self.ramped.left + self.ramped.right) / 2.0 * config.drive.wheel_radius;
        let brake = moving > limits.forward || -moving > limits.backward;
        let (wheels, crooked_pid) = self.drive(config, target, measured, brake, dt);
        TrackerOutput {
            wheels,
            requested,
            desired_heading,
            heading_error,
            heading_pid,
            crooked_pid,
        }
    }

    /// The heading error to steer by: `error` itself, or, while a large turn is committed, the
    /// same error measured the committed way round.
    fn committed(&mut self, error: f32, limits: &MotionLimits) -> f32 {
        let magnitude = error.abs();
        if magnitude < RELEASE_BELOW {
            self.turn_sign = 0.0;
            return error;
        }
        if self.turn_sign == 0.0 && magnitude > COMMIT_ABOVE {
            self.turn_sign = if error >= 0.0 { 1.0 } else { -1.0 };
        }
        if self.turn_sign == 0.0 {
            return error;
        }
        if !limits.turn_allowed(self.turn_sign) && limits.turn_allowed(-self.turn_sign) {
            self.turn_sign = -self.turn_sign;
        }
        if error * self.turn_sign < 0.0 {
            error + self.turn_sign * core::f32::consts::TAU
        } else {
            error
        }
    }

    /// Brings the wheels to rest (through the ramp when it is on), holding nothing.
    pub(crate) fn stop(&mut self, config: &Config, heading: f32, dt: f32) -> TrackerOutput {
        self.heading_pid.reset();
        self.turn_sign = 0.0;
        let heading = wrap_angle(heading);
        let (wheels, crooked_pid) = self.drive(config, WheelSpeeds::ZERO, None, false, dt);
        TrackerOutput {
            wheels,
            requested: Unicycle::default(),
            desired_heading: heading,
            heading_error: 0.0,
            heading_pid: PidOutput::default(),
            crooked_pid,
        }
    }

    /// Ramp (braking first when `brake`), then crooked-drive compensation, then the final
    /// motor-limit clamp.
    #[inline]
    fn drive(
        &mut self,
        config: &Config,
        target: WheelSpeeds,
        measured: Option<WheelSpeeds>,
        brake: bool,
        dt: f32,
    ) -> (WheelSpeeds, PidOutput) {
        let (max, stall) = config.motors.bounds();
        self.ramped = if config.mitigations.ramp {
            let ramp = Ramp { max_rate: config.wheel_acceleration };
            let stepped = if brake {
                ramp.brake_wheels(self.ramped, target, dt)
            } else {
                ramp.step_wheels(self.ramped, target, dt)
            };
            WheelSpeeds::new(
                MotorLimits::enforce_towards_within(stepped.left, target.left, max, stall),
                MotorLimits::enforce_towards_within(stepped.right, target.right, max, stall),
            )
        } else {
            target
        };
        let base = self.ramped;
        let stopped = base == WheelSpeeds::ZERO;
        let crooked = match measured {
            Some(m) if config.mitigations.crooked_drive && !stopped && m.is_finite() => {
                self.crooked_pid.update(base.right - base.left, m.right - m.left, dt)
            }
            _ => {
                if stopped {
                    self.crooked_pid.reset();
                }
                PidOutput::default()
            }
        };
        let half = crooked.output / 2.0;
        let wheels = WheelSpeeds::new(
            MotorLimits::enforce_within(base.left - half, max, stall),
            MotorLimits::enforce_within(base.right + half, max, stall),
        );
        (wheels, crooked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    #[test]
    fn drives_towards_the_direction_and_respects_limits() {
        let config = Config::paper_robot();
        let mut tracker = Tracker::new(&config);
        let mut out = TrackerOutput::default();
        for _ in 0..100 {
            out = tracker.track(
                &config,
                0.0,
                Vec2::new(1.0, 0.0),
                0.35,
                false,
                &MotionLimits::FREE,
                None,
                0.01,
            );
        }
        assert!(
            (out.wheels.left - 7.0).abs() < 1e-4 && (out.wheels.right - 7.0).abs() < 1e-4,
            "{out:?}"
        );
        assert_eq!(out.heading_error, 0.0);
    }

    #[test]
    fn ramp_limits_the_first_step_and_skips_the_stall_band() {
        let config = Config::paper_robot();
        let mut tracker = Tracker::new(&config);
        let out = tracker.track(
            &config,
            0.0,
            Vec2::new(1.0, 0.0),
            0.35,
            false,
            &MotionLimits::FREE,
            None,
            0.01,
        );
        assert_eq!(out.wheels, WheelSpeeds::new(0.7, 0.7), "0.2 rad/s would stall: jump to 0.7");
        let out = tracker.track(
            &config,
            0.0,
            Vec2::new(1.0, 0.0),
            0.35,
            false,
            &MotionLimits::FREE,
            None,
            0.01,
        );
        assert!((out.wheels.left - 0.9).abs() < 1e-5);
        let mut step = config.clone();
        step.mitigations.ramp = false;
        let mut tracker = Tracker::new(&step);
        let out = tracker.track(
            &step,
            0.0,
            Vec2::new(1.0, 0.0),
            0.35,
            false,
            &MotionLimits::FREE,
            None,
            0.01,
        );
        assert!((out.wheels.left - 7.0).abs() < 1e-4);
    }

    #[test]
    fn goal_behind_turns_in_place() {
        let config = Config::paper_robot();
        let mut tracker = Tracker::new(&config);
        let out = tracker.track(
            &config,
            0.0,
            Vec2::new(-1.0, 0.01),
            0.35,
            false,
            &MotionLimits::FREE,
            None,
            0.01,
        );
        assert_eq!(out.requested.v, 0.0);
        assert!(out.requested.omega > 0.0);
        assert!((out.desired_heading.abs() - core::f32::consts::PI).abs() < 0.02);
    }

    #[test]
    fn reverse_backs_along_a_direction_behind() {
        let config = Config::paper_robot();
        let mut tracker = Tracker::new(&config);
        let out = tracker.track(
            &config,
            0.0,
            Vec2::new(-1.0, 0.0),
            0.08,
            true,
            &MotionLimits::FREE,
            None,
            0.01,
        );
        assert!((out.requested.v + 0.08).abs() < 1e-6, "{out:?}");
        assert!(out.heading_error.abs() < 1e-6, "the rear already faces the way out");
        assert!(out.wheels.left < 0.0 && out.wheels.right < 0.0);
    }

    #[test]
    fn crooked_pid_opens_the_slow_wheel() {
        let config = Config::paper_robot();
        let mut tracker = Tracker::new(&config);
        let mut out = TrackerOutput::default();
        for _ in 0..200 {
            // The right wheel runs 5% slow.
            let m = WheelSpeeds::new(out.wheels.left, out.wheels.right * 0.95);
            out = tracker.track(
                &config,
                0.0,
                Vec2::new(1.0, 0.0),
                0.35,
                false,
                &MotionLimits::FREE,
                Some(m),
                0.01,
            );
        }
        assert!(out.wheels.right > out.wheels.left + 0.2, "{out:?}");
    }
}
