//! Position fixes (issue 15, part 3): markers at the goals bring the robot to them within
//! 2 cm, and an indoor positioning system keeps the estimate within 0.15 m over whole runs,
//! crooked drive and wheel skid included.

use guidebot_sim::faults::{Crooked, Skid};
use guidebot_sim::generate::{Family, Params, generate};
use guidebot_sim::{Marker, Positioning, Scenario, Simulation};

const TABLE2: [&str; 8] = [
    "table2-test1",
    "table2-test2",
    "table2-test3",
    "table2-test4",
    "table2-test5",
    "table2-test6",
    "table2-test7",
    "table2-test8",
];

fn scenario(name: &str) -> Scenario {
    Scenario::builtin(name).expect("a built-in scenario")
}

/// The scenario with a marker at each of its waypoints and its goal, and the goal radius a
/// marker's centimetre allows.
fn with_goal_markers(mut s: Scenario) -> Scenario {
    s.fixes.markers = s.waypoints.iter().chain([&s.goal]).map(|p| Marker::at(*p)).collect();
    s.config.goal_radius = 0.01;
    s
}

#[test]
fn markers_at_the_goals_bring_the_robot_within_two_centimetres() {
    for name in TABLE2 {
        let before = Simulation::new(&scenario(name)).expect("valid").run().metrics;
        let marked = with_goal_markers(scenario(name));
        let sim = Simulation::new(&marked).expect("valid");
        let after = sim.run().metrics;
        println!(
            "{name}: final true error {:.3} m without markers, {:.3} m with",
            before.final_error, after.final_error
        );
        assert!(after.success && after.collisions == 0, "{name}: {after:?}");
        assert!(after.final_error <= 0.02, "{name}: {:.3} m", after.final_error);
    }
}

/// The largest distance between the true and the estimated position over a run, m, and
/// whether the run succeeded.
fn worst_estimate_error(s: &Scenario) -> (f32, bool) {
    let mut sim = Simulation::new(s).expect("valid");
    let mut worst = 0.0f32;
    while sim.step().is_some() {
        let truth = sim.true_pose().position();
        let believed = sim.navigator().expect("the navigator drives").pose().position();
        worst = worst.max((truth - believed).norm());
    }
    (worst, sim.finish().metrics.success)
}

#[test]
fn indoor_positioning_keeps_the_estimate_within_fifteen_centimetres_despite_faults() {
    for name in TABLE2 {
        let mut faulty = scenario(name);
        faulty.faults.skid = Some(Skid::default());
        faulty.faults.crooked = Some(Crooked { wheel_radius_mismatch: 0.03, ..Crooked::default() });
        let (without, _) = worst_estimate_error(&faulty);
        let mut fixed = faulty.clone();
        fixed.fixes.positioning = Some(Positioning { noise: 0.10, rate: 2.0 });
        let (with, success) = worst_estimate_error(&fixed);
        println!(
            "{name}, skid and 3% crooked drive: worst estimate error {without:.3} m without \
             positioning, {with:.3} m with"
        );
        assert!(with <= 0.15, "{name}: {with:.3} m");
        assert!(success, "{name}");
    }
}

#[test]
fn indoor_positioning_bounds_the_drift_a_compass_bent_by_steel_leaves() {
    // Steel-corridor world 2, one of the family's misses: crooked drive and steel bending the
    // compass leave the estimate 0.24 m off by the end of the corridor.
    let world = generate(Family::SteelCorridor, 2, &Params::default()).expect("drawn");
    let s = world.scenario().expect("valid");
    let (without, _) = worst_estimate_error(&s);
    let mut fixed = s.clone();
    fixed.fixes.positioning = Some(Positioning { noise: 0.10, rate: 2.0 });
    let (with, _) = worst_estimate_error(&fixed);
    println!("steel-corridor-2: worst estimate error {without:.3} m without, {with:.3} m with");
    assert!(without > 0.2, "steel-corridor-2 no longer drifts ({without:.3} m)");
    assert!(with <= 0.15, "steel-corridor-2: {with:.3} m");
}
