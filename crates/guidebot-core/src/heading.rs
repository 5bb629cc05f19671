//! Heading fusion: odometry's smooth but drifting heading corrected by an absolute one
//! (compass, or a wall seen by the side ultrasonic pair) through a complementary filter.

use crate::geometry::{angle_between, wrap_angle};

/// A complementary filter on angles with time constant `tau`.
///
/// Each update moves the prediction towards the measurement by `dt / (tau + dt)` of their
/// wrapped difference, so a compass reading of 179° and a prediction of -179° pull 2° apart,
/// not 358°. Over times much shorter than `tau` the prediction (odometry) dominates; over
/// longer times the measurement does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingFusion {
    /// Time constant, s. Zero trusts the measurement completely.
    pub time_constant: f32,
}

impl HeadingFusion {
    /// The fraction of the innovation applied over `dt` seconds, in `[0, 1]`.
    pub fn gain(&self, dt: f32) -> f32 {
        if !(dt > 0.0 && dt.is_finite()) {
            return 0.0;
        }
        let tau = if self.time_constant.is_finite() { self.time_constant.max(0.0) } else { 0.0 };
        dt / (tau + dt)
    }

    /// The fused heading from a prediction and a measurement, both in rad, over `dt` seconds.
    ///
    /// A non-finite measurement leaves the prediction unchanged.
    pub fn fuse(&self, predicted: f32, measured: f32, dt: f32) -> f32 {
        if !measured.is_finite() {
            return wrap_angle(predicted);
        }
        wrap_angle(predicted + self.gain(dt) * angle_between(predicted, measured))
    }
}

/// The offset from a compass's zero to the world's +x, found by averaging at rest.
///
/// A single reading would bake its noise into every heading after it; the circular mean of
/// `heading - compass` over the readings of a calibration window does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CompassOffset {
    /// Summing unit vectors of `heading - compass` so far.
    Collecting {
        /// Sum of the sines.
        sin: f32,
        /// Sum of the cosines.
        cos: f32,
        /// Readings summed.
        count: u32,
    },
    /// The offset, rad: world heading = compass + offset.
    Fixed(f32),
}

impl Default for CompassOffset {
    fn default() -> Self {
        Self::Collecting { sin: 0.0, cos: 0.0, count: 0 }
    }
}

impl CompassOffset {
    /// Adds a reading taken while the heading is known to be `heading` (rad).
    pub fn collect(&mut self, compass: f32, heading: f32) {
        if let Self::Collecting { sin, cos, count } = self
            && compass.is_finite()
            && heading.is_finite()
        {
            let d = angle_between(compass, heading);
            let (s, c) = crate::math::sin_cos(d);
            *sin += s;
            *cos += c;
            *count += 1;
        }
    }

    /// Ends collecting: the mean of what was collected, or, if nothing was, the offset that
    /// maps `compass` to `heading` now.
    pub fn fix(&mut self, compass: f32, heading: f32) -> f32 {
        let offset = match *self {
            Self::Fixed(offset) => offset,
            Self::Collecting { sin, cos, count } if count > 0 => crate::math::atan2(sin, cos),
            Self::Collecting { .. } => angle_between(compass, heading),
        };
        let offset = wrap_angle(offset);
        *self = Self::Fixed(offset);
        offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

    #[test]
    fn compass_offset_is_the_circular_mean() {
        let mut c = CompassOffset::default();
        // Offsets of 3.1 and -3.1 rad average to π, not 0.
        c.collect(0.0, 3.1);
        c.collect(0.0, -3.1);
        let offset = c.fix(0.0, 0.0);
        assert!((offset.abs() - PI).abs() < 1e-4, "{offset}");
        assert_eq!(c.fix(1.0, 1.0), offset, "fixed stays fixed");
        let mut empty = CompassOffset::default();
        assert!((empty.fix(0.5, 0.2) + 0.3).abs() < 1e-6);
    }

    #[test]
    fn converges_to_measurement() {
        let f = HeadingFusion { time_constant: 0.5 };
        let mut h = 0.0;
        for _ in 0..1000 {
            h = f.fuse(h, 1.0, 0.01);
        }
        assert!((h - 1.0).abs() < 1e-4);
    }

    #[test]
    fn pulls_the_short_way_across_the_wrap() {
        let f = HeadingFusion { time_constant: 0.0 };
        let predicted = PI - 0.01;
        let fused = f.fuse(predicted, -PI + 0.01, 0.01);
        assert!((fused - (-PI + 0.01)).abs() < 1e-5);
        let half = HeadingFusion { time_constant: 0.01 };
        let mid = half.fuse(predicted, -PI + 0.01, 0.01);
        assert!((mid.abs() - PI).abs() < 1e-5, "half way is ±π, got {mid}");
    }

    #[test]
    fn bad_inputs_change_nothing() {
        let f = HeadingFusion { time_constant: 0.5 };
        assert_eq!(f.fuse(0.3, f32::NAN, 0.01), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, -1.0), 0.3);
        assert_eq!(f.fuse(0.3, 1.0, f32::NAN), 0.3);
    }
}
