//! What IR-SIM's `rvo` robots avoid: the fixed obstacles, the people and the robots, gathered
//! each tick (as each robot decides, where it goes, as IR-SIM steps them in turn).

use guidebot_core::Pose2;
use rapier2d::prelude::PhysicsWorld;

use crate::crowd::Crowd;
use crate::robot::Robot;
use crate::rvo::Disc;
use crate::surroundings::{self, Surroundings};
use crate::world::Obstacle;

/// The discs and lines `rvo` robots avoid.
#[derive(Debug, Clone, Default)]
pub(crate) struct Avoidance {
    fixed: Surroundings,
    people: Vec<Disc>,
    robots: Vec<Disc>,
    /// Each robot's footprint radius, m.
    radius: f32,
}

impl Avoidance {
    /// Readies each kinematic robot's drive for footprints of `radius` (each drawing from
    /// `seed` and its index); what they avoid, if any of them steers by `rvo`.
    pub(crate) fn prepare(
        robots: &mut [Robot],
        obstacles: &[(String, Obstacle)],
        radius: f32,
        seed: u64,
    ) -> Option<Self> {
        let mut avoiding = false;
        for (i, robot) in robots.iter_mut().enumerate() {
            if let Some(drive) = robot.controller.kinematic() {
                drive.prepare(radius, seed.wrapping_add(i as u64));
                avoiding |= drive.avoids();
            }
        }
        avoiding.then(|| Avoidance {
            fixed: surroundings::fixed(obstacles.iter().map(|(_, o)| o)),
            radius,
            ..Avoidance::default()
        })
    }

    /// What robot `i` avoids this tick, into `around`: the fixed obstacles, the people and
    /// the other robots.
    pub(crate) fn fill(&self, around: &mut Surroundings, i: usize) {
        surroundings::fill(around, &self.fixed, &self.people, &self.robots, i);
    }

    /// Robot `i` goes to `next` at `velocity` (m/s, world frame): the robots after it see it
    /// there, as IR-SIM steps its objects in turn.
    pub(crate) fn moved(&mut self, i: usize, next: Pose2, velocity: [f32; 2]) {
        self.robots[i] = surroundings::robot(next, self.radius, velocity);
    }

    /// Where the people and robots are and how fast they go, this tick.
    pub(crate) fn gather(
        &mut self,
        crowd: &Crowd,
        world: &PhysicsWorld,
        robots: &mut [Robot],
        dt: f32,
    ) {
        self.people.clear();
        crowd.discs(world, dt, &mut self.people);
        self.robots.clear();
        for robot in robots {
            let body = &world.bodies[robot.body];
            let p = body.position();
            let pose = Pose2::new(p.translation.x, p.translation.y, p.rotation.angle());
            let v = match robot.controller.kinematic() {
                Some(drive) => drive.velocity(pose.heading),
                None => [body.linvel().x, body.linvel().y],
            };
            self.robots.push(surroundings::robot(pose, self.radius, v));
        }
    }
}
