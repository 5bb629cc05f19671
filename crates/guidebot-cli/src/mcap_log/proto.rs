//! Protobuf encoding of the messages sent every tick, in one pass over each message: byte
//! for byte what prost writes (the tests hold it to that), for about a third of the cost.
//!
//! prost writes a nested message's length before its fields, so it measures every nested
//! message once per level above it (a ray's end point, five levels down in a `SceneUpdate`,
//! is measured four times). Here a nested message is written after a one-byte length, which
//! is widened in place the rare times the message is 128 bytes or longer. The primitives only
//! the world uses (sent once) go through prost.

use foxglove::Encode;
use foxglove::messages::{
    Color, CylinderPrimitive, Duration, FrameTransform, KeyValuePair, LaserScan, LinePrimitive,
    Log, Point3, Pose, PoseInFrame, Quaternion, SceneEntity, SceneUpdate, Timestamp, Vector3,
};

/// Why a message could not be encoded: prost's `EncodeError`, a buffer too small, which a
/// `Vec` never is.
pub(crate) type EncodeError = <Log as Encode>::Error;

/// A message as protobuf.
pub(crate) trait Wire {
    /// Appends the message's fields to `out`, as prost's `encode` would.
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError>;
}

const VARINT: u32 = 0;
const FIXED64: u32 = 1;
const LENGTH_DELIMITED: u32 = 2;
const FIXED32: u32 = 5;

fn varint(out: &mut Vec<u8>, mut value: u64) {
    while value >= 0x80 {
        out.push((value as u8) | 0x80);
        value >>= 7;
    }
    out.push(value as u8);
}

fn key(out: &mut Vec<u8>, tag: u32, wire_type: u32) {
    varint(out, u64::from(tag << 3 | wire_type));
}

/// A `double` field: left out when zero, as proto3 leaves out defaults.
fn double(out: &mut Vec<u8>, tag: u32, value: f64) {
    if value != 0.0 {
        key(out, tag, FIXED64);
        out.extend_from_slice(&value.to_le_bytes());
    }
}

fn uint32(out: &mut Vec<u8>, tag: u32, value: u32) {
    if value != 0 {
        key(out, tag, VARINT);
        varint(out, u64::from(value));
    }
}

/// An `int32` or enum field: negative values are sign-extended to ten bytes, as prost does.
fn int32(out: &mut Vec<u8>, tag: u32, value: i32) {
    if value != 0 {
        key(out, tag, VARINT);
        varint(out, i64::from(value) as u64);
    }
}

/// A packed `repeated double` field: left out when empty.
fn doubles(out: &mut Vec<u8>, tag: u32, values: &[f64]) {
    if !values.is_empty() {
        key(out, tag, LENGTH_DELIMITED);
        varint(out, 8 * values.len() as u64);
        for value in values {
            out.extend_from_slice(&value.to_le_bytes());
        }
    }
}

fn boolean(out: &mut Vec<u8>, tag: u32, value: bool) {
    if value {
        key(out, tag, VARINT);
        out.push(1);
    }
}

fn string(out: &mut Vec<u8>, tag: u32, value: &str) {
    if !value.is_empty() {
        key(out, tag, LENGTH_DELIMITED);
        varint(out, value.len() as u64);
        out.extend_from_slice(value.as_bytes());
    }
}

/// A nested message, written whatever it holds (as prost writes a `Some` message field and
/// each element of a repeated one).
fn message(out: &mut Vec<u8>, tag: u32, m: &impl Wire) -> Result<(), EncodeError> {
    key(out, tag, LENGTH_DELIMITED);
    let at = out.len();
    out.push(0);
    m.fields(out)?;
    let length = out.len() - at - 1;
    if length < 0x80 {
        out[at] = length as u8;
    } else {
        let mut prefix = Vec::with_capacity(4);
        varint(&mut prefix, length as u64);
        out.splice(at..=at, prefix);
    }
    Ok(())
}

fn optional(out: &mut Vec<u8>, tag: u32, m: Option<&impl Wire>) -> Result<(), EncodeError> {
    m.map_or(Ok(()), |m| message(out, tag, m))
}

fn repeated(out: &mut Vec<u8>, tag: u32, ms: &[impl Wire]) -> Result<(), EncodeError> {
    ms.iter().try_for_each(|m| message(out, tag, m))
}

/// A message prost encodes: for what is sent once, not every tick.
struct ByProst<'a, T>(&'a T);

impl<T: Encode<Error = EncodeError>> Wire for ByProst<'_, T> {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        self.0.encode(out)
    }
}

fn by_prost<T: Encode<Error = EncodeError>>(
    out: &mut Vec<u8>,
    tag: u32,
    ms: &[T],
) -> Result<(), EncodeError> {
    ms.iter().try_for_each(|m| message(out, tag, &ByProst(m)))
}

