//! The bodies of guidebot's fuzz targets: each takes arbitrary bytes and panics only on a
//! bug. `cargo fuzz run <target>` drives them with libFuzzer; the committed corpus is replayed
//! through the same functions by `crates/guidebot-cli/tests/fuzz_corpus.rs` in the test suite.

use std::path::Path;

use guidebot_core::{
    Config, EncoderCounts, MAX_RANGE_SENSORS, Navigator, Pose2, Route, SensorFrame, Vec2,
};
use guidebot_sim::{Scenario, Simulation};

/// Ticks a world that loaded is run for: enough to build it, sense and drive.
const TICKS: usize = 40;

/// A scenario file: parsed and checked, and if accepted, built and run for a few ticks.
pub fn scenario_toml(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(scenario) = Scenario::from_toml(text, "fuzz.toml")
    {
        run_briefly(&scenario);
    }
}

/// An IR-SIM world file: read, translated and checked, and if accepted, built and run.
pub fn irsim_yaml(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(scenario) = Scenario::from_irsim(text, "fuzz.yaml")
    {
        run_briefly(&scenario);
    }
}

fn run_briefly(scenario: &Scenario) {
    let Ok(mut sim) = Simulation::new(scenario) else { return };
    for _ in 0..TICKS {
        if sim.step().is_none() {
            break;
        }
    }
}

/// The navigator stepped on frames made of the bytes: every range, the compass, the
/// encoders and `dt` as the bytes say, NaN and infinities included. Its commands must stay
/// within the motor limits.
pub fn navigator_step(data: &[u8]) {
    let route = [Vec2::new(2.0, 0.5), Vec2::new(-1.0, 3.0)];
    let Ok(route) = Route::from_points(&route) else { return };
    // No calibration window: every frame is a tick that senses, decides and drives.
    let config = Config { compass_calibration_ticks: 0, ..Config::paper_robot() };
    let Ok(mut nav) = Navigator::new(config, Pose2::default(), route) else {
        return;
    };
    let motors = nav.config().motors;
    let mut words = data.chunks_exact(4).map(|w| [w[0], w[1], w[2], w[3]]);
    let mut next = || words.next();
    'frames: loop {
        let mut frame = SensorFrame::empty();
        for range in &mut frame.ranges[..MAX_RANGE_SENSORS] {
            let Some(w) = next() else { break 'frames };
            *range = f32::from_le_bytes(w);
        }
        let (Some(compass), Some(left), Some(right), Some(dt)) = (next(), next(), next(), next())
        else {
            break;
        };
        // The low bit of the compass word says whether there is a reading this tick.
        frame.compass = (compass[0] & 1 == 0).then(|| f32::from_le_bytes(compass));
        frame.encoders =
            Some(EncoderCounts::new(i32::from_le_bytes(left), i32::from_le_bytes(right)));
        let command = nav.step(&frame, f32::from_le_bytes(dt));
        let wheels = command.wheels;
        assert!(
            motors.allows(wheels.left) && motors.allows(wheels.right),
            "a command outside the motor limits: {wheels:?}"
        );
    }
}

/// A run's MCAP log, as `guidebot plot` reads it.
pub fn mcap_log(data: &[u8]) {
    let _ = guidebot_cli::plot::figure_of_log(data, Path::new("fuzz.mcap"));
}
