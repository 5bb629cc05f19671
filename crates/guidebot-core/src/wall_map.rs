//! Straight walls as lines in the world frame, learnt where the pose is known, by which a
//! later sighting of the same wall sets the robot's distance from it right again.
//!
//! A heading corrected by walls and compass still lets the position drift across a corridor:
//! a few hundredths of a radian held for a few metres is several centimetres, and a compass
//! bent by steel that is trusted for a while is tens. A corridor's walls do not move, and the
//! side ultrasonic pair measures the distance to them to about a centimetre: a wall seen at
//! the start, where the pose is known, tells the robot how far across the corridor it is
//! wherever it sees that wall again.

use crate::geometry::{Pose2, Side, Vec2, unit};
use crate::heading::direction_between;

/// A straight wall beside the robot as one side's ultrasonic pair reads it (robot frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WallLine {
    /// The wall's direction in the robot frame, rad (modulo π).
    pub(crate) angle: f32,
    /// The wall's distance from the robot's centre, m.
    pub(crate) distance: f32,
}

impl WallLine {
    /// The point of the wall nearest the robot's centre, in the robot frame, for a wall on
    /// `side`.
    fn foot(&self, side: Side) -> Vec2 {
        let towards = match side {
            Side::Left => self.angle + core::f32::consts::FRAC_PI_2,
            Side::Right => self.angle - core::f32::consts::FRAC_PI_2,
        };
        unit(towards) * self.distance
    }
}

/// How many lines [`WallMap`] keeps.
const WALL_LINES: usize = 4;
/// A wall seen is taken for a known line within this of its direction, rad...
const SAME_DIRECTION: f32 = 0.1;
/// ...and this of its place, m: well under any corridor's width, so the wall across the
/// corridor is never taken for this one, and over what the position drifts between sightings.
pub(crate) const SAME_PLACE: f32 = 0.15;

/// One face of a known wall: a line in the world frame and the side it is seen from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Face {
    /// Direction, rad (modulo π, in `(-π/2, π/2]`).
    direction: f32,
    /// Offset along the normal `(-sin, cos)` of the direction, m.
    offset: f32,
    /// Whether the robot was on the side the normal points to: a wall's other face, 0.1 m
    /// behind this one, is seen from the other side.
    from_above: bool,
}

/// Faces of known walls in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct WallMap {
    faces: [Face; WALL_LINES],
    len: u8,
}

impl WallMap {
    /// The offset of the wall `line` seen on `side` from `pose` along the normal of
    /// `direction`, and whether the robot is on the side the normal points to.
    fn offset(pose: &Pose2, side: Side, line: &WallLine, direction: f32) -> (f32, bool) {
        let normal = unit(direction + core::f32::consts::FRAC_PI_2);
        let offset = normal.dot(&pose.to_world(line.foot(side)));
        (offset, normal.dot(&pose.position()) > offset)
    }

    /// Learns the wall `line` seen on `side` from `pose`, which must be known (at the start, or
    /// just set); returns whether it was kept. A line already known, or a full map, keeps
    /// what it has.
    pub(crate) fn learn(&mut self, pose: &Pose2, side: Side, line: &WallLine) -> bool {
        if !(pose.is_finite() && line.angle.is_finite() && line.distance.is_finite()) {
            return false;
        }
        let len = usize::from(self.len);
        if len >= WALL_LINES || self.nearest(pose, side, line, SAME_PLACE).is_some() {
            return false;
        }
        let direction = direction_between(0.0, pose.heading + line.angle);
        let (offset, from_above) = Self::offset(pose, side, line, direction);
        self.faces[len] = Face { direction, offset, from_above };
        self.len += 1;
        true
    }

    /// The known line the wall seen on `side` from `pose` is taken for, as the shift (world
    /// frame, m) that puts the robot where that line says it is; `None` if none is near.
    /// Only a line within `within` m of where the wall is seen counts (at most
    /// [`SAME_PLACE`]).
    pub(crate) fn fix(
        &self,
        pose: &Pose2,
        side: Side,
        line: &WallLine,
        within: f32,
    ) -> Option<Vec2> {
        let (direction, shift) = self.nearest(pose, side, line, within.min(SAME_PLACE))?;
        Some(unit(direction + core::f32::consts::FRAC_PI_2) * shift)
    }

