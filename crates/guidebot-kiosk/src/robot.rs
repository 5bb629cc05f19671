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
    /// Contacts with anything since the robot started (the simulated one: since it was made,
    /// which `guidebot serve` does as the server starts).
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
///
/// A method that panics puts the robot out of order: the guide ends the trip under way as a
/// fault, says so, and asks the robot nothing more.
pub trait Robot: Send {
    /// Starts driving `route` (points in order, the last the destination) from wherever the
    /// robot is, replacing any route it had.
    ///
    /// Once it returns `Ok`, [`report`](Robot::report) must say [`Drive::Driving`] (from the
    /// very next call, or after a while for a link that waits for the robot's word) before it
    /// says the route [`Finished`](Drive::Finished): the guide takes an `Idle` or `Finished`
    /// before the first `Driving` as left over from before the route (and the trip's time limit
    /// still runs). A `Blocked` is taken at once.
    fn drive(&mut self, route: &[Point]) -> Result<(), RobotError>;

    /// Stops at once and forgets the route.
    fn stop(&mut self);

    /// Lets `dt` seconds of robot time pass (the guide passes a finite `dt` of 0 or more).
    fn advance(&mut self, dt: f64);

    /// Where it is and what it is doing now.
    fn report(&self) -> Report;
}
