//! `guidebot.Simulation` and `run_many`: runs of the simulator, the long ones with the GIL
//! released, their traces handed to Python as numpy columns.

use std::num::NonZeroUsize;

use guidebot_sim::{Outcome as SimOutcome, Simulation as SimSimulation, Trace};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyInt, PyType};
use rayon::prelude::*;

use crate::error::{core_config_error, guard, internal_error};
use crate::metrics::Metrics;
use crate::navigator::{Command, SensorFrame};
use crate::scenario::{Scenario, scenario_arg};
use crate::types::{Pose, WheelsArg};

/// `guidebot._trace.Trace` and `Outcome`, imported once.
static TRACE_TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static OUTCOME_TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn f64s<'py>(py: Python<'py>, xs: impl Iterator<Item = f64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, xs.collect()).into_any()
}

fn i64s<'py>(py: Python<'py>, xs: impl Iterator<Item = i64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, xs.collect()).into_any()
}

fn f32s<'py>(py: Python<'py>, xs: &[f32]) -> Bound<'py, PyAny> {
    f64s(py, xs.iter().map(|x| f64::from(*x)))
}

/// The trace's columns as numpy arrays (float64 and int64), keyed as `guidebot.Trace` names them.
fn columns<'py>(py: Python<'py>, t: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let ticks = t.len();
    let d = PyDict::new(py);
    d.set_item("time", PyArray1::from_slice(py, &t.time))?;
    let pose = |poses: &[guidebot_core::Pose2], f: fn(&guidebot_core::Pose2) -> f32| {
        f64s(py, poses.iter().map(|p| f64::from(f(p))))
    };
    d.set_item("x", pose(&t.true_pose, |p| p.x))?;
    d.set_item("y", pose(&t.true_pose, |p| p.y))?;
    d.set_item("heading", pose(&t.true_pose, |p| p.heading))?;
    d.set_item("x_est", pose(&t.estimated_pose, |p| p.x))?;
    d.set_item("y_est", pose(&t.estimated_pose, |p| p.y))?;
    d.set_item("heading_est", pose(&t.estimated_pose, |p| p.heading))?;
    d.set_item("setpoint_left", f64s(py, t.setpoints.iter().map(|w| f64::from(w.left))))?;
    d.set_item("setpoint_right", f64s(py, t.setpoints.iter().map(|w| f64::from(w.right))))?;
    d.set_item("speed_left", f64s(py, t.wheel_speeds.iter().map(|w| f64::from(w.left))))?;
    d.set_item("speed_right", f64s(py, t.wheel_speeds.iter().map(|w| f64::from(w.right))))?;
    d.set_item("behavior", i64s(py, t.behavior.iter().map(|b| b.index() as i64)))?;
    d.set_item("events", i64s(py, t.events.iter().map(|e| i64::from(e.bits()))))?;
    d.set_item(
        "transition_from",
        i64s(py, t.transitions.iter().map(|tr| tr.map_or(-1, |tr| tr.from.index() as i64))),
    )?;
    d.set_item("target", i64s(py, t.target.iter().map(|x| i64::from(*x))))?;
    d.set_item("dist_to_goal", f32s(py, &t.dist_to_goal))?;
    d.set_item("heading_error", f32s(py, &t.heading_error))?;
    let sensors = t.n_sensors();
    d.set_item(
        "ranges",
        f32s(py, &t.ranges).cast_into::<PyArray1<f64>>()?.reshape([ticks, sensors])?,
    )?;
    d.set_item(
        "true_ranges",
        f32s(py, &t.true_ranges).cast_into::<PyArray1<f64>>()?.reshape([ticks, sensors])?,
    )?;
    d.set_item("compass", f32s(py, &t.compass))?;
    d.set_item("encoder_left", i64s(py, t.encoders.iter().map(|e| i64::from(e.left))))?;
    d.set_item("encoder_right", i64s(py, t.encoders.iter().map(|e| i64::from(e.right))))?;
    let people = f64s(py, t.people.iter().flat_map(|p| [f64::from(p[0]), f64::from(p[1])]));
    d.set_item("people", people.cast_into::<PyArray1<f64>>()?.reshape([ticks, t.n_people, 2])?)?;
    d.set_item("collisions", i64s(py, t.collisions.iter().map(|c| i64::from(*c))))?;
    let lidar = f32s(py, &t.lidar).cast_into::<PyArray1<f64>>()?;
    d.set_item("lidar", lidar.reshape([ticks, t.lidar_beams])?)?;
    Ok(d)
}

/// A `guidebot.Trace` of a Rust trace.
fn trace_object<'py>(py: Python<'py>, t: &Trace, scenario: &str) -> PyResult<Bound<'py, PyAny>> {
    let cls = TRACE_TYPE.import(py, "guidebot._trace", "Trace")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("sensor_names", t.sensor_names.clone())?;
    kwargs.set_item("n_people", t.n_people)?;
    kwargs.set_item("lidar_beams", t.lidar_beams)?;
    kwargs.set_item("scenario", scenario)?;
    cls.call((columns(py, t)?,), Some(&kwargs))
}

