//! On a slippery floor a stepped wheel set-point spins the wheels faster than the robot can
//! follow, and the encoders, which count wheel turns, over-count the distance driven.

use guidebot_sim::{Override, Scenario, Simulation};

/// Distance the encoders say the robot drove minus the distance it really drove, over the
/// first `seconds` of motion.
fn over_count(ramp: bool, seconds: f64) -> f32 {
    let overrides = [
        Override::new("faults.skid.friction", 0.2),
        Override::new("config.mitigations.ramp", ramp),
        Override::new("duration", 8.0),
    ];
    let s = Scenario::builtin("table2-test1")
        .expect("built-in")
        .with_overrides(overrides)
        .expect("valid");
    let metres_per_tick =
        std::f32::consts::TAU * s.config.drive.wheel_radius / s.config.ticks_per_rev;
    let trace = Simulation::new(&s).expect("valid").run().trace;
    let start = trace.setpoints.iter().position(|w| w.left != 0.0).expect("the robot moves");
    let end =
        trace.time.iter().position(|t| *t >= trace.time[start] + seconds).expect("long enough");
    let (e0, e1) = (trace.encoders[start], trace.encoders[end]);
    let counted = ((e1.left - e0.left) + (e1.right - e0.right)) as f32 / 2.0 * metres_per_tick;
    let driven: f32 = trace.true_pose[start..=end]
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum();
    counted - driven
}

#[test]
fn a_stepped_start_over_counts_and_a_ramped_one_does_not() {
    let (step, ramp) = (over_count(false, 2.0), over_count(true, 2.0));
    println!("encoder over-count in the first 2 s: {step:.4} m stepped, {ramp:.4} m ramped");
    assert!(step > 0.01, "the wheels slipped: {step}");
    assert!(ramp < step / 3.0, "ramped {ramp} vs stepped {step}");
}
