//! Range sensors: where each one sits on the robot, what it can measure, how an infrared
//! sensor's voltage maps to metres, which readings are valid, and the obstacle points they give
//! in the robot and world frames (fig. 4).

use crate::free_space::{FREE_BINS, FreeSpace};
use crate::geometry::{Pose2, Side, Vec2, unit};
use crate::math;
use crate::memory::ULTRASONIC_REACH;
use crate::odometry::EncoderCounts;

/// How many range sensors a layout can hold.
pub const MAX_RANGE_SENSORS: usize = 24;

/// Where a sensor looks, which sets the thresholds its readings are compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SensorGroup {
    /// Looking ahead.
    Front,
    /// Looking diagonally out of a front corner.
    Corner,
    /// Looking sideways.
    Side,
}

/// A threshold distance for each sensor group, m.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct GroupRanges {
    /// For front sensors, m.
    pub front: f32,
    /// For corner sensors, m.
    pub corner: f32,
    /// For side sensors, m.
    pub side: f32,
}

impl GroupRanges {
    /// The threshold for a group.
    pub const fn get(&self, group: SensorGroup) -> f32 {
        match group {
            SensorGroup::Front => self.front,
            SensorGroup::Corner => self.corner,
            SensorGroup::Side => self.side,
        }
    }
}

/// An infrared triangulation sensor's output curve, Sharp GP2Y0A-style.
///
/// Beyond its peak the output voltage falls with range as `V = (d / scale)^(-1/exponent)`,
/// i.e. `d = scale · V^(-exponent)`. Closer than the peak the voltage falls again, so a very
/// near obstacle reads as a farther one: the sensor cannot tell, and neither can the core.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct IrCurve {
    /// Range at 1 V output, m.
    pub scale: f32,
    /// Power-law exponent, dimensionless.
    pub exponent: f32,
    /// Range of peak output, m: the nearest unambiguous range.
    pub peak_range: f32,
}

/// Voltage at contact as a fraction of the peak voltage (the fold below the peak range).
const FOLD_FLOOR: f32 = 0.4;

impl IrCurve {
    /// A 0.10-0.80 m sensor like the Sharp GP2Y0A21 (the paper's side sensors).
    pub const SHORT_RANGE: IrCurve = IrCurve { scale: 0.2786, exponent: 1.15, peak_range: 0.10 };
    /// A 0.20-1.50 m sensor like the Sharp GP2Y0A02 (the paper's front and corner sensors).
    pub const LONG_RANGE: IrCurve = IrCurve { scale: 0.6157, exponent: 1.1068, peak_range: 0.20 };

    /// The range the curve assigns to an output voltage, m (infinite for no output).
    pub fn range_from_volts(&self, volts: f32) -> f32 {
        if !volts.is_finite() || volts <= 0.0 {
            return f32::INFINITY;
        }
        self.scale * math::powf(volts, -self.exponent)
    }

    /// The voltage the sensor outputs for an obstacle at `range` m, including the fold below
    /// the peak range (0 V for no obstacle).
    pub fn volts_at_range(&self, range: f32) -> f32 {
        if !range.is_finite() || self.scale <= 0.0 || self.exponent <= 0.0 {
            return 0.0;
        }
        let beyond_peak = |d: f32| math::powf(d / self.scale, -1.0 / self.exponent);
        if range >= self.peak_range {
            beyond_peak(range)
        } else {
            let fraction = (range / self.peak_range).max(0.0);
            beyond_peak(self.peak_range) * (FOLD_FLOOR + (1.0 - FOLD_FLOOR) * fraction)
        }
    }
}

/// The physics a range sensor uses.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SensorKind {
    /// Infrared triangulation with this output curve.
    Infrared(IrCurve),
    /// Ultrasonic time of flight: the nearest echo within its cone.
    Ultrasonic,
    /// A laser time-of-flight beam (one ray of a lidar).
    Laser,
}

/// One range sensor: where it sits, which way it looks and what it can measure.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SensorSpec {
    /// Position and pointing direction in the robot frame.
    pub pose: Pose2,
    /// Nearest valid reading, m.
    pub min_range: f32,
    /// Farthest valid reading, m.
    pub max_range: f32,
    /// Which thresholds apply.
    pub group: SensorGroup,
    /// Weight α_i in the avoid-obstacles sum (eq. 6); 0 leaves the sensor out of it.
    pub weight: f32,
    /// The sensing physics.
    pub kind: SensorKind,
    /// Full opening angle of the beam, rad (0 for a ray).
    pub cone: f32,
}

impl SensorSpec {
    /// The side of the robot the sensor looks to, or `None` if it looks straight ahead/back.
    pub fn side(&self) -> Option<Side> {
        let lateral = math::sin(self.pose.heading);
        if lateral > 0.05 {
            Some(Side::Left)
        } else if lateral < -0.05 {
            Some(Side::Right)
        } else {
            None
        }
    }
}

