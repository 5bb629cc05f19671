//! From guidebot's planar SI values to Foxglove's 3D messages.

use foxglove::messages::{Color, Pose, Quaternion, Timestamp, Vector3};

/// A message timestamp at `ns` from the start of the run.
pub(crate) fn timestamp(ns: u64) -> Timestamp {
    // Runs are minutes long: seconds fit in u32 for 136 years.
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A rotation by `heading` about +z.
pub(crate) fn yaw(heading: f32) -> Quaternion {
    let half = f64::from(heading) / 2.0;
    Quaternion { x: 0.0, y: 0.0, z: half.sin(), w: half.cos() }
}

/// The heading a rotation about +z turns by.
pub(crate) fn heading_of(q: &Quaternion) -> f64 {
    2.0 * q.z.atan2(q.w)
}

/// A vector in space.
pub(crate) fn vec3(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

/// A pose at `(x, y, z)` turned by `heading`.
pub(crate) fn pose(x: f32, y: f32, z: f64, heading: f32) -> Pose {
    Pose { position: Some(vec3(f64::from(x), f64::from(y), z)), orientation: Some(yaw(heading)) }
}

/// An RGBA colour.
pub(crate) const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headings_round_trip_through_quaternions() {
        for h in [-3.0_f32, -1.0, 0.0, 0.5, 3.1] {
            assert!((heading_of(&yaw(h)) - f64::from(h)).abs() < 1e-6, "{h}");
        }
    }

    #[test]
    fn nanoseconds_split_into_timestamps() {
        let t = timestamp(61_005_000_000);
        assert_eq!((t.sec(), t.nsec()), (61, 5_000_000));
    }
}
