//! The seam between the kiosk and a robot: the simulator ([`SimRobot`](crate::SimRobot)) today,
//! a real robot's link later. The kiosk plans trips and judges them; the robot drives a route
//! and says where it is.

use guidebot_core::{Behavior, BlockReason, Pose2};

use crate::venue::Point;

/// What the robot is doing about its route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// No route: standing, or coming to rest after a stop.
    Idle,
    /// Driving to `points[target]` of the route it was given.
    Driving {
        /// Index of the route point being driven to.
        target: usize,
    },
    /// The navigator believes it reached the route's last point and stopped there.
    Finished,
    /// The navigator gave up.
    Blocked(BlockReason),
}

/// What a robot reports, each time the kiosk asks.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The robot's clock, s.
    pub time: f64,
    /// Where the robot really is: the simulator's true pose, or a real robot's best
    /// localisation. Arrival is judged on it, never on the navigator's belief.
    pub pose: Pose2,
    /// Its forward speed, m/s.
    pub speed: f32,
    /// The navigator's active behavior while a route is driven.
    pub behavior: Option<Behavior>,
    /// What it is doing about its route.
    pub drive: Drive,
    /// Where the people near it are, m.
    pub people: Vec<Point>,
    /// Contacts with anything since it started.
    pub contacts: u32,
}

/// Why a robot refused a command.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct RobotError(pub String);

/// A robot the kiosk can send places.
///
/// The kiosk calls [`advance`](Robot::advance) about twenty times a second with the robot time
/// that passed; a simulator steps that much, a real robot's link reads its latest state.
pub trait Robot: Send {
    /// Starts driving `route` (points in order, the last the destination) from wherever the
    /// robot is, replacing any route it had.
    fn drive(&mut self, route: &[Point]) -> Result<(), RobotError>;

    /// Stops at once and forgets the route.
    fn stop(&mut self);

    /// Lets `dt` seconds of robot time pass.
    fn advance(&mut self, dt: f64);

    /// Where it is and what it is doing now.
    fn report(&self) -> Report;
}
