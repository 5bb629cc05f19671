//! A run is judged on where the robot really is, not where its navigator believes it is: a
//! navigator with the wrong wheel radius stops where it thinks the goal is and fails.

use guidebot_core::WheelSpeeds;
use guidebot_sim::{Failure, Metrics, Override, Scenario, Simulation};

/// The true wheel radius is set: `config.drive.wheel_radius` then changes only the belief.
const FLOOR: &str = r#"
name = "open-floor"
duration = 60.0
[route]
goal = [3.0, 0.0]
[robot]
wheel_radius = 0.05
"#;

fn run(overrides: &[(&str, toml::Value)]) -> (Scenario, Metrics) {
    let overrides = overrides.iter().map(|(k, v)| Override::new(*k, v.clone()));
    let s = Scenario::from_toml(FLOOR, "open-floor.toml")
        .and_then(|s| s.with_overrides(overrides))
        .unwrap_or_else(|e| panic!("{e}"));
    let m = Simulation::new(&s).expect("valid").run().metrics;
    (s, m)
}

#[test]
fn a_navigator_that_believes_it_arrived_where_it_is_not_fails() {
    // It believes its wheels are 4 cm; they are 5 cm: it drives 25% farther than it thinks.
    let (s, m) = run(&[("config.drive.wheel_radius", 0.04.into())]);
    assert_eq!(s.body.wheel_radius, 0.05);
    assert!(m.believed_reached, "the navigator believes it reached the goal: {m:?}");
    assert!(m.final_error > 0.5, "{m:?}");
    assert!(!m.reached, "it is judged on its true position: {m:?}");
    assert!(!m.success, "{m:?}");
    assert_eq!(Failure::of(&m, 0), Some(Failure::MissedGoal(m.final_error)));
}

#[test]
fn success_is_the_judges_rule_on_the_true_position() {
    for radius in [0.04, 0.05, 0.06] {
        let (s, m) = run(&[("config.drive.wheel_radius", radius.into())]);
        let truly = m.final_error <= s.success.goal_tolerance;
        assert_eq!(m.reached, truly, "{radius}: {m:?}");
        let judged = m.reached && m.believed_reached && m.collisions == 0;
        assert_eq!(m.success, judged, "{radius}: {m:?}");
        assert_eq!(m.success, Failure::of(&m, 0).is_none());
    }
}

#[test]
fn without_stopping_the_run_ends_as_the_true_position_meets_the_goal() {
    let stopping = run(&[]).1;
    let (s, m) = run(&[
        ("success.stop_at_goal", false.into()),
        ("success.goal_tolerance", 1.0.into()),
        // The navigator would stop short: the judge, not the navigator, ends the run.
        ("config.drive.wheel_radius", 0.06.into()),
    ]);
    assert!(m.success && m.reached, "{m:?}");
    assert!(!m.believed_reached, "the run ended before the navigator believed it was there: {m:?}");
    assert!((0.9..=1.0).contains(&m.final_error), "ended on entering 1 m of the goal: {m:?}");
    let dt = f64::from(s.control_period);
    assert_eq!(m.ticks as f64 * dt, m.time, "no settling after the judge's end");
    if stopping.believed_reached {
        assert!(m.time < stopping.time, "{} s against {} s", m.time, stopping.time);
    }
}

#[test]
fn waypoints_must_be_passed_by_the_true_path() {
    // Round a corner with odometry half short (wheels and axle both believed half their
    // size): the first waypoint lies on the true path (the heading is right, only distances
    // stretch), the corner falls well outside it.
    let points =
        |ps: &[[f64; 2]]| toml::Value::Array(ps.iter().map(|p| p.to_vec().into()).collect());
    let overrides = [
        ("route.waypoints", points(&[[1.5, 0.0], [1.5, 1.5]])),
        ("route.goal", vec![0.0, 1.5].into()),
        ("success.waypoint_tolerance", 0.2.into()),
        ("config.drive.wheel_radius", 0.025.into()),
        ("config.drive.axle_length", 0.15.into()),
    ];
    let overrides = overrides.iter().map(|(k, v)| Override::new(*k, v.clone()));
    let s = Scenario::from_toml(FLOOR, "open-floor.toml")
        .and_then(|s| s.with_overrides(overrides))
        .unwrap_or_else(|e| panic!("{e}"));
    let outcome = Simulation::new(&s).expect("valid").run();
    let m = outcome.metrics;
    // The waypoints the recorded true path passes within the tolerance, in order.
    let mut visited = 0;
    for pose in &outcome.trace.true_pose {
        let near = |w: [f32; 2]| (pose.x - w[0]).hypot(pose.y - w[1]) <= 0.2;
        while visited < s.waypoints.len() && near(s.waypoints[visited]) {
            visited += 1;
        }
    }
    assert_eq!(m.waypoints_visited, visited, "{m:?}");
    assert!(
        m.believed_reached && m.waypoints_passed == 2,
        "the navigator believes it passed both: {m:?}"
    );
    assert_eq!(visited, 1, "the corner is missed: {m:?}");
    assert!(!m.reached, "a missed waypoint is not reached, wherever the run ends: {m:?}");
    assert_eq!(
        Failure::of(&m, s.waypoints.len()),
        Some(Failure::Waypoints { visited: 1, total: 2 })
    );
}

#[test]
fn the_longest_stop_leaves_out_the_calibration() {
    let s = Scenario::from_toml(FLOOR, "open-floor.toml").expect("valid");
    let calibration = s.config.compass_calibration_ticks;
    let mut sim = Simulation::new(&s).expect("valid");
    for _ in 0..150 {
        sim.advance(WheelSpeeds::ZERO);
    }
    let m = sim.finish().metrics;
    let dt = f64::from(s.control_period);
    assert!((m.longest_stop - (150 - calibration) as f64 * dt).abs() < 1e-9, "{m:?}");
    assert!(!m.success && m.blocked.is_none());
}

#[test]
fn bad_success_values_are_located() {
    let text = format!("{FLOOR}\n[success]\ngoal_tolerance = -1.0\nreference_length = 0.0\n");
    let e = Scenario::from_toml(&text, "judge.toml").expect_err("rejected").to_string();
    assert!(
        e.contains("judge.toml:10:1: success.goal_tolerance: must be a positive number"),
        "{e}"
    );
    assert!(
        e.contains("judge.toml:11:1: success.reference_length: must be a positive number"),
        "{e}"
    );
    let text = format!("{FLOOR}\n[success]\ngoal_tolerence = 1.0\n");
    let e = Scenario::from_toml(&text, "judge.toml").expect_err("rejected").to_string();
    assert!(e.contains("success.goal_tolerence: unknown field"), "{e}");
}
