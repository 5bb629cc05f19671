//! The people walking their scripted paths, and how they give way to robots.

use rapier2d::parry::query;
use rapier2d::parry::shape::SharedShape;
use rapier2d::prelude::{
    ColliderBuilder, PhysicsWorld, Pose, RigidBodyBuilder, RigidBodyHandle, Vector,
};

use crate::raycast::Shape;
use crate::world::{PathMode, Person, vector};

/// A yielding person waits rather than step within this distance of a robot, m...
const PERSONAL_SPACE: f32 = 0.5;
/// ...for at most this long, then turns back (walking back and forth) or walks on past it, s...
const PATIENCE: f32 = 3.0;
/// ...though never nearer than this, m (more than a turning footprint sweeps).
const MIN_GAP: f32 = 0.25;

/// A person and the kinematic rapier body that carries them.
#[derive(Debug, Clone)]
struct Walker {
    person: Person,
    body: RigidBodyHandle,
    /// Distance along the routine at the start and at the end of the current tick, m.
    walked: [f32; 2],
    waited: f32,
    shape: SharedShape,
}

/// Everyone walking in the world.
#[derive(Debug, Clone, Default)]
pub(crate) struct Crowd {
    walkers: Vec<Walker>,
}

impl Crowd {
    /// The people of a scenario, placed in `world` at the start of their paths.
    pub(crate) fn new(people: &[Person], world: &mut PhysicsWorld) -> Self {
        let walkers = people
            .iter()
            .map(|p| {
                let shape = SharedShape::ball(p.radius);
                let (body, _) = world.insert(
                    RigidBodyBuilder::kinematic_position_based()
                        .translation(vector(p.position_after(0.0))),
                    ColliderBuilder::new(shape.clone()).friction(0.3),
                );
                Walker { person: p.clone(), body, walked: [0.0; 2], waited: 0.0, shape }
            })
            .collect();
        Self { walkers }
    }

    /// Number of people.
    pub(crate) fn len(&self) -> usize {
        self.walkers.len()
    }

    /// Their shapes as the sensors see them, where they start.
    pub(crate) fn shapes(&self) -> Vec<Shape> {
        self.walkers
            .iter()
            .map(|w| Shape::Circle {
                centre: vector(w.person.position_after(0.0)),
                radius: w.person.radius,
            })
            .collect()
    }

    /// Moves `shapes` (from [`shapes`](Self::shapes)) to where the people are now.
    pub(crate) fn update_shapes(&self, world: &PhysicsWorld, shapes: &mut [Shape]) {
        for (shape, w) in shapes.iter_mut().zip(&self.walkers) {
            if let Shape::Circle { centre, .. } = shape {
                *centre = world.bodies[w.body].translation();
            }
        }
    }

    /// Where they are now, m.
    pub(crate) fn positions(&self, world: &PhysicsWorld) -> Vec<[f32; 2]> {
        let mut out = Vec::with_capacity(self.walkers.len());
        self.record(world, &mut out);
        out
    }

    /// Appends each as a disc with the velocity of its last tick of `dt` s (what an IR-SIM
    /// `rvo` robot avoids) to `out`.
    pub(crate) fn discs(&self, world: &PhysicsWorld, dt: f32, out: &mut Vec<crate::rvo::Disc>) {
        out.extend(self.walkers.iter().map(|w| {
            let t = world.bodies[w.body].translation();
            let ([ax, ay], [bx, by]) =
                (w.person.position_after(w.walked[0]), w.person.position_after(w.walked[1]));
            let v = if dt > 0.0 { [(bx - ax) / dt, (by - ay) / dt] } else { [0.0; 2] };
            crate::surroundings::disc([t.x, t.y], w.person.radius, v)
        }));
    }

    /// Appends where they are now to `out`.
    pub(crate) fn record(&self, world: &PhysicsWorld, out: &mut Vec<[f32; 2]>) {
        out.extend(self.walkers.iter().map(|w| {
            let t = world.bodies[w.body].translation();
            [t.x, t.y]
        }));
    }

    /// Decides each person's walk for the coming tick of `dt` s, `elapsed` s into the run,
    /// with robots at `robots` of outline `footprint`.
    ///
    /// A person who yields waits (up to their patience) rather than step into a robot's
    /// personal space, then turns back if they walk back and forth, or walks on past it,
    /// never nearer than a minimum gap.
    pub(crate) fn walk(&mut self, dt: f32, elapsed: f32, robots: &[Pose], footprint: &SharedShape) {
        for w in &mut self.walkers {
            w.walked[0] = w.walked[1];
            let p = &w.person;
            if elapsed < p.start_delay {
                continue;
            }
            let now = w.walked[1];
            let next = now + p.speed * dt;
            if p.yields {
                let gap = |walked: f32| {
                    let at = Pose::new(vector(p.position_after(walked)), 0.0);
                    robots
                        .iter()
                        .map(|r| {
                            query::distance(r, footprint.as_ref(), &at, w.shape.as_ref())
                                .map_or(0.0, |d| d.distance)
                        })
                        .fold(f32::INFINITY, f32::min)
                };
                let (gap_now, gap_next) = (gap(now), gap(next));
                let closing = gap_next < gap_now;
                if !(closing && gap_next < PERSONAL_SPACE) {
                    w.waited = 0.0;
                } else if w.waited < PATIENCE {
                    w.waited += dt;
                    continue;
                } else if p.mode == PathMode::BackAndForth {
                    let turned = p.turned_back(now);
                    w.walked = [turned, turned];
                    w.waited = 0.0;
                    continue;
                } else if gap_next < MIN_GAP {
                    continue;
                }
            }
            w.walked[1] = next;
        }
    }

    /// Places the people `fraction` of the way through the tick, in a straight line from where
    /// they were to where they are going.
    pub(crate) fn place(&self, world: &mut PhysicsWorld, fraction: f32) {
        for w in &self.walkers {
            let (from, to) = (
                vector(w.person.position_after(w.walked[0])),
                vector(w.person.position_after(w.walked[1])),
            );
            let at: Vector = from + (to - from) * fraction;
            if let Some(body) = world.bodies.get_mut(w.body) {
                body.set_next_kinematic_translation(at);
            }
        }
    }
}
