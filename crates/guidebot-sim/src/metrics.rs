//! A run's results in numbers.

use guidebot_core::{Behavior, Blockage};

/// How a run went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Whether the run succeeded, judged on the robot's true position by the scenario's
    /// `[success]` rules: [`reached`](Self::reached) with no collision, within the duration,
    /// and (under `success.stop_at_goal`, the default) with the navigator stopped at the goal.
    pub success: bool,
    /// Whether the robot really reached the goal: its true path passed every waypoint in order
    /// within `success.waypoint_tolerance` (default 0.5 m), then its true position ended within
    /// `success.goal_tolerance` (default 0.25 m) of the final goal, or under
    /// `success.stop_at_goal = false` came within it. Collisions and time do not count here
    /// (they do in [`success`](Self::success)).
    pub reached: bool,
    /// Whether the navigator believes it passed every waypoint in order and reached the final
    /// goal: its own estimate, which can be wrong (see [`reached`](Self::reached)).
    pub believed_reached: bool,
    /// Where and why the navigator gave up on its goal, if it did.
    pub blocked: Option<Blockage>,
    /// Intermediary waypoints the navigator believes it passed.
    pub waypoints_passed: usize,
    /// Intermediary waypoints the true path passed within the scenario's
    /// `success.waypoint_tolerance`, in order.
    pub waypoints_visited: usize,
    /// When the run's end came, s: the navigator believed it reached its goal or gave up, or (with
    /// `success.stop_at_goal = false`) the true position met the goal; else the whole run.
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
    /// The longest the robot stood still (true speed under 0.01 m/s) before the run's end, s,
    /// leaving out the compass calibration at the start.
    pub longest_stop: f64,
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
