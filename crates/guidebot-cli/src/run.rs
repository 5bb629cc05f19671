//! One run of a scenario, reported as events to listeners: the MCAP log, the plot and the
//! summary each consume the same ticks and the same metrics, and none knows about the others.

use guidebot_core::{Behavior, EncoderCounts, Events, Pose2, Transition, WheelSpeeds};
use guidebot_sim::{Metrics, Scenario, Simulation, Trace};

use crate::error::CliError;
use crate::interrupt::Interrupt;
use crate::progress::Progress;

/// Everything recorded at one control tick.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    /// Index of the tick from 0.
    pub index: usize,
    /// Simulation time, ns: the tick times the control period rounded to a nanosecond (the
    /// trace's `f64` seconds of an `f32` period are a hair off round numbers).
    pub nanos: u64,
    /// Where the robot really was.
    pub true_pose: Pose2,
    /// Where the navigator believed it was.
    pub estimated_pose: Pose2,
    /// Wheel set-points commanded, rad/s.
    pub setpoints: WheelSpeeds,
    /// Wheel speeds the motors turned at, rad/s.
    pub wheel_speeds: WheelSpeeds,
    /// The active behavior.
    pub behavior: Behavior,
    /// The events that fired.
    pub events: Events,
    /// The behavior change of the tick, if any.
    pub transition: Option<Transition>,
    /// Index of the route point being driven to.
    pub target: u8,
    /// The navigator's distance to that point, m.
    pub dist_to_goal: f32,
    /// The navigator's heading error, rad.
    pub heading_error: f32,
    /// Range readings as the navigator received them, m (NaN = no reading).
    pub ranges: &'a [f32],
    /// True ranges along the sensors' axes, m (infinite = nothing within reach).
    pub true_ranges: &'a [f32],
    /// Compass reading, rad (NaN = none).
    pub compass: f32,
    /// Encoder counts.
    pub encoders: EncoderCounts,
    /// Where the people were, m.
    pub people: &'a [[f32; 2]],
    /// The lidar's ranges, m, from its first ray to its last (empty without a lidar).
    pub lidar: &'a [f32],
    /// Where the robots after the first really were (empty with one robot).
    pub others: &'a [Pose2],
    /// Contacts that began during the tick.
    pub collisions: u32,
}

impl<'a> Tick<'a> {
    /// Tick `index` of a run with this control period, from `row` of its trace (which must
    /// have it: the last, when the trace holds the latest tick only); the trace follows the
    /// first robot only, so `others` is empty.
    pub fn of(trace: &'a Trace, row: usize, index: usize, control_period: f32) -> Self {
        let period_ns = (f64::from(control_period) * 1e9).round() as u64;
        Self {
            index,
            nanos: index as u64 * period_ns,
            true_pose: trace.true_pose[row],
            estimated_pose: trace.estimated_pose[row],
            setpoints: trace.setpoints[row],
            wheel_speeds: trace.wheel_speeds[row],
            behavior: trace.behavior[row],
            events: trace.events[row],
            transition: trace.transitions[row],
            target: trace.target[row],
            dist_to_goal: trace.dist_to_goal[row],
            heading_error: trace.heading_error[row],
            ranges: trace.ranges_at(row),
            true_ranges: &trace.true_ranges[row * trace.n_sensors()..][..trace.n_sensors()],
            compass: trace.compass[row],
            encoders: trace.encoders[row],
            people: trace.people_at(row),
            lidar: &trace.lidar[row * trace.lidar_beams..][..trace.lidar_beams],
            others: &[],
            collisions: trace.collisions[row],
        }
    }
}

/// Something that reports on a run.
pub trait RunListener {
    /// Whether it needs every tick; a run nobody needs ticks from records no trace.
    fn wants_ticks(&self) -> bool {
        false
    }

    /// One control tick, in order.
    fn tick(&mut self, _tick: &Tick<'_>) -> Result<(), CliError> {
        Ok(())
    }

    /// The run is over. Not called when the run fails or is interrupted: a listener then
    /// drops what it was writing.
    fn finished(&mut self, _metrics: &Metrics) -> Result<(), CliError> {
        Ok(())
    }
}

