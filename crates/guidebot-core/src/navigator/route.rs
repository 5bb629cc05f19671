//! The route a navigator follows and the errors its set-up can give.

use super::*;

/// How many points a route can hold (waypoints plus the final goal).
pub const MAX_WAYPOINTS: usize = 64;

/// The points to visit, in order: intermediary waypoints, then the final goal (world frame, m).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct Route {
    points: heapless::Vec<Vec2, MAX_WAYPOINTS>,
}

/// The route already holds [`MAX_WAYPOINTS`] points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RouteFull;

impl core::fmt::Display for RouteFull {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "a route holds at most {MAX_WAYPOINTS} points")
    }
}

impl core::error::Error for RouteFull {}

/// Why a navigator could not be made, or could not take a new route or pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum NavigatorError {
    /// A configuration value is out of its range.
    Config(ConfigError),
    /// The route holds no point.
    EmptyRoute,
    /// The route point at this index is NaN or infinite.
    RoutePoint(usize),
    /// The start pose (or the pose set) is NaN or infinite.
    Pose,
}

impl NavigatorError {
    /// What the error is about: a dotted `Config` field, `"route"` or `"start"`.
    pub fn field(&self) -> &'static str {
        match self {
            NavigatorError::Config(e) => e.field,
            NavigatorError::EmptyRoute | NavigatorError::RoutePoint(_) => "route",
            NavigatorError::Pose => "start",
        }
    }

    /// What is wrong with it.
    pub fn problem(&self) -> &'static str {
        match self {
            NavigatorError::Config(e) => e.problem,
            NavigatorError::EmptyRoute => "must hold at least one point",
            NavigatorError::RoutePoint(_) => "every point must be finite",
            NavigatorError::Pose => "pose must be finite",
        }
    }
}

impl From<ConfigError> for NavigatorError {
    fn from(e: ConfigError) -> Self {
        NavigatorError::Config(e)
    }
}

impl core::fmt::Display for NavigatorError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            NavigatorError::Config(e) => write!(f, "{e}"),
            NavigatorError::RoutePoint(i) => write!(f, "route point {i}: must be finite"),
            _ => write!(f, "{}: {}", self.field(), self.problem()),
        }
    }
}

impl core::error::Error for NavigatorError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            NavigatorError::Config(e) => Some(e),
            _ => None,
        }
    }
}

impl Route {
    /// An empty route.
    pub const fn new() -> Self {
        Self { points: heapless::Vec::new() }
    }

    /// A route through `points`, the last being the final goal.
    pub fn from_points(points: &[Vec2]) -> Result<Self, RouteFull> {
        let mut route = Self::new();
        for &p in points {
            route.push(p).map_err(|_| RouteFull)?;
        }
        Ok(route)
    }

    /// Appends a point; a full route hands it back.
    pub fn push(&mut self, point: Vec2) -> Result<(), Vec2> {
        self.points.push(point)
    }

    /// The points in order.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// The final goal.
    pub fn goal(&self) -> Option<Vec2> {
        self.points.last().copied()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the route has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

pub(super) fn check_start(pose: &Pose2) -> Result<(), NavigatorError> {
    if pose.is_finite() { Ok(()) } else { Err(NavigatorError::Pose) }
}

pub(super) fn check_route(route: &Route) -> Result<(), NavigatorError> {
    if route.is_empty() {
        return Err(NavigatorError::EmptyRoute);
    }
    match route.points().iter().position(|p| !(p.x.is_finite() && p.y.is_finite())) {
        Some(i) => Err(NavigatorError::RoutePoint(i)),
        None => Ok(()),
    }
}
