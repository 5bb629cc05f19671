//! Short-term obstacle memory: the points the range sensors saw over the last few seconds,
//! kept in the odometry frame so they move with the robot's own motion estimate.
//!
//! Twelve infrared beams leave wide gaps: a post between two beams, or one the robot has just
//! passed, is not in this tick's scan. The memory keeps what was seen for
//! [`Config::memory_time`](crate::Config) seconds while it is within
//! [`MEMORY_RADIUS`] of the robot, so the behaviors steer by everything seen lately, not only
//! by this tick's readings. A point a beam now sees through (a person who walked on) is
//! forgotten. Capacity is fixed: [`MEMORY_POINTS`] points, 20 bytes each.

use crate::geometry::{Pose2, Vec2, cross};
use crate::math;
use crate::perception::LocalFrame;
use crate::sensors::{Ray, Scan, SensorGeometry};

/// How many points the memory holds.
pub(crate) const MEMORY_POINTS: usize = 128;

/// Points farther than this from the robot are forgotten, m.
pub(crate) const MEMORY_RADIUS: f32 = 2.0;

/// The memory keeps one point per square cell this wide: a newer reading in a cell replaces
/// the older, m.
pub(crate) const CELL: f32 = 0.06;

/// Ultrasonic echoes farther than this are not remembered: the cone is too wide there to place
/// a point, m.
pub(crate) const ULTRASONIC_REACH: f32 = 1.0;

/// Points within this of the robot's centre are kept [`NEAR_KEEP`] times as long, m: the
/// infrared beams do not measure nearer than 0.10-0.20 m from the body, so a post the robot is
/// pressed against is seen no more.
pub(crate) const NEAR_RADIUS: f32 = 0.45;

/// How many times as long near points are kept.
pub(crate) const NEAR_KEEP: u32 = 4;

/// How many remembered points are checked against this tick's beams each tick.
const CARVE_PER_TICK: usize = 12;

/// A beam must pass this much beyond a point (and start this far before it) to erase it, m.
const CARVE_MARGIN: f32 = 0.06;

/// Half-width of an infrared or laser beam for erasing, m.
const BEAM_HALF_WIDTH: f32 = 0.015;

/// Entries in the cell index (a power of two).
const INDEX: usize = 256;

/// One remembered point.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot {
    /// Odometry frame, m.
    point: Vec2,
    /// The cell it lies in.
    cell: (i32, i32),
    /// When it was last seen, ms on the navigator's clock.
    seen_ms: u32,
}

/// The remembered obstacle points, in the odometry (world) frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ObstacleMemory {
    slots: [Slot; MEMORY_POINTS],
    /// Whether each slot holds a point, a bit per slot.
    used: u128,
    /// For each hash of a cell, the slot that last held a point in such a cell: a lookup that
    /// finds a slot of another cell (or an empty one) just misses.
    index: [u8; INDEX],
    /// Where the next eviction and the next carving look.
    cursor: u8,
    carve_cursor: u8,
}

const NO_SLOT: u8 = u8::MAX;

// A `u128` holds a bit per slot, and a `u8` names any slot.
const _: () = assert!(MEMORY_POINTS <= 128 && MEMORY_POINTS < NO_SLOT as usize);

impl Default for ObstacleMemory {
    fn default() -> Self {
        Self::new()
    }
}

impl ObstacleMemory {
    /// An empty memory.
    pub(crate) const fn new() -> Self {
        Self {
            slots: [Slot { point: Vec2::new(0.0, 0.0), cell: (0, 0), seen_ms: 0 }; MEMORY_POINTS],
            used: 0,
            index: [NO_SLOT; INDEX],
            cursor: 0,
            carve_cursor: 0,
        }
    }

    /// Forgets everything.
    pub(crate) fn clear(&mut self) {
        *self = Self::new();
    }

