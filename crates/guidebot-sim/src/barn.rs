//! The 300 static worlds of BARN (the Benchmark for Autonomous Robot Navigation) as scenarios
//! for the paper robot, and BARN's score of a run.
//!
//! The worlds' cylinders and reference path lengths are embedded from `data/barn` (MIT; its
//! README says where they come from). World `id` becomes the scenario `barn-{id:03}`: its
//! cylinders as circles, BARN's start (-2.25, 3) heading 1.57 rad and goal (-2.25, 13), no hall,
//! 100 s, a success once the true position is within 1 m of the goal with no collision.
//!
//! ```
//! use guidebot_sim::barn::Barn;
//!
//! let barn = Barn::embedded()?;
//! assert_eq!(barn.worlds().len(), 300);
//! let scenario = barn.worlds()[7].scenario()?;
//! assert_eq!(scenario.name, "barn-007");
//! assert!(!scenario.success.stop_at_goal);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt;
use std::fmt::Write;
use std::path::Path;

use serde::Deserialize;

use crate::generate::layout::{obstacle, point};
use crate::metrics::Metrics;
use crate::scenario::{Scenario, ScenarioError};
use crate::world::Obstacle;

/// The worlds' file, compiled in.
const EMBEDDED: &str = include_str!("../data/barn/barn_worlds.json");
/// BARN's start: x, y (m) and heading (rad, as BARN's code gives it).
pub const START: [f32; 3] = [-2.25, 3.0, 1.57];
/// BARN's goal, m.
pub const GOAL: [f32; 2] = [-2.25, 13.0];
/// BARN's time limit, s.
pub const TIME_LIMIT: f32 = 100.0;
/// BARN's success radius about the goal, m.
pub const SUCCESS_RADIUS: f32 = 1.0;
/// The speed BARN's optimal time assumes, m/s.
pub const BARN_SPEED: f64 = 2.0;
/// The paper robot's top speed, m/s: 9 rad/s at 0.05 m wheels.
pub const ROBOT_TOP_SPEED: f64 = 0.45;

/// BARN's worlds, read from its data file.
#[derive(Debug, Clone)]
pub struct Barn {
    worlds: Vec<BarnWorld>,
}

/// One BARN world.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct BarnWorld {
    /// BARN's id of the world, 0 to 299.
    pub id: u32,
    /// Cylinders as `[x, y, radius]`, m.
    pub cylinders: Vec<[f32; 3]>,
    /// Length of the A* path BARN gives for the world, m (its `astar_path_length_m`).
    #[serde(rename = "astar_path_length_m")]
    pub reference_length: f32,
}

#[derive(Deserialize)]
struct File {
    worlds: Vec<BarnWorld>,
}

/// A BARN data file that cannot be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BarnError {
    /// The file (`builtin:barn` for the embedded one).
    pub origin: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for BarnError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.origin, self.message)
    }
}

impl std::error::Error for BarnError {}

impl Barn {
    /// The 300 worlds embedded in guidebot.
    pub fn embedded() -> Result<Self, BarnError> {
        Self::from_json(EMBEDDED, "builtin:barn")
    }

    /// The worlds of another file of the same layout.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, BarnError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = crate::input::read_to_string(path).map_err(|e| BarnError {
            origin: origin.clone(),
            message: format!("cannot read the file: {e}"),
        })?;
        Self::from_json(&text, origin)
    }

    /// The worlds of a data file's text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: impl Into<String>) -> Result<Self, BarnError> {
        let origin = origin.into();
        let mut deserializer = serde_json::Deserializer::from_str(text);
        let file: File = serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
            BarnError { origin: origin.clone(), message: format!("{}: {}", e.path(), e.inner()) }
        })?;
        Ok(Self { worlds: file.worlds })
    }

    /// Every world, in the file's order.
    pub fn worlds(&self) -> &[BarnWorld] {
        &self.worlds
    }

    /// The world with BARN's id `id`, if the file has it.
    pub fn world(&self, id: u32) -> Option<&BarnWorld> {
        self.worlds.iter().find(|w| w.id == id)
    }
}

impl BarnWorld {
    /// `barn-{id:03}`.
    pub fn name(&self) -> String {
        format!("barn-{:03}", self.id)
    }

    /// The world as a scenario file.
    pub fn toml(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "# BARN world {} (Daffan/the-barn-challenge at bf5a226, MIT; see crates/guidebot-sim/data/barn).",
            self.id
        );
        let _ = writeln!(t, "name = \"{}\"", self.name());
        let _ = writeln!(
            t,
            "description = \"BARN world {}: {} cylinders of 0.15 m between the start and the goal 10 m ahead.\"",
            self.id,
            self.cylinders.len()
        );
        let _ = writeln!(t, "seed = {}", self.id);
        let _ = writeln!(t, "duration = {TIME_LIMIT:?}\n\nobstacles = [");
        for &[x, y, radius] in &self.cylinders {
            let _ = writeln!(t, "  {},", obstacle(&Obstacle::Circle { centre: [x, y], radius }));
        }
        let [x, y, heading] = START;
        let _ = write!(
            t,
            "]\n\n[start]\nx = {x:?}\ny = {y:?}\nheading = {heading:?}\n\n[route]\ngoal = {}\n\n",
            point(GOAL)
        );
        let _ = write!(
            t,
            "[success]\ngoal_tolerance = {SUCCESS_RADIUS:?}\nstop_at_goal = false\nreference_length = {:?}\n",
            self.reference_length
        );
        t
    }

    /// The world as a scenario (its origin is `builtin:{name}`).
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(&self.toml(), format!("builtin:{}", self.name()))
    }
}

