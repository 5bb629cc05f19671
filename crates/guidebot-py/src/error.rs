//! Every Rust error becomes a Python exception here, with the message the CLI prints.
//!
//! - [`ScenarioError`](guidebot_sim::ScenarioError) -> `guidebot.ScenarioError` (a
//!   `ValueError`): its text is the error's `Display`, one `file:line:col: field: problem` line
//!   per problem, and `.problems` holds them as `guidebot.Problem`s.
//! - [`ConfigError`](guidebot_core::ConfigError) and a config dict that does not fit `Config` ->
//!   `guidebot.ConfigError` (a `ValueError`) with `.field`.
//! - A Rust panic -> `guidebot.InternalError` (a `RuntimeError`), never pyo3's
//!   `PanicException` (a `BaseException` that `except Exception` would not catch).

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;

pyo3::create_exception!(
    guidebot,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be read: its text lists every problem as `origin:line:col: field: problem`."
);
pyo3::create_exception!(
    guidebot,
    ConfigError,
    PyValueError,
    "A navigator configuration, start pose or route that the core rejects; `.field` names it."
);
pyo3::create_exception!(
    guidebot,
    InternalError,
    PyRuntimeError,
    "A bug in guidebot: the Rust side panicked. The object that was running may not be used again."
);

/// One problem of a `ScenarioError`.
#[pyclass(module = "guidebot", frozen, get_all, eq)]
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Problem {
    /// The field, as a path into the file (`obstacles[2].radius`); empty for the file itself.
    field: String,
    /// What is wrong with it.
    message: String,
    /// 1-based line of the field in the file, if it is there.
    line: Option<usize>,
    /// 1-based column of the field in the file, if it is there.
    column: Option<usize>,
    /// The `key=value` override that set the field, if one did.
    set_by: Option<String>,
}

#[pymethods]
impl Problem {
    fn __repr__(&self) -> String {
        format!(
            "Problem(field={:?}, message={:?}, line={}, column={}, set_by={})",
            self.field,
            self.message,
            opt(self.line),
            opt(self.column),
            self.set_by.as_ref().map_or_else(|| "None".to_owned(), |s| format!("{s:?}")),
        )
    }
}

fn opt(x: Option<usize>) -> String {
    x.map_or_else(|| "None".to_owned(), |x| x.to_string())
}

/// A `guidebot.ScenarioError` with `.origin` and `.problems`.
pub(crate) fn scenario_error(py: Python<'_>, e: &guidebot_sim::ScenarioError) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let exc = py.get_type::<ScenarioError>().call1((e.to_string(),))?;
        let problems = e.problems.iter().map(|p| Problem {
            field: p.field.clone(),
            message: p.message.clone(),
            line: p.location.map(|l| l.0),
            column: p.location.map(|l| l.1),
            set_by: p.set_by.clone(),
        });
        let list = PyList::empty(py);
        for p in problems {
            list.append(Py::new(py, p)?)?;
        }
        exc.setattr("origin", &e.origin)?;
        exc.setattr("problems", list)?;
        Ok(PyErr::from_value(exc))
    };
    build().unwrap_or_else(|err| err)
}

/// A `guidebot.ConfigError` whose text is `field: problem` and whose `.field` is `field`.
pub(crate) fn config_error(py: Python<'_>, field: &str, problem: &str) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let text =
            if field.is_empty() { problem.to_owned() } else { format!("{field}: {problem}") };
        let exc = py.get_type::<ConfigError>().call1((text,))?;
        exc.setattr("field", field)?;
        Ok(PyErr::from_value(exc))
    };
    build().unwrap_or_else(|err| err)
}

/// The core's own error.
pub(crate) fn core_config_error(py: Python<'_>, e: guidebot_core::ConfigError) -> PyErr {
    config_error(py, &e.path().to_string(), e.problem)
}

/// The exception for a navigator the core refused: its config, route or start pose.
pub(crate) fn navigator_error(py: Python<'_>, e: guidebot_core::NavigatorError) -> PyErr {
    match e {
        guidebot_core::NavigatorError::Config(e) => core_config_error(py, e),
        e => config_error(py, e.field(), e.problem()),
    }
}

/// Runs `f`, turning a panic into `guidebot.InternalError` naming `what` was running.
pub(crate) fn guard<T>(what: &str, f: impl FnOnce() -> T) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| internal_error(what, payload.as_ref()))
}

/// The exception for a caught panic.
pub(crate) fn internal_error(what: &str, payload: &(dyn Any + Send)) -> PyErr {
    InternalError::new_err(format!("internal error in {what}: {}", panic_message(payload)))
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-text payload".to_owned()
    }
}

/// Panics inside the guard every binding uses, so the tests can check that a Rust panic
/// arrives as `guidebot.InternalError` (no input is known to make guidebot panic).
#[pyfunction]
pub(crate) fn _panic_for_tests(message: &str) -> PyResult<()> {
    guard::<()>("_panic_for_tests", || panic!("{message}"))
}
