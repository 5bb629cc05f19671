//! The sensors with their trigonometry done once, as the control loop uses them: each one's ray
//! in the robot frame, and which free-space bins and walls they cover.

use super::{MAX_RANGE_SENSORS, SensorGroup, SensorKind, SensorLayout};
use crate::free_space::{FREE_BINS, FreeSpace};
use crate::geometry::{Side, Vec2, unit};
use crate::math;
use crate::memory::ULTRASONIC_REACH;

/// One sensor with its trigonometry done once, as the control loop uses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Where the ray starts, in the robot frame, m.
    pub origin: Vec2,
    /// Unit direction of the ray in the robot frame.
    pub direction: Vec2,
    /// Nearest valid reading, m.
    pub min_range: f32,
    /// Farthest valid reading, m.
    pub max_range: f32,
    /// Weight α_i in the avoid-obstacles sum (eq. 6).
    pub weight: f32,
    /// Which thresholds apply.
    pub group: SensorGroup,
    /// The side it looks out of, if any.
    pub side: Option<Side>,
    /// Whether it looks straight out of its side, square to the robot's axis.
    pub sideways: bool,
    /// Whether it is ultrasonic (too wide a cone to place a point on a wall).
    pub ultrasonic: bool,
    /// `tan(cone / 2)`: how far the beam spreads sideways per metre of range.
    pub cone_half_tan: f32,
}

impl Ray {
    /// The valid range in a raw reading: `None` for NaN, infinite, negative or out-of-range.
    pub fn reading(&self, raw: f32) -> Option<f32> {
        // `new` keeps min_range >= 0 and max_range finite, so this also rejects NaN, ±inf
        // and negative readings.
        // `&` rather than `&&`: both comparisons are cheap, a branch is not.
        ((raw >= self.min_range) & (raw <= self.max_range)).then_some(raw)
    }

    /// The point at `range` along the ray, in the robot frame.
    pub fn point_at(&self, range: f32) -> Vec2 {
        self.origin + self.direction * range
    }

    /// Whether the follow-wall behavior reads a wall on `side` from this sensor: it looks out
    /// of that side and is not ultrasonic (a cone too wide to place a point on a wall).
    pub fn follows_walls(&self, side: Side) -> bool {
        self.side == Some(side) && !self.ultrasonic
    }
}

/// A [`SensorLayout`] prepared for the control loop: each sensor's ray computed once, and the
/// side ultrasonic pairs found once, so a tick does no trigonometry for the layout.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorGeometry {
    rays: heapless::Vec<Ray, MAX_RANGE_SENSORS>,
    ultrasonic_pairs: [Option<(usize, usize)>; 2],
    /// For each side (left, right), a bit per ray that reads that side's walls.
    wall_rays: [u32; 2],
    /// For each side (left, right) with an ultrasonic pair, a bit per ray that looks straight
    /// out of that side and is not one of the pair: the rays that confirm the pair's wall.
    confirmers: [u32; 2],
    /// For each direction of the free-space histogram ([`FreeSpace`]'s bins), how far along
    /// it the sensors that look that way put obstacles into memory, m (0 where none looks).
    sensed: [f32; FREE_BINS],
}

/// A beam looks along the histogram's directions within this of its own, beyond its cone, rad
/// (one and a half bins: the lanes it crosses near the robot).
const SENSED_SPREAD: f32 = 7.5 * core::f32::consts::PI / 180.0;

/// The wall slot of a ray that reads no wall.
const NO_WALL: u8 = 2;

// A `u32` holds a bit per ray.
const _: () = assert!(MAX_RANGE_SENSORS <= 32);

impl Default for SensorGeometry {
    fn default() -> Self {
        Self::new(&SensorLayout::new())
    }
}

