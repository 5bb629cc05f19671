//! Python bindings of guidebot: the native module `guidebot._guidebot`.
//!
//! Thin wrappers that convert and delegate to `guidebot-core` (the navigator the firmware runs)
//! and `guidebot-sim` (scenarios, runs, traces, metrics); `error.rs` maps every Rust error to a
//! Python exception and no panic crosses into Python. The curated Python API, the trace
//! class, the MCAP reader, plots and the gymnasium environment live in `python/guidebot/`.
#![forbid(unsafe_code)]

mod config;
mod convert;
mod error;
mod metrics;
mod navigator;
mod scenario;
mod simulation;
mod suite;
mod sysid;
mod types;

use pyo3::prelude::*;

/// The native half of `guidebot`; import `guidebot` instead.
#[pymodule]
mod _guidebot {
    use guidebot_core::{Events, MAX_RANGE_SENSORS, MAX_WAYPOINTS};
    use pyo3::prelude::*;
    use pyo3::types::PyDict;

    #[pymodule_export]
    use crate::config::Config;
    #[pymodule_export]
    use crate::error::{_panic_for_tests, ConfigError, InternalError, Problem, ScenarioError};
    #[pymodule_export]
    use crate::metrics::Metrics;
    #[pymodule_export]
    use crate::navigator::{_time_rust_navigator, Command, Navigator, SensorFrame};
    #[pymodule_export]
    use crate::scenario::{_scenario_from_source, Scenario};
    #[pymodule_export]
    use crate::simulation::{_time_rust_run, Simulation, run_many};
    #[pymodule_export]
    use crate::suite::{generate, run_suite};
    #[pymodule_export]
    use crate::sysid::sysid;
    #[pymodule_export]
    use crate::types::{PidOutput, Pose, WheelSpeeds};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        let py = m.py();
        m.add("MAX_RANGE_SENSORS", MAX_RANGE_SENSORS)?;
        m.add("MAX_WAYPOINTS", MAX_WAYPOINTS)?;
        m.add("BEHAVIORS", pyo3::types::PyTuple::new(py, crate::navigator::behavior_names())?)?;
        let events = PyDict::new(py);
        for (bit, name) in Events::NAMES {
            events.set_item(name, bit.bits())?;
        }
        m.add("EVENTS", events)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        Ok(())
    }
}
