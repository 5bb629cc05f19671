//! The navigator on a board of its own, joined to the wheel board by a serial line: it still
//! reaches the Table 2 goals with one byte in a hundred corrupted, and a cut line stops the
//! robot within the link watchdog's time.

use guidebot_sim::{Override, Scenario, Simulation};

fn scenario(name: &str, overrides: &[&str]) -> Scenario {
    let overrides = overrides.iter().map(|o| o.parse::<Override>().expect("valid override"));
    let base = Scenario::builtin(name).expect("built-in");
    base.with_overrides(overrides).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn table2_reaches_its_goals_with_one_byte_in_a_hundred_corrupted() {
    for i in 1..=8 {
        let name = format!("table2-test{i}");
        let s = scenario(&name, &["link.byte_error_rate=0.01"]);
        let mut sim = Simulation::new(&s).expect("valid");
        while sim.step().is_some() {}
        let tally = sim.link_tally().expect("a link");
        let m = sim.finish().metrics;
        println!("{name} over a noisy link: {m:?}, {tally:?}");
        // More than a frame a second was lost to the noise: the line was really noisy.
        assert!(f64::from(tally.bad_frames) > m.time, "{name}: {tally:?} in {} s", m.time);
        assert!(m.reached, "{name} did not reach its goal: {m:?}");
        assert_eq!(m.waypoints_passed, s.waypoints.len(), "{name} skipped a waypoint");
        assert_eq!(m.collisions, 0, "{name} collided: {m:?}");
    }
}

#[test]
fn a_cut_line_stops_the_robot_within_the_watchdog_time() {
    let (cut, timeout) = (8.0, 0.25);
    let s = scenario(
        "table2-test1",
        &["link.cut_time=8.0", "link.watchdog_timeout=0.25", "duration=11.0"],
    );
    let trace = Simulation::new(&s).expect("valid").run().trace;
    let speed_at = |t: f64| {
        let i = trace.time.iter().position(|&at| at >= t).expect("within the run");
        let (a, b) = (trace.true_pose[i], trace.true_pose[i + 1]);
        let dt = trace.time[i + 1] - trace.time[i];
        (b.position() - a.position()).norm() / dt as f32
    };
    assert!(speed_at(cut - 0.1) > 0.1, "driving before the cut: {} m/s", speed_at(cut - 0.1));
    assert!(speed_at(cut + 0.1) > 0.05, "the watchdog waits its time out");
    // The watchdog trips a timeout after the last frame; the motors then take a few time
    // constants (59 ms) to spin down.
    let stopped = cut + timeout + 0.3;
    for t in [stopped, stopped + 0.5, stopped + 2.0] {
        assert!(speed_at(t) < 0.005, "still moving at {t} s: {} m/s", speed_at(t));
    }
    assert!(trace.setpoints.iter().rev().take(100).all(|w| w.left == 0.0 && w.right == 0.0));
}

#[test]
fn a_noisy_line_is_seeded_by_the_scenario() {
    let run = |seed: &str| {
        let s = scenario("table2-test2", &["link.byte_error_rate=0.02", "duration=8.0", seed]);
        assert!(s.is_random());
        Simulation::new(&s).expect("valid").run().trace.fingerprint()
    };
    assert_eq!(run("seed=4"), run("seed=4"));
    assert_ne!(run("seed=4"), run("seed=5"));
}

#[test]
fn a_slow_line_skips_frames_rather_than_queueing_them() {
    // At 9600 bit/s a sensor frame takes 90 ms: the wheel board sends the newest every tenth
    // tick or so, and the line never falls behind.
    let s = scenario("table2-test1", &["link.baud=9600", "duration=5.0"]);
    let mut sim = Simulation::new(&s).expect("valid");
    while sim.step().is_some() {}
    let tally = sim.link_tally().expect("a link");
    assert!(tally.skipped_frames > 350, "{tally:?}");
    assert_eq!(tally.bad_frames, 0, "{tally:?}");
}

#[test]
fn the_link_table_is_documented_with_its_defaults() {
    const README: &str = include_str!("../../../scenarios/README.md");
    let section = &README[README.find("## `[link]`").expect("a [link] section")..];
    let rows: Vec<(String, String)> = section
        .lines()
        .skip_while(|line| !line.starts_with("| `"))
        .take_while(|line| line.starts_with("| `"))
        .map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            (cells[1].trim_matches('`').to_owned(), cells[3].to_owned())
        })
        .collect();
    let defaults = toml::Table::try_from(guidebot_sim::SerialLink::default()).expect("serializes");
    // Numbers as the README writes them: `0`, not TOML's `0.0`.
    let number = |value: &toml::Value| {
        value.as_float().or(value.as_integer().map(|i| i as f64)).map(|x| x.to_string())
    };
    let mut expected: Vec<(String, String)> = defaults
        .iter()
        .map(|(field, value)| (field.clone(), number(value).expect("a number")))
        .collect();
    // `cut_time` is unset by default, and TOML has no way to say so.
    expected.push(("cut_time".to_owned(), "none".to_owned()));
    let (mut rows, mut expected) = (rows, expected);
    rows.sort();
    expected.sort();
    assert_eq!(rows, expected);
}
