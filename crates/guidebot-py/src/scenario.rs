//! `guidebot.Scenario`: the simulator's scenarios, loaded and overridden exactly as the CLI
//! does, with every field readable.

use guidebot_sim::{Override, Scenario as SimScenario};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::config::Config;
use crate::convert::{nice, py_to_json, to_py};
use crate::error::scenario_error;

/// A scenario: the world, the robot and what it must do, checked and ready to run.
#[pyclass(module = "guidebot", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct Scenario {
    pub(crate) inner: SimScenario,
}

impl Scenario {
    fn wrap(
        py: Python<'_>,
        result: Result<SimScenario, guidebot_sim::ScenarioError>,
    ) -> PyResult<Self> {
        result.map(|inner| Self { inner }).map_err(|e| scenario_error(py, &e))
    }
}

/// A `scenario` argument: a `Scenario`, or a built-in name or file path (`Scenario.load`).
pub(crate) fn scenario_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<SimScenario> {
    if let Ok(s) = obj.cast::<Scenario>() {
        return Ok(s.get().inner.clone());
    }
    if let Ok(text) = obj.cast::<PyString>() {
        return SimScenario::load(&text.to_cow()?).map_err(|e| scenario_error(py, &e));
    }
    if obj.hasattr("__fspath__")? {
        let path: std::path::PathBuf = obj.extract()?;
        return SimScenario::from_file(path).map_err(|e| scenario_error(py, &e));
    }
    Err(PyTypeError::new_err("a scenario is a guidebot.Scenario, a built-in name or a file path"))
}

/// An `overrides` argument: a mapping `{"config.alpha": 0.6}` or `key=value` strings.
pub(crate) fn overrides_arg(overrides: &Bound<'_, PyAny>) -> PyResult<Vec<Override>> {
    let mut parsed = Vec::new();
    if let Ok(map) = overrides.cast::<PyDict>() {
        for (key, value) in map.iter() {
            let key: String = key.extract()?;
            let json = py_to_json(&value)?;
            let value = toml::Value::try_from(json).map_err(|e| {
                pyo3::exceptions::PyValueError::new_err(format!(
                    "{key}: cannot be a scenario value: {e}"
                ))
            })?;
            parsed.push(Override::new(key, value));
        }
    } else if overrides.cast::<PyString>().is_ok() {
        return Err(PyTypeError::new_err(
            "overrides are a dict or a list of \"key=value\" strings, not one string",
        ));
    } else {
        for item in overrides.try_iter()? {
            let text: String = item?.extract()?;
            let o = text.parse::<Override>().map_err(pyo3::exceptions::PyValueError::new_err)?;
            parsed.push(o);
        }
    }
    Ok(parsed)
}

#[pymethods]
impl Scenario {
    /// A built-in scenario by name (see `Scenario.names()`).
    #[staticmethod]
    fn builtin(py: Python<'_>, name: &str) -> PyResult<Self> {
        Self::wrap(py, SimScenario::builtin(name))
    }