/// The robot's range sensors, in the order their readings appear in a [`SensorFrame`].
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct SensorLayout {
    sensors: heapless::Vec<SensorSpec, MAX_RANGE_SENSORS>,
}

/// A list of sensors; one too many for the layout is an error that says how many fit.
#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for SensorLayout {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Sensors;

        impl<'de> serde::de::Visitor<'de> for Sensors {
            type Value = SensorLayout;

            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                write!(f, "a list of at most {MAX_RANGE_SENSORS} sensors")
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut layout = SensorLayout::new();
                while let Some(sensor) = seq.next_element()? {
                    if layout.push(sensor).is_err() {
                        let n = MAX_RANGE_SENSORS
                            + 1
                            + core::iter::from_fn(|| {
                                seq.next_element::<serde::de::IgnoredAny>().ok().flatten()
                            })
                            .count();
                        return Err(serde::de::Error::invalid_length(n, &self));
                    }
                }
                Ok(layout)
            }
        }

        deserializer.deserialize_seq(Sensors)
    }
}

impl SensorLayout {
    /// An empty layout.
    pub const fn new() -> Self {
        Self { sensors: heapless::Vec::new() }
    }

    /// Adds a sensor; a full layout hands it back.
    pub fn push(&mut self, sensor: SensorSpec) -> Result<(), SensorSpec> {
        self.sensors.push(sensor)
    }

    /// The sensors in frame order.
    pub fn sensors(&self) -> &[SensorSpec] {
        &self.sensors
    }

    /// Mutable access to the sensors (to tune a preset).
    pub fn sensors_mut(&mut self) -> &mut [SensorSpec] {
        &mut self.sensors
    }

    /// Number of sensors.
    pub fn len(&self) -> usize {
        self.sensors.len()
    }

    /// Whether there are no sensors.
    pub fn is_empty(&self) -> bool {
        self.sensors.is_empty()
    }

    /// The paper's robot: 6 front and 2 corner long-range IR, 4 side short-range IR and
    /// 4 side ultrasonic sensors on a 0.40 m x 0.36 m body (positions are ours; fig. 2 shows
    /// the arrangement without dimensions).
    ///
    /// Frame order: IR left side rear, left side front, left corner, front 1-6 (left to
    /// right), right corner, right side front, right side rear; then ultrasonic left front,
    /// left rear, right front, right rear.
    pub fn paper_robot() -> Self {
        let deg = |d: f32| d * core::f32::consts::PI / 180.0;
        let ir = |x: f32, y: f32, bearing: f32, group: SensorGroup| {
            let (curve, min_range, max_range, weight) = match group {
                SensorGroup::Side => (IrCurve::SHORT_RANGE, 0.10, 0.80, 0.5),
                SensorGroup::Corner => (IrCurve::LONG_RANGE, 0.20, 1.50, 1.0),
                SensorGroup::Front => (IrCurve::LONG_RANGE, 0.20, 1.50, 1.0),
            };
            SensorSpec {
                pose: Pose2::new(x, y, deg(bearing)),
                min_range,
                max_range,
                group,
                weight,
                kind: SensorKind::Infrared(curve),
                cone: 0.0,
            }
        };
        let sonar = |x: f32, y: f32, bearing: f32| SensorSpec {
            pose: Pose2::new(x, y, deg(bearing)),
            min_range: 0.02,
            max_range: 4.00,
            group: SensorGroup::Side,
            weight: 0.0,
            kind: SensorKind::Ultrasonic,
            cone: deg(15.0),
        };
        use SensorGroup::{Corner, Front, Side as S};
        let all = [
            ir(-0.10, 0.18, 90.0, S),
            ir(0.10, 0.18, 90.0, S),
            ir(0.20, 0.18, 45.0, Corner),
            ir(0.20, 0.15, 25.0, Front),
            ir(0.20, 0.09, 15.0, Front),
            ir(0.20, 0.03, 5.0, Front),
            ir(0.20, -0.03, -5.0, Front),
            ir(0.20, -0.09, -15.0, Front),
            ir(0.20, -0.15, -25.0, Front),
            ir(0.20, -0.18, -45.0, Corner),
            ir(0.10, -0.18, -90.0, S),
            ir(-0.10, -0.18, -90.0, S),
            sonar(0.15, 0.18, 90.0),
            sonar(-0.15, 0.18, 90.0),
            sonar(0.15, -0.18, -90.0),
            sonar(-0.15, -0.18, -90.0),
        ];
        let mut layout = Self::new();
        for s in all {
            // 16 sensors always fit in MAX_RANGE_SENSORS.
            let _ = layout.push(s);
        }
        layout
    }
}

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

