//! Where each range sensor sits on the robot and what it can measure: its group, its kind
//! (an infrared sensor's voltage curve, or an ultrasonic cone), and the paper robot's layout.

use super::MAX_RANGE_SENSORS;
use crate::geometry::{Pose2, Side};
use crate::math;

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

    /// Whether any group's range is under that group's threshold in `thresholds`.
    pub fn any_below(&self, thresholds: &GroupRanges) -> bool {
        self.front < thresholds.front
            || self.corner < thresholds.corner
            || self.side < thresholds.side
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

    /// The range nearer than the peak that reads as `range` (the other root of the fold), m;
    /// `None` for a reading no near obstacle gives (nearer than the peak, or beyond what the
    /// fold reaches at contact).
    pub fn fold_back(&self, range: f32) -> Option<f32> {
        // NaN compares false: no near root.
        if range.is_nan() || range < self.peak_range {
            return None;
        }
        let peak = self.volts_at_range(self.peak_range);
        let fraction = (self.volts_at_range(range) / peak - FOLD_FLOOR) / (1.0 - FOLD_FLOOR);
        (0.0..=1.0).contains(&fraction).then_some(fraction * self.peak_range)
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

/// The robot's range sensors, in the order their readings appear in a [`SensorFrame`](super::SensorFrame).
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
