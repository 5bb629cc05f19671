//! `guidebot.Config`: the core's `Config`, read and written field by field through its serde
//! form, so the Python object has exactly the fields, names and nesting of the Rust struct
//! (documented in `scenarios/README.md` under `[config]`).

use guidebot_core::{Config as CoreConfig, Unicycle};
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::convert::{json_to_py, merge, py_to_json, to_json};
use crate::error::{config_error, core_config_error};
use crate::types::WheelSpeeds;

/// The navigator's configuration (the paper's robot unless told otherwise).
///
/// `Config(alpha=0.6, heading_pid={"kp": 4.0})` is the paper robot with those fields changed;
/// a dict merges into the field's current value, anything else replaces it. Fields read as
/// plain values (nested tables as read-only mappings) and can be assigned the same way.
#[pyclass(module = "guidebot", eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Config {
    pub(crate) inner: CoreConfig,
}

impl Config {
    fn json(&self) -> PyResult<Value> {
        to_json(&self.inner)
    }

    /// `base` with `changes` (a Python mapping) merged over it.
    fn changed(
        py: Python<'_>,
        base: &CoreConfig,
        changes: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<CoreConfig> {
        let mut value = to_json(base)?;
        for (key, change) in changes.iter().flat_map(|c| c.iter()) {
            let key: String = key.extract()?;
            let over = py_to_json(&change)
                .map_err(|e| config_error(py, &key, &e.value(py).to_string()))?;
            let mut one = serde_json::Map::new();
            one.insert(key, over);
            merge(&mut value, Value::Object(one));
        }
        from_json(py, value)
    }
}

/// A `Config` from its JSON form, naming the field that does not fit.
pub(crate) fn from_json(py: Python<'_>, value: Value) -> PyResult<CoreConfig> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let message = e.inner().to_string();
        // serde_path_to_error's path ends at an unknown field itself.
        let field = match message.strip_prefix("unknown field `").and_then(|m| m.split('`').next())
        {
            Some(name) if path.is_empty() => name.to_owned(),
            _ => path,
        };
        config_error(py, &field, &message)
    })
}

/// A `config=` argument: a `Config`, a dict of fields over the paper robot, or `None`.
pub(crate) fn config_arg(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<CoreConfig> {
    match obj {
        None => Ok(CoreConfig::paper_robot()),
        Some(obj) if obj.is_none() => Ok(CoreConfig::paper_robot()),
        Some(obj) => {
            if let Ok(c) = obj.cast::<Config>() {
                return Ok(c.borrow().inner.clone());
            }
            let dict = obj.cast::<PyDict>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(
                    "config must be a guidebot.Config, a dict or None",
                )
            })?;
            Config::changed(py, &CoreConfig::paper_robot(), Some(dict))
        }
    }
}

#[pymethods]
impl Config {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self { inner: Self::changed(py, &CoreConfig::paper_robot(), fields)? })
    }

    /// The paper's robot with guidebot's default parameters.
    #[staticmethod]
    fn paper_robot() -> Self {
        Self { inner: CoreConfig::paper_robot() }
    }

    /// A config from a (partial) dict of fields over the paper robot.
    #[staticmethod]
    fn from_dict(py: Python<'_>, fields: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::new(py, Some(fields))
    }

    /// Every field as plain Python values (a dict that `from_dict` reads back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json()?, false)
    }

    /// A copy with some fields changed (dicts merge into the current value).
    #[pyo3(signature = (**changes))]
    fn replace(&self, py: Python<'_>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self { inner: Self::changed(py, &self.inner, changes)? })
    }

    /// Raises `ConfigError` naming the first field the navigator cannot work with.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.validate().map_err(|e| core_config_error(py, e))
    }

    /// The wheel set-points the motors can follow nearest to the forward speed `v` (m/s) and
    /// turn rate `omega` (rad/s), keeping the turn first (the core's `MotorLimits::realize`).
    fn realize(&self, v: f32, omega: f32) -> WheelSpeeds {
        self.inner.motors.realize(&self.inner.drive, Unicycle::new(v, omega)).into()
    }

    /// The names of the fields.
    #[staticmethod]
    fn fields(py: Python<'_>) -> PyResult<Vec<String>> {
        let value = to_json(&CoreConfig::paper_robot())?;
        let _ = py;
        Ok(value.as_object().map(|m| m.keys().cloned().collect()).unwrap_or_default())
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.json()?.get(name) {
            Some(value) => json_to_py(py, value, true),
            None => Err(PyAttributeError::new_err(format!("Config has no field `{name}`"))),
        }
    }

    fn __setattr__(
        &mut self,
        py: Python<'_>,
        name: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let mut json = self.json()?;
        let Some(slot) = json.get_mut(name) else {
            let fields = Self::fields(py)?.join(", ");
            return Err(PyAttributeError::new_err(format!(
                "Config has no field `{name}`; its fields are: {fields}"
            )));
        };
        let over =
            py_to_json(value).map_err(|e| config_error(py, name, &e.value(py).to_string()))?;
        merge(slot, over);
        self.inner = from_json(py, json)?;
        Ok(())
    }

    fn __delattr__(&mut self, name: &str) -> PyResult<()> {
        Err(PyAttributeError::new_err(format!("Config fields cannot be deleted (`{name}`)")))
    }

    fn __dir__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyList>> {
        let py = slf.py();
        let object_dir = py.import("builtins")?.getattr("object")?.getattr("__dir__")?;
        let names =
            PyList::new(py, object_dir.call1((slf,))?.try_iter()?.collect::<PyResult<Vec<_>>>()?)?;
        for name in Self::fields(py)? {
            names.append(name)?;
        }
        Ok(names)
    }

    /// Only the fields that differ from the paper robot.
    fn __repr__(&self) -> PyResult<String> {
        let (mine, paper) = (self.json()?, to_json(&CoreConfig::paper_robot())?);
        let changed: Vec<String> = match (mine.as_object(), paper.as_object()) {
            (Some(mine), Some(paper)) => mine
                .iter()
                .filter(|(k, v)| paper.get(*k) != Some(*v))
                .map(|(k, v)| format!("{k}={}", python_literal(v)))
                .collect(),
            _ => Vec::new(),
        };
        Ok(format!("Config({})", changed.join(", ")))
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, memo: &Bound<'_, PyAny>) -> Self {
        let _ = memo;
        self.clone()
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let from_dict = py.get_type::<Self>().getattr("from_dict")?;
        Ok((from_dict, (self.to_dict(py)?,)))
    }
}

/// A JSON value written as a Python literal (`True`, `None`, `{'kp': 3.0}`).
fn python_literal(v: &Value) -> String {
    match v {
        Value::Null => "None".to_owned(),
        Value::Bool(true) => "True".to_owned(),
        Value::Bool(false) => "False".to_owned(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => format!("{s:?}"),
        Value::Array(items) => {
            format!("[{}]", items.iter().map(python_literal).collect::<Vec<_>>().join(", "))
        }
        Value::Object(map) => format!(
            "{{{}}}",
            map.iter()
                .map(|(k, v)| format!("{k:?}: {}", python_literal(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