/// Everything the robot's sensors report in one control tick.
///
/// Any reading may be missing: `None`, NaN, infinite, negative or out of the sensor's range
/// all mean "no reading", and the core never lets such a value reach its outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFrame {
    /// Cumulative wheel encoder counts.
    pub encoders: Option<EncoderCounts>,
    /// Absolute heading from the compass, rad (its zero need not be the world's +x).
    pub compass: Option<f32>,
    /// Range readings in metres, in the layout's order; entries past the layout are ignored.
    pub ranges: [f32; MAX_RANGE_SENSORS],
}

impl Default for SensorFrame {
    fn default() -> Self {
        Self::empty()
    }
}

impl SensorFrame {
    /// A frame with no readings at all.
    pub const fn empty() -> Self {
        Self { encoders: None, compass: None, ranges: [f32::NAN; MAX_RANGE_SENSORS] }
    }

    /// Stores an infrared sensor's output voltage as a range through its curve; returns
    /// `false` (storing nothing) if `index` is not an infrared sensor of `layout`.
    pub fn set_ir_volts(&mut self, layout: &SensorLayout, index: usize, volts: f32) -> bool {
        match layout.sensors().get(index).map(|s| s.kind) {
            Some(SensorKind::Infrared(curve)) if index < MAX_RANGE_SENSORS => {
                self.ranges[index] = curve.range_from_volts(volts);
                true
            }
            _ => false,
        }
    }
}

/// One tick's range readings, validated against their sensors.
///
/// A sensor without a valid reading offers the point at its maximum range: it sees nothing
/// nearer, which is what the avoid and follow-wall vectors need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scan {
    len: usize,
    readings: [Option<f32>; MAX_RANGE_SENSORS],
}

impl Scan {
    /// Validates the frame's ranges against the sensors.
    #[inline]
    pub fn new(sensors: &SensorGeometry, frame: &SensorFrame) -> Self {
        let mut readings = [None; MAX_RANGE_SENSORS];
        for ((slot, ray), &raw) in readings.iter_mut().zip(sensors.rays()).zip(&frame.ranges) {
            *slot = ray.reading(raw);
        }
        Scan { len: sensors.rays().len(), readings }
    }

    /// Number of sensors scanned.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there were no sensors.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The valid readings, m, in frame order.
    pub fn readings(&self) -> &[Option<f32>] {
        &self.readings[..self.len]
    }

    /// The obstacle point of sensor `index` in the robot frame (max range if nothing seen).
    pub fn point(&self, sensors: &SensorGeometry, index: usize) -> Option<Vec2> {
        let ray = sensors.rays().get(index)?;
        let range = self.readings().get(index)?.unwrap_or(ray.max_range);
        Some(ray.point_at(range))
    }

    /// The obstacle points in the robot frame, in frame order.
    pub fn points<'a>(&'a self, sensors: &'a SensorGeometry) -> impl Iterator<Item = Vec2> + 'a {
        sensors
            .rays()
            .iter()
            .zip(self.readings())
            .map(|(ray, r)| ray.point_at(r.unwrap_or(ray.max_range)))
    }

    /// The obstacle point of sensor `index` in the world frame, given the robot's pose.
    pub fn world_point(
        &self,
        sensors: &SensorGeometry,
        index: usize,
        robot: &Pose2,
    ) -> Option<Vec2> {
        self.point(sensors, index).map(|p| robot.to_world(p))
    }

    /// The nearest valid reading of each sensor group, m (infinite where none reads).
    pub fn nearest_by_group(&self, sensors: &SensorGeometry) -> GroupRanges {
        let mut nearest =
            GroupRanges { front: f32::INFINITY, corner: f32::INFINITY, side: f32::INFINITY };
        for (ray, reading) in sensors.rays().iter().zip(self.readings()) {
            if let Some(r) = *reading {
                let slot = match ray.group {
                    SensorGroup::Front => &mut nearest.front,
                    SensorGroup::Corner => &mut nearest.corner,
                    SensorGroup::Side => &mut nearest.side,
                };
                *slot = slot.min(r);
            }
        }
        nearest
    }
}

