//! The running totals behind a run's [`Metrics`](crate::Metrics): the true path's length, the
//! least clearance, the contacts begun, the time in each behavior.

use guidebot_core::Behavior;
use rapier2d::parry::bounding_volume::BoundingVolume;
use rapier2d::parry::query;
use rapier2d::prelude::{ColliderHandle, PhysicsWorld, Pose, SharedShape, Vector};

/// Obstacles farther than this from the robot are not measured for clearance, m.
const CLEARANCE_HORIZON: f32 = 2.0;

/// Running totals of the first robot's run.
#[derive(Debug, Clone)]
pub(crate) struct Tally {
    /// Length of the true path so far, m.
    pub(crate) path_length: f32,
    /// Least gap between the footprint and any collider so far, m.
    pub(crate) min_clearance: f32,
    /// Contacts begun.
    pub(crate) collisions: u32,
    /// Time in each behavior, s, indexed by [`Behavior::index`].
    pub(crate) time_in: [f64; Behavior::ALL.len()],
    /// Waypoints the navigator believes it passed.
    pub(crate) waypoints_passed: usize,
    /// Where the robot was at the last [`moved_to`](Self::moved_to).
    last_position: Vector,
    /// The colliders touching the robot after the last substep.
    touching: Vec<ColliderHandle>,
    /// Scratch for this substep's, swapped into `touching` once counted.
    contacts: Vec<ColliderHandle>,
}

impl Tally {
    /// Nothing yet, the robot at `start`.
    pub(crate) fn new(start: Vector) -> Self {
        Self {
            path_length: 0.0,
            min_clearance: f32::INFINITY,
            collisions: 0,
            time_in: [0.0; Behavior::ALL.len()],
            waypoints_passed: 0,
            last_position: start,
            touching: Vec::new(),
            contacts: Vec::new(),
        }
    }

    /// The robot is at `position` now; returns how far it moved since the last call, m.
    pub(crate) fn moved_to(&mut self, position: Vector) -> f32 {
        let moved = (position - self.last_position).length();
        self.path_length += moved;
        self.last_position = position;
        moved
    }

    /// Counts the contacts of the robot's `collider` that began this substep.
    pub(crate) fn count_contacts(&mut self, world: &PhysicsWorld, collider: ColliderHandle) {
        self.contacts.clear();
        self.contacts.extend(
            world
                .narrow_phase
                .contact_pairs_with(collider)
                .filter(|pair| pair.has_any_active_contact())
                .map(
                    |pair| if pair.collider1 == collider { pair.collider2 } else { pair.collider1 },
                ),
        );
        let new = self.contacts.iter().filter(|c| !self.touching.contains(c)).count();
        self.collisions += new as u32;
        std::mem::swap(&mut self.touching, &mut self.contacts);
    }

    /// Lowers the least clearance to the gap between the robot's `footprint` at `pose` and the
    /// nearest other collider. Only colliders nearer than the least so far are measured, so a
    /// run far from everything measures almost nothing.
    pub(crate) fn measure_clearance(
        &mut self,
        world: &PhysicsWorld,
        pose: Pose,
        footprint: &SharedShape,
        collider: ColliderHandle,
    ) {
        let footprint = footprint.as_ref();
        let reach = self.min_clearance.min(CLEARANCE_HORIZON);
        let aabb = footprint.compute_aabb(&pose).loosened(reach);
        let gap = world
            .query_pipeline()
            .intersect_aabb_conservative(aabb)
            .filter(|(handle, _)| *handle != collider)
            .filter_map(|(_, other)| {
                query::distance(&pose, footprint, other.position(), other.shape())
                    .ok()
                    .map(|d| d.distance)
            })
            .fold(f32::INFINITY, f32::min);
        self.min_clearance = self.min_clearance.min(gap);
    }
}