impl SensorGeometry {
    /// Prepares a layout.
    pub fn new(layout: &SensorLayout) -> Self {
        let mut rays = heapless::Vec::new();
        for s in layout.sensors() {
            let ray = Ray {
                origin: s.pose.position(),
                direction: unit(s.pose.heading),
                min_range: if s.min_range > 0.0 { s.min_range } else { 0.0 },
                max_range: if s.max_range.is_finite() { s.max_range } else { f32::MAX },
                weight: s.weight,
                group: s.group,
                side: s.side(),
                sideways: math::cos(s.pose.heading).abs() < 0.1,
                ultrasonic: s.kind == SensorKind::Ultrasonic,
                cone_half_tan: if s.cone.is_finite() && s.cone > 0.0 {
                    math::tan(s.cone.min(3.0) / 2.0)
                } else {
                    0.0
                },
            };
            // Both vectors hold at most MAX_RANGE_SENSORS.
            let _ = rays.push(ray);
        }
        let pair = |side| ultrasonic_pair(&rays, side);
        let ultrasonic_pairs = [pair(Side::Left), pair(Side::Right)];
        let mut wall_slots = [NO_WALL; MAX_RANGE_SENSORS];
        let mut wall_rays = [0; 2];
        for (i, (slot, ray)) in wall_slots.iter_mut().zip(&rays).enumerate() {
            *slot = match ray.side {
                Some(Side::Left) if ray.follows_walls(Side::Left) => 0,
                Some(Side::Right) if ray.follows_walls(Side::Right) => 1,
                _ => NO_WALL,
            };
            if let Some(bits) = wall_rays.get_mut(usize::from(*slot)) {
                *bits |= 1 << i;
            }
        }
        let confirmers = [(Side::Left, ultrasonic_pairs[0]), (Side::Right, ultrasonic_pairs[1])];
        let confirmers = confirmers.map(|(side, pair)| {
            let Some((front, rear)) = pair else { return 0 };
            let mut bits = 0;
            for (i, ray) in rays.iter().enumerate() {
                if i != front && i != rear && ray.sideways && ray.side == Some(side) {
                    bits |= 1 << i;
                }
            }
            bits
        });
        let mut sensed = [0.0; FREE_BINS];
        for ray in &rays {
            let bearing = math::atan2(ray.direction.y, ray.direction.x);
            let half = math::atan(ray.cone_half_tan) + SENSED_SPREAD;
            let reach =
                if ray.ultrasonic { ray.max_range.min(ULTRASONIC_REACH) } else { ray.max_range };
            for (bin, range) in sensed.iter_mut().enumerate() {
                let offset = crate::geometry::angle_between(FreeSpace::angle_of(bin), bearing);
                if offset.abs() <= half {
                    *range = reach.max(*range);
                }
            }
        }
        Self { rays, ultrasonic_pairs, wall_rays, confirmers, sensed }
    }

    /// A bit per ray (bit `i` for ray `i`) that reads the walls on `side`.
    pub(crate) fn wall_rays(&self, side: Side) -> u32 {
        match side {
            Side::Left => self.wall_rays[0],
            Side::Right => self.wall_rays[1],
        }
    }

    /// A bit per ray (bit `i` for ray `i`) that looks straight out of `side` and is not one of
    /// its [`ultrasonic_pair`](Self::ultrasonic_pair); zero if the side has no pair.
    pub(crate) fn confirmers(&self, side: Side) -> u32 {
        match side {
            Side::Left => self.confirmers[0],
            Side::Right => self.confirmers[1],
        }
    }

    /// Whether some sensor looks along the free-space histogram's direction `bin`.
    pub fn senses(&self, bin: usize) -> bool {
        self.sensed_range(bin) > 0.0
    }

    /// How far along the free-space histogram's direction `bin` the sensors looking that way
    /// put what they see into memory, m (0 if none looks that way): a lane found free in
    /// memory is known free only that far.
    pub fn sensed_range(&self, bin: usize) -> f32 {
        self.sensed.get(bin).copied().unwrap_or(0.0)
    }

    /// The rays in frame order.
    pub fn rays(&self) -> &[Ray] {
        &self.rays
    }

    /// The front and rear ultrasonic sensors looking straight out of `side`, if there are
    /// exactly two: the straight-move controller reads a wall's angle from them.
    pub fn ultrasonic_pair(&self, side: Side) -> Option<(usize, usize)> {
        match side {
            Side::Left => self.ultrasonic_pairs[0],
            Side::Right => self.ultrasonic_pairs[1],
        }
    }
}

/// Indices (front, rear) of the two sideways ultrasonic rays on `side`, if exactly two at
/// different positions along the robot.
fn ultrasonic_pair(rays: &[Ray], side: Side) -> Option<(usize, usize)> {
    let mut found = rays
        .iter()
        .enumerate()
        .filter(|(_, r)| r.ultrasonic && r.sideways && r.side == Some(side))
        .map(|(i, _)| i);
    let (a, b) = (found.next()?, found.next()?);
    if found.next().is_some() {
        return None;
    }
    let (xa, xb) = (rays[a].origin.x, rays[b].origin.x);
    if (xa - xb).abs() < 0.02 {
        None
    } else if xa > xb {
        Some((a, b))
    } else {
        Some((b, a))
    }
}
