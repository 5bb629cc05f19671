//! Same scenario and seed, bit-identical trace; another seed, another trace.

use guidebot_sim::{Override, Scenario, Simulation, Trace};

/// `table2-test5` (a person walking, a box, a wall) with every kind of random corruption on.
fn noisy(seed: u64) -> Scenario {
    let overrides = [
        "faults.sensors.ir_noise=0.02",
        "faults.sensors.ultrasonic_noise=0.01",
        "faults.sensors.dropout=0.02",
        "faults.compass.noise=0.02",
        "faults.skid.friction=0.3",
        "duration=20.0",
    ]
    .iter()
    .map(|o| o.parse::<Override>().expect("valid override"))
    .chain([Override::new("seed", seed as i64)]);
    let base = Scenario::builtin("table2-test5").expect("built-in");
    base.with_overrides(overrides).unwrap_or_else(|e| panic!("{e}"))
}

fn run(s: &Scenario) -> Trace {
    Simulation::new(s).expect("valid").run().trace
}

#[test]
fn same_seed_same_bits() {
    let (a, b) = (run(&noisy(7)), run(&noisy(7)));
    assert_eq!(a.len(), b.len());
    assert_eq!(a.fingerprint(), b.fingerprint());
    // The fingerprint covers every column; check two of them bit by bit as well.
    let bits =
        |t: &Trace| t.true_pose.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    let ranges = |t: &Trace| t.ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
    assert_eq!(ranges(&a), ranges(&b));
}

#[test]
fn another_seed_changes_the_noise() {
    let (a, b) = (run(&noisy(7)), run(&noisy(8)));
    assert_ne!(a.fingerprint(), b.fingerprint());
    let differing =
        a.ranges.iter().zip(&b.ranges).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
    assert!(differing > a.ranges.len() / 10, "only {differing} readings differ");
}

#[test]
fn without_noise_the_seed_changes_nothing() {
    let quiet = |seed: i64| {
        let s = Scenario::builtin("table2-test5").expect("built-in");
        s.with_overrides(["duration=20.0".parse().expect("valid"), Override::new("seed", seed)])
            .expect("valid")
    };
    assert!(!quiet(7).is_random() && noisy(7).is_random());
    assert_eq!(run(&quiet(7)).fingerprint(), run(&quiet(8)).fingerprint());
    for one in ["faults.sensors.dropout=0.01", "faults.compass.noise=0.01"] {
        let s = quiet(7).with_overrides([one.parse().expect("valid")]).expect("valid");
        assert!(s.is_random(), "{one}");
    }
}

#[test]
fn an_outside_controller_drives_the_same_world() {
    // Observe, decide, advance: a controller that is not the navigator (here, straight
    // ahead at 5 rad/s) moves the robot and sees the world move past.
    let s = Scenario::builtin("table2-test1").expect("built-in");
    let mut sim = Simulation::new(&s).expect("valid");
    let first = sim.observe();
    for _ in 0..100 {
        assert!(sim.advance(guidebot_core::WheelSpeeds::new(5.0, 5.0)));
    }
    let later = sim.observe();
    let pose = sim.true_pose();
    assert!(pose.x > 0.2 && pose.y.abs() < 0.02, "{pose:?}");
    let (e0, e1) = (first.encoders.expect("encoders"), later.encoders.expect("encoders"));
    assert!(e1.left > e0.left + 1000 && e1.right > e0.right + 1000);
    assert_eq!(sim.collisions(), 0);
}

/// A logger reading the trace tick by tick sees exactly the trace the run ends with.
#[test]
fn trace_read_during_the_run_is_the_final_one() {
    let scenario = Scenario::builtin("table2-test5").expect("builtin");
    let mut sim = Simulation::new(&scenario).expect("valid");
    let mut seen: Vec<(_, Vec<u32>)> = Vec::new();
    while sim.step().is_some() {
        let trace = sim.trace();
        assert_eq!(trace.len(), seen.len() + 1);
        let ranges = trace.ranges_at(trace.len() - 1).iter().map(|r| r.to_bits()).collect();
        seen.push((trace.true_pose[trace.len() - 1], ranges));
    }
    let trace = sim.finish().trace;
    assert_eq!(trace.sensor_names, scenario.sensor_names());
    assert_eq!(seen.len(), trace.len());
    for (tick, (pose, ranges)) in seen.iter().enumerate() {
        assert_eq!(*pose, trace.true_pose[tick]);
        let bits: Vec<u32> = trace.ranges_at(tick).iter().map(|r| r.to_bits()).collect();
        assert_eq!(*ranges, bits);
    }
}

#[test]
fn keeping_the_latest_tick_only_keeps_each_tick_as_it_was() {
    let scenario = noisy(3).with_overrides(["duration=2".parse().expect("valid")]).expect("valid");
    let full = run(&scenario);
    let mut latest = Simulation::new(&scenario).expect("valid").latest_tick_only();
    let mut ticks = 0;
    while latest.step().is_some() {
        let trace = latest.trace();
        assert_eq!(trace.len(), 1, "one tick held, however long the run");
        assert_eq!(trace.people.len(), trace.n_people);
        let bits = |xs: &[f32]| xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(trace.ranges_at(0)), bits(full.ranges_at(ticks)));
        assert_eq!(trace.true_pose[0], full.true_pose[ticks]);
        assert_eq!(trace.collisions, [full.collisions[ticks]]);
        ticks += 1;
    }
    assert_eq!(ticks, full.len());
}
