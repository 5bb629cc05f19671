//! `guidebot.Metrics`: how a run went, each metric a read-only property, and `to_dict` from the
//! metrics' one schema (`guidebot_sim::Metrics::COLUMNS`).

use guidebot_core::Behavior;
use guidebot_sim::{MetricValue, Metrics as SimMetrics};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// How a run went.
#[pyclass(module = "guidebot", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Metrics {
    pub(crate) inner: SimMetrics,
}

#[pymethods]
impl Metrics {
    /// Whether the run succeeded, judged on the robot's true position by the scenario's
    /// `[success]` rules (waypoints and goal met, no collision, within the duration).
    #[getter]
    fn success(&self) -> bool {
        self.inner.success
    }

    /// Whether the robot truly reached the goal: the true path passed every waypoint in order,
    /// then ended within `success.goal_tolerance` (default 0.25 m) of the goal.
    #[getter]
    fn reached(&self) -> bool {
        self.inner.reached
    }

    /// Whether the navigator believes it passed every waypoint and reached the goal (its own
    /// estimate, which can be wrong; `reached` is the truth).
    #[getter]
    fn believed_reached(&self) -> bool {
        self.inner.believed_reached
    }

    /// Why the navigator gave up on its goal (`"unreachable"`, `"boxed"`), or `None`.
    #[getter]
    fn blocked(&self) -> Option<&'static str> {
        self.inner.blocked.map(|b| b.reason.name())
    }

    /// Intermediary waypoints the navigator believes it passed.
    #[getter]
    fn waypoints_passed(&self) -> usize {
        self.inner.waypoints_passed
    }

    /// Intermediary waypoints the true path passed, in order.
    #[getter]
    fn waypoints_visited(&self) -> usize {
        self.inner.waypoints_visited
    }

    /// When the run's end came (goal believed reached or given up; with `stop_at_goal = false`, the true
    /// position at the goal), or the whole run's time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }

    /// Length of the path the robot really drove, m.
    #[getter]
    fn path_length(&self) -> f32 {
        self.inner.path_length
    }

    /// True distance from the robot's final position to the final goal, m.
    #[getter]
    fn final_error(&self) -> f32 {
        self.inner.final_error
    }

    /// Distance between the robot's true and estimated final positions, m.
    #[getter]
    fn estimate_error(&self) -> f32 {
        self.inner.estimate_error
    }

    /// Smallest gap between the robot's footprint and any obstacle or person, m (inf if none
    /// came within 2 m).
    #[getter]
    fn min_clearance(&self) -> f32 {
        self.inner.min_clearance
    }

    /// Contacts begun between the robot and anything else.
    #[getter]
    fn collisions(&self) -> u32 {
        self.inner.collisions
    }

    /// Behavior changes.
    #[getter]
    fn behavior_switches(&self) -> u32 {
        self.inner.behavior_switches
    }

    /// The longest the robot stood still (true speed under 0.01 m/s) before the run's end, s,
    /// leaving out the compass calibration at the start.
    #[getter]
    fn longest_stop(&self) -> f64 {
        self.inner.longest_stop
    }

    /// Time spent in each behavior, s, by behavior name.
    #[getter]
    fn time_in<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for b in Behavior::ALL {
            d.set_item(b.name(), self.inner.time_in(b))?;
        }
        Ok(d)
    }

    /// Control ticks simulated.
    #[getter]
    fn ticks(&self) -> u64 {
        self.inner.ticks
    }

    /// Every metric as a plain dict: the names of the Rust crate's `Metrics::COLUMNS`, then
    /// `time_in` (infinite numbers stay `float('inf')`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, read) in SimMetrics::COLUMNS {
            match read(&self.inner) {
                MetricValue::Bool(b) => d.set_item(name, b)?,
                MetricValue::Count(n) => d.set_item(name, n)?,
                MetricValue::F32(x) => d.set_item(name, f64::from(x))?,
                MetricValue::F64(x) => d.set_item(name, x)?,
                MetricValue::Name(text) => d.set_item(name, text)?,
            }
        }
        d.set_item("time_in", self.time_in(py)?)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "Metrics(success={}, reached={}, believed_reached={}, time={}, final_error={}, collisions={}, behavior_switches={}, ticks={})",
            if m.success { "True" } else { "False" },
            if m.reached { "True" } else { "False" },
            if m.believed_reached { "True" } else { "False" },
            m.time,
            m.final_error,
            m.collisions,
            m.behavior_switches,
            m.ticks
        )
    }
}