/// A `guidebot.Outcome` of a run.
fn outcome_object<'py>(
    py: Python<'py>,
    outcome: &SimOutcome,
    scenario: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let cls = OUTCOME_TYPE.import(py, "guidebot._trace", "Outcome")?;
    let metrics = Py::new(py, Metrics { inner: outcome.metrics })?;
    cls.call1((trace_object(py, &outcome.trace, scenario)?, metrics))
}

/// A simulation of one scenario, stepped from Python or run to the end in Rust.
#[pyclass(module = "guidebot")]
pub(crate) struct Simulation {
    /// `None` once `run` or `finish` has taken it, or after a panic.
    inner: Option<SimSimulation>,
    scenario: Scenario,
    lost: Option<String>,
}

impl Simulation {
    /// Why the simulation is no longer there.
    fn gone(&self) -> PyErr {
        PyRuntimeError::new_err(match &self.lost {
            Some(why) => format!("the simulation was lost: {why}"),
            None => "the simulation has finished: run() or finish() already returned its outcome"
                .to_owned(),
        })
    }

    fn sim(&mut self) -> PyResult<&mut SimSimulation> {
        match self.inner {
            Some(ref mut sim) => Ok(sim),
            None => Err(self.gone()),
        }
    }

    fn sim_ref(&self) -> PyResult<&SimSimulation> {
        self.inner.as_ref().ok_or_else(|| self.gone())
    }

    /// Runs `f` on the simulation; a panic loses it (its state is no longer trustworthy).
    fn guarded<T>(&mut self, what: &str, f: impl FnOnce(&mut SimSimulation) -> T) -> PyResult<T> {
        let sim = self.sim()?;
        match guard(what, || f(sim)) {
            Ok(x) => Ok(x),
            Err(e) => {
                self.inner = None;
                self.lost = Some(format!("{what} panicked"));
                Err(e)
            }
        }
    }

    fn take(&mut self) -> PyResult<SimSimulation> {
        match self.inner.take() {
            Some(sim) => Ok(sim),
            None => Err(self.gone()),
        }
    }
}

/// The scenario with `seed` (if given) in place of its own.
fn seeded(mut s: guidebot_sim::Scenario, seed: Option<u64>) -> guidebot_sim::Scenario {
    if let Some(seed) = seed {
        s.seed = seed;
    }
    s
}

/// Builds the world (with the GIL released: a big world takes a while).
fn new_simulation(py: Python<'_>, s: &guidebot_sim::Scenario) -> PyResult<SimSimulation> {
    py.detach(|| guard("Simulation()", || SimSimulation::new(s)))?
        .map_err(|e| core_config_error(py, e))
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (scenario, *, seed=None, record=true))]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        seed: Option<u64>,
        record: bool,
    ) -> PyResult<Self> {
        let s = seeded(scenario_arg(py, scenario)?, seed);
        let sim = new_simulation(py, &s)?;
        let sim = if record { sim } else { sim.without_trace() };
        Ok(Self { inner: Some(sim), scenario: Scenario { inner: s }, lost: None })
    }

    /// Runs one control tick; returns the navigator's command, or `None` once the run is over.
    fn step(&mut self) -> PyResult<Option<Command>> {
        Ok(self.guarded("Simulation.step", SimSimulation::step)?.map(|inner| Command { inner }))
    }

    /// Runs to the end (with the GIL released) and returns the outcome.
    fn run<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.take()?;
        let outcome =
            py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sim.run())));
        let outcome = outcome.map_err(|payload| {
            self.lost = Some("Simulation.run panicked".into());
            internal_error("Simulation.run", payload.as_ref())
        })?;
        outcome_object(py, &outcome, &self.scenario.inner.name)
    }

    /// The outcome of the ticks run so far; the simulation cannot be stepped after it.
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.take()?;
        let outcome = guard("Simulation.finish", || sim.finish())?;
        outcome_object(py, &outcome, &self.scenario.inner.name)
    }

    /// What the robot's sensors read now, for a controller of your own (draws sensor noise).
    fn observe(&mut self) -> PyResult<SensorFrame> {
        Ok(SensorFrame { inner: self.guarded("Simulation.observe", SimSimulation::observe)? })
    }

    /// Drives one control tick with the given wheel set-points (rad/s), bypassing the
    /// navigator; not recorded in the trace. Returns `False` once the duration is spent.
    fn advance(&mut self, wheels: WheelsArg) -> PyResult<bool> {
        self.guarded("Simulation.advance", |sim| sim.advance(wheels.0))
    }

    /// The trace recorded so far (a copy of every tick run; empty with `record=False`).
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        trace_object(py, self.sim_ref()?.trace(), &self.scenario.inner.name)
    }

    /// The scenario being run (with the seed in use).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// Whether the run is over (goal reached or given up and settled, the goal met under
    /// `success.stop_at_goal = false`, or the duration spent).
    #[getter]
    fn is_done(&self) -> PyResult<bool> {
        Ok(self.sim_ref()?.is_done())
    }

    /// Simulation time, s.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.sim_ref()?.time())
    }

    /// Where the robot really is.
    #[getter]
    fn true_pose(&self) -> PyResult<Pose> {
        Ok(self.sim_ref()?.true_pose().into())
    }

    /// The navigator's pose estimate (`None` when the scenario's robots are driven by `dash`).
    #[getter]
    fn estimated_pose(&self) -> PyResult<Option<Pose>> {
        Ok(self.sim_ref()?.navigator().map(|n| n.pose().into()))
    }

    /// Where every robot really is, the first (the one the run reports) first.
    #[getter]
    fn robot_poses(&self) -> PyResult<Vec<Pose>> {
        Ok(self.sim_ref()?.robot_poses().into_iter().map(Into::into).collect())
    }

    /// Where the people are now, `(x, y)` each, m.
    #[getter]
    fn people_positions(&self) -> PyResult<Vec<(f32, f32)>> {
        Ok(self.sim_ref()?.people_positions().into_iter().map(|p| (p[0], p[1])).collect())
    }

    /// Contacts between the robot and anything else so far.
    #[getter]
    fn collisions(&self) -> PyResult<u32> {
        Ok(self.sim_ref()?.collisions())
    }

    fn __repr__(&self) -> String {
        let state = match (&self.inner, &self.lost) {
            (Some(sim), _) => format!("time={}", sim.time()),
            (None, Some(_)) => "lost".to_owned(),
            (None, None) => "finished".to_owned(),
        };
        format!(
            "Simulation({:?}, seed={}, {state})",
            self.scenario.inner.name, self.scenario.inner.seed
        )
    }
}