    /// The nearest known line to the wall seen, as its direction and the offset still to go.
    fn nearest(
        &self,
        pose: &Pose2,
        side: Side,
        line: &WallLine,
        within: f32,
    ) -> Option<(f32, f32)> {
        let seen = pose.heading + line.angle;
        self.faces[..usize::from(self.len)]
            .iter()
            .filter(|face| direction_between(face.direction, seen).abs() < SAME_DIRECTION)
            .filter_map(|face| {
                let (offset, from_above) = Self::offset(pose, side, line, face.direction);
                (from_above == face.from_above).then_some((face.direction, face.offset - offset))
            })
            .filter(|(_, shift)| shift.abs() < within)
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_seen_again_says_how_far_across_the_robot_is() {
        let mut map = WallMap::default();
        // A wall along y = 0.6 on the robot's left, the robot at the origin facing +x.
        let start = Pose2::new(0.0, 0.0, 0.0);
        assert!(map.learn(&start, Side::Left, &WallLine { angle: 0.0, distance: 0.6 }));
        // The same wall seen again is not learnt twice.
        assert!(!map.learn(&start, Side::Left, &WallLine { angle: 0.0, distance: 0.62 }));
        // Three metres on, the robot believes it is at y = 0.05 and reads the wall 0.6 m away,
        // turned 0.02 rad: it is in fact at y = 0, and the fix says so, whatever the heading.
        let later = Pose2::new(3.0, 0.05, 0.02);
        let shift =
            map.fix(&later, Side::Left, &WallLine { angle: -0.02, distance: 0.6 }, SAME_PLACE);
        let shift = shift.expect("the known wall");
        assert!(shift.x.abs() < 1e-3 && (shift.y + 0.05).abs() < 1e-3, "{shift:?}");
        // The wall across the corridor, 1.4 m off this one, is not taken for it.
        let across =
            map.fix(&later, Side::Right, &WallLine { angle: 0.0, distance: 0.85 }, SAME_PLACE);
        assert_eq!(across, None);
        // Nor is the wall's other face, 0.1 m behind it, seen from beyond.
        let beyond = Pose2::new(3.0, 0.8, 0.0);
        assert_eq!(
            map.fix(&beyond, Side::Right, &WallLine { angle: 0.0, distance: 0.1 }, SAME_PLACE),
            None
        );
        // Nor is a wall across the robot's way.
        let turned = Pose2::new(3.0, 0.05, 1.5);
        assert_eq!(
            map.fix(&turned, Side::Left, &WallLine { angle: 0.0, distance: 0.6 }, SAME_PLACE),
            None
        );
    }

    #[test]
    fn lines_near_the_wrap_of_directions_are_one() {
        let mut map = WallMap::default();
        // A wall along x = -0.5 (direction ±π/2) seen facing +y, then facing -y.
        let up = Pose2::new(0.0, 0.0, core::f32::consts::FRAC_PI_2 - 0.01);
        assert!(map.learn(&up, Side::Left, &WallLine { angle: 0.01, distance: 0.5 }));
        let down = Pose2::new(0.03, 2.0, -core::f32::consts::FRAC_PI_2);
        let shift =
            map.fix(&down, Side::Right, &WallLine { angle: 0.0, distance: 0.5 }, SAME_PLACE);
        let shift = shift.expect("the same wall from the other way");
        assert!((shift.x + 0.03).abs() < 2e-3 && shift.y.abs() < 2e-3, "{shift:?}");
    }

    #[test]
    fn hostile_readings_learn_and_fix_nothing() {
        let mut map = WallMap::default();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(!map.learn(&pose, Side::Left, &WallLine { angle: bad, distance: 0.5 }));
            assert!(!map.learn(&pose, Side::Left, &WallLine { angle: 0.0, distance: bad }));
        }
        assert!(map.learn(&pose, Side::Left, &WallLine { angle: 0.0, distance: 0.5 }));
        for bad in [f32::NAN, f32::INFINITY] {
            assert_eq!(
                map.fix(&pose, Side::Left, &WallLine { angle: bad, distance: 0.5 }, SAME_PLACE),
                None
            );
            assert_eq!(
                map.fix(&pose, Side::Left, &WallLine { angle: 0.0, distance: bad }, SAME_PLACE),
                None
            );
        }
    }
}