/// Runs a scenario to the end and reports it to the listeners; stops between ticks when
/// `interrupt` is raised.
pub fn run(
    scenario: &Scenario,
    listeners: &mut [&mut dyn RunListener],
    interrupt: &Interrupt,
) -> Result<Metrics, CliError> {
    run_showing(scenario, listeners, interrupt, &Progress::simulated(0.0, false))
}

/// [`run`], showing the simulated time on `progress`.
pub fn run_showing(
    scenario: &Scenario,
    listeners: &mut [&mut dyn RunListener],
    interrupt: &Interrupt,
    progress: &Progress,
) -> Result<Metrics, CliError> {
    let mut simulation = Simulation::new(scenario)
        .map_err(|source| CliError::Config { origin: scenario.origin().to_owned(), source })?;
    let wants_ticks = listeners.iter().any(|l| l.wants_ticks());
    // Listeners take each tick as it happens: the trace need hold no more than that one.
    simulation =
        if wants_ticks { simulation.latest_tick_only() } else { simulation.without_trace() };
    let mut others = Vec::with_capacity(scenario.robots.len());
    for index in 0.. {
        if simulation.step().is_none() {
            break;
        }
        interrupt.check()?;
        progress.simulated_until(simulation.time());
        // Each tick is reported as it happens, while it is still in the cache: the log then
        // encodes it on its own thread while the next ticks run.
        // (The trace stays empty when no listener wants ticks.)
        let trace = simulation.trace();
        if let Some(row) = trace.len().checked_sub(1) {
            others.clear();
            others.extend(simulation.other_robot_poses());
            let tick = Tick::of(trace, row, index, scenario.control_period);
            let tick = Tick { others: &others, ..tick };
            for listener in listeners.iter_mut().filter(|l| l.wants_ticks()) {
                listener.tick(&tick)?;
            }
        }
    }
    progress.finish();
    let outcome = simulation.finish();
    for listener in listeners.iter_mut() {
        listener.finished(&outcome.metrics)?;
    }
    Ok(outcome.metrics)
}

/// Runs a scenario without a trace, for sweeps: only the metrics, `None` if interrupted.
pub fn metrics_only(
    scenario: &Scenario,
    interrupt: &Interrupt,
) -> Result<Option<Metrics>, CliError> {
    let mut simulation = Simulation::new(scenario)
        .map_err(|source| CliError::Config { origin: scenario.origin().to_owned(), source })?
        .without_trace();
    while simulation.step().is_some() {
        if interrupt.is_set() {
            return Ok(None);
        }
    }
    Ok(Some(simulation.finish().metrics))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Counter {
        ticks: usize,
        times_increase: bool,
        finished: Option<Metrics>,
    }

    impl RunListener for Counter {
        fn wants_ticks(&self) -> bool {
            true
        }

        fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
            self.times_increase &= tick.index == self.ticks;
            self.ticks += 1;
            Ok(())
        }

        fn finished(&mut self, metrics: &Metrics) -> Result<(), CliError> {
            self.finished = Some(*metrics);
            Ok(())
        }
    }

    fn short_run() -> Scenario {
        let s = Scenario::builtin("table2-test5").expect("builtin");
        s.with_overrides(["duration=0.5".parse().expect("valid")]).expect("valid")
    }

    #[test]
    fn every_tick_reaches_the_listener_then_the_metrics() {
        let mut counter = Counter { times_increase: true, ..Counter::default() };
        let metrics = run(&short_run(), &mut [&mut counter], &Interrupt::new()).expect("runs");
        assert_eq!(counter.ticks as u64, metrics.ticks);
        assert!(counter.times_increase);
        assert_eq!(counter.finished, Some(metrics));
        assert_eq!(metrics_only(&short_run(), &Interrupt::new()).expect("runs"), Some(metrics));
    }

    #[test]
    fn an_interrupted_run_reports_no_end() {
        let interrupt = Interrupt::new();
        interrupt.set();
        let mut counter = Counter::default();
        let result = run(&short_run(), &mut [&mut counter], &interrupt);
        assert!(matches!(result, Err(CliError::Interrupted)));
        assert!(counter.finished.is_none());
        assert_eq!(metrics_only(&short_run(), &interrupt).expect("runs"), None);
    }
}
