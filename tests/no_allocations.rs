//! The control loop allocates nothing: `Navigator::step` never, and the simulator's step
//! nothing of its own — what a tick allocates is what rapier's own step allocates (reported).
//!
//! `allocation_counter` counts per thread, so tests running side by side do not mix.

use guidebot::core::{EncoderCounts, SensorFrame};
use guidebot::sim::{Override, Scenario, Simulation};
use guidebot::{Config, Navigator, Pose2, Route, Vec2};
use rapier2d::prelude::{
    ColliderBuilder, MassProperties, PhysicsWorld, Pose, RigidBodyBuilder, Vector,
};

fn allocations_during(f: impl FnOnce()) -> u64 {
    allocation_counter::measure(f).count_total
}

#[test]
fn navigator_step_never_allocates() {
    let route = Route::from_points(&[Vec2::new(5.0, 1.0), Vec2::new(2.0, 4.0)]).expect("fits");
    let mut nav = Navigator::new(Config::paper_robot(), Pose2::default(), route).expect("valid");
    let mut frame = SensorFrame::empty();
    frame.compass = Some(0.3);
    let n = allocations_during(|| {
        for tick in 0..5_000i32 {
            frame.encoders = Some(EncoderCounts::new(tick * 40, tick * 41));
            // An obstacle comes and goes, so every behavior's path runs.
            for (i, r) in frame.ranges.iter_mut().take(16).enumerate() {
                *r = if tick % 700 < 350 { 0.3 + 0.05 * i as f32 } else { f32::NAN };
            }
            std::hint::black_box(nav.step(&frame, 0.01));
        }
    });
    assert_eq!(n, 0, "Navigator::step allocated {n} times in 5,000 ticks");
}

/// Allocations per control tick (its physics substeps) of a bare rapier world holding the
/// scenario's colliders and robots.
fn rapier_alone(s: &Scenario, ticks: usize) -> f64 {
    let substeps = s.physics_substeps as usize;
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = s.control_period / substeps as f32;
    world.integration_parameters.num_solver_iterations = 1;
    world.integration_parameters.max_ccd_substeps = 0;
    for (_, o) in s.all_obstacles() {
        let (pose, shape) = o.shape().expect("valid obstacle");
        world.insert_collider(ColliderBuilder::new(shape).position(pose), None);
    }
    let mut robots = Vec::new();
    for (start, _) in s.all_robots() {
        let pose = Pose::new(Vector::new(start.x, start.y), start.heading);
        // Awake, with the robot's mass, and pushed at a wheel every step as a robot is.
        let mass = MassProperties::new(Vector::ZERO, s.body.mass, s.body.inertia());
        let body = RigidBodyBuilder::dynamic()
            .pose(pose)
            .can_sleep(false)
            .additional_mass_properties(mass);
        let (handle, _) = world.insert(body, ColliderBuilder::new(s.body.footprint()).density(0.0));
        robots.push(handle);
    }
    let push = |world: &mut PhysicsWorld| {
        for &handle in &robots {
            let body = &mut world.bodies[handle];
            body.reset_forces(false);
            body.reset_torques(false);
            let at = body.position().transform_point(Vector::new(0.0, 0.15));
            let forward = *body.rotation() * Vector::new(0.5, 0.0);
            body.add_force_at_point(forward, at, false);
        }
        world.step();
    };
    for _ in 0..100 {
        push(&mut world);
    }
    allocations_during(|| {
        for _ in 0..ticks * substeps {
            push(&mut world);
        }
    }) as f64
        / ticks as f64
}

fn simulator(s: &Scenario, steps: usize) -> f64 {
    let mut sim = Simulation::new(s).expect("valid").without_trace();
    // Past set-up and the first reallocations of the scratch buffers.
    for _ in 0..200 {
        sim.step();
    }
    allocations_during(|| {
        for _ in 0..steps {
            sim.step();
        }
    }) as f64
        / steps as f64
}

/// Three disc robots with 16-beam lidars shuttling past pillars, IR-SIM style.
const PEERS: &str = r#"
name = "peers"
duration = 600.0
physics_substeps = 1
[start]
x = 1.0
y = 1.0
heading = 0.6
[route]
goal = [9.0, 7.0]
[robot]
shape = "disc"
width = 0.4
[config]
sensors = []
[dash]
speed = 0.4
[lidar]
beams = 16
[[robots]]
start = { x = 1.0, y = 3.0, heading = 0.6 }
goal = [7.0, 8.0]
[[robots]]
start = { x = 3.0, y = 1.0, heading = 0.6 }
goal = [9.0, 5.0]
[world.hall]
min = [0.0, 0.0]
max = [10.0, 9.0]
[[obstacles]]
kind = "circle"
centre = [8.0, 2.0]
radius = 0.3
[[obstacles]]
kind = "box"
centre = [2.0, 7.0]
size = [0.5, 0.4]
heading = 0.3
"#;

#[test]
fn a_simulator_tick_allocates_only_what_rapier_does() {
    let scenarios = [
        Scenario::builtin("table2-test5").expect("built-in"),
        Scenario::from_toml(PEERS, "peers").unwrap_or_else(|e| panic!("{e}")),
    ];
    // One substep, as IR-SIM worlds run, and two, the default.
    for s in scenarios {
        for substeps in [1, 2] {
            let name = format!("{} with {substeps} substeps", s.name);
            let s = s
                .with_overrides([
                    Override::new("physics_substeps", substeps),
                    Override::new("duration", 600.0),
                ])
                .expect("valid");
            let (ours, theirs) = (simulator(&s, 1000), rapier_alone(&s, 1000));
            println!("{name}: {ours:.2} allocations a tick, {theirs:.2} of them in rapier's steps");
            assert!(
                ours <= theirs + 0.05,
                "{name}: the tick allocates {ours:.2}, rapier alone {theirs:.2}"
            );
        }
    }
}
