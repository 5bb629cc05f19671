//! Range sensors: where each one sits on the robot, what it can measure and how an infrared
//! sensor's voltage maps to metres (`layout`); the rays the control loop reads them by
//! (`rays`); and here, one tick's readings, which of them are valid, and the obstacle points
//! they give in the robot and world frames (fig. 4).

use crate::geometry::{Pose2, Vec2};
use crate::odometry::EncoderCounts;

mod fold;
mod layout;
mod rays;

pub(crate) use fold::FoldWatch;
pub use layout::{GroupRanges, IrCurve, SensorGroup, SensorKind, SensorLayout, SensorSpec};
pub use rays::{Ray, SensorGeometry};

/// How many range sensors a layout can hold.
pub const MAX_RANGE_SENSORS: usize = 24;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Side;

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