impl Wire for Timestamp {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        uint32(out, 1, self.sec());
        uint32(out, 2, self.nsec());
        Ok(())
    }
}

impl Wire for Duration {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        int32(out, 1, self.sec());
        uint32(out, 2, self.nsec());
        Ok(())
    }
}

impl Wire for Vector3 {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        double(out, 1, self.x);
        double(out, 2, self.y);
        double(out, 3, self.z);
        Ok(())
    }
}

impl Wire for Point3 {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        double(out, 1, self.x);
        double(out, 2, self.y);
        double(out, 3, self.z);
        Ok(())
    }
}

impl Wire for Quaternion {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        double(out, 1, self.x);
        double(out, 2, self.y);
        double(out, 3, self.z);
        double(out, 4, self.w);
        Ok(())
    }
}

impl Wire for Color {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        double(out, 1, self.r);
        double(out, 2, self.g);
        double(out, 3, self.b);
        double(out, 4, self.a);
        Ok(())
    }
}

impl Wire for Pose {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.position.as_ref())?;
        optional(out, 2, self.orientation.as_ref())
    }
}

impl Wire for KeyValuePair {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        string(out, 1, &self.key);
        string(out, 2, &self.value);
        Ok(())
    }
}

impl Wire for FrameTransform {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.timestamp.as_ref())?;
        string(out, 2, &self.parent_frame_id);
        string(out, 3, &self.child_frame_id);
        optional(out, 4, self.translation.as_ref())?;
        optional(out, 5, self.rotation.as_ref())
    }
}

impl Wire for PoseInFrame {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.timestamp.as_ref())?;
        string(out, 2, &self.frame_id);
        optional(out, 3, self.pose.as_ref())
    }
}

impl Wire for CylinderPrimitive {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.pose.as_ref())?;
        optional(out, 2, self.size.as_ref())?;
        double(out, 3, self.bottom_scale);
        double(out, 4, self.top_scale);
        optional(out, 5, self.color.as_ref())
    }
}

impl Wire for LinePrimitive {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        int32(out, 1, self.r#type);
        optional(out, 2, self.pose.as_ref())?;
        double(out, 3, self.thickness);
        boolean(out, 4, self.scale_invariant);
        repeated(out, 5, &self.points)?;
        optional(out, 6, self.color.as_ref())?;
        repeated(out, 7, &self.colors)?;
        if !self.indices.is_empty() {
            // Packed, as proto3 packs repeated scalars.
            key(out, 8, LENGTH_DELIMITED);
            varint(out, 4 * self.indices.len() as u64);
            for index in &self.indices {
                out.extend_from_slice(&index.to_le_bytes());
            }
        }
        Ok(())
    }
}

impl Wire for SceneEntity {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.timestamp.as_ref())?;
        string(out, 2, &self.frame_id);
        string(out, 3, &self.id);
        optional(out, 4, self.lifetime.as_ref())?;
        boolean(out, 5, self.frame_locked);
        repeated(out, 6, &self.metadata)?;
        by_prost(out, 7, &self.arrows)?;
        by_prost(out, 8, &self.cubes)?;
        by_prost(out, 9, &self.spheres)?;
        repeated(out, 10, &self.cylinders)?;
        repeated(out, 11, &self.lines)?;
        by_prost(out, 12, &self.triangles)?;
        by_prost(out, 13, &self.texts)?;
        by_prost(out, 14, &self.models)
    }
}

impl Wire for SceneUpdate {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        by_prost(out, 1, &self.deletions)?;
        repeated(out, 2, &self.entities)
    }
}

impl Wire for Log {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.timestamp.as_ref())?;
        int32(out, 2, self.level);
        string(out, 3, &self.message);
        string(out, 4, &self.name);
        string(out, 5, &self.file);
        if self.line != 0 {
            key(out, 6, FIXED32);
            out.extend_from_slice(&self.line.to_le_bytes());
        }
        Ok(())
    }
}

