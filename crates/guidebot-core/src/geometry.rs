//! Planar poses, angle wrapping and the robot <-> world transforms of the paper's fig. 4.
//!
//! World frame: x forward at start, y left, heading counter-clockwise from +x. Robot frame:
//! x forward, y left, origin at the wheel-axle centre. Angles are radians wrapped to (-π, π].

use core::f32::consts::{PI, TAU};

use crate::math;

/// A 2D vector or point in metres (frame given by context).
pub type Vec2 = nalgebra::Vector2<f32>;

/// Wraps an angle to (-π, π]; a non-finite angle wraps to 0 so it cannot poison a controller.
pub fn wrap_angle(angle: f32) -> f32 {
    // Most angles are already wrapped or one turn out: skip the division.
    if angle > -PI && angle <= PI {
        return angle;
    }
    if angle > PI && angle <= 3.0 * PI {
        return wrap_small(angle - TAU);
    }
    if angle <= -PI && angle > -3.0 * PI {
        return wrap_small(angle + TAU);
    }
    if !angle.is_finite() {
        return 0.0;
    }
    let wrapped = math::remainder(angle, TAU);
    if wrapped <= -PI {
        wrapped + TAU
    } else if wrapped > PI {
        PI
    } else {
        wrapped
    }
}

/// Clamps a value rounded just past ±π after one turn was added or removed.
fn wrap_small(angle: f32) -> f32 {
    if angle <= -PI { PI } else { angle.min(PI) }
}

/// The signed smallest rotation from `from` to `to`, in (-π, π].
pub fn angle_between(from: f32, to: f32) -> f32 {
    wrap_angle(wrap_angle(to) - wrap_angle(from))
}