    /// How many points are held.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.used.count_ones() as usize
    }

    /// Whether no point is held.
    #[cfg(test)]
    pub(crate) fn is_empty(&self) -> bool {
        self.used == 0
    }

    /// The held points, odometry frame.
    pub(crate) fn points(&self) -> impl Iterator<Item = Vec2> + '_ {
        let mut used = self.used;
        core::iter::from_fn(move || {
            if used == 0 {
                return None;
            }
            let i = used.trailing_zeros() as usize;
            used &= used - 1;
            Some(self.slots[i].point)
        })
    }

    /// Moves every point by `by` (the estimate they were seen from was moved by a position
    /// fix), with the cell index made again.
    pub(crate) fn shift(&mut self, by: Vec2) {
        if !(by.x.is_finite() && by.y.is_finite()) {
            return;
        }
        self.index = [NO_SLOT; INDEX];
        let mut used = self.used;
        while used != 0 {
            let i = used.trailing_zeros() as usize;
            used &= used - 1;
            let slot = &mut self.slots[i];
            slot.point += by;
            slot.cell = cell_of(slot.point);
            self.index[cell_hash(slot.cell)] = i as u8;
        }
    }

    /// Takes in one tick: drops points older than `keep_ms` or beyond [`MEMORY_RADIUS`] of
    /// `pose`, erases points this tick's beams see through, and adds the points they hit.
    pub(crate) fn update(
        &mut self,
        sensors: &SensorGeometry,
        scan: &Scan,
        pose: &Pose2,
        now_ms: u32,
        keep_ms: u32,
    ) {
        if !(pose.x.is_finite() && pose.y.is_finite() && pose.heading.is_finite()) {
            return;
        }
        let here = pose.position();
        let mut used = self.used;
        while used != 0 {
            let i = used.trailing_zeros() as usize;
            used &= used - 1;
            let slot = &self.slots[i];
            let distance_squared = (slot.point - here).norm_squared();
            // Close by, a point may be inside the beams' minimum range, where nothing can
            // see it again: it is kept longer.
            let keep = if distance_squared < NEAR_RADIUS * NEAR_RADIUS {
                keep_ms.saturating_mul(NEAR_KEEP)
            } else {
                keep_ms
            };
            let old = now_ms.wrapping_sub(slot.seen_ms) > keep;
            if old || distance_squared > MEMORY_RADIUS * MEMORY_RADIUS {
                self.used &= !(1 << i);
            }
        }
        let frame = LocalFrame::of(pose);
        self.carve(sensors, scan, &frame);
        let (rays, readings) = (sensors.rays(), scan.readings());
        for (ray, reading) in rays.iter().zip(readings) {
            let Some(range) = *reading else { continue };
            if ray.ultrasonic && range > ULTRASONIC_REACH {
                continue;
            }
            self.remember(frame.to_world(ray.point_at(range)), here, now_ms, keep_ms);
        }
    }

    /// Stores a point, replacing the one in its cell if there is one. Full, the memory gives
    /// up the next point in turn, passing over those within [`NEAR_RADIUS`] of the robot at
    /// `here` seen within `keep_ms`.
    fn remember(&mut self, point: Vec2, here: Vec2, now_ms: u32, keep_ms: u32) {
        let cell = cell_of(point);
        let hash = cell_hash(cell);
        let known = usize::from(self.index[hash]);
        if known < MEMORY_POINTS && self.used & (1 << known) != 0 && self.slots[known].cell == cell
        {
            self.slots[known] = Slot { point, cell, seen_ms: now_ms };
            return;
        }
        let free = !self.used & (u128::MAX >> (128 - MEMORY_POINTS));
        let slot = if free != 0 {
            free.trailing_zeros() as usize
        } else {
            // Full: the slot under the cursor goes; the cursor walks round, so no point stays
            // in the way of new ones for long. It passes over what the robot is pressed
            // against, which no beam sees again: forgetting those while the robot turned
            // there let its corners swing into the posts they stood for (half the contacts in
            // clutter, BENCHMARKS.md).
            let start = usize::from(self.cursor) % MEMORY_POINTS;
            let near = |i: usize| {
                let slot = &self.slots[i];
                (slot.point - here).norm_squared() < NEAR_RADIUS * NEAR_RADIUS
                    && now_ms.wrapping_sub(slot.seen_ms) <= keep_ms
            };
            let slot = (0..MEMORY_POINTS)
                .map(|k| (start + k) % MEMORY_POINTS)
                .find(|&i| !near(i))
                .unwrap_or(start);
            self.cursor = ((slot + 1) % MEMORY_POINTS) as u8;
            slot
        };
        self.slots[slot] = Slot { point, cell, seen_ms: now_ms };
        self.used |= 1 << slot;
        self.index[hash] = slot as u8;
    }

    /// Erases a few points (in turn) that a beam of this tick passes through.
    ///
    /// A beam erases a point only where it measures reliably: beyond its minimum range (an
    /// infrared sensor closer than that reads a fold-back range farther than the obstacle) and
    /// short of what it hit, with a margin either side.
    fn carve(&mut self, sensors: &SensorGeometry, scan: &Scan, frame: &LocalFrame) {
        let (rays, readings) = (sensors.rays(), scan.readings());
        for _ in 0..CARVE_PER_TICK {
            let i = usize::from(self.carve_cursor) % MEMORY_POINTS;
            self.carve_cursor = ((i + 1) % MEMORY_POINTS) as u8;
            if self.used & (1 << i) == 0 {
                continue;
            }
            let local = frame.to_local(self.slots[i].point);
            if rays.iter().zip(readings).any(|(ray, r)| sees_through(ray, *r, local)) {
                self.used &= !(1 << i);
            }
        }
    }
}

