//! A polar histogram of free space round the robot, as in the vector field histogram (VFH):
//! for each of [`FREE_BINS`] directions, how far a lane as wide as the robot is free of the
//! remembered obstacle points. The navigator picks gaps to steer through from it and asks it
//! where a leave from a followed boundary could lead.

use core::f32::consts::{PI, TAU};

use crate::geometry::Vec2;

/// Directions in the histogram, evenly round the robot (5° apart).
pub(crate) const FREE_BINS: usize = 72;

/// The angle between neighbouring directions, rad.
pub(crate) const BIN_WIDTH: f32 = TAU / FREE_BINS as f32;

// A quarter turn is a whole number of bins.
const _: () = assert!(FREE_BINS.is_multiple_of(4));

/// Bins in a quarter turn.
const QUARTER: usize = FREE_BINS / 4;

/// `cos(k · 5°)` for k = 0..=18; `sin(k · 5°)` is `COS[18 - k]`.
const COS: [f32; QUARTER + 1] = [
    1.0,
    0.9961947,
    0.9848077,
    0.9659258,
    0.9396926,
    0.9063078,
    0.8660254,
    0.81915206,
    0.76604444,
    0.70710677,
    0.64278764,
    0.57357645,
    0.5,
    0.42261827,
    0.34202015,
    0.25881904,
    0.17364818,
    0.087155744,
    6.123234e-17,
];

/// How far a lane is free in each direction, robot frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FreeSpace {
    free: [f32; FREE_BINS],
}

impl FreeSpace {
    /// The histogram of `points` (robot frame) for a lane `half_width` m either side of the
    /// line from the robot centre.
    ///
    /// A point at range `r` and bearing `β` lies in the lanes whose direction is within
    /// `asin(half_width / r)` of `β` (all those ahead of it when `r` is within the half-width),
    /// at `r · cos(θ - β)` along the lane of direction `θ`.
    pub(crate) fn new(points: &[Vec2], half_width: f32) -> Self {
        let mut free = [f32::INFINITY; FREE_BINS];
        let half_width = if half_width.is_finite() { half_width.max(0.0) } else { 0.0 };
        for p in points {
            let r = crate::math::hypot(p.x, p.y);
            if !(r > 1.0e-6 && r.is_finite()) {
                continue;
            }
            let centre = Self::bin_of(fast_atan2(p.y, p.x));
            let ratio = half_width / r;
            let spread = (0..=QUARTER).find(|&k| COS[QUARTER - k] >= ratio).unwrap_or(QUARTER);
            for (j, cos) in COS.iter().enumerate().take(spread + 1) {
                let along = r * cos;
                let [a, b] = [(centre + j) % FREE_BINS, (centre + FREE_BINS - j) % FREE_BINS];
                free[a] = free[a].min(along);
                free[b] = free[b].min(along);
            }
        }
        Self { free }
    }

    /// The bin nearest a direction (rad, robot frame).
    pub(crate) fn bin_of(angle: f32) -> usize {
        if !angle.is_finite() {
            return 0;
        }
        let turns = crate::math::round(angle / BIN_WIDTH) as i64;
        turns.rem_euclid(FREE_BINS as i64) as usize
    }

    /// The direction of a bin, rad in (-π, π].
    pub(crate) fn angle_of(bin: usize) -> f32 {
        let angle = (bin % FREE_BINS) as f32 * BIN_WIDTH;
        if angle > PI { angle - TAU } else { angle }
    }

    /// How far the lane in bin `bin`'s direction is free, m (infinite if nothing is in it).
    pub(crate) fn free(&self, bin: usize) -> f32 {
        self.free[bin % FREE_BINS]
    }

    /// The bins within `span` bins either side of `centre`, nearest first (at each distance,
    /// the side of `prefer`'s sign first: +1 counter-clockwise).
    pub(crate) fn around(centre: usize, span: usize, prefer: f32) -> impl Iterator<Item = usize> {
        let first_ccw = prefer >= 0.0;
        (0..=span.min(FREE_BINS / 2)).flat_map(move |k| {
            let ccw = (centre + k) % FREE_BINS;
            let cw = (centre + FREE_BINS - k % FREE_BINS) % FREE_BINS;
            let (a, b) = if first_ccw { (ccw, cw) } else { (cw, ccw) };
            core::iter::once(a).chain((k != 0).then_some(b))
        })
    }
}

/// `atan2(y, x)` to within about 0.004 rad, without a library call: plenty for 5° bins.
fn fast_atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    let (small, large) = if ax > ay { (ay, ax) } else { (ax, ay) };
    if large == 0.0 {
        return 0.0;
    }
    let z = small / large;
    // atan(z) on [0, 1] (Rajan et al., "Efficient approximations for the arctangent function").
    let mut a = z * (core::f32::consts::FRAC_PI_4 + 0.273 * (1.0 - z));
    if ay > ax {
        a = core::f32::consts::FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 { -a } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_is_close() {
        for k in 0..720 {
            let angle = -PI + k as f32 * TAU / 720.0 + 1.0e-3;
            let (y, x) = (libm::sinf(angle) * 3.0, libm::cosf(angle) * 3.0);
            let error = crate::geometry::angle_between(fast_atan2(y, x), angle);
            assert!(error.abs() < 0.005, "{angle}: {error}");
        }
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn a_point_ahead_blocks_the_lanes_it_is_in() {
        let space = FreeSpace::new(&[Vec2::new(1.0, 0.0)], 0.25);
        assert!((space.free(0) - 1.0).abs() < 1e-6);
        // asin(0.25) ≈ 14.5°: the bins at ±10° are blocked, ±20° are not.
        assert!(space.free(2).is_finite() && space.free(FREE_BINS - 2).is_finite());
        assert!(space.free(4).is_infinite() && space.free(FREE_BINS - 4).is_infinite());
        assert!(space.free(FREE_BINS / 2).is_infinite(), "behind is free");
    }

    #[test]
    fn a_point_within_the_half_width_blocks_the_half_plane() {
        let space = FreeSpace::new(&[Vec2::new(0.0, 0.2)], 0.25);
        assert_eq!(space.free(FreeSpace::bin_of(core::f32::consts::FRAC_PI_2)), 0.2);
        assert!(space.free(FreeSpace::bin_of(0.3)).is_finite());
        assert!(space.free(FreeSpace::bin_of(-0.3)).is_infinite());
    }

    #[test]
    fn bins_and_angles_round_trip() {
        for bin in 0..FREE_BINS {
            assert_eq!(FreeSpace::bin_of(FreeSpace::angle_of(bin)), bin);
        }
        assert_eq!(FreeSpace::bin_of(f32::NAN), 0);
        let order: heapless::Vec<usize, 8> = FreeSpace::around(0, 2, -1.0).collect();
        assert_eq!(order.as_slice(), &[0, FREE_BINS - 1, 1, FREE_BINS - 2, 2]);
    }
}
