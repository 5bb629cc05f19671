//! With the paper's faults (skid, a 2% crooked drive, noisy sensors, a noisy compass, coarse
//! encoders) and its fixes on, every Table 2 test still ends within 2% of its path length.

use guidebot_sim::{Override, Scenario, Simulation};

const FAULTS: [&str; 8] = [
    "faults.skid.friction=0.3",
    "faults.crooked.wheel_radius_mismatch=0.02",
    "faults.crooked.motor_gain_mismatch=0.02",
    "faults.sensors.ir_noise=0.02",
    "faults.sensors.ultrasonic_noise=0.01",
    "faults.sensors.dropout=0.02",
    "faults.compass.noise=0.02",
    "faults.encoders.quantum=4",
];

fn check(name: &str) {
    let overrides = FAULTS.iter().map(|o| o.parse::<Override>().expect("valid override"));
    let s = Scenario::builtin(name)
        .expect("built-in")
        .with_overrides(overrides)
        .unwrap_or_else(|e| panic!("{e}"));
    let m = Simulation::new(&s).expect("valid").run().metrics;
    let share = m.final_error / m.path_length;
    println!(
        "{name} with faults: final error {:.3} m over {:.2} m ({:.2}%)",
        m.final_error,
        m.path_length,
        100.0 * share
    );
    assert!(m.reached, "{name}: {m:?}");
    assert_eq!(m.collisions, 0, "{name}: {m:?}");
    assert!(share <= 0.02, "{name} ended {:.2}% of its path from the goal", 100.0 * share);
}

#[test]
fn test1() {
    check("table2-test1");
}
#[test]
fn test2() {
    check("table2-test2");
}
#[test]
fn test3() {
    check("table2-test3");
}
#[test]
fn test4() {
    check("table2-test4");
}
#[test]
fn test5() {
    check("table2-test5");
}
#[test]
fn test6() {
    check("table2-test6");
}
#[test]
fn test7() {
    check("table2-test7");
}
#[test]
fn test8() {
    check("table2-test8");
}
