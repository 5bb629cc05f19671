//! Dead reckoning from wheel encoder counts (eq. 3), integrated along the arc each wheel pair
//! actually drives rather than with a straight Euler step.

use core::f32::consts::TAU;

use crate::geometry::{Pose2, wrap_angle};
use crate::kinematics::{DiffDrive, WheelSpeeds};
use crate::math;

/// Cumulative encoder counts of both wheels, as a hardware counter reports them.
///
/// Counters may wrap: deltas are taken with wrapping arithmetic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EncoderCounts {
    /// Left wheel count, ticks (forward positive).
    pub left: i32,
    /// Right wheel count, ticks (forward positive).
    pub right: i32,
}

impl EncoderCounts {
    /// Counts for the left and right wheels.
    pub const fn new(left: i32, right: i32) -> Self {
        Self { left, right }
    }
}

/// What the wheels did between two encoder readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelTravel {
    /// Arc length rolled by the left wheel, m (`D_l` of eq. 3).
    pub left: f32,
    /// Arc length rolled by the right wheel, m (`D_r` of eq. 3).
    pub right: f32,
}

impl WheelTravel {
    /// How far the robot drove (m, unsigned) and turned (rad, counter-clockwise) on wheels
    /// `axle_length` m apart.
    pub fn driven_and_turned(self, axle_length: f32) -> (f32, f32) {
        ((self.left + self.right).abs() / 2.0, (self.right - self.left) / axle_length)
    }
}

/// The learnt right-wheel scale is kept within this (±10%): a mismatch beyond is a broken
/// wheel, not one to calibrate.
pub const RIGHT_SCALE_RANGE: (f32, f32) = (0.9, 1.1);

/// Integrates encoder counts into a pose estimate.
#[derive(Debug, Clone)]
pub struct Odometry {
    pose: Pose2,
    last: Option<EncoderCounts>,
    metres_per_tick: f32,
    /// Wheel radians per metre of travel, `radians_per_tick / metres_per_tick`: divided once
    /// here rather than every tick.
    radians_per_metre: f32,
    axle_length: f32,
    max_step_ticks: u32,
    glitches: u32,
    /// The right wheel's radius over the left's (the configured radius), as learnt.
    right_scale: f32,
}

impl Odometry {
    /// Odometry starting at `pose` for a drive whose encoders give `ticks_per_rev` counts per
    /// wheel revolution.
    pub fn new(pose: Pose2, drive: &DiffDrive, ticks_per_rev: f32) -> Self {
        let radians_per_tick = TAU / ticks_per_rev;
        let metres_per_tick = radians_per_tick * drive.wheel_radius;
        Self {
            pose,
            last: None,
            metres_per_tick,
            radians_per_metre: radians_per_tick / metres_per_tick,
            axle_length: drive.axle_length,
            // Half a wheel turn between two 10 ms ticks would be ~300 rad/s: a counter glitch.
            max_step_ticks: (ticks_per_rev / 2.0) as u32,
            glitches: 0,
            right_scale: 1.0,
        }
    }

    /// The current pose estimate.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Replaces the pose estimate (e.g. after a fix from a beacon), keeping the encoder history.
    pub fn set_pose(&mut self, pose: Pose2) {
        self.pose = pose;
    }

    /// Replaces only the heading estimate (used by heading fusion).
    pub fn set_heading(&mut self, heading: f32) {
        self.pose.heading = wrap_angle(heading);
    }

    /// The right wheel's effective radius over the left's: 1 for wheels as configured.
    pub fn right_scale(&self) -> f32 {
        self.right_scale
    }

    /// Sets the right wheel's effective radius over the left's (the configured radius is the
    /// left wheel's); values outside [`RIGHT_SCALE_RANGE`] are clamped, non-finite ignored.
    pub fn set_right_scale(&mut self, scale: f32) {
        if scale.is_finite() {
            self.right_scale = scale.clamp(RIGHT_SCALE_RANGE.0, RIGHT_SCALE_RANGE.1);
        }
    }

    /// Readings rejected because the count jumped further than a wheel can turn in one step.
    pub fn glitches(&self) -> u32 {
        self.glitches
    }

    /// Takes a new pair of cumulative counts and integrates the travel since the previous one
    /// (the right wheel's scaled by [`right_scale`](Self::right_scale)).
    ///
    /// The first reading only sets the reference. A jump of more than half a wheel turn is
    /// counted as a glitch and skipped (the reference still moves on, so one bad read costs
    /// one step, not the rest of the run).
    pub fn update(&mut self, counts: EncoderCounts) -> Option<WheelTravel> {
        let last = self.last.replace(counts)?;
        let d_left = counts.left.wrapping_sub(last.left);
        let d_right = counts.right.wrapping_sub(last.right);
        if d_left.unsigned_abs() > self.max_step_ticks
            || d_right.unsigned_abs() > self.max_step_ticks
        {
            self.glitches = self.glitches.saturating_add(1);
            return None;
        }
        let travel = WheelTravel {
            left: d_left as f32 * self.metres_per_tick,
            right: d_right as f32 * self.metres_per_tick * self.right_scale,
        };
        self.integrate(travel);
        Some(travel)
    }