/// `run` of every item, in order, on `jobs` threads (default: one per core) with the GIL
/// released; a run that panics gives its panic's payload.
///
/// In batches, so that Ctrl-C (a signal Python handles only when it holds the GIL) stops a
/// long job between two batches.
pub(crate) fn in_parallel<T: Sync, R: Send>(
    py: Python<'_>,
    items: &[T],
    jobs: Option<usize>,
    run: impl Fn(&T) -> R + Sync,
) -> PyResult<Vec<std::thread::Result<R>>> {
    let threads = match jobs {
        Some(0) => return Err(PyValueError::new_err("jobs must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, NonZeroUsize::get),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let mut results = Vec::with_capacity(items.len());
    for batch in items.chunks(threads * 8) {
        results.extend(py.detach(|| {
            pool.install(|| {
                batch
                    .par_iter()
                    .map(|item| {
                        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(item)))
                    })
                    .collect::<Vec<_>>()
            })
        }));
        py.check_signals()?;
    }
    Ok(results)
}

/// Runs many simulations in parallel in Rust and returns their metrics, in order.
///
/// `runs` holds scenarios (or built-in names or paths), or seeds of `scenario`. The GIL is
/// released while they run, on `jobs` threads (default: one per core).
#[pyfunction]
#[pyo3(signature = (runs, scenario=None, *, jobs=None))]
pub(crate) fn run_many(
    py: Python<'_>,
    runs: &Bound<'_, PyAny>,
    scenario: Option<&Bound<'_, PyAny>>,
    jobs: Option<usize>,
) -> PyResult<Vec<Metrics>> {
    let base = scenario.map(|s| scenario_arg(py, s)).transpose()?;
    let mut scenarios = Vec::new();
    for item in runs.try_iter()? {
        let item = item?;
        if item.cast::<PyInt>().is_ok() {
            let seed: u64 = item.extract()?;
            let base = base.as_ref().ok_or_else(|| {
                PyTypeError::new_err("run_many: a seed needs a scenario: run_many(seeds, scenario)")
            })?;
            scenarios.push(seeded(base.clone(), Some(seed)));
        } else {
            scenarios.push(scenario_arg(py, &item)?);
        }
    }
    let results = in_parallel(py, &scenarios, jobs, |s| {
        SimSimulation::new(s).map(|sim| sim.without_trace().run().metrics)
    })?;
    results
        .into_iter()
        .zip(&scenarios)
        .enumerate()
        .map(|(i, (result, s))| match result {
            Ok(Ok(inner)) => Ok(Metrics { inner }),
            Ok(Err(e)) => Err(core_config_error(py, e)),
            Err(payload) => {
                Err(internal_error(&format!("run_many: run {i} ({})", s.name), payload.as_ref()))
            }
        })
        .collect()
}

/// Times `Simulation::new(scenario).run()` in Rust alone, `repeats` times, s each: the baseline
/// the Python benchmark compares `Simulation.run()` against.
#[pyfunction]
pub(crate) fn _time_rust_run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    repeats: usize,
) -> PyResult<Vec<f64>> {
    let s = scenario_arg(py, scenario)?;
    let times = py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = std::time::Instant::now();
                let outcome = SimSimulation::new(&s).map(SimSimulation::run);
                let elapsed = start.elapsed().as_secs_f64();
                std::hint::black_box(outcome).map(|_| elapsed)
            })
            .collect::<Result<Vec<_>, _>>()
    });
    times.map_err(|e| core_config_error(py, e))
}
