//! Unicycle and differential-drive kinematics (eqs. 1, 2, 18), their inverses, and the motor
//! limits of the paper's robot: a top speed and a stall speed below which a wheel will not turn.

use crate::geometry::Vec2;
use crate::math;

/// A unicycle command or velocity: forward speed and turn rate (eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Unicycle {
    /// Forward speed, m/s.
    pub v: f32,
    /// Turn rate, rad/s, counter-clockwise positive.
    pub omega: f32,
}

impl Unicycle {
    /// A unicycle velocity.
    pub const fn new(v: f32, omega: f32) -> Self {
        Self { v, omega }
    }

    /// The pose rate `(ẋ, ẏ, φ̇)` at `heading` (eq. 1).
    pub fn pose_rate(&self, heading: f32) -> (Vec2, f32) {
        let (sin, cos) = math::sin_cos(heading);
        (Vec2::new(self.v * cos, self.v * sin), self.omega)
    }
}

/// Angular speeds of the left and right wheels, rad/s (positive drives the robot forward).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WheelSpeeds {
    /// Left wheel, rad/s.
    pub left: f32,
    /// Right wheel, rad/s.
    pub right: f32,
}

impl WheelSpeeds {
    /// Both wheels stopped.
    pub const ZERO: Self = Self { left: 0.0, right: 0.0 };

    /// Wheel speeds from left and right values.
    pub const fn new(left: f32, right: f32) -> Self {
        Self { left, right }
    }

    /// Whether both values are finite.
    pub fn is_finite(&self) -> bool {
        self.left.is_finite() && self.right.is_finite()
    }
}

/// The geometry of a differential drive: wheel radius `R` and axle length `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DiffDrive {
    /// Wheel radius R, m.
    pub wheel_radius: f32,
    /// Distance between the wheel contact points L, m.
    pub axle_length: f32,
}

impl DiffDrive {
    /// Wheel speeds that realise a unicycle velocity (eq. 18).
    pub fn to_wheels(&self, u: Unicycle) -> WheelSpeeds {
        let (r, l) = (self.wheel_radius, self.axle_length);
        WheelSpeeds {
            right: (2.0 * u.v + u.omega * l) / (2.0 * r),
            left: (2.0 * u.v - u.omega * l) / (2.0 * r),
        }
    }

    /// The unicycle velocity produced by wheel speeds (eq. 2).
    pub fn to_unicycle(&self, w: WheelSpeeds) -> Unicycle {
        let (r, l) = (self.wheel_radius, self.axle_length);
        Unicycle { v: r / 2.0 * (w.right + w.left), omega: r / l * (w.right - w.left) }
    }
}

/// What the motors can do: a top speed and a stall speed, both rad/s at the wheel.
///
/// A wheel is commanded either exactly zero or a magnitude in `[stall_speed, max_speed]`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MotorLimits {
    /// Top wheel speed, rad/s (9 on the paper's robot).
    pub max_speed: f32,
    /// Wheel speed below which the motor stalls, rad/s (0.7 on the paper's robot).
    pub stall_speed: f32,
}

/// Requests slower than this (rad/s at the wheel) mean "stop", not "creep".
const STOP_REQUEST: f32 = 1.0e-3;

/// Slack for values rounded a few ulps past a limit; [`MotorLimits::enforce`] makes them exact.
const SLACK: f32 = 1.0e-4;

impl MotorLimits {
    fn max(&self) -> f32 {
        math::finite_or(self.max_speed, 0.0).max(0.0)
    }

    fn stall(&self) -> f32 {
        math::clamp(self.stall_speed, 0.0, self.max())
    }

    /// Whether a single wheel set-point is one the motor can follow.
    pub fn allows(&self, speed: f32) -> bool {
        speed == 0.0 || (speed.abs() >= self.stall() && speed.abs() <= self.max())
    }

    /// Forces one wheel set-point into the allowed set: clamps to the top speed, and snaps a
    /// magnitude under the stall speed to the stall speed (if at least half of it) or to zero.
    pub fn enforce(&self, speed: f32) -> f32 {
        Self::enforce_within(speed, self.max(), self.stall())
    }

    /// The top and stall speeds as [`enforce`](Self::enforce) uses them.
    #[inline]
    pub(crate) fn bounds(&self) -> (f32, f32) {
        (self.max(), self.stall())
    }

    /// [`enforce`](Self::enforce) with the [`bounds`](Self::bounds) already computed.
    #[inline]
    pub(crate) fn enforce_within(speed: f32, max: f32, stall: f32) -> f32 {
        if !speed.is_finite() {
            return 0.0;
        }
        let magnitude = speed.abs().min(max);
        let magnitude = if magnitude >= stall {
            magnitude
        } else if magnitude >= 0.5 * stall && stall > 0.0 {
            stall
        } else {
            0.0
        };
        if magnitude == 0.0 { 0.0 } else { magnitude.copysign(speed) }
    }

    /// Like [`enforce`](Self::enforce) for a wheel being ramped towards `target`: inside the
    /// stall band it jumps up to the stall speed when heading for a faster target of the same
    /// sign, and drops to zero when heading for zero or the other direction.
    pub fn enforce_towards(&self, speed: f32, target: f32) -> f32 {
        Self::enforce_towards_within(speed, target, self.max(), self.stall())
    }

