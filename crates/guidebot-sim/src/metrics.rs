//! A run's results in numbers.

use guidebot_core::Behavior;

/// How a run went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Whether the navigator passed every waypoint in order and reached the final goal.
    pub reached: bool,
    /// Intermediary waypoints passed.
    pub waypoints_passed: usize,
    /// Time at which the goal was reached, or the whole run's time if it was not, s.
    pub time: f64,
    /// Length of the path the robot really drove, m.
    pub path_length: f32,
    /// True distance from the robot's final position to the final goal, m.
    pub final_error: f32,
    /// Distance between the robot's true and estimated final positions, m.
    pub estimate_error: f32,
    /// Smallest gap between the robot's footprint and any obstacle or person, m.
    pub min_clearance: f32,
    /// Contacts begun between the robot and anything else.
    pub collisions: u32,
    /// Behavior changes.
    pub behavior_switches: u32,
    /// Time spent in each behavior, s, indexed by [`Behavior::index`].
    pub time_in: [f64; Behavior::ALL.len()],
    /// Control ticks simulated.
    pub ticks: u64,
}

impl Metrics {
    /// Time spent in one behavior, s.
    pub fn time_in(&self, behavior: Behavior) -> f64 {
        self.time_in[behavior.index()]
    }
}
