//! The paper's two field findings, reproduced: ramped wheel set-points beat stepped ones on a
//! slippery floor (over the eight Table 2 tests), and the crooked-drive PID with the heading
//! hold beats neither on a robot whose wheel radii differ by 2%.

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
    // All eight Table 2 tests: one run's final error also depends on which way the slip
    // happened to push the robot relative to its goal, so the finding is over the set.
    let skid = "faults.skid.friction=0.2";
    let (mut ramp_final, mut step_final) = (0.0, 0.0);
    let (mut ramp_odometry, mut step_odometry) = (0.0, 0.0);
    for i in 1..=8 {
        let name = format!("table2-test{i}");
        let ramp = run(&name, &[skid, "config.mitigations.ramp=true"]);
        let step = run(&name, &[skid, "config.mitigations.ramp=false"]);
        println!(
            "{name} on a slippery floor: final error {:.3} m with the ramp, {:.3} m with steps \
             (odometry error {:.3} vs {:.3} m)",
            ramp.final_error, step.final_error, ramp.estimate_error, step.estimate_error
        );
        // The stepped robot may lose itself so badly that it ends blocked short of where it
        // believes the goal is; its error still counts below.
        assert!(ramp.reached, "{name}: ramp {ramp:?}\nstep {step:?}");
        assert!(
            step.estimate_error > 1.3 * ramp.estimate_error,
            "{name}: stepped set-points make the wheels slip, and the odometry shows it"
        );
        ramp_final += ramp.final_error;
        step_final += step.final_error;
        ramp_odometry += ramp.estimate_error;
        step_odometry += step.estimate_error;
    }
    println!(
        "means: final error {:.3} m with the ramp, {:.3} m with steps; odometry error {:.3} vs \
         {:.3} m",
        ramp_final / 8.0,
        step_final / 8.0,
        ramp_odometry / 8.0,
        step_odometry / 8.0
    );
    assert!(step_odometry > 2.0 * ramp_odometry, "{step_odometry} vs {ramp_odometry}");
    assert!(step_final > 1.3 * ramp_final, "{step_final} vs {ramp_final}");
}

#[test]
fn crooked_drive_pid_and_heading_hold_lower_the_error_from_a_crooked_drive() {
    // A right wheel 2% larger than the navigator believes: the encoders count its turns
    // right, so odometry misjudges every turn and straight line alike.
    let crooked = "faults.crooked.wheel_radius_mismatch=0.02";
    let off = ["config.mitigations.crooked_drive=false", "config.mitigations.heading_hold=false"];
    let on = run("table2-test4", &[crooked]);
    let without = run("table2-test4", &[crooked, off[0], off[1]]);
    println!(
        "2% crooked drive: final error {:.3} m with the crooked-drive PID and heading hold, {:.3} m without",
        on.final_error, without.final_error
    );
    assert!(
        on.believed_reached && without.believed_reached,
        "both stop where they believe the goal is"
    );
    assert!(on.reached && !without.reached, "on {on:?}\nwithout {without:?}");
    assert!(without.final_error > 5.0 * on.final_error, "on {on:?}\nwithout {without:?}");
    assert!(without.final_error > on.final_error + 0.5);

    // A motor 2% stronger than the other is another matter: the encoders see the extra
    // turns, so odometry and the heading PID absorb it even without the mitigations.
    let gain = run("table2-test4", &["faults.crooked.motor_gain_mismatch=0.02", off[0], off[1]]);
    println!("2% motor gain mismatch without mitigations: final error {:.3} m", gain.final_error);
    assert!(gain.reached && gain.final_error < 0.1, "{gain:?}");
}