    /// [`enforce_towards`](Self::enforce_towards) with the [`bounds`](Self::bounds) already
    /// computed.
    #[inline]
    pub(crate) fn enforce_towards_within(speed: f32, target: f32, max: f32, stall: f32) -> f32 {
        if speed.is_finite() && speed != 0.0 && speed.abs() < stall {
            let rising = target.is_finite() && target * speed > 0.0 && target.abs() >= stall;
            return if rising { stall.copysign(speed) } else { 0.0 };
        }
        Self::enforce_within(speed, max, stall)
    }

    /// Wheel speeds the motors can follow that come nearest to `u`, keeping the turn first.
    ///
    /// The turn (half the wheel-speed difference) is clamped to the top speed; a turn slower
    /// than the stall speed is raised to it when the request is mostly a turn. The forward
    /// part is then moved to the nearest value for which both wheels are allowed: down when
    /// the faster wheel would exceed the top speed, up (or to a pivot) when a wheel would stall.
    #[inline]
    pub fn realize(&self, drive: &DiffDrive, u: Unicycle) -> WheelSpeeds {
        let (max, stall) = (self.max(), self.stall());
        let ok = drive.wheel_radius.is_finite()
            && drive.wheel_radius > 0.0
            && drive.axle_length.is_finite()
            && drive.axle_length > 0.0
            && u.v.is_finite()
            && u.omega.is_finite();
        if !ok {
            return WheelSpeeds::ZERO;
        }
        let mean = u.v / drive.wheel_radius;
        let mut half_diff =
            math::clamp(u.omega * drive.axle_length / (2.0 * drive.wheel_radius), -max, max);
        if !mean.is_finite() || (mean.abs() < STOP_REQUEST && half_diff.abs() < STOP_REQUEST) {
            return WheelSpeeds::ZERO;
        }
        if half_diff != 0.0 && half_diff.abs() < stall && mean.abs() < half_diff.abs() {
            half_diff = stall.copysign(half_diff);
        }
        match nearest_feasible_mean(mean, half_diff, max, stall) {
            Some(m) => WheelSpeeds {
                left: Self::enforce_within(m - half_diff, max, stall),
                right: Self::enforce_within(m + half_diff, max, stall),
            },
            None => WheelSpeeds::ZERO,
        }
    }
}

