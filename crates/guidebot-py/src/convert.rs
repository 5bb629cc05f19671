//! Plain data between Python and serde: Python values to JSON values (for configs and
//! scenario overrides) and serde types to Python dicts and lists.
//!
//! Floats go through serde_json's text form, which writes an `f32` in its shortest form: a
//! config's `alpha` reads back as `0.3`, not `0.30000001192092896`, and parses back to the same
//! `f32`.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};
use serde::Serialize;
use serde_json::{Map, Number, Value};

/// An `f32` a person wrote (`13.6`) as the `f64` with the same shortest form, rather than its
/// exact value (`13.600000381469727`); it converts back to the same `f32`.
pub(crate) fn nice(x: f32) -> f64 {
    if x.is_finite() { x.to_string().parse().unwrap_or(f64::from(x)) } else { f64::from(x) }
}

/// A float as Python writes it (`1.0`, `nan`, `inf`).
pub(crate) fn py_float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".to_owned() } else { "-inf".to_owned() }
    } else {
        format!("{x:?}")
    }
}

/// A Python value as JSON: `None`, bools, ints, floats, strings, sequences and mappings with
/// string keys, numpy scalars and arrays included.
pub(crate) fn py_to_json(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.cast::<PyInt>().is_ok() {
        return int(obj);
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return float(f.value());
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return mapping(d.items().iter());
    }
    if let Ok(m) = obj.cast::<PyMapping>() {
        return mapping(m.items()?.iter());
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        return obj.try_iter()?.map(|item| py_to_json(&item?)).collect::<PyResult<_>>();
    }
    // numpy scalars and arrays, and anything else that says what number it is.
    let type_name = obj.get_type().name()?.to_string();
    if type_name.starts_with("bool") {
        return Ok(Value::Bool(obj.is_truthy()?));
    }
    if obj.hasattr("tolist")? {
        return py_to_json(&obj.call_method0("tolist")?);
    }
    if obj.hasattr("__index__")? {
        return int(obj);
    }
    if obj.hasattr("__float__")? {
        return float(obj.extract()?);
    }
    Err(PyTypeError::new_err(format!(
        "cannot use a {type_name} here: give a number, bool, string, list or dict"
    )))
}

fn int(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if let Ok(i) = obj.extract::<i64>() {
        return Ok(Value::from(i));
    }
    obj.extract::<u64>()
        .map(Value::from)
        .map_err(|_| PyValueError::new_err(format!("{obj} is too large an integer")))
}

fn float(x: f64) -> PyResult<Value> {
    Number::from_f64(x)
        .map(Value::Number)
        .ok_or_else(|| PyValueError::new_err(format!("{} is not a finite number", py_float(x))))
}

fn mapping<'py>(items: impl Iterator<Item = Bound<'py, PyAny>>) -> PyResult<Value> {
    let mut map = Map::new();
    for item in items {
        let (key, value): (Bound<'py, PyAny>, Bound<'py, PyAny>) = item.extract()?;
        let key = key
            .cast::<PyString>()
            .map_err(|_| PyTypeError::new_err(format!("keys must be strings, not {key:?}")))?;
        map.insert(key.to_cow()?.into_owned(), py_to_json(&value)?);
    }
    Ok(Value::Object(map))
}

/// A serde value as JSON, its `f32`s in their shortest form (non-finite floats become `null`).
pub(crate) fn to_json<T: Serialize>(value: &T) -> PyResult<Value> {
    serde_json::to_string(value)
        .and_then(|text| serde_json::from_str(&text))
        .map_err(|e| PyValueError::new_err(format!("internal: cannot encode a value: {e}")))
}

/// A JSON value as plain Python objects; `frozen` makes dicts read-only mappings and lists
/// tuples, so that a value read from an object cannot be changed thinking it changes the object.
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    value: &Value,
    frozen: bool,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let items =
                items.iter().map(|v| json_to_py(py, v, frozen)).collect::<PyResult<Vec<_>>>()?;
            if frozen {
                PyTuple::new(py, items)?.into_any()
            } else {
                PyList::new(py, items)?.into_any()
            }
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_py(py, v, frozen)?)?;
            }
            if frozen {
                py.import("types")?.getattr("MappingProxyType")?.call1((dict,))?
            } else {
                dict.into_any()
            }
        }
    })
}

/// A serde value as plain Python objects.
pub(crate) fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    json_to_py(py, &to_json(value)?, false)
}

/// Merges `over` into `base`: objects key by key, recursively; anything else replaces.
pub(crate) fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Object(base), Value::Object(over)) => {
            for (key, value) in over {
                match base.get_mut(&key) {
                    Some(slot) => merge(slot, value),
                    None => {
                        base.insert(key, value);
                    }
                }
            }
        }
        (slot, over) => *slot = over,
    }
}
