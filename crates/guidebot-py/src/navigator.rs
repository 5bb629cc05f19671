//! The navigation core as the firmware runs it: `Navigator`, `SensorFrame` in, `Command` out.

use guidebot_core::{
    Behavior, Command as CoreCommand, EncoderCounts, Events, MAX_RANGE_SENSORS,
    Navigator as CoreNavigator, Route, SensorFrame as CoreFrame,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::config::{Config, config_arg};
use crate::convert::{nice, py_float};
use crate::error::{config_error, guard, navigator_error};
use crate::scenario::scenario_arg;
use crate::types::{PidOutput, Pose, PoseArg, WheelSpeeds, points};

/// Everything the robot's sensors report in one control tick.
///
/// `ranges` are metres in the layout's order (at most `MAX_RANGE_SENSORS`; missing entries,
/// NaN, infinite or out-of-range values mean "no reading"); `compass` is the absolute heading
/// in radians or `None`; `encoders` the cumulative `(left, right)` counts or `None`.
#[pyclass(module = "guidebot")]
#[derive(Debug, Clone)]
pub(crate) struct SensorFrame {
    pub(crate) inner: CoreFrame,
}

fn ranges_array(ranges: &[f32]) -> PyResult<[f32; MAX_RANGE_SENSORS]> {
    if ranges.len() > MAX_RANGE_SENSORS {
        return Err(PyValueError::new_err(format!(
            "a frame holds at most {MAX_RANGE_SENSORS} ranges, not {}",
            ranges.len()
        )));
    }
    let mut all = [f32::NAN; MAX_RANGE_SENSORS];
    all[..ranges.len()].copy_from_slice(ranges);
    Ok(all)
}

#[pymethods]
impl SensorFrame {
    #[new]
    #[pyo3(signature = (ranges=Vec::new(), compass=None, encoders=None))]
    fn new(ranges: Vec<f32>, compass: Option<f32>, encoders: Option<(i32, i32)>) -> PyResult<Self> {
        Ok(Self {
            inner: CoreFrame {
                encoders: encoders.map(|(l, r)| EncoderCounts::new(l, r)),
                compass,
                ranges: ranges_array(&ranges)?,
            },
        })
    }

    /// Range readings, m: always `MAX_RANGE_SENSORS` values (NaN where none was given).
    #[getter]
    fn get_ranges(&self) -> Vec<f32> {
        self.inner.ranges.to_vec()
    }

    #[setter]
    fn set_ranges(&mut self, ranges: Vec<f32>) -> PyResult<()> {
        self.inner.ranges = ranges_array(&ranges)?;
        Ok(())
    }

    /// Absolute heading from the compass, rad, or `None`.
    #[getter]
    fn get_compass(&self) -> Option<f32> {
        self.inner.compass
    }

    #[setter]
    fn set_compass(&mut self, compass: Option<f32>) {
        self.inner.compass = compass;
    }

    /// Cumulative `(left, right)` encoder counts, or `None`.
    #[getter]
    fn get_encoders(&self) -> Option<(i32, i32)> {
        self.inner.encoders.map(|e| (e.left, e.right))
    }

    #[setter]
    fn set_encoders(&mut self, encoders: Option<(i32, i32)>) {
        self.inner.encoders = encoders.map(|(l, r)| EncoderCounts::new(l, r));
    }

    fn __repr__(&self) -> String {
        let n = self.inner.ranges.iter().rposition(|r| !r.is_nan()).map_or(0, |i| i + 1);
        let ranges: Vec<String> =
            self.inner.ranges[..n].iter().map(|r| py_float(nice(*r))).collect();
        let compass = self.inner.compass.map_or_else(|| "None".to_owned(), |c| py_float(nice(c)));
        let encoders = self
            .inner
            .encoders
            .map_or_else(|| "None".to_owned(), |e| format!("({}, {})", e.left, e.right));
        format!(
            "SensorFrame(ranges=[{}], compass={compass}, encoders={encoders})",
            ranges.join(", ")
        )
    }
}

/// What the navigator commands for one tick, and what it saw and decided on the way.
#[pyclass(module = "guidebot", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct Command {
    pub(crate) inner: CoreCommand,
}