    /// Wheel angular speeds implied by a travel over `dt` seconds, or `None` if `dt` is unusable.
    pub fn wheel_speeds(&self, travel: WheelTravel, dt: f32) -> Option<WheelSpeeds> {
        if !(dt > 0.0 && dt.is_finite()) {
            return None;
        }
        let per_metre = self.radians_per_metre;
        Some(WheelSpeeds::new(travel.left * per_metre / dt, travel.right * per_metre / dt))
    }

    /// Advances the pose by the wheel travel (eq. 3) along the circular arc it describes.
    ///
    /// With `Δs = (D_r + D_l) / 2` and `Δφ = (D_r - D_l) / L` the exact arc displacement is
    /// `Δs · sinc(Δφ/2)` along the mid-heading `φ + Δφ/2`; the sinc form stays exact as the arc
    /// straightens, where the textbook `(Δs/Δφ)(sin … - sin …)` divides zero by zero.
    pub fn integrate(&mut self, travel: WheelTravel) {
        let ds = (travel.right + travel.left) / 2.0;
        let dphi = (travel.right - travel.left) / self.axle_length;
        if !ds.is_finite() || !dphi.is_finite() {
            return;
        }
        let chord = ds * math::sinc(dphi / 2.0);
        let mid = self.pose.heading + dphi / 2.0;
        let (sin, cos) = math::sin_cos(mid);
        self.pose.x += chord * cos;
        self.pose.y += chord * sin;
        self.pose.heading = wrap_angle(self.pose.heading + dphi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DRIVE: DiffDrive = DiffDrive { wheel_radius: 0.05, axle_length: 0.30 };

    #[test]
    fn straight_travel() {
        let mut odo = Odometry::new(Pose2::default(), &DRIVE, 8400.0);
        assert!(odo.update(EncoderCounts::new(0, 0)).is_none());
        // One wheel revolution each: 2πR = 0.314 m forward.
        odo.update(EncoderCounts::new(4200, 4200));
        odo.update(EncoderCounts::new(8400, 8400));
        let p = odo.pose();
        assert!((p.x - TAU * 0.05).abs() < 1e-5, "{p:?}");
        assert_eq!(p.y, 0.0);
        assert_eq!(p.heading, 0.0);
    }

    #[test]
    fn quarter_circle_lands_on_the_arc() {
        // Drive a quarter circle of radius 1 m in 100 steps: right wheel on r = 1.15, left on 0.85.
        let mut odo = Odometry::new(Pose2::default(), &DRIVE, 8400.0);
        let n = 100;
        for _ in 0..n {
            let arc = core::f32::consts::FRAC_PI_2 / n as f32;
            odo.integrate(WheelTravel { left: arc * 0.85, right: arc * 1.15 });
        }
        let p = odo.pose();
        assert!((p.x - 1.0).abs() < 1e-4 && (p.y - 1.0).abs() < 1e-4, "{p:?}");
        assert!((p.heading - core::f32::consts::FRAC_PI_2).abs() < 1e-5);
    }

    #[test]
    fn one_big_arc_step_is_exact() {
        // A naive Euler step would put a half-turn arc at (Δs, 0); the arc ends at (0, 2r).
        let mut odo = Odometry::new(Pose2::default(), &DRIVE, 8400.0);
        let r = 1.0;
        odo.integrate(WheelTravel {
            left: core::f32::consts::PI * (r - 0.15),
            right: core::f32::consts::PI * (r + 0.15),
        });
        let p = odo.pose();
        assert!(p.x.abs() < 1e-5 && (p.y - 2.0).abs() < 1e-5, "{p:?}");
    }

    #[test]
    fn counter_wrap_is_a_small_step() {
        let mut odo = Odometry::new(Pose2::default(), &DRIVE, 8400.0);
        odo.update(EncoderCounts::new(i32::MAX - 5, i32::MAX - 5));
        let travel = odo.update(EncoderCounts::new(i32::MIN + 4, i32::MIN + 4));
        let travel = travel.expect("a wrap of 10 ticks is a normal step");
        assert!((travel.left - 10.0 * TAU * 0.05 / 8400.0).abs() < 1e-7);
    }

    #[test]
    fn glitches_are_counted_and_skipped() {
        let mut odo = Odometry::new(Pose2::default(), &DRIVE, 8400.0);
        odo.update(EncoderCounts::new(0, 0));
        assert!(odo.update(EncoderCounts::new(1_000_000, 0)).is_none());
        assert_eq!(odo.glitches(), 1);
        assert_eq!(odo.pose(), Pose2::default());
        // The next normal step is measured from the glitched value.
        assert!(odo.update(EncoderCounts::new(1_000_010, 10)).is_some());
    }

    #[test]
    fn wheel_speeds_from_travel() {
        let odo = Odometry::new(Pose2::default(), &DRIVE, 8400.0);
        let w = odo.wheel_speeds(WheelTravel { left: 0.0045, right: -0.0045 }, 0.01);
        let w = w.expect("dt is valid");
        assert!((w.left - 9.0).abs() < 1e-4 && (w.right + 9.0).abs() < 1e-4);
        assert!(odo.wheel_speeds(WheelTravel { left: 1.0, right: 1.0 }, 0.0).is_none());
    }
}
