//! The paper's two field findings, reproduced: ramped wheel set-points beat stepped ones on a
//! slippery floor, and the crooked-drive PID with the heading hold beats neither on a robot
//! whose wheels differ by 2%.

use guidebot_sim::{Metrics, Override, Scenario, Simulation};

fn run(name: &str, overrides: &[&str]) -> Metrics {
    let overrides = overrides.iter().map(|o| o.parse::<Override>().expect("valid override"));
    let s = Scenario::builtin(name)
        .expect("built-in")
        .with_overrides(overrides)
        .unwrap_or_else(|e| panic!("{e}"));
    Simulation::new(&s).expect("valid").run().metrics
}

#[test]
fn ramping_the_set_points_lowers_the_error_from_skid() {
    let skid = "faults.skid.friction=0.2";
    let ramp = run("table2-test1", &[skid, "config.mitigations.ramp=true"]);
    let step = run("table2-test1", &[skid, "config.mitigations.ramp=false"]);
    println!(
        "skid: final error {:.3} m with the ramp, {:.3} m with steps (odometry drift {:.3} vs {:.3} m)",
        ramp.final_error, step.final_error, ramp.estimate_error, step.estimate_error
    );
    assert!(ramp.reached && step.reached);
    assert!(step.final_error > ramp.final_error + 0.02, "ramp {ramp:?}\nstep {step:?}");
    assert!(step.estimate_error > 3.0 * ramp.estimate_error, "the slip shows in the odometry");
}

#[test]
fn crooked_drive_pid_and_heading_hold_lower_the_error_from_a_crooked_drive() {
    let crooked =
        ["faults.crooked.wheel_radius_mismatch=0.02", "faults.crooked.motor_gain_mismatch=0.02"];
    let on = run("table2-test4", &[crooked[0], crooked[1]]);
    let off = run(
        "table2-test4",
        &[
            crooked[0],
            crooked[1],
            "config.mitigations.crooked_drive=false",
            "config.mitigations.heading_hold=false",
        ],
    );
    println!(
        "2% crooked drive: final error {:.3} m with the crooked-drive PID and heading hold, {:.3} m without",
        on.final_error, off.final_error
    );
    assert!(on.reached && off.reached);
    assert!(off.final_error > 5.0 * on.final_error, "on {on:?}\noff {off:?}");
    assert!(off.final_error > on.final_error + 0.5);
}
