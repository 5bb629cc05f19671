//! How a run is judged: always on the robot's true position, never on what the navigator
//! believes. The scenario's `[success]` table says how close is close enough; the judge
//! follows the true path tick by tick.

use std::fmt;

use guidebot_core::BlockReason;
use serde::{Deserialize, Serialize};

use crate::metrics::Metrics;
use crate::world::Point;

/// True speed under which the robot counts as stopped, m/s.
const STOPPED_SPEED: f32 = 0.01;

/// A scenario's `[success]` table: what a run must do to succeed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Success {
    /// How near the final goal the true position must end, m.
    pub goal_tolerance: f32,
    /// How near each waypoint, in order, the true path must pass, m.
    pub waypoint_tolerance: f32,
    /// Whether the navigator must stop at the goal (its true final position is judged);
    /// `false` ends the run, a success, as soon as the true position is within
    /// `goal_tolerance` of the goal after the waypoints (BARN's rule).
    pub stop_at_goal: bool,
    /// Length of the shortest feasible path through the route, m, if known.
    pub reference_length: Option<f32>,
}

impl Default for Success {
    fn default() -> Self {
        Self {
            goal_tolerance: 0.25,
            waypoint_tolerance: 0.5,
            stop_at_goal: true,
            reference_length: None,
        }
    }
}

/// Follows the first robot's true path: the waypoints it passes, the goal, its stops.
#[derive(Debug, Clone)]
pub(crate) struct Judge {
    criteria: Success,
    waypoints: Vec<Point>,
    goal: Point,
    /// Ticks of start-up calibration, when the robot stands still by design.
    calibration_ticks: u64,
    visited: usize,
    at_goal_tick: Option<u64>,
    still_ticks: u64,
    longest_still: u64,
}

impl Judge {
    /// A judge of a route by these criteria; the first `calibration_ticks` ticks' stops are
    /// not counted.
    pub(crate) fn new(
        criteria: Success,
        waypoints: &[Point],
        goal: Point,
        calibration_ticks: u64,
    ) -> Self {
        Self {
            criteria,
            waypoints: waypoints.to_vec(),
            goal,
            calibration_ticks,
            visited: 0,
            at_goal_tick: None,
            still_ticks: 0,
            longest_still: 0,
        }
    }

    /// The robot's true position at the end of tick `tick` (from 1), after moving `moved` m
    /// in `dt` s.
    pub(crate) fn observe(&mut self, tick: u64, position: Point, moved: f32, dt: f32) {
        let near = |p: Point, tolerance: f32| distance(position, p) <= tolerance;
        while self.visited < self.waypoints.len()
            && near(self.waypoints[self.visited], self.criteria.waypoint_tolerance)
        {
            self.visited += 1;
        }
        if self.at_goal_tick.is_none()
            && self.visited == self.waypoints.len()
            && near(self.goal, self.criteria.goal_tolerance)
        {
            self.at_goal_tick = Some(tick);
        }
        if tick > self.calibration_ticks {
            if moved < STOPPED_SPEED * dt {
                self.still_ticks += 1;
                self.longest_still = self.longest_still.max(self.still_ticks);
            } else {
                self.still_ticks = 0;
            }
        }
    }

    /// The tick at which the run ends a success under `stop_at_goal = false`, if it has come.
    pub(crate) fn ends_run_at(&self) -> Option<u64> {
        if self.criteria.stop_at_goal { None } else { self.at_goal_tick }
    }

    /// Waypoints the true path has passed, in order.
    pub(crate) fn visited(&self) -> usize {
        self.visited
    }

    /// The longest stop so far, in ticks.
    pub(crate) fn longest_stop_ticks(&self) -> u64 {
        self.longest_still
    }

    /// Whether the robot truly reached the goal ([`Metrics::reached`]): every waypoint visited,
    /// then the true position within the goal tolerance at the end, `final_error` m from the
    /// goal, or (without `stop_at_goal`) at the tick that ended the run.
    pub(crate) fn reached(&self, final_error: f32) -> bool {
        let at_goal = final_error <= self.criteria.goal_tolerance
            || (!self.criteria.stop_at_goal && self.at_goal_tick.is_some());
        self.visited == self.waypoints.len() && at_goal
    }

