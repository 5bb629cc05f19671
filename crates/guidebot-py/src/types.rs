//! Small value types shared by the core and the simulator: poses, wheel speeds, PID outputs.
//! Each is an immutable Python object that unpacks like a tuple (`x, y, heading = pose`);
//! arguments accept the object or a plain tuple.

use guidebot_core::pid::PidOutput as CorePidOutput;
use guidebot_core::{Pose2, Vec2, WheelSpeeds as CoreWheels};
use pyo3::prelude::*;
use pyo3::types::{PyIterator, PyTuple};

/// A planar pose: position in metres and heading in radians (counter-clockwise from +x).
#[pyclass(module = "guidebot", frozen, get_all, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    /// x, m.
    x: f32,
    /// y, m.
    y: f32,
    /// Heading, rad.
    heading: f32,
}

impl From<Pose2> for Pose {
    fn from(p: Pose2) -> Self {
        Self { x: p.x, y: p.y, heading: p.heading }
    }
}

impl From<Pose> for Pose2 {
    fn from(p: Pose) -> Self {
        Pose2::new(p.x, p.y, p.heading)
    }
}

#[pymethods]
impl Pose {
    #[new]
    #[pyo3(signature = (x=0.0, y=0.0, heading=0.0))]
    fn new(x: f32, y: f32, heading: f32) -> Self {
        Self { x, y, heading }
    }

    fn __repr__(&self) -> String {
        format!("Pose(x={:?}, y={:?}, heading={:?})", self.x, self.y, self.heading)
    }

    fn __len__(&self) -> usize {
        3
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        PyTuple::new(py, [self.x, self.y, self.heading])?.try_iter()
    }

    fn __hash__(&self) -> u64 {
        hash_floats(&[self.x, self.y, self.heading])
    }

    fn __getnewargs__(&self) -> (f32, f32, f32) {
        (self.x, self.y, self.heading)
    }
}

/// Angular speeds of the left and right wheels, rad/s (positive drives forward).
#[pyclass(module = "guidebot", frozen, get_all, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WheelSpeeds {
    /// Left wheel, rad/s.
    left: f32,
    /// Right wheel, rad/s.
    right: f32,
}

impl From<CoreWheels> for WheelSpeeds {
    fn from(w: CoreWheels) -> Self {
        Self { left: w.left, right: w.right }
    }
}

impl From<WheelSpeeds> for CoreWheels {
    fn from(w: WheelSpeeds) -> Self {
        CoreWheels::new(w.left, w.right)
    }
}

#[pymethods]
impl WheelSpeeds {
    #[new]
    #[pyo3(signature = (left=0.0, right=0.0))]
    fn new(left: f32, right: f32) -> Self {
        Self { left, right }
    }

    fn __repr__(&self) -> String {
        format!("WheelSpeeds(left={:?}, right={:?})", self.left, self.right)
    }

    fn __len__(&self) -> usize {
        2
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyIterator>> {
        PyTuple::new(py, [self.left, self.right])?.try_iter()
    }

    fn __hash__(&self) -> u64 {
        hash_floats(&[self.left, self.right])
    }

    fn __getnewargs__(&self) -> (f32, f32) {
        (self.left, self.right)
    }
}

/// One PID update: the output and the contributions that made it.
#[pyclass(module = "guidebot", frozen, get_all, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PidOutput {
    /// The control output, clamped to the output limit.
    output: f32,
    /// `kp · e`.
    proportional: f32,
    /// `ki · ∫e dt`, clamped.
    integral: f32,
    /// `-kd · d(measurement)/dt`, filtered.
    derivative: f32,
}

impl From<CorePidOutput> for PidOutput {
    fn from(p: CorePidOutput) -> Self {
        Self {
            output: p.output,
            proportional: p.proportional,
            integral: p.integral,
            derivative: p.derivative,
        }
    }
}

#[pymethods]
impl PidOutput {
    fn __repr__(&self) -> String {
        format!(
            "PidOutput(output={:?}, proportional={:?}, integral={:?}, derivative={:?})",
            self.output, self.proportional, self.integral, self.derivative
        )
    }
}

/// A hash consistent with `==` on floats (`0.0 == -0.0`).
fn hash_floats(xs: &[f32]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for x in xs {
        let x = if *x == 0.0 { 0.0f32 } else { *x };
        x.to_bits().hash(&mut h);
    }
    h.finish()
}

/// A pose argument: a `Pose` or an `(x, y, heading)` sequence.
pub(crate) struct PoseArg(pub(crate) Pose2);

impl<'a, 'py> FromPyObject<'a, 'py> for PoseArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(pose) = obj.cast::<Pose>() {
            return Ok(Self(pose.get().to_owned().into()));
        }
        let (x, y, heading): (f32, f32, f32) = obj.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "a pose is a guidebot.Pose or an (x, y, heading) tuple of numbers",
            )
        })?;
        Ok(Self(Pose2::new(x, y, heading)))
    }
}

/// A wheel-speeds argument: `WheelSpeeds` or a `(left, right)` sequence.
pub(crate) struct WheelsArg(pub(crate) CoreWheels);

impl<'a, 'py> FromPyObject<'a, 'py> for WheelsArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(w) = obj.cast::<WheelSpeeds>() {
            return Ok(Self(w.get().to_owned().into()));
        }
        let (left, right): (f32, f32) = obj.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "wheel speeds are a guidebot.WheelSpeeds or a (left, right) tuple of numbers",
            )
        })?;
        Ok(Self(CoreWheels::new(left, right)))
    }
}

/// Route points from a sequence of `(x, y)` pairs.
pub(crate) fn points(points: Vec<(f32, f32)>) -> Vec<Vec2> {
    points.into_iter().map(|(x, y)| Vec2::new(x, y)).collect()
}