/// The cell a point lies in.
fn cell_of(point: Vec2) -> (i32, i32) {
    (math::floor(point.x / CELL) as i32, math::floor(point.y / CELL) as i32)
}

/// The index entry of a cell.
fn cell_hash((x, y): (i32, i32)) -> usize {
    let h = (x as u32).wrapping_mul(0x9E37_79B1) ^ (y as u32).wrapping_mul(0x85EB_CA77);
    (h ^ (h >> 16)) as usize % INDEX
}

/// Whether a beam reading `reading` passes clean through the robot-frame point `p`.
fn sees_through(ray: &Ray, reading: Option<f32>, p: Vec2) -> bool {
    let offset = p - ray.origin;
    let along = offset.dot(&ray.direction);
    let reach = reading.unwrap_or(ray.max_range) - CARVE_MARGIN;
    if along < ray.min_range + CARVE_MARGIN || along > reach {
        return false;
    }
    let half_width = if ray.ultrasonic { along * ray.cone_half_tan } else { BEAM_HALF_WIDTH };
    cross(ray.direction, offset).abs() < half_width
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{MAX_RANGE_SENSORS, SensorFrame, SensorLayout};

    fn geometry() -> SensorGeometry {
        SensorGeometry::new(&SensorLayout::paper_robot())
    }

    #[test]
    fn full_it_gives_up_far_points_before_fresh_near_ones() {
        let mut memory = ObstacleMemory::new();
        let here = Vec2::zeros();
        // Eight near points, then far ones until the memory is full.
        let near: heapless::Vec<Vec2, 8> =
            (0..8).map(|k| Vec2::new(0.33, -0.21 + 0.06 * k as f32)).collect();
        for p in &near {
            memory.remember(*p, here, 0, 1000);
        }
        for k in 0..(MEMORY_POINTS - near.len()) {
            memory.remember(Vec2::new(1.53, -2.97 + 0.06 * k as f32), here, 0, 1000);
        }
        assert_eq!(memory.len(), MEMORY_POINTS);
        for k in 0..40 {
            memory.remember(Vec2::new(-1.47, 0.03 + 0.06 * k as f32), here, 500, 1000);
        }
        assert_eq!(memory.len(), MEMORY_POINTS);
        let held: heapless::Vec<Vec2, MEMORY_POINTS> = memory.points().collect();
        assert!(near.iter().all(|p| held.contains(p)), "the near points stay");
        // Older than the memory time, near points go in turn like the rest.
        for k in 0..MEMORY_POINTS {
            memory.remember(Vec2::new(-1.77, 0.03 + 0.06 * k as f32), here, 1500, 1000);
        }
        assert!(!memory.points().any(|p| near.contains(&p)), "old near points go");
    }

    /// A memory that saw one point from the origin at time 0 (sensor 5 at 0.8 m), and the
    /// frame it saw it in.
    fn seen_once(sensors: &SensorGeometry) -> (ObstacleMemory, SensorFrame) {
        let mut memory = ObstacleMemory::new();
        let mut frame = SensorFrame::empty();
        frame.ranges[5] = 0.8;
        memory.update(sensors, &Scan::new(sensors, &frame), &Pose2::default(), 0, 1000);
        (memory, frame)
    }

    #[test]
    fn remembers_what_was_seen_and_forgets_it_in_time() {
        let sensors = geometry();
        let (mut memory, frame) = seen_once(&sensors);
        let pose = Pose2::default();
        assert_eq!(memory.len(), 1);
        // Seen again from the same place: refreshed, not duplicated.
        memory.update(&sensors, &Scan::new(&sensors, &frame), &pose, 10, 1000);
        assert_eq!(memory.len(), 1);
        // The sensor looks elsewhere now (no reading is a beam to max range through the
        // point, so face away): the point stays until it is too old.
        let turned = Pose2::new(0.0, 0.0, 2.0);
        let empty = Scan::new(&sensors, &SensorFrame::empty());
        memory.update(&sensors, &empty, &turned, 500, 1000);
        assert_eq!(memory.len(), 1);
        memory.update(&sensors, &empty, &turned, 1011, 1000);
        assert!(memory.is_empty());
    }

    #[test]
    fn a_shift_moves_every_point_and_its_cell() {
        let sensors = geometry();
        let (mut memory, frame) = seen_once(&sensors);
        let before = memory.points().next().expect("one point seen");
        let by = Vec2::new(0.31, -0.2);
        memory.shift(by);
        assert_eq!(memory.points().next(), Some(before + by));
        assert_eq!(memory.len(), 1);
        // Seen again where it now lies, it is refreshed in its new cell, not added twice.
        let moved = Pose2::new(by.x, by.y, 0.0);
        memory.update(&sensors, &Scan::new(&sensors, &frame), &moved, 10, 1000);
        assert_eq!(memory.len(), 1);
        // A shift that is not a number moves nothing.
        memory.shift(Vec2::new(f32::NAN, 0.0));
        assert!(memory.points().all(|p| p.x.is_finite()));
    }

    #[test]
    fn a_point_close_by_is_kept_longer_than_one_farther_off() {
        let sensors = geometry();
        let mut memory = ObstacleMemory::new();
        let mut frame = SensorFrame::empty();
        // Two front beams: one 0.2 m from the front face (0.4 m from the centre), one 0.8 m.
        frame.ranges[5] = 0.2;
        frame.ranges[6] = 0.8;
        memory.update(&sensors, &Scan::new(&sensors, &frame), &Pose2::default(), 0, 1000);
        assert_eq!(memory.len(), 2);
        let turned = Pose2::new(0.0, 0.0, 2.0);
        let empty = Scan::new(&sensors, &SensorFrame::empty());
        memory.update(&sensors, &empty, &turned, 1011, 1000);
        assert_eq!(memory.len(), 1);
        assert!(memory.points().all(|p| p.norm() < NEAR_RADIUS));
        memory.update(&sensors, &empty, &turned, 1000 * NEAR_KEEP + 11, 1000);
        assert!(memory.is_empty());
    }

    #[test]
    fn a_beam_through_a_point_erases_it() {
        let sensors = geometry();
        let mut memory = ObstacleMemory::new();
        let mut frame = SensorFrame::empty();
        frame.ranges[5] = 0.8;
        let pose = Pose2::default();
        memory.update(&sensors, &Scan::new(&sensors, &frame), &pose, 0, 5000);
        // The obstacle walked off: the same beam now reads nothing.
        let empty = Scan::new(&sensors, &SensorFrame::empty());
        for t in 1..=(MEMORY_POINTS / CARVE_PER_TICK) as u32 {
            memory.update(&sensors, &empty, &pose, t * 10, 5000);
        }
        assert!(memory.is_empty());
    }

    #[test]
    fn far_points_are_forgotten_and_capacity_is_fixed() {
        let sensors = geometry();
        let mut memory = ObstacleMemory::new();
        let mut frame = SensorFrame::empty();
        frame.ranges[0] = 0.5;
        frame.ranges[11] = 0.5;
        // Drive along a corridor: every tick adds two wall points.
        for k in 0..200u32 {
            let pose = Pose2::new(0.05 * k as f32, 0.0, 0.0);
            memory.update(&sensors, &Scan::new(&sensors, &frame), &pose, k * 10, 60_000);
            assert!(memory.len() <= MEMORY_POINTS);
            let here = pose.position();
            assert!(memory.points().all(|p| (p - here).norm() <= MEMORY_RADIUS + 0.1));
        }
        assert!(memory.len() > 10);
    }

    #[test]
    fn bad_poses_and_readings_change_nothing() {
        let sensors = geometry();
        let mut memory = ObstacleMemory::new();
        let mut frame = SensorFrame::empty();
        frame.ranges = [f32::NAN; MAX_RANGE_SENSORS];
        frame.ranges[3] = f32::INFINITY;
        frame.ranges[4] = -1.0;
        memory.update(&sensors, &Scan::new(&sensors, &frame), &Pose2::default(), 0, 1000);
        assert!(memory.is_empty());
        frame.ranges[5] = 0.5;
        let bad = Pose2 { x: f32::NAN, y: 0.0, heading: 0.0 };
        memory.update(&sensors, &Scan::new(&sensors, &frame), &bad, 0, 1000);
        assert!(memory.is_empty());
    }
}