impl GroupRanges {
    /// Whether any group's range is under that group's threshold in `thresholds`.
    pub fn any_below(&self, thresholds: &GroupRanges) -> bool {
        self.front < thresholds.front
            || self.corner < thresholds.corner
            || self.side < thresholds.side
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_cover_their_datasheet_ranges() {
        let short = IrCurve::SHORT_RANGE;
        assert!((short.range_from_volts(short.volts_at_range(0.10)) - 0.10).abs() < 1e-4);
        assert!((short.range_from_volts(short.volts_at_range(0.80)) - 0.80).abs() < 1e-3);
        assert!(short.volts_at_range(0.10) > 2.0 && short.volts_at_range(0.10) < 3.0);
        let long = IrCurve::LONG_RANGE;
        assert!((long.range_from_volts(long.volts_at_range(1.5)) - 1.5).abs() < 1e-3);
        assert!(long.volts_at_range(0.2) > 2.0 && long.volts_at_range(0.2) < 3.0);
    }

    #[test]
    fn too_close_reads_far() {
        let long = IrCurve::LONG_RANGE;
        let apparent = long.range_from_volts(long.volts_at_range(0.05));
        assert!(apparent > 0.25, "a 5 cm obstacle looks like {apparent} m");
    }

    #[test]
    fn no_reflection_is_no_reading() {
        let long = IrCurve::LONG_RANGE;
        assert_eq!(long.volts_at_range(f32::INFINITY), 0.0);
        assert_eq!(long.range_from_volts(0.0), f32::INFINITY);
        assert_eq!(long.range_from_volts(f32::NAN), f32::INFINITY);
    }

    #[test]
    fn validity() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let front = sensors.rays()[5];
        assert_eq!(front.reading(0.5), Some(0.5));
        assert_eq!(front.reading(0.1), None);
        assert_eq!(front.reading(2.0), None);
        assert_eq!(front.reading(-0.5), None);
        assert_eq!(front.reading(f32::NAN), None);
        assert_eq!(front.reading(f32::INFINITY), None);
    }

    #[test]
    fn paper_layout_is_complete_and_mirrored() {
        let layout = SensorLayout::paper_robot();
        assert_eq!(layout.len(), 16);
        let ir = |g| {
            layout
                .sensors()
                .iter()
                .filter(|s| matches!(s.kind, SensorKind::Infrared(_)) && s.group == g)
                .count()
        };
        assert_eq!(
            (ir(SensorGroup::Front), ir(SensorGroup::Corner), ir(SensorGroup::Side)),
            (6, 2, 4)
        );
        for i in 0..6 {
            let (a, b) = (layout.sensors()[i], layout.sensors()[11 - i]);
            assert!(
                (a.pose.y + b.pose.y).abs() < 1e-6
                    && (a.pose.heading + b.pose.heading).abs() < 1e-6
            );
        }
        let sensors = SensorGeometry::new(&layout);
        assert_eq!(sensors.ultrasonic_pair(Side::Left), Some((12, 13)));
        assert_eq!(sensors.ultrasonic_pair(Side::Right), Some((14, 15)));
        let ray = sensors.rays()[2];
        assert_eq!((ray.side, ray.sideways, ray.ultrasonic), (Some(Side::Left), false, false));
    }

    #[test]
    fn scan_points_in_both_frames() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let mut frame = SensorFrame::empty();
        frame.ranges[1] = 0.3; // left side front, at (0.10, 0.18) looking +y
        let scan = Scan::new(&sensors, &frame);
        let points: heapless::Vec<Vec2, 16> = scan.points(&sensors).collect();
        assert!((points[1] - Vec2::new(0.10, 0.48)).norm() < 1e-5);
        // No reading: the point sits at max range.
        assert!((points[0] - Vec2::new(-0.10, 0.98)).norm() < 1e-5);
        let robot = Pose2::new(1.0, 1.0, core::f32::consts::FRAC_PI_2);
        let w = scan.world_point(&sensors, 1, &robot).expect("sensor exists");
        assert!((w - Vec2::new(1.0 - 0.48, 1.10)).norm() < 1e-5);
    }

    #[test]
    fn nearest_by_group_and_thresholds() {
        let sensors = SensorGeometry::new(&SensorLayout::paper_robot());
        let mut frame = SensorFrame::empty();
        frame.ranges[5] = 0.9;
        frame.ranges[6] = 0.5;
        frame.ranges[0] = 0.2;
        frame.ranges[7] = 0.1; // below the front sensors' minimum: no reading
        let nearest = Scan::new(&sensors, &frame).nearest_by_group(&sensors);
        assert_eq!((nearest.front, nearest.corner, nearest.side), (0.5, f32::INFINITY, 0.2));
        let t = GroupRanges { front: 0.6, corner: 0.45, side: 0.25 };
        assert!(nearest.any_below(&t));
        let t = GroupRanges { front: 0.4, corner: 0.45, side: 0.15 };
        assert!(!nearest.any_below(&t));
    }

    #[test]
    fn set_ir_volts_converts() {
        let layout = SensorLayout::paper_robot();
        let mut frame = SensorFrame::empty();
        let v = IrCurve::LONG_RANGE.volts_at_range(0.7);
        assert!(frame.set_ir_volts(&layout, 5, v));
        assert!((frame.ranges[5] - 0.7).abs() < 1e-4);
        assert!(!frame.set_ir_volts(&layout, 12, v), "12 is ultrasonic");
        assert!(!frame.set_ir_volts(&layout, 40, v));
    }
}
