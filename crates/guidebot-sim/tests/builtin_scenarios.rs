//! Every built-in scenario, without faults, reaches its goals in order with no collision and a
//! true final error of at most 0.10 m; the excitation one (`sysid-prbs`) drives its signal for
//! its whole duration instead.

use guidebot_sim::{Scenario, Simulation};

fn check(name: &str) {
    let scenario = Scenario::builtin(name).unwrap_or_else(|e| panic!("{e}"));
    let m = Simulation::new(&scenario).unwrap_or_else(|e| panic!("{e}")).run().metrics;
    println!(
        "{name}: reached {} in {:.1} s, path {:.2} m, final error {:.3} m, clearance {:.3} m, {} collisions, {} switches",
        m.reached,
        m.time,
        m.path_length,
        m.final_error,
        m.min_clearance,
        m.collisions,
        m.behavior_switches
    );
    assert!(m.reached, "{name} did not reach its goal: {m:?}");
    assert_eq!(m.waypoints_passed, scenario.waypoints.len(), "{name} skipped a waypoint");
    assert_eq!(m.collisions, 0, "{name} collided: {m:?}");
    assert!(m.final_error <= 0.10, "{name} ended {:.3} m from its goal", m.final_error);
}

macro_rules! builtin_tests {
    ($($test:ident => $name:literal),* $(,)?) => {
        $(#[test] fn $test() { check($name); })*

        #[test]
        fn every_builtin_has_a_test() {
            let tested = [$($name,)* "sysid-prbs"];
            for name in Scenario::names() {
                assert!(tested.contains(&name), "no test for built-in {name}");
            }
        }
    };
}

builtin_tests! {
    paper_sim => "paper-sim",
    table2_test1 => "table2-test1",
    table2_test2 => "table2-test2",
    table2_test3 => "table2-test3",
    table2_test4 => "table2-test4",
    table2_test5 => "table2-test5",
    table2_test6 => "table2-test6",
    table2_test7 => "table2-test7",
    table2_test8 => "table2-test8",
}

#[test]
fn sysid_prbs_turns_in_place_on_its_signal_for_its_duration() {
    let scenario = Scenario::builtin("sysid-prbs").unwrap_or_else(|e| panic!("{e}"));
    let outcome = Simulation::new(&scenario).unwrap_or_else(|e| panic!("{e}")).run();
    let (trace, m) = (outcome.trace, outcome.metrics);
    assert_eq!(trace.len(), 6000, "the whole 60 s");
    assert!(trace.setpoints.iter().all(|w| w.left.abs() == 4.0 && w.right == -w.left));
    let far = trace.true_pose.iter().map(|p| p.x.hypot(p.y)).fold(0.0f32, f32::max);
    assert!(far < 0.1, "it turns in place, {far} m at most from the start");
    assert_eq!(m.collisions, 0);
}
