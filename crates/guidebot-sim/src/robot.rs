//! One simulated robot: its body in the physics world, its motors, instruments and
//! controller, and the serial line and position fixes a scenario may give it.

use guidebot_core::{ConfigError, Pose2, Route, WheelSpeeds};
use rapier2d::prelude::{ColliderHandle, PhysicsWorld, Pose, RigidBodyHandle, Vector};

use crate::chassis::Chassis;
use crate::controller::{Controller, Dash};
use crate::fixes::{FixSources, FixTally};
use crate::instruments::Instruments;
use crate::kinematic::Kinematic;
use crate::linked::Linked;
use crate::motor::Motor;
use crate::scenario::Scenario;

/// One robot: its rapier body, motors, instruments and controller.
pub(crate) struct Robot {
    pub(crate) body: RigidBodyHandle,
    pub(crate) collider: ColliderHandle,
    pub(crate) motors: [Motor; 2],
    pub(crate) instruments: Instruments,
    pub(crate) controller: Controller,
    /// The serial line between its boards, when the scenario has one.
    pub(crate) link: Option<Linked>,
    /// Its position fix sources, when the scenario has any.
    pub(crate) fixes: Option<FixSources>,
    /// What became of their fixes.
    pub(crate) fix_tally: FixTally,
    /// The wheel set-points it was last given.
    pub(crate) command: WheelSpeeds,
}

impl Robot {
    /// Robot `index` of the scenario `s`, standing at `start` to drive `route` (with IR-SIM's
    /// `dash` and kinematic model if it has them), added to `world` on `chassis`.
    /// Each robot draws its own noise, from the scenario's seed and its index.
    pub(crate) fn new(
        s: &Scenario,
        index: usize,
        chassis: &Chassis,
        world: &mut PhysicsWorld,
        (start, route): (Pose2, Route),
        (dash, kinematic): (Option<Dash>, Option<Kinematic>),
    ) -> Result<Self, ConfigError> {
        let body = &s.body;
        let seed = s.seed.wrapping_add(index as u64);
        let pose = Pose::new(Vector::new(start.x, start.y), start.heading);
        let (handle, collider) = chassis.insert(world, pose, kinematic.is_some());
        let instruments = Instruments::new(
            &s.config.sensors,
            body.ultrasonic_rays,
            body.compass_zero,
            body.ticks_per_rev,
            &s.faults,
            s.lidar,
            seed,
        );
        let tau = s.faults.skid.map_or(body.motor_time_constant, |skid| skid.motor_time_constant);
        let motor = |gain| {
            Motor::new(body.motor_model, tau, body.motor_max_speed, body.motor_stall_speed, gain)
        };
        let crooked = s.faults.crooked.unwrap_or_default();
        Ok(Self {
            body: handle,
            collider,
            motors: [motor(1.0), motor(1.0 + crooked.motor_gain_mismatch)],
            instruments,
            controller: Controller::new(&s.config, dash, kinematic, start, route)?,
            link: s.link.map(|link| Linked::new(link, seed)),
            fixes: FixSources::new(&s.fixes, seed),
            fix_tally: FixTally::default(),
            command: WheelSpeeds::ZERO,
        })
    }
}
