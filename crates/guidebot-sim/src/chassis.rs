//! The robot's chassis in the physics world: its rigid body and footprint, its two powered
//! wheels with their loads and traction, and its footprint as the other robots' sensors see
//! it. The motors that turn the wheels are [`motor`](crate::motor)'s.

use rapier2d::parry::shape::SharedShape;
use rapier2d::prelude::{
    ActiveCollisionTypes, ColliderBuilder, ColliderHandle, MassProperties, PhysicsWorld, Pose,
    RigidBodyBuilder, RigidBodyHandle, Vector,
};

use crate::body::{Body, BodyShape};
use crate::raycast::{self, Shape};
use crate::scenario::Scenario;

/// Standard gravity, m/s², for the wheels' normal loads.
const GRAVITY: f32 = 9.81;

/// A powered wheel: where it touches the floor and which way it rolls, in the robot frame.
#[derive(Debug, Clone, Copy)]
struct Wheel {
    contact: Vector,
    forward: Vector,
    radius: f32,
    friction: f32,
    load: f32,
}

/// What every robot of a scenario shares: its body's physics.
#[derive(Debug, Clone)]
pub(crate) struct Chassis {
    /// The body's dimensions and physical parameters.
    body: Body,
    /// Its footprint as a collider shape.
    pub(crate) footprint: SharedShape,
    wheels: [Wheel; 2],
    caster_load: f32,
    /// The centre of mass, robot frame, m.
    centre_of_mass: Vector,
}

impl Chassis {
    /// The wheels and loads of the scenario's body, with its faults.
    pub(crate) fn of(s: &Scenario) -> Self {
        let body = s.body;
        let crooked = s.faults.crooked.unwrap_or_default();
        let weight = body.mass * GRAVITY;
        let half_axle = body.axle_length / 2.0;
        // The powered wheels share their load by the centre of mass's lateral offset.
        let left_share = (0.5 + crooked.com_offset[1] / body.axle_length).clamp(0.05, 0.95);
        let drive_weight = weight * body.drive_load;
        let friction = s.faults.skid.map_or(body.friction, |skid| skid.friction);
        let yaw = crooked.axle_yaw;
        let wheels = [
            Wheel {
                contact: Vector::new(0.0, half_axle),
                forward: Vector::X,
                radius: body.wheel_radius,
                friction,
                load: drive_weight * left_share,
            },
            Wheel {
                contact: Vector::new(0.0, -half_axle),
                forward: Vector::new(yaw.cos(), yaw.sin()),
                radius: body.wheel_radius * (1.0 + crooked.wheel_radius_mismatch),
                friction,
                load: drive_weight * (1.0 - left_share),
            },
        ];
        Self {
            body,
            footprint: body.footprint(),
            wheels,
            caster_load: weight * (1.0 - body.drive_load),
            centre_of_mass: Vector::new(crooked.com_offset[0], crooked.com_offset[1]),
        }
    }

    /// Adds a robot standing at `pose` to the world: a body pushed by its wheels, or with
    /// `kinematic` one whose pose is set each step (IR-SIM's equations move it).
    pub(crate) fn insert(
        &self,
        world: &mut PhysicsWorld,
        pose: Pose,
        kinematic: bool,
    ) -> (RigidBodyHandle, ColliderHandle) {
        let collider = ColliderBuilder::new(self.footprint.clone()).density(0.0).friction(0.3);
        if kinematic {
            // Its contacts with fixed and other kinematic bodies are wanted too, to stop it
            // (and count its collisions).
            world.insert(
                RigidBodyBuilder::kinematic_position_based().pose(pose),
                collider.active_collision_types(ActiveCollisionTypes::all()),
            )
        } else {
            let mass =
                MassProperties::new(self.centre_of_mass, self.body.mass, self.body.inertia());
            world.insert(
                RigidBodyBuilder::dynamic()
                    .pose(pose)
                    .can_sleep(false)
                    .additional_mass_properties(mass),
                collider,
            )
        }
    }

    /// Applies each wheel's traction force and the casters' rolling drag for one substep.
    ///
    /// The force a wheel needs to make the ground at its contact match its rim speed within
    /// the substep (half the robot's mass per wheel) is capped by friction × normal load: a
    /// rim that outruns what the tyre can transmit slips, and the encoder, counting the
    /// wheel's turns, over-counts. Across the wheel the same cap bounds the lateral grip.
    pub(crate) fn push_wheels(
        &self,
        world: &mut PhysicsWorld,
        handle: RigidBodyHandle,
        rim_speeds: [f32; 2],
        h: f32,
    ) {
        let body = &mut world.bodies[handle];
        body.reset_forces(false);
        body.reset_torques(false);
        let pose = *body.position();
        let mass = self.body.mass;
        let share = mass / 2.0;
        for (wheel, omega) in self.wheels.iter().zip(rim_speeds) {
            let contact = pose.transform_point(wheel.contact);
            let forward = pose.rotation * wheel.forward;
            let lateral = forward.perp();
            let v = body.velocity_at_point(contact);
            let slip = omega * wheel.radius - v.dot(forward);
            let wanted = forward * (share * slip / h) - lateral * (share * v.dot(lateral) / h);
            let limit = wheel.friction * wheel.load;
            let force =
                if wanted.length() > limit { wanted * (limit / wanted.length()) } else { wanted };
            body.add_force_at_point(force, contact, false);
        }
        let velocity = body.linvel();
        let speed = velocity.length();
        if speed > 1e-6 {
            let drag =
                (self.body.caster_rolling_resistance * self.caster_load).min(mass * speed / h);
            body.add_force(-velocity * (drag / speed), false);
        }
    }

    /// The robot's footprint standing at `pose`, as the sensors of the others see it.
    pub(crate) fn footprint_shape(&self, pose: &Pose) -> Shape {
        let body = &self.body;
        let heading = pose.rotation.angle();
        let centre = [pose.translation.x, pose.translation.y];
        let obstacle = match body.shape {
            BodyShape::Box => {
                crate::world::Obstacle::Box { centre, size: [body.length, body.width], heading }
            }
            BodyShape::Disc => crate::world::Obstacle::Circle { centre, radius: body.width / 2.0 },
        };
        Shape::of(&obstacle).unwrap_or(Shape::Circle { centre: pose.translation, radius: 0.0 })
    }

    /// Moves a footprint shape (from [`footprint_shape`](Self::footprint_shape)) to where the
    /// robot now stands at `pose`, in place.
    pub(crate) fn place_footprint(&self, shape: &mut Shape, pose: &Pose) {
        match shape {
            Shape::Circle { centre, .. } => *centre = pose.translation,
            Shape::Convex { edges } => {
                let (along, across) = (pose.rotation * Vector::X, pose.rotation * Vector::Y);
                let half = [self.body.length / 2.0, self.body.width / 2.0];
                let corners = raycast::box_corners(pose.translation, along, across, half);
                // Edge i starts at corner i and faces out along the sides in this order.
                let normals = [across, -along, -across, along];
                for ((edge, corner), normal) in edges.iter_mut().zip(corners).zip(normals) {
                    *edge = (corner, normal);
                }
            }
        }
    }
}