/// BARN's scores of a run: `t_opt / clip(t, 2 t_opt, 8 t_opt)` for a success, 0 otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    /// With BARN's `t_opt`: the reference length at 2 m/s (at most 0.5).
    pub barn: f64,
    /// With `t_opt` the reference length at the paper robot's top speed, 0.45 m/s.
    pub robot: f64,
}

impl Scores {
    /// The scores of a run of a world with this reference length, m; `t` is the run's time
    /// (BARN counts from the first 0.1 m of motion, guidebot from the start: the half second
    /// of compass calibration and the first 0.1 m are counted too).
    pub fn of(metrics: &Metrics, reference_length: f32) -> Self {
        let length = f64::from(reference_length);
        Self {
            barn: score(metrics.success, metrics.time, length / BARN_SPEED),
            robot: score(metrics.success, metrics.time, length / ROBOT_TOP_SPEED),
        }
    }
}

/// BARN's score of a run that took `time` s against an optimal time `t_opt` s.
pub fn score(success: bool, time: f64, t_opt: f64) -> f64 {
    if success && t_opt > 0.0 { t_opt / time.clamp(2.0 * t_opt, 8.0 * t_opt) } else { 0.0 }
}

/// Parses a selection of world ids: `0-49`, `3,7,10-12`; each id at most `max`.
pub fn parse_ids(spec: &str, max: u32) -> Result<Vec<u32>, String> {
    let mut ids = Vec::new();
    for part in spec.split(',') {
        let part = part.trim();
        let id =
            |text: &str| {
                text.trim().parse::<u32>().ok().filter(|id| *id <= max).ok_or_else(|| {
                    format!("`{text}` in `{spec}` is not a BARN world id (0 to {max})")
                })
            };
        match part.split_once('-') {
            Some((from, to)) => {
                let (from, to) = (id(from)?, id(to)?);
                if from > to {
                    return Err(format!("`{part}` in `{spec}` runs backwards"));
                }
                ids.extend(from..=to);
            }
            None => ids.push(id(part)?),
        }
    }
    Ok(ids)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_worlds_are_all_there() {
        let barn = Barn::embedded().expect("embedded");
        let ids: Vec<u32> = barn.worlds().iter().map(|w| w.id).collect();
        assert_eq!(ids, (0..300).collect::<Vec<_>>());
        for w in barn.worlds() {
            assert!((181..=365).contains(&w.cylinders.len()), "{}", w.id);
            assert!((10.0..14.0).contains(&w.reference_length), "{}", w.id);
            assert!(w.cylinders.iter().all(|c| c[2] == 0.075));
        }
        assert_eq!(barn.world(0).map(|w| w.reference_length), Some(13.5923));
    }

    #[test]
    fn a_world_is_a_scenario_of_barns_task() {
        let barn = Barn::embedded().expect("embedded");
        let world = barn.world(42).expect("world 42");
        let s = world.scenario().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((s.name.as_str(), s.seed, s.duration), ("barn-042", 42, 100.0));
        assert_eq!((s.start.x, s.start.y, s.start.heading), (-2.25, 3.0, 1.57));
        assert_eq!(s.goal, GOAL);
        assert!(s.hall.is_none() && s.waypoints.is_empty() && s.people.is_empty());
        assert_eq!(s.obstacles.len(), world.cylinders.len());
        assert_eq!(s.obstacles[0], Obstacle::Circle { centre: [-4.425, 0.075], radius: 0.075 });
        assert_eq!(s.success.goal_tolerance, 1.0);
        assert!(!s.success.stop_at_goal);
        assert_eq!(s.success.reference_length, Some(world.reference_length));
        assert_eq!(s.config.sensors.sensors().len(), 16);
    }

    #[test]
    fn scores_clip_the_time_between_two_and_eight_optimal_times() {
        assert_eq!(score(true, 1.0, 5.0), 0.5, "faster than 2 t_opt");
        assert_eq!(score(true, 20.0, 5.0), 0.25);
        assert_eq!(score(true, 100.0, 5.0), 0.125, "slower than 8 t_opt");
        assert_eq!(score(false, 20.0, 5.0), 0.0);
    }

    #[test]
    fn selections_of_ids() {
        assert_eq!(parse_ids("0-3,7", 299), Ok(vec![0, 1, 2, 3, 7]));
        assert_eq!(parse_ids("299", 299), Ok(vec![299]));
        for bad in ["300", "5-2", "a", "", "1,,2", "-3"] {
            assert!(parse_ids(bad, 299).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_bad_file_is_named_with_the_place() {
        let e = Barn::from_json(r#"{"worlds": [{"id": 0, "cylinders": [[1, 2]]}]}"#, "mine.json")
            .expect_err("bad");
        assert!(e.to_string().starts_with("mine.json: worlds[0].cylinders[0]"), "{e}");
    }
}