    /// Reads a scenario file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        Self::wrap(py, SimScenario::from_file(path))
    }

    /// Reads a scenario from TOML text; `origin` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, origin="<string>"))]
    fn from_toml(py: Python<'_>, text: &str, origin: &str) -> PyResult<Self> {
        Self::wrap(py, SimScenario::from_toml(text, origin))
    }

    /// A file path if one exists there (or the argument ends in `.toml`), else a built-in name.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self { inner: scenario_arg(py, name_or_path)? })
    }

    /// The names of the built-in scenarios.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        SimScenario::names().collect()
    }

    /// The same source re-read with more overrides (later ones win): a mapping
    /// `{"config.alpha": 0.6}` or `key=value` strings as the CLI takes them.
    fn with_overrides(&self, py: Python<'_>, overrides: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap(py, self.inner.with_overrides(overrides_arg(overrides)?))
    }

    /// What of the file was read past without changing the world (an IR-SIM world's `gui`,
    /// colours and plot options), as `(field, message)` pairs.
    #[getter]
    fn warnings(&self) -> Vec<(String, String)> {
        self.inner.warnings().iter().map(|w| (w.field.clone(), w.message.clone())).collect()
    }

    /// Short name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// What the scenario shows.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// Longest simulated time, s.
    #[getter]
    fn duration(&self) -> f64 {
        nice(self.inner.duration)
    }

    /// The navigator's control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        nice(self.inner.control_period)
    }

    /// Physics steps per control period.
    #[getter]
    fn physics_substeps(&self) -> u32 {
        self.inner.physics_substeps
    }

    /// Seed of every random draw.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The robot's start pose `(x, y, heading)`, world frame, m and rad.
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        let s = self.inner.start;
        (nice(s.x), nice(s.y), nice(s.heading))
    }

    /// Intermediary waypoints, in order, m.
    #[getter]
    fn waypoints(&self) -> Vec<(f64, f64)> {
        self.inner.waypoints.iter().map(|p| (nice(p[0]), nice(p[1]))).collect()
    }

    /// The final goal, m.
    #[getter]
    fn goal(&self) -> (f64, f64) {
        (nice(self.inner.goal[0]), nice(self.inner.goal[1]))
    }

    /// The navigator's route: the waypoints, then the goal.
    #[getter]
    fn route(&self) -> Vec<(f64, f64)> {
        let mut r = self.waypoints();
        r.push(self.goal());
        r
    }

    /// Walls all round (`{"min": [x, y], "max": [x, y], "wall_thickness": t}`), or `None`.
    #[getter]
    fn hall<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.hall)
    }

    /// Fixed obstacles as dicts with a `kind` (`wall`, `box`, `circle`, `polygon`).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.obstacles)
    }

    /// Every fixed obstacle, the hall's walls first, as dicts like `obstacles`.
    #[getter]
    fn all_obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let all: Vec<_> = self.inner.all_obstacles().into_iter().map(|(_, o)| o).collect();
        to_py(py, &all)
    }

    /// Moving obstacles (people) as dicts.
    #[getter]
    fn people<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.people)
    }

    /// The robot preset's name.
    #[getter]
    fn preset(&self) -> &str {
        &self.inner.preset
    }

    /// The navigator's configuration (a copy: change it through `with_overrides`).
    #[getter]
    fn config(&self) -> Config {
        Config { inner: self.inner.config.clone() }
    }

    /// The robot's physical body as a dict.
    #[getter]
    fn body<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.body)
    }

    /// The faults switched on, as a dict (`None` for each one off).
    #[getter]
    fn faults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.faults)
    }

    /// The lidar on every robot (`beams`, `range_min`, `range_max`, `angle_range`, `noise`), or
    /// `None`.
    #[getter]
    fn lidar<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.lidar)
    }

    /// IR-SIM's `dash` controller's parameters if it drives the robots instead of the
    /// navigator, else `None`.
    #[getter]
    fn dash<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.dash)
    }

    /// The robots after the first, as dicts (`start`, `waypoints`, `goal`).
    #[getter]
    fn robots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.robots)
    }

    /// The range sensors' names, in frame order (`ir0`, ..., `us0`, ...), as in traces and logs.
    #[getter]
    fn sensor_names(&self) -> Vec<String> {
        self.inner.sensor_names()
    }

    /// Where the scenario came from: a file path, `builtin:<name>` or the origin given.
    #[getter]
    fn origin(&self) -> &str {
        self.inner.origin()
    }

    /// The TOML text it was read from (before overrides).
    #[getter]
    fn source_text(&self) -> &str {
        self.inner.source_text()
    }

    /// The overrides applied, in order, as `key=value` strings.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.inner.overrides().iter().map(ToString::to_string).collect()
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?}, origin={:?})", self.inner.name, self.inner.origin())
    }

    /// Pickles as its source and overrides.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Reduced<'py>> {
        let rebuild = py.import("guidebot._guidebot")?.getattr("_scenario_from_source")?;
        Ok((
            rebuild,
            (self.inner.source_text().to_owned(), self.inner.origin().to_owned(), self.overrides()),
        ))
    }
}

/// What `Scenario.__reduce__` returns: the rebuilding function and its arguments.
type Reduced<'py> = (Bound<'py, PyAny>, (String, String, Vec<String>));

/// Rebuilds a pickled scenario.
#[pyfunction]
pub(crate) fn _scenario_from_source(
    py: Python<'_>,
    text: &str,
    origin: &str,
    overrides: Vec<String>,
) -> PyResult<Scenario> {
    let parsed = overrides
        .iter()
        .map(|o| o.parse::<Override>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    let base = SimScenario::from_toml(text, origin).map_err(|e| scenario_error(py, &e))?;
    Scenario::wrap(py, base.with_overrides(parsed))
}