/// The mean wheel speed nearest to `mean` for which both `mean ± half_diff` are allowed.
///
/// Each wheel's allowed set is `{0} ∪ ±[stall, max]`, so the feasible means form a union of
/// intervals; the nearest point of such a set is `mean` itself or one of the interval ends.
fn nearest_feasible_mean(mean: f32, half_diff: f32, max: f32, stall: f32) -> Option<f32> {
    let allowed = |w: f32| w.abs() <= SLACK || (w.abs() >= stall - SLACK && w.abs() <= max + SLACK);
    // The request is not a stop (the caller handles those), so standing still is no answer.
    let moving = |m: f32| (m + half_diff).abs() > SLACK || (m - half_diff).abs() > SLACK;
    let feasible = |m: f32| allowed(m + half_diff) && allowed(m - half_diff) && moving(m);
    if feasible(mean) {
        return Some(mean);
    }
    let d = half_diff;
    let ends =
        [-d, d, stall - d, stall + d, -stall - d, -stall + d, max - d, max + d, -max - d, -max + d];
    // The best so far and its distance from `mean`. Nearer wins, then smaller in magnitude,
    // then earlier; feasibility, the dearer test, is only asked of an end that would win.
    let mut best: Option<(f32, f32)> = None;
    for &m in &ends {
        let dm = (m - mean).abs();
        let better = match best {
            None => true,
            Some((b, db)) => dm < db || (dm == db && m.abs() < b.abs()),
        };
        if better && feasible(m) {
            best = Some((m, dm));
        }
    }
    best.map(|(m, _)| m)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DRIVE: DiffDrive = DiffDrive { wheel_radius: 0.05, axle_length: 0.30 };
    const LIMITS: MotorLimits = MotorLimits { max_speed: 9.0, stall_speed: 0.7 };

    /// `nearest_feasible_mean` as first written: every end tested for feasibility, in order.
    fn nearest_feasible_mean_reference(
        mean: f32,
        half_diff: f32,
        max: f32,
        stall: f32,
    ) -> Option<f32> {
        let allowed =
            |w: f32| w.abs() <= SLACK || (w.abs() >= stall - SLACK && w.abs() <= max + SLACK);
        let moving = |m: f32| (m + half_diff).abs() > SLACK || (m - half_diff).abs() > SLACK;
        let feasible = |m: f32| allowed(m + half_diff) && allowed(m - half_diff) && moving(m);
        if feasible(mean) {
            return Some(mean);
        }
        let d = half_diff;
        let ends = [
            -d,
            d,
            stall - d,
            stall + d,
            -stall - d,
            -stall + d,
            max - d,
            max + d,
            -max - d,
            -max + d,
        ];
        let mut best: Option<f32> = None;
        for &m in ends.iter().filter(|&&m| feasible(m)) {
            let better = match best {
                None => true,
                Some(b) => {
                    let (dm, db) = ((m - mean).abs(), (b - mean).abs());
                    dm < db || (dm == db && m.abs() < b.abs())
                }
            };
            if better {
                best = Some(m);
            }
        }
        best
    }

    #[test]
    fn nearest_feasible_mean_matches_testing_every_end() {
        let grid = (-300..=300).map(|i| i as f32 * 0.04);
        let values: heapless::Vec<f32, 1200> = grid
            .chain(crate::math::awkward_f32s().filter(|x| x.is_finite()))
            .chain([0.7, -0.7, 0.7 - SLACK, 9.0 + SLACK, 4.5, -4.5, 8.3, 9.7])
            .collect();
        for (max, stall) in [(9.0, 0.7), (9.0, 0.0), (1.0, 0.3), (3.0, 3.0)] {
            for &mean in &values {
                for &half_diff in values.iter().filter(|d| d.abs() <= max) {
                    let new = nearest_feasible_mean(mean, half_diff, max, stall);
                    let old = nearest_feasible_mean_reference(mean, half_diff, max, stall);
                    assert_eq!(new.map(f32::to_bits), old.map(f32::to_bits), "{mean} {half_diff}");
                }
            }
        }
    }

    #[test]
    fn eq18_and_eq2_are_inverses() {
        let u = Unicycle::new(0.2, 0.5);
        let w = DRIVE.to_wheels(u);
        // ω_r = (2v + ωL) / 2R = (0.4 + 0.15) / 0.1 = 5.5
        assert!((w.right - 5.5).abs() < 1e-5);
        assert!((w.left - 2.5).abs() < 1e-5);
        let back = DRIVE.to_unicycle(w);
        assert!((back.v - 0.2).abs() < 1e-6 && (back.omega - 0.5).abs() < 1e-6);
    }

    #[test]
    fn eq1_pose_rate() {
        let (vel, omega) = Unicycle::new(2.0, 0.3).pose_rate(core::f32::consts::FRAC_PI_2);
        assert!(vel.x.abs() < 1e-6 && (vel.y - 2.0).abs() < 1e-6 && omega == 0.3);
    }

    #[test]
    fn within_limits_is_unchanged() {
        let w = LIMITS.realize(&DRIVE, Unicycle::new(0.2, 0.5));
        assert!((w.right - 5.5).abs() < 1e-5 && (w.left - 2.5).abs() < 1e-5);
    }

    #[test]
    fn too_fast_shifts_both_down_and_keeps_turn() {
        // v = 0.45 m/s (9 rad/s) plus a turn: the right wheel would be 10.5.
        let w = LIMITS.realize(&DRIVE, Unicycle::new(0.45, 0.5));
        assert!((w.right - 9.0).abs() < 1e-5);
        assert!(((w.right - w.left) - 3.0).abs() < 1e-4, "turn kept: {w:?}");
    }

    #[test]
    fn too_slow_scales_forward_speed_up() {
        let w = LIMITS.realize(&DRIVE, Unicycle::new(0.01, 0.0));
        assert_eq!(w, WheelSpeeds::new(0.7, 0.7));
    }

    #[test]
    fn slow_turn_in_place_is_raised_to_stall() {
        let w = LIMITS.realize(&DRIVE, Unicycle::new(0.0, 0.05));
        assert_eq!(w, WheelSpeeds::new(-0.7, 0.7));
    }

    #[test]
    fn inner_wheel_in_stall_band_pivots_or_moves_up() {
        // Right 3.0, left 0.3: the left wheel cannot run at 0.3.
        let u = DRIVE.to_unicycle(WheelSpeeds::new(0.3, 3.0));
        let w = LIMITS.realize(&DRIVE, u);
        assert!(LIMITS.allows(w.left) && LIMITS.allows(w.right), "{w:?}");
        assert!(((w.right - w.left) - 2.7).abs() < 1e-4, "turn kept: {w:?}");
    }

    #[test]
    fn zero_and_garbage_stop() {
        assert_eq!(LIMITS.realize(&DRIVE, Unicycle::new(0.0, 0.0)), WheelSpeeds::ZERO);
        assert_eq!(LIMITS.realize(&DRIVE, Unicycle::new(f32::NAN, 1.0)), WheelSpeeds::ZERO);
        assert_eq!(LIMITS.realize(&DRIVE, Unicycle::new(f32::INFINITY, 1.0)), WheelSpeeds::ZERO);
    }

    #[test]
    fn enforce_towards_jumps_the_stall_band() {
        assert_eq!(LIMITS.enforce_towards(0.2, 5.0), 0.7);
        assert_eq!(LIMITS.enforce_towards(0.6, 0.0), 0.0);
        assert_eq!(LIMITS.enforce_towards(0.6, -3.0), 0.0);
        assert_eq!(LIMITS.enforce_towards(-0.2, -3.0), -0.7);
        assert_eq!(LIMITS.enforce_towards(12.0, 12.0), 9.0);
    }
}
