//! Worlds drawn at random from families of layouts (a U trap, rooms with doors, a long wall,
//! a steel corridor, clutter, a crowd, an office tour), each checked solvable for the robot's
//! footprint and written as a scenario file with its reference path length and time limit.
//!
//! World `seed` of a family is drawn from a ChaCha8 stream seeded with `seed` alone, so any
//! world can be made again on its own and the same arguments give the same bytes. A draw that
//! is not solvable (no path on an occupancy grid of the fixed obstacles, inflated by the
//! robot's half-width and a margin) is drawn again from the same stream. The workspace's
//! `docs/worlds.md` describes every family and the rules.
//!
//! ```
//! use guidebot_sim::generate::{Family, Params, generate};
//!
//! let world = generate(Family::UTrap, 7, &Params::default())?;
//! assert_eq!(world.name, "u-trap-7");
//! let scenario = world.scenario()?;
//! assert_eq!(scenario.success.reference_length, Some(world.reference_length));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod clutter;
mod crowd;
mod doorway;
mod draw;
mod grid;
pub(crate) mod layout;
mod long_wall;
mod office_tour;
mod steel_corridor;
mod u_trap;

use std::fmt;
use std::str::FromStr;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::Vector;

use crate::scenario::{Scenario, ScenarioError};
use crate::world::Point;
use draw::Draw;
use grid::Grid;
use layout::Layout;

/// Clearance the solvability grid adds to the radius the robot sweeps turning in place, m.
pub const MARGIN: f32 = 0.03;
/// Speed the time limit allows for, m/s: the paper robot's cruise speed.
pub const TIME_LIMIT_SPEED: f64 = 0.35;
/// Draws of one world before it counts as impossible to make.
const MAX_DRAWS: usize = 200;
/// Least gap between the start and any fixed obstacle, m, whatever the family.
const START_CLEARANCE: f32 = 0.55;
/// Least gap between the goal and any fixed obstacle, m.
const GOAL_CLEARANCE: f32 = 0.45;

/// A family of worlds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// A U of three walls opening towards the start, the goal behind its base.
    UTrap,
    /// Two or three rooms in a row, one door in each dividing wall.
    Doorway,
    /// A long straight wall between the start and the goal.
    LongWall,
    /// A corridor with a crooked drive and steel that bends the compass.
    SteelCorridor,
    /// A hall strewn with boxes, pillars and polygons.
    Clutter,
    /// A corridor with people walking along and across it.
    Crowd,
    /// A corridor of offices, toured through their doors.
    OfficeTour,
}

impl Family {
    /// Every family, in presentation order.
    pub const ALL: [Family; 7] = [
        Family::UTrap,
        Family::Doorway,
        Family::LongWall,
        Family::SteelCorridor,
        Family::Clutter,
        Family::Crowd,
        Family::OfficeTour,
    ];