impl Wire for LaserScan {
    fn fields(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        optional(out, 1, self.timestamp.as_ref())?;
        string(out, 2, &self.frame_id);
        optional(out, 3, self.pose.as_ref())?;
        double(out, 4, self.start_angle);
        double(out, 5, self.end_angle);
        doubles(out, 6, &self.ranges);
        doubles(out, 7, &self.intensities);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use foxglove::messages::line_primitive::Type as LineType;
    use foxglove::messages::log::Level;
    use foxglove::messages::{ArrowPrimitive, CubePrimitive, SceneEntityDeletion};

    use super::*;

    fn same_as_prost<T: Wire + Encode<Error = EncodeError>>(m: &T) {
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        m.fields(&mut ours).expect("encoded");
        m.encode(&mut theirs).expect("encoded");
        assert_eq!(ours, theirs);
    }

    fn v(x: f64, y: f64, z: f64) -> Vector3 {
        Vector3 { x, y, z }
    }

    fn stamp(sec: u32, nsec: u32) -> Option<Timestamp> {
        Some(Timestamp::new(sec, nsec))
    }

    #[test]
    fn frames_and_poses_encode_as_prost_encodes_them() {
        let odd = [0.0, -0.0, 1.5, -2.25e-300, f64::NAN, f64::INFINITY, f64::MAX];
        for (i, &x) in odd.iter().enumerate() {
            let y = odd[(i + 3) % odd.len()];
            let rotation = Quaternion { x, y, z: -x, w: 1.0 };
            same_as_prost(&FrameTransform {
                timestamp: stamp(i as u32 * 1000, u32::MAX - i as u32),
                parent_frame_id: "world".into(),
                child_frame_id: if i % 2 == 0 { String::new() } else { "base_link".into() },
                translation: Some(v(x, y, 0.0)),
                rotation: (i % 3 != 0).then_some(rotation),
            });
            same_as_prost(&PoseInFrame {
                timestamp: stamp(0, 0),
                frame_id: "world".into(),
                pose: Some(Pose { position: Some(v(y, x, 1.0)), orientation: Some(rotation) }),
            });
        }
        same_as_prost(&FrameTransform::default());
        same_as_prost(&PoseInFrame { pose: Some(Pose::default()), ..PoseInFrame::default() });
    }

    #[test]
    fn scene_updates_encode_as_prost_encodes_them() {
        // Long enough for lengths of two and three bytes.
        let points: Vec<Point3> =
            (0..2000).map(|i| Point3 { x: f64::from(i) * 0.5, y: -1.0, z: 0.0 }).collect();
        let colour = Some(Color { r: 1.0, g: 0.0, b: 0.5, a: 0.9 });
        let rays = SceneEntity {
            timestamp: stamp(54, 820_000_000),
            frame_id: "base_link".into(),
            id: "ranges".into(),
            frame_locked: true,
            lines: vec![
                LinePrimitive {
                    r#type: LineType::LineList as i32,
                    pose: Some(Pose { position: Some(v(0.0, 0.0, 0.15)), orientation: None }),
                    thickness: 0.015,
                    points: points[..3].to_vec(),
                    color: colour,
                    ..LinePrimitive::default()
                },
                LinePrimitive {
                    r#type: -1,
                    scale_invariant: true,
                    points: points.clone(),
                    colors: vec![Color::default(); 3],
                    indices: vec![0, 1, u32::MAX],
                    ..LinePrimitive::default()
                },
            ],
            ..SceneEntity::default()
        };
        let person = SceneEntity {
            id: "person-0".into(),
            frame_id: "world".into(),
            metadata: vec![KeyValuePair { key: "kind".into(), value: "person".into() }],
            cylinders: vec![CylinderPrimitive {
                pose: Some(Pose::default()),
                size: Some(v(0.5, 0.5, 1.7)),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: colour,
            }],
            lifetime: Some(Duration::new(-3, 5)),
            ..SceneEntity::default()
        };
        let world = SceneEntity {
            arrows: vec![ArrowPrimitive { shaft_length: 0.3, ..ArrowPrimitive::default() }],
            cubes: vec![CubePrimitive { size: Some(v(1.0, 2.0, 3.0)), ..CubePrimitive::default() }],
            ..person.clone()
        };
        same_as_prost(&SceneUpdate {
            deletions: vec![SceneEntityDeletion {
                id: "x".into(),
                ..SceneEntityDeletion::default()
            }],
            entities: vec![rays, person, world, SceneEntity::default()],
        });
        same_as_prost(&SceneUpdate::default());
    }

    #[test]
    fn laser_scans_encode_as_prost_encodes_them() {
        for beams in [0, 1, 16, 64] {
            same_as_prost(&LaserScan {
                timestamp: stamp(3, 10_000_000),
                frame_id: "base_link".into(),
                pose: Some(Pose { position: Some(v(0.0, 0.0, 0.15)), orientation: None }),
                start_angle: -2.945,
                end_angle: if beams > 1 { 2.945 } else { 0.0 },
                ranges: (0..beams).map(|i| 0.25 + f64::from(i) * 0.02).collect(),
                intensities: if beams == 16 { vec![0.0, -1.0, f64::NAN] } else { Vec::new() },
            });
        }
        same_as_prost(&LaserScan::default());
    }

    #[test]
    fn log_lines_encode_as_prost_encodes_them() {
        same_as_prost(&Log {
            timestamp: stamp(1, 2),
            level: Level::Warning as i32,
            message: "collision (2 contacts)".into(),
            name: "guidebot".into(),
            file: "run.rs".into(),
            line: 7,
        });
        same_as_prost(&Log::default());
    }
}