    /// Whether the run passed: every waypoint visited and the goal met by the criteria's rule,
    /// given whether the navigator finished and how far from the goal the robot ended, m.
    pub(crate) fn passed(&self, navigator_finished: bool, final_error: f32) -> bool {
        let goal = if self.criteria.stop_at_goal {
            navigator_finished && final_error <= self.criteria.goal_tolerance
        } else {
            self.at_goal_tick.is_some()
        };
        self.visited == self.waypoints.len() && goal
    }
}

/// Why a run failed, the first reason that applies in this order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// The robot touched something.
    Contact,
    /// The navigator gave up.
    Blocked(BlockReason),
    /// The navigator stopped at what it took for the goal, but the true path missed waypoints
    /// (it passed this many of them).
    Waypoints {
        /// Waypoints the true path passed, in order.
        visited: usize,
        /// Waypoints in the route.
        total: usize,
    },
    /// The navigator stopped at what it took for the goal, this far from it, m.
    MissedGoal(f32),
    /// The duration ran out first.
    Timeout,
}

impl Failure {
    /// Why a run of a scenario with `waypoints` waypoints failed; `None` for a success.
    pub fn of(metrics: &Metrics, waypoints: usize) -> Option<Self> {
        let m = metrics;
        Some(if m.success {
            return None;
        } else if m.collisions > 0 {
            Failure::Contact
        } else if let Some(blockage) = m.blocked {
            Failure::Blocked(blockage.reason)
        } else if !m.believed_reached {
            Failure::Timeout
        } else if m.waypoints_visited < waypoints {
            Failure::Waypoints { visited: m.waypoints_visited, total: waypoints }
        } else {
            Failure::MissedGoal(m.final_error)
        })
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Contact => f.write_str("contact"),
            Failure::Blocked(reason) => write!(f, "blocked({})", reason.name()),
            Failure::Waypoints { visited, total } => {
                write!(f, "waypoints ({visited} of {total} passed)")
            }
            Failure::MissedGoal(error) => write!(f, "missed goal by {error:.2} m"),
            Failure::Timeout => f.write_str("timeout"),
        }
    }
}

fn distance(a: Point, b: Point) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn judge(stop_at_goal: bool) -> Judge {
        let criteria = Success { stop_at_goal, ..Success::default() };
        Judge::new(criteria, &[[1.0, 0.0], [2.0, 0.0]], [3.0, 0.0], 2)
    }

    #[test]
    fn waypoints_count_only_in_order() {
        let mut j = judge(true);
        j.observe(1, [2.0, 0.1], 0.1, 0.01);
        assert_eq!(j.visited(), 0, "the second before the first does not count");
        j.observe(2, [1.3, 0.3], 0.1, 0.01);
        assert_eq!(j.visited(), 1);
        j.observe(3, [2.0, 0.4], 0.1, 0.01);
        assert_eq!(j.visited(), 2);
        assert!(!j.passed(true, 0.3), "0.3 m from the goal is outside 0.25");
        assert!(j.passed(true, 0.2));
        assert!(!j.passed(false, 0.2), "the navigator must finish");
        assert!(j.reached(0.2) && !j.reached(0.3), "reached is the true position alone");
    }

    #[test]
    fn without_stopping_the_goal_is_met_once_the_waypoints_are() {
        let mut j = judge(false);
        j.observe(1, [3.0, 0.0], 0.1, 0.01);
        assert_eq!(j.ends_run_at(), None, "the waypoints come first");
        j.observe(2, [1.0, 0.0], 0.1, 0.01);
        j.observe(3, [2.0, 0.0], 0.1, 0.01);
        j.observe(4, [2.9, 0.1], 0.1, 0.01);
        assert_eq!(j.ends_run_at(), Some(4));
        assert!(j.passed(false, 5.0), "the end position does not matter");
        assert!(j.reached(5.0));
        assert_eq!(judge(true).ends_run_at(), None);
    }

    #[test]
    fn the_longest_stop_leaves_out_calibration() {
        let mut j = judge(true);
        let moves = [0.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.00005, 0.0, 0.01];
        for (i, moved) in moves.into_iter().enumerate() {
            j.observe(i as u64 + 1, [0.0, 0.0], moved, 0.01);
        }
        // Ticks 1-2 calibrate; 3-4 stand; 5 moves; 6-9 stand (0.005 m/s is under 0.01).
        assert_eq!(j.longest_stop_ticks(), 4);
    }
}
