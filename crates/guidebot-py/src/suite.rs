//! `guidebot.run_suite` and `guidebot.generate`: the simulator's suites and generated worlds,
//! run and made with the GIL released.

use guidebot_sim::generate::{Family, Params};
use guidebot_sim::suite::{Row, Source, SuiteError, World};
use guidebot_sim::{Override, Simulation as SimSimulation};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyString;
use rayon::prelude::*;

use crate::convert::to_py;
use crate::error::{core_config_error, internal_error, scenario_error};
use crate::scenario::{Scenario, overrides_arg};
use crate::simulation::in_parallel;

/// A suite's error as a Python exception: `guidebot.ScenarioError` for a scenario with
/// problems, `ValueError` otherwise.
fn suite_error(py: Python<'_>, e: SuiteError) -> PyErr {
    match e {
        SuiteError::Scenario(e) => scenario_error(py, &e),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// One run of a suite's world, or why it could not be made or run.
enum Outcome {
    Row(Box<Row>),
    World(SuiteError),
    Config(guidebot_core::ConfigError),
}

fn run_world(world: &World, overrides: &[Override]) -> Outcome {
    let scenario = match world.load(overrides) {
        Ok(s) => s,
        Err(e) => return Outcome::World(e),
    };
    match SimSimulation::new(&scenario) {
        Ok(sim) => {
            let metrics = sim.without_trace().run().metrics;
            Outcome::Row(Box::new(Row::new(world.family(), &scenario, &metrics)))
        }
        Err(e) => Outcome::Config(e),
    }
}

/// Runs every world of the sources in parallel (GIL released) and returns a dict per run, in
/// the sources' order, as `guidebot suite --json` writes them.
///
/// A source is what `guidebot suite` takes: a scenario file, a folder, a built-in or a
/// generated or BARN world's name, `FAMILY:COUNT[:SEED]`, `barn`, `barn:IDS` or
/// `barn=PATH.json`. `overrides` (a dict or `key=value` strings) apply to every scenario.
#[pyfunction]
#[pyo3(signature = (sources, jobs=None, overrides=None))]
pub(crate) fn run_suite<'py>(
    py: Python<'py>,
    sources: &Bound<'py, PyAny>,
    jobs: Option<usize>,
    overrides: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let specs: Vec<String> =
        if sources.cast::<PyString>().is_ok() || sources.hasattr("__fspath__")? {
            vec![sources.str()?.extract()?]
        } else {
            sources.try_iter()?.map(|s| s?.str()?.extract()).collect::<PyResult<_>>()?
        };
    let overrides = overrides.map(overrides_arg).transpose()?.unwrap_or_default();
    let mut worlds = Vec::new();
    for spec in &specs {
        let found = py
            .detach(|| spec.parse::<Source>().and_then(|s| s.worlds(&Params::default())))
            .map_err(|e| suite_error(py, e))?;
        worlds.extend(found);
    }
    let outcomes = in_parallel(py, &worlds, jobs, |w| run_world(w, &overrides))?;
    let mut rows = Vec::with_capacity(worlds.len());
    for (outcome, world) in outcomes.into_iter().zip(&worlds) {
        match outcome {
            Ok(Outcome::Row(row)) => rows.push(to_py(py, &*row)?),
            Ok(Outcome::World(e)) => return Err(suite_error(py, e)),
            Ok(Outcome::Config(e)) => return Err(core_config_error(py, e)),
            Err(payload) => {
                let what = format!("run_suite: {}", world.name());
                return Err(internal_error(&what, payload.as_ref()));
            }
        }
    }
    Ok(rows)
}

/// `count` worlds of a family, seeds `seed` to `seed + count - 1`, as scenarios (made with
/// the GIL released), the same as `guidebot generate` writes.
#[pyfunction]
#[pyo3(signature = (family, count=10, seed=0, density=0.08))]
pub(crate) fn generate(
    py: Python<'_>,
    family: &str,
    count: u64,
    seed: u64,
    density: f32,
) -> PyResult<Vec<Scenario>> {
    let family: Family = family.parse().map_err(|e| PyValueError::new_err(format!("{e}")))?;
    let last = seed.checked_add(count.saturating_sub(1)).filter(|last| *last <= i64::MAX as u64);
    let Some(last) = last.filter(|_| count > 0) else {
        return Err(PyValueError::new_err(
            "count must be 1 or more and seed + count - 1 at most 2**63 - 1",
        ));
    };
    let params = Params { density };
    let worlds = py.detach(|| {
        (seed..=last)
            .into_par_iter()
            .map(|s| guidebot_sim::generate::generate(family, s, &params))
            .collect::<Result<Vec<_>, _>>()
    });
    let worlds = worlds.map_err(|e| PyValueError::new_err(e.to_string()))?;
    worlds
        .iter()
        .map(|w| w.scenario().map(|inner| Scenario { inner }).map_err(|e| scenario_error(py, &e)))
        .collect()
}
