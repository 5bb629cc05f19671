//! Steps a scenario or an IR-SIM world a fixed number of control ticks, without recording a
//! trace, and prints how long the stepping took as one JSON line: the guidebot side of the peer
//! benchmark in `benches/peer/`.
//!
//! ```sh
//! cargo run --release -p guidebot-sim --example step_world -- benches/peer/worlds/b16.yaml 20000
//! ```

use std::process::ExitCode;
use std::time::Instant;

use guidebot_sim::{Scenario, Simulation};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [world, steps] = args.as_slice() else {
        eprintln!(
            "usage: step_world WORLD STEPS   (WORLD: a built-in name, .toml or IR-SIM .yaml)"
        );
        return ExitCode::from(2);
    };
    let Ok(steps) = steps.parse::<u64>() else {
        eprintln!("step_world: STEPS must be a whole number, got {steps:?}");
        return ExitCode::from(2);
    };
    let setup = Instant::now();
    let mut scenario = match Scenario::load(world) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    // Long enough for every step asked for: the run must not end early.
    scenario.duration = scenario.duration.max((steps + 1) as f32 * scenario.control_period);
    let mut sim = match Simulation::new(&scenario) {
        Ok(sim) => sim.without_trace(),
        Err(e) => {
            eprintln!("{world}: {e}");
            return ExitCode::from(2);
        }
    };
    let setup = setup.elapsed().as_secs_f64();
    let start = Instant::now();
    for _ in 0..steps {
        if sim.step().is_none() {
            eprintln!("{world}: the run ended after {:.2} s", sim.time());
            return ExitCode::FAILURE;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let robots = scenario.all_robots().len();
    let peak = peak_rss_kib().map_or("null".to_owned(), |k| k.to_string());
    println!(
        "{{\"engine\": \"guidebot\", \"world\": {world:?}, \"robots\": {robots}, \"steps\": {steps}, \"seconds\": {seconds}, \"setup_seconds\": {setup}, \"peak_rss_kib\": {peak}, \"collisions\": {}}}",
        sim.collisions()
    );
    ExitCode::SUCCESS
}

/// This process's peak resident memory, KiB (Linux's `VmHWM`; `None` elsewhere). Measured from
/// inside because a parent's `wait4` counts the memory of the process it forked from as well.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