/// The names of the events set, in bit order.
pub(crate) fn event_names(events: Events) -> Vec<&'static str> {
    events.names().collect()
}

#[pymethods]
impl Command {
    /// Wheel set-points, rad/s: each zero or within `[stall, max]` in magnitude.
    #[getter]
    fn wheels(&self) -> WheelSpeeds {
        self.inner.wheels.into()
    }

    /// The behavior that produced them (`go-to-goal`, `follow-wall-left`, ...).
    #[getter]
    fn behavior(&self) -> &'static str {
        self.inner.behavior.name()
    }

    /// The events that fired this tick, by name, in bit order.
    #[getter]
    fn events(&self) -> Vec<&'static str> {
        event_names(self.inner.events)
    }

    /// The events as a bit mask (`guidebot.EVENTS` maps names to bits).
    #[getter]
    fn event_bits(&self) -> u32 {
        self.inner.events.bits()
    }

    /// `(from, to)` behavior names if the behavior changed this tick, else `None`.
    #[getter]
    fn transition(&self) -> Option<(&'static str, &'static str)> {
        self.inner.transition.map(|t| (t.from.name(), t.to.name()))
    }

    /// The pose estimate after this tick's odometry and heading fusion.
    #[getter]
    fn pose(&self) -> Pose {
        self.inner.pose.into()
    }

    /// Index in the route of the point being driven to.
    #[getter]
    fn target(&self) -> usize {
        self.inner.target
    }

    /// Distance from the pose estimate to that point, m.
    #[getter]
    fn dist_to_goal(&self) -> f32 {
        self.inner.dist_to_goal
    }

    /// `φ_d`, rad.
    #[getter]
    fn desired_heading(&self) -> f32 {
        self.inner.desired_heading
    }

    /// `wrap(φ_d - φ)`, rad.
    #[getter]
    fn heading_error(&self) -> f32 {
        self.inner.heading_error
    }

    /// The `(v, omega)` asked of the tracker before motor limits, m/s and rad/s.
    #[getter]
    fn requested(&self) -> (f32, f32) {
        (self.inner.requested.v, self.inner.requested.omega)
    }

    /// Wheel speeds measured by the encoders over the last tick, rad/s, if known.
    #[getter]
    fn measured(&self) -> Option<WheelSpeeds> {
        self.inner.measured.map(Into::into)
    }

    /// The heading PID's contributions.
    #[getter]
    fn heading_pid(&self) -> PidOutput {
        self.inner.heading_pid.into()
    }

    /// The crooked-drive PID's contributions.
    #[getter]
    fn crooked_pid(&self) -> PidOutput {
        self.inner.crooked_pid.into()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Command>().is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let w = self.inner.wheels;
        format!(
            "Command(wheels=({}, {}), behavior={:?}, events={:?}, dist_to_goal={})",
            w.left,
            w.right,
            self.inner.behavior.name(),
            self.events(),
            self.inner.dist_to_goal
        )
    }
}

/// The navigation core: call `step` once per control tick with that tick's sensor frame.
#[pyclass(module = "guidebot")]
#[derive(Debug, Clone)]
pub(crate) struct Navigator {
    inner: CoreNavigator,
}

pub(crate) fn route_arg(py: Python<'_>, route: Vec<(f32, f32)>) -> PyResult<Route> {
    Route::from_points(&points(route)).map_err(|e| config_error(py, "route", &e.to_string()))
}

#[pymethods]
impl Navigator {
    #[new]
    #[pyo3(signature = (config=None, *, route, start=None))]
    fn new(
        py: Python<'_>,
        config: Option<&Bound<'_, PyAny>>,
        route: Vec<(f32, f32)>,
        start: Option<PoseArg>,
    ) -> PyResult<Self> {
        let config = config_arg(py, config)?;
        let route = route_arg(py, route)?;
        let start = start.map(|s| s.0).unwrap_or_default();
        let inner = CoreNavigator::new(config, start, route).map_err(|e| navigator_error(py, e))?;
        Ok(Self { inner })
    }