    /// Its kebab-case name, as `guidebot generate` takes it.
    pub const fn name(self) -> &'static str {
        match self {
            Family::UTrap => "u-trap",
            Family::Doorway => "doorway",
            Family::LongWall => "long-wall",
            Family::SteelCorridor => "steel-corridor",
            Family::Clutter => "clutter",
            Family::Crowd => "crowd",
            Family::OfficeTour => "office-tour",
        }
    }

    /// One line on what its worlds hold.
    pub const fn description(self) -> &'static str {
        match self {
            Family::UTrap => {
                "a U of three walls opening towards the start, the goal behind its base"
            }
            Family::Doorway => {
                "2 or 3 rooms in a row, one door in each dividing wall, start and goal in the end rooms"
            }
            Family::LongWall => "a straight wall 6-20 m long between the start and the goal",
            Family::SteelCorridor => {
                "a closed corridor, a crooked drive and steel bending the compass; goal within 0.10 m"
            }
            Family::Clutter => {
                "a hall strewn with boxes, pillars and polygons (--density of the floor)"
            }
            Family::Crowd => {
                "a corridor with 3-10 people walking along and across it, benches and bins"
            }
            Family::OfficeTour => "a corridor of 4-10 offices, toured through their doors and back",
        }
    }

    fn draw(self, draw: &mut Draw, params: &Params) -> Option<Layout> {
        match self {
            Family::UTrap => u_trap::draw(draw),
            Family::Doorway => doorway::draw(draw),
            Family::LongWall => long_wall::draw(draw),
            Family::SteelCorridor => steel_corridor::draw(draw),
            Family::Clutter => clutter::draw(draw, params.density),
            Family::Crowd => crowd::draw(draw),
            Family::OfficeTour => office_tour::draw(draw),
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not a family's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownFamily(pub String);

impl fmt::Display for UnknownFamily {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
        write!(f, "no world family `{}`; the families are: {}", self.0, names.join(", "))
    }
}

impl std::error::Error for UnknownFamily {}

impl FromStr for Family {
    type Err = UnknownFamily;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Family::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| UnknownFamily(s.to_owned()))
    }
}

/// What the families take besides the seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Share of the floor `clutter` covers with obstacles, 0 to 0.3.
    pub density: f32,
}

impl Default for Params {
    fn default() -> Self {
        Self { density: 0.08 }
    }
}

/// A generated world.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedWorld {
    /// `{family}-{seed}`.
    pub name: String,
    /// The scenario file.
    pub toml: String,
    /// Length of the shortest feasible path through the route, m.
    pub reference_length: f32,
}

impl GeneratedWorld {
    /// The world as a scenario (its origin is `generated:{name}`).
    pub fn scenario(&self) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(&self.toml, format!("generated:{}", self.name))
    }

    /// Its time limit, s (see [`time_limit`]).
    pub fn time_limit(&self) -> f32 {
        time_limit(self.reference_length)
    }
}

/// Why a world could not be generated.
#[derive(Debug, Clone, PartialEq)]
pub enum GenerateError {
    /// `Params::density` is outside 0 to 0.3.
    Density(f32),
    /// The seed does not fit a scenario file's `seed` (a TOML integer).
    Seed(u64),
    /// No draw of the world was solvable.
    Unsolvable {
        /// The world's name.
        name: String,
        /// Draws tried.
        draws: usize,
    },
}

impl fmt::Display for GenerateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GenerateError::Density(d) => {
                write!(f, "density: must be between 0 and 0.3 (a share of the floor), not {d}")
            }
            GenerateError::Seed(seed) => {
                write!(f, "seed: must be at most {} (a TOML integer), not {seed}", i64::MAX)
            }
            GenerateError::Unsolvable { name, draws } => write!(
                f,
                "{name}: none of {draws} draws was solvable for the robot; try another seed"
            ),
        }
    }
}

impl std::error::Error for GenerateError {}

/// A world's time limit, s: 30 s plus three times its reference length at the cruise speed.
/// Rounded up to a tenth of a second.
pub fn time_limit(reference_length: f32) -> f32 {
    let seconds = 30.0 + 3.0 * f64::from(reference_length) / TIME_LIMIT_SPEED;
    // Less a hair, so a limit that is a whole tenth but for rounding stays one.
    ((seconds * 10.0 - 1e-6).ceil() / 10.0) as f32
}

