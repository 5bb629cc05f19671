//! `guidebot.sysid`: a wheel motor identified from a set-point record and the wheel speeds it
//! gave, as `guidebot sysid` does for a log or a CSV.

use guidebot_sysid::{Estimate, Record, fit_percent, hammerstein, oe};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyDict};

use crate::error::guard;

/// Fits an output-error model (refined from ARX) of `poles` poles, `zeros` zeros and `delay`
/// samples to `u` → `y` sampled every `ts` s, and a Hammerstein-Wiener model of the same
/// orders; returns the coefficients with their standard deviations, poles, zeros, the DC gain,
/// each model's fit % (the paper's) on the estimation data and on the last `validation` share
/// of the record, and the OE model's output simulated over the whole record.
#[pyfunction]
#[pyo3(signature = (u, y, ts, poles = 1, zeros = 0, delay = 1, validation = 0.3))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sysid<'py>(
    py: Python<'py>,
    u: Vec<f64>,
    y: Vec<f64>,
    ts: f64,
    poles: usize,
    zeros: usize,
    delay: usize,
    validation: f64,
) -> PyResult<Bound<'py, PyDict>> {
    if !(0.0..=0.9).contains(&validation) {
        let message = format!("validation must be between 0 and 0.9, not {validation}");
        return Err(PyValueError::new_err(message));
    }
    let bad = |e: guidebot_sysid::SysidError| PyValueError::new_err(e.to_string());
    let orders = guidebot_sysid::Orders { poles, zeros, delay }.check().map_err(bad)?;
    let record = Record::new(u, y, ts).map_err(bad)?;
    let (estimation, checking) = record.split(validation);
    let (oe, hw) = guard("sysid", || {
        Ok::<_, guidebot_sysid::SysidError>((
            oe::fit(&estimation, orders)?,
            hammerstein::fit(&estimation, orders)?,
        ))
    })?
    .map_err(bad)?;
    let fit = |simulate: &dyn Fn(&Record) -> Vec<f64>, r: &Record| {
        if r.is_empty() { f64::NAN } else { fit_percent(&r.y, &simulate(r)) }
    };
    let linear = |r: &Record| oe.model.simulate_from(&r.u, &r.y);
    let nonlinear = |r: &Record| hw.simulate_from(&r.u, &r.y);
    let d = model_dict(py, &oe)?;
    d.set_item("fit_estimation", fit(&linear, &estimation))?;
    d.set_item("fit_validation", fit(&linear, &checking))?;
    d.set_item("simulated", linear(&record))?;
    d.set_item("estimation_samples", estimation.len())?;
    let h = PyDict::new(py);
    h.set_item("dead_zone", hw.input.dead_zone)?;
    h.set_item("saturation", hw.input.saturation)?;
    h.set_item("fit_estimation", fit(&nonlinear, &estimation))?;
    h.set_item("fit_validation", fit(&nonlinear, &checking))?;
    d.set_item("hammerstein_wiener", h)?;
    Ok(d)
}

/// A linear model's coefficients, uncertainty, poles, zeros and gain as a dict.
fn model_dict<'py>(py: Python<'py>, e: &Estimate) -> PyResult<Bound<'py, PyDict>> {
    let m = &e.model;
    let complex = |roots: Vec<guidebot_sysid::model::Complex<f64>>| -> Vec<Bound<'py, PyComplex>> {
        roots.into_iter().map(|c| PyComplex::from_doubles(py, c.re, c.im)).collect()
    };
    let d = PyDict::new(py);
    d.set_item("a", m.a.clone())?;
    d.set_item("b", m.b.clone())?;
    d.set_item("delay", m.delay)?;
    d.set_item("ts", m.ts)?;
    d.set_item("std_dev", e.std_dev.clone())?;
    d.set_item("poles", complex(m.poles()))?;
    d.set_item("zeros", complex(m.zeros()))?;
    d.set_item("dc_gain", m.dc_gain())?;
    Ok(d)
}