    /// The navigator a scenario's run starts with: its config, start pose and route.
    #[staticmethod]
    fn from_scenario(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s = scenario_arg(py, scenario)?;
        let inner = CoreNavigator::new(s.config.clone(), s.start, s.route())
            .map_err(|e| navigator_error(py, e))?;
        Ok(Self { inner })
    }

    /// Runs one control tick on this tick's frame; `dt` is the time since the last tick, s.
    fn step(&mut self, frame: &SensorFrame, dt: f32) -> PyResult<Command> {
        let inner = guard("Navigator.step", || self.inner.step(&frame.inner, dt))?;
        Ok(Command { inner })
    }

    /// The configuration in use (a copy).
    #[getter]
    fn config(&self) -> Config {
        Config { inner: self.inner.config().clone() }
    }

    /// The route being driven.
    #[getter]
    fn route(&self) -> Vec<(f32, f32)> {
        self.inner.route().points().iter().map(|p| (p.x, p.y)).collect()
    }

    /// Index in the route of the point being driven to.
    #[getter]
    fn target(&self) -> usize {
        self.inner.target()
    }

    /// The pose estimate.
    #[getter]
    fn pose(&self) -> Pose {
        self.inner.pose().into()
    }

    /// The current behavior's name.
    #[getter]
    fn behavior(&self) -> &'static str {
        self.inner.mode().behavior().name()
    }

    /// Behavior changes so far.
    #[getter]
    fn switches(&self) -> u32 {
        self.inner.switches()
    }

    /// Encoder readings rejected as glitches so far.
    #[getter]
    fn encoder_glitches(&self) -> u32 {
        self.inner.encoder_glitches()
    }

    /// Whether the final goal has been reached.
    #[getter]
    fn is_finished(&self) -> bool {
        self.inner.is_finished()
    }

    /// Replaces the route and starts it from its first point (the pose estimate is kept).
    fn set_route(&mut self, py: Python<'_>, route: Vec<(f32, f32)>) -> PyResult<()> {
        let route = route_arg(py, route)?;
        self.inner.set_route(route).map_err(|e| navigator_error(py, e))
    }

    /// Overrides the pose estimate and calibrates the compass again.
    fn set_pose(&mut self, py: Python<'_>, pose: PoseArg) -> PyResult<()> {
        self.inner.set_pose(pose.0).map_err(|e| navigator_error(py, e))
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, memo: &Bound<'_, PyAny>) -> Self {
        let _ = memo;
        self.clone()
    }

    fn __repr__(&self) -> String {
        let p = self.inner.pose();
        format!(
            "Navigator(behavior={:?}, pose=({}, {}, {}), target={})",
            self.inner.mode().behavior().name(),
            p.x,
            p.y,
            p.heading,
            self.inner.target()
        )
    }
}

/// Times `calls` steps of a copy of `navigator` on `frame` in Rust alone, s per step: the
/// baseline the Python benchmark compares `Navigator.step()` against.
#[pyfunction]
pub(crate) fn _time_rust_navigator(
    py: Python<'_>,
    navigator: &Navigator,
    frame: &SensorFrame,
    dt: f32,
    calls: u32,
) -> f64 {
    let mut nav = navigator.inner.clone();
    let frame = frame.inner;
    py.detach(|| {
        let start = std::time::Instant::now();
        for _ in 0..calls {
            std::hint::black_box(nav.step(std::hint::black_box(&frame), dt));
        }
        start.elapsed().as_secs_f64() / f64::from(calls.max(1))
    })
}

/// The behavior names, in `Behavior::index` order.
pub(crate) fn behavior_names() -> Vec<&'static str> {
    Behavior::ALL.iter().map(|b| b.name()).collect()
}