/// Rotates a vector counter-clockwise by `angle` radians.
pub fn rotate(v: Vec2, angle: f32) -> Vec2 {
    let (s, c) = math::sin_cos(angle);
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The unit vector pointing along `angle`.
pub fn unit(angle: f32) -> Vec2 {
    let (s, c) = math::sin_cos(angle);
    Vec2::new(c, s)
}

/// The direction of a vector, or `None` for a zero or non-finite one.
pub fn heading_of(v: Vec2) -> Option<f32> {
    heading_with_norm(v, length(v))
}

/// [`heading_of`] for a vector whose [`length`] is already known.
#[inline]
pub(crate) fn heading_with_norm(v: Vec2, norm: f32) -> Option<f32> {
    direction_defined(norm).then(|| math::atan2(v.y, v.x))
}

/// Whether a vector of length `norm` has a direction: not (nearly) zero, and finite.
#[inline]
pub(crate) fn direction_defined(norm: f32) -> bool {
    norm > 1.0e-9 && norm.is_finite()
}

/// Euclidean length, computed without overflow.
///
/// A function of the components' magnitudes alone, bit for bit: `length(-v)` and the length
/// of `v` with its components swapped are exactly `length(v)`.
pub fn length(v: Vec2) -> f32 {
    math::hypot(v.x, v.y)
}

/// `v / |v|`, or zero when `v` is (nearly) zero or not finite.
pub fn normalize_or_zero(v: Vec2) -> Vec2 {
    normalize_with_norm(v, length(v))
}

/// [`normalize_or_zero`] for a vector whose [`length`] is already known.
#[inline]
pub(crate) fn normalize_with_norm(v: Vec2, norm: f32) -> Vec2 {
    if direction_defined(norm) { v / norm } else { Vec2::zeros() }
}

/// The z component of the 3D cross product `a x b`: positive when `b` lies to the left of `a`.
pub fn cross(a: Vec2, b: Vec2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// A side of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Side {
    /// +y in the robot frame.
    Left,
    /// -y in the robot frame.
    Right,
}

impl Side {
    /// The other side.
    pub const fn opposite(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// +1 for left, -1 for right: the sign of y on this side.
    pub const fn sign(self) -> f32 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// A position and heading in the plane: metres and radians.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Pose2 {
    /// Position along x, m.
    pub x: f32,
    /// Position along y, m.
    pub y: f32,
    /// Heading counter-clockwise from +x, rad.
    pub heading: f32,
}

impl Pose2 {
    /// A pose at `(x, y)` facing `heading` (wrapped).
    pub fn new(x: f32, y: f32, heading: f32) -> Self {
        Self { x, y, heading: wrap_angle(heading) }
    }

    /// The position as a vector.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Maps a point given in this pose's frame into the parent (world) frame.
    pub fn to_world(&self, point: Vec2) -> Vec2 {
        self.position() + rotate(point, self.heading)
    }

    /// Maps a point given in the parent (world) frame into this pose's frame.
    pub fn to_local(&self, point: Vec2) -> Vec2 {
        rotate(point - self.position(), -self.heading)
    }

    /// Rotates a direction from this pose's frame into the parent frame (no translation).
    pub fn direction_to_world(&self, direction: Vec2) -> Vec2 {
        rotate(direction, self.heading)
    }

    /// Rotates a direction from the parent frame into this pose's frame (no translation).
    pub fn direction_to_local(&self, direction: Vec2) -> Vec2 {
        rotate(direction, -self.heading)
    }

    /// The pose `child`, given in this pose's frame, expressed in the parent frame.
    pub fn compose(&self, child: &Pose2) -> Pose2 {
        let p = self.to_world(child.position());
        Pose2::new(p.x, p.y, self.heading + child.heading)
    }

    /// Whether every field is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.heading.is_finite()
    }

    /// Converts to a nalgebra isometry for users who work in nalgebra types.
    pub fn to_isometry(&self) -> nalgebra::Isometry2<f32> {
        nalgebra::Isometry2::new(self.position(), self.heading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_maps_into_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(TAU + 0.5) - 0.5).abs() < 1e-5);
        assert!((wrap_angle(-TAU - 0.5) + 0.5).abs() < 1e-5);
        assert_eq!(wrap_angle(f32::NAN), 0.0);
        assert_eq!(wrap_angle(f32::INFINITY), 0.0);
        let big = wrap_angle(1.0e9);
        assert!(big > -PI && big <= PI);
    }

    #[test]
    fn wrap_is_idempotent_on_its_range() {
        for i in -1000..=1000 {
            let a = wrap_angle(i as f32 * 0.0123);
            assert_eq!(wrap_angle(a), a);
        }
    }

    #[test]
    fn angle_between_crosses_the_wrap() {
        // From 179 degrees to -179 degrees is +2 degrees, not -358.
        let d = angle_between(179f32.to_radians(), (-179f32).to_radians());
        assert!((d - 2f32.to_radians()).abs() < 1e-5);
    }

    #[test]
    fn fig4_robot_to_world_and_back() {
        // A sensor point 1 m ahead of a robot at (2, 3) facing +y lies at (2, 4).
        let robot = Pose2::new(2.0, 3.0, PI / 2.0);
        let world = robot.to_world(Vec2::new(1.0, 0.0));
        assert!((world - Vec2::new(2.0, 4.0)).norm() < 1e-6);
        let back = robot.to_local(world);
        assert!((back - Vec2::new(1.0, 0.0)).norm() < 1e-6);
    }

    #[test]
    fn compose_matches_isometry() {
        let a = Pose2::new(1.0, -2.0, 0.7);
        let b = Pose2::new(0.3, 0.4, -1.2);
        let c = a.compose(&b);
        let iso = a.to_isometry() * b.to_isometry();
        assert!((c.x - iso.translation.x).abs() < 1e-6);
        assert!((c.y - iso.translation.y).abs() < 1e-6);
        assert!(angle_between(c.heading, iso.rotation.angle()).abs() < 1e-6);
    }

    #[test]
    fn length_depends_only_on_the_magnitudes() {
        for x in math::awkward_f32s() {
            for y in math::awkward_f32s() {
                let l = length(Vec2::new(x, y)).to_bits();
                assert_eq!(length(Vec2::new(-x, -y)).to_bits(), l, "{x} {y}");
                assert_eq!(length(Vec2::new(-x, y)).to_bits(), l, "{x} {y}");
                assert_eq!(length(Vec2::new(y, x)).to_bits(), l, "{x} {y}");
            }
        }
    }

    #[test]
    fn a_normalized_vector_has_a_direction_when_its_source_had() {
        // What lets the heading hold skip the length of a vector it has just normalized.
        for x in math::awkward_f32s() {
            for y in math::awkward_f32s() {
                let v = Vec2::new(x, y);
                let norm = length(v);
                let along = normalize_with_norm(v, norm);
                let shortcut = direction_defined(norm).then(|| math::atan2(along.y, along.x));
                assert_eq!(
                    heading_of(along).map(f32::to_bits),
                    shortcut.map(f32::to_bits),
                    "{v:?}"
                );
            }
        }
    }

    #[test]
    fn normalize_handles_zero_and_nan() {
        assert_eq!(normalize_or_zero(Vec2::zeros()), Vec2::zeros());
        assert_eq!(normalize_or_zero(Vec2::new(f32::NAN, 1.0)), Vec2::zeros());
        assert!((normalize_or_zero(Vec2::new(3.0, 4.0)).norm() - 1.0).abs() < 1e-6);
        assert_eq!(heading_of(Vec2::zeros()), None);
    }
}