/// World `seed` of a family.
pub fn generate(
    family: Family,
    seed: u64,
    params: &Params,
) -> Result<GeneratedWorld, GenerateError> {
    if !(params.density.is_finite() && (0.0..=0.3).contains(&params.density)) {
        return Err(GenerateError::Density(params.density));
    }
    if seed > i64::MAX as u64 {
        return Err(GenerateError::Seed(seed));
    }
    let name = format!("{family}-{seed}");
    let header = header(family, seed, params);
    let mut draw = Draw(ChaCha8Rng::seed_from_u64(seed));
    for _ in 0..MAX_DRAWS {
        let Some(layout) = family.draw(&mut draw, params) else { continue };
        let layout = layout.turned(draw.angle());
        let draft = layout.to_toml(&header, &name, seed, None);
        let Ok(scenario) = Scenario::from_toml(&draft, name.as_str()) else { continue };
        if !clear_ends(&scenario) {
            continue;
        }
        let Some(length) = reference_length(&scenario) else { continue };
        // The length as the file gives it, to the millimetre.
        let length = (length * 1000.0).round() / 1000.0;
        let toml = layout.to_toml(&header, &name, seed, Some((length, time_limit(length))));
        return Ok(GeneratedWorld { name, toml, reference_length: length });
    }
    Err(GenerateError::Unsolvable { name, draws: MAX_DRAWS })
}

/// Length of the shortest path from a scenario's start through its waypoints to its goal
/// that keeps the radius the robot sweeps turning in place plus [`MARGIN`] from every fixed
/// obstacle (so the robot can turn anywhere along it), on a 0.05 m grid, m; `None` if there
/// is none (people are not obstacles here).
pub fn reference_length(scenario: &Scenario) -> Option<f32> {
    let obstacles: Vec<_> = scenario.all_obstacles().into_iter().map(|(_, o)| o).collect();
    let start = [scenario.start.x, scenario.start.y];
    let route: Vec<Point> = std::iter::once(start)
        .chain(scenario.waypoints.iter().copied())
        .chain([scenario.goal])
        .collect();
    Grid::new(&obstacles, &route, scenario.body.swept_radius() + MARGIN).route_length(&route)
}

/// Whether the start and the goal keep their clearances from every fixed obstacle.
fn clear_ends(s: &Scenario) -> bool {
    let ends = [([s.start.x, s.start.y], START_CLEARANCE), (s.goal, GOAL_CLEARANCE)];
    s.all_obstacles().iter().filter_map(|(_, o)| o.shape()).all(|(pose, shape)| {
        ends.iter().all(|(p, clearance)| {
            shape.distance_to_point(&pose, Vector::new(p[0], p[1]), true) >= *clearance
        })
    })
}

/// The comment at the top of a world's file: what made it and how to make it again.
fn header(family: Family, seed: u64, params: &Params) -> String {
    let density = if family == Family::Clutter && *params != Params::default() {
        format!(" --density {}", params.density)
    } else {
        String::new()
    };
    format!(
        "A guidebot world of the `{family}` family, seed {seed} (see docs/worlds.md).\n\
         Made again alone by: guidebot generate {family} --count 1 --seed {seed}{density} --out DIR"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_parse_by_name_and_list_themselves_when_unknown() {
        for family in Family::ALL {
            assert_eq!(family.name().parse::<Family>(), Ok(family));
        }
        let e = "u_trap".parse::<Family>().expect_err("unknown").to_string();
        assert!(e.contains("`u_trap`") && e.contains("u-trap, doorway, long-wall"), "{e}");
    }

    #[test]
    fn the_time_limit_allows_three_times_the_reference_at_cruise_speed() {
        assert_eq!(time_limit(0.0), 30.0);
        assert_eq!(time_limit(3.5), 60.0);
        assert_eq!(time_limit(7.0), 90.0);
    }

    #[test]
    fn a_seed_a_file_cannot_hold_is_refused() {
        let e = generate(Family::UTrap, u64::MAX, &Params::default()).expect_err("refused");
        assert!(e.to_string().starts_with("seed: must be at most 9223372036854775807"), "{e}");
    }

    #[test]
    fn a_density_out_of_range_is_refused() {
        for density in [-0.1, 0.31, f32::NAN] {
            let e = generate(Family::Clutter, 0, &Params { density }).expect_err("refused");
            assert!(e.to_string().starts_with("density: must be between 0 and 0.3"), "{e}");
        }
    }
}
