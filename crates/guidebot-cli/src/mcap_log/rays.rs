//! The range sensors as rays in the robot's frame: one `foxglove.SceneUpdate` per tick on
//! `/ranges` draws each reading as a ray from the sensor to what it saw; every sensor's full
//! reach is drawn faintly once, with the robot's footprint ([`Rays::reach`]).
//!
//! One message for all the sensors, rather than one per sensor, keeps logging cheap: a
//! message costs about the same to write whatever its size, and a tick has 16 sensors.

use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::{Color, LinePrimitive, Point3, SceneEntity, SceneUpdate, Timestamp};
use guidebot_core::SensorKind;
use guidebot_sim::Scenario;

use super::convert::{pose, rgba};
use super::scene::BASE_LINK;

/// Height of the rays above the floor, m: only for drawing.
pub(crate) const SENSOR_HEIGHT: f64 = 0.15;

const READING: Color = rgba(1.0, 0.35, 0.2, 0.95);
const REACH: Color = rgba(0.7, 0.7, 0.7, 0.3);

/// One ray of a sensor, in the robot frame.
struct Ray {
    origin: [f64; 2],
    direction: [f64; 2],
    max_range: f64,
}

/// The rays of every range sensor, refilled each tick.
pub(crate) struct Rays {
    /// Each sensor's rays: one along an infrared or laser beam, a few across an ultrasonic cone.
    sensors: Vec<Vec<Ray>>,
    update: SceneUpdate,
    /// The readings' line while a tick has none (an entity with no lines then: an empty line
    /// list is no drawing, and some viewers warn of it).
    spare: Option<LinePrimitive>,
}

impl Rays {
    /// The rays of a scenario's sensor layout.
    pub(crate) fn new(scenario: &Scenario) -> Self {
        let sensors = scenario
            .config
            .sensors
            .sensors()
            .iter()
            .map(|spec| {
                let n = match spec.kind {
                    SensorKind::Ultrasonic if spec.cone > 0.0 => {
                        scenario.body.ultrasonic_rays.max(2)
                    }
                    _ => 1,
                };
                let (cone, heading) = (f64::from(spec.cone), f64::from(spec.pose.heading));
                (0..n)
                    .map(|k| {
                        let across =
                            if n == 1 { 0.0 } else { f64::from(k) / f64::from(n - 1) - 0.5 };
                        let angle = heading + cone * across;
                        Ray {
                            origin: [f64::from(spec.pose.x), f64::from(spec.pose.y)],
                            direction: [angle.cos(), angle.sin()],
                            max_range: f64::from(spec.max_range),
                        }
                    })
                    .collect()
            })
            .collect();
        let entity = SceneEntity {
            id: "ranges".into(),
            frame_id: BASE_LINK.into(),
            frame_locked: true,
            lines: vec![rays_line(READING, 0.015)],
            ..SceneEntity::default()
        };
        Self {
            sensors,
            update: SceneUpdate { deletions: Vec::new(), entities: vec![entity] },
            spare: None,
        }
    }

    /// Every ray out to its sensor's maximum range, faint: what the sensors can see.
    pub(crate) fn reach(&self) -> LinePrimitive {
        let mut line = rays_line(REACH, 0.006);
        for ray in self.sensors.iter().flatten() {
            ray.push(&mut line.points, ray.max_range);
        }
        line
    }

    /// The rays of one tick's readings (NaN: no reading, no ray), stamped `at`.
    pub(crate) fn update(&mut self, at: Timestamp, ranges: &[f32]) -> &SceneUpdate {
        let entity = &mut self.update.entities[0];
        entity.timestamp = Some(at);
        let mut line = entity
            .lines
            .pop()
            .or_else(|| self.spare.take())
            .unwrap_or_else(|| rays_line(READING, 0.015));
        line.points.clear();
        for (rays, reading) in self.sensors.iter().zip(ranges) {
            if reading.is_finite() {
                for ray in rays {
                    ray.push(&mut line.points, f64::from(*reading));
                }
            }
        }
        if line.points.is_empty() {
            self.spare = Some(line);
        } else {
            entity.lines.push(line);
        }
        &self.update
    }
}

impl Ray {
    /// The ray's two ends, `length` apart.
    fn push(&self, points: &mut Vec<Point3>, length: f64) {
        let [x, y] = self.origin;
        points.push(Point3 { x, y, z: 0.0 });
        points.push(Point3 {
            x: x + length * self.direction[0],
            y: y + length * self.direction[1],
            z: 0.0,
        });
    }
}

/// A list of separate rays, drawn at the sensors' height.
fn rays_line(colour: Color, thickness: f64) -> LinePrimitive {
    LinePrimitive {
        r#type: LineType::LineList as i32,
        pose: Some(pose(0.0, 0.0, SENSOR_HEIGHT, 0.0)),
        thickness,
        color: Some(colour),
        ..LinePrimitive::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_per_beam_and_a_few_per_cone() {
        let scenario = Scenario::builtin("paper-sim").expect("builtin");
        let mut rays = Rays::new(&scenario);
        let n = scenario.config.sensors.len();
        let mut ranges = vec![f32::NAN; n];
        ranges[5] = 0.5;
        let update = rays.update(Timestamp::new(2, 0), &ranges).clone();
        let entity = &update.entities[0];
        assert_eq!(entity.timestamp, Some(Timestamp::new(2, 0)));
        // Sensor 5 is a front infrared sensor: one ray, 0.5 m long; the rest read nothing.
        let seen = &entity.lines[0].points;
        assert_eq!(seen.len(), 2);
        let length = ((seen[1].x - seen[0].x).powi(2) + (seen[1].y - seen[0].y).powi(2)).sqrt();
        assert!((length - 0.5).abs() < 1e-6, "{length}");
        // A tick with no reading has no line at all, and the next with one has it again.
        let none = rays.update(Timestamp::new(3, 0), &vec![f32::NAN; n]).clone();
        assert!(none.entities[0].lines.is_empty(), "{none:?}");
        let again = rays.update(Timestamp::new(4, 0), &ranges).clone();
        assert_eq!(again.entities[0].lines, entity.lines);
        // Their reach: 12 infrared rays and 4 ultrasonic cones of a few rays.
        let rays_per_cone = scenario.body.ultrasonic_rays as usize;
        assert_eq!(rays.reach().points.len(), 2 * (12 + 4 * rays_per_cone));
    }
}
