//! Venue files: the place a guide robot works in, its home, its destinations and the world it is
//! simulated in, read from TOML with errors that name the file, line, field and problem (the
//! scenario loader's [`ScenarioError`], so they read the same).
//!
//! The format is documented in the crate's `venues/README.md`. A venue's world keys (`world`,
//! `obstacles`, `people`, `robot`, `config`, `faults`, `seed`, ...) are a scenario's: each
//! destination is checked as a scenario from home to it, so a destination inside an obstacle,
//! or a home in collision, is reported at the venue's own line.

mod builtin;
mod file;

use std::path::Path;
use std::sync::Arc;

use guidebot_core::{Pose2, Vec2};
use guidebot_sim::{Problem, Scenario, ScenarioError};

pub use guidebot_sim::world::Point;

/// Whether two route points are the same place (they come from the same file's numbers).
pub(crate) fn same_point(a: Point, b: Point) -> bool {
    (a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4
}

/// The most destinations a venue may have.
pub const MAX_DESTINATIONS: usize = 64;
/// The most waypoints on a destination's route from home (a trip from one destination to another
/// goes back along one route and out along the other, and a route holds at most 64 points).
pub const MAX_ROUTE_WAYPOINTS: usize = 30;
/// The largest image file a destination may show, bytes.
pub const MAX_IMAGE_BYTES: u64 = 4 << 20;

/// A destination's picture, as the page is sent it.
#[derive(Debug, Clone)]
pub struct Image {
    /// Its media type, from the file's extension (`image/png`, `image/svg+xml`, ...).
    pub content_type: &'static str,
    /// The file's bytes.
    pub bytes: Arc<[u8]>,
}

/// Somewhere a visitor can ask to be taken.
#[derive(Debug, Clone)]
pub struct Destination {
    /// Short id, as the API names it: lower-case letters, digits, `-` and `_`.
    pub id: String,
    /// The name shown on its button.
    pub name: String,
    /// What is there, shown on arrival.
    pub description: String,
    /// A picture shown on arrival, if any.
    pub image: Option<Image>,
    /// Where the robot stops, m.
    pub position: Point,
    /// The route to it from home, in order (doorways, corners), m.
    pub waypoints: Vec<Point>,
}

/// The robot's base.
#[derive(Debug, Clone)]
pub struct Home {
    /// What the page calls it ("the entrance").
    pub name: String,
    /// Where the robot waits, and which way it faces.
    pub pose: Pose2,
}

/// A venue, read and checked.
#[derive(Debug, Clone)]
pub struct Venue {
    /// The venue's name, shown at the top of the page.
    pub name: String,
    /// A line about the venue.
    pub description: String,
    /// The robot's base.
    pub home: Home,
    /// The destinations, in the file's order (the page's order).
    pub destinations: Vec<Destination>,
    /// How near the destination the robot's true position must be for a trip to count as
    /// arrived, m.
    pub arrival_tolerance: f32,
    /// The world to simulate: the venue's world keys, the robot starting at home.
    pub world: Scenario,
    origin: String,
}

impl Venue {
    /// Reads a venue from TOML text; `origin` names it in errors, and images are read from
    /// `image_dir` (a venue read from text with no folder has `None`, and may show no image).
    pub fn from_toml(
        text: &str,
        origin: impl Into<String>,
        image_dir: Option<&Path>,
    ) -> Result<Self, ScenarioError> {
        let origin = origin.into();
        let read = |name: &str| match image_dir {
            Some(dir) => file::read_image(&dir.join(name)),
            None => Err("a venue read from text has no folder to find images in".to_owned()),
        };
        file::parse(text, origin, &read)
    }

    /// Reads a venue file; its images are found beside it.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = guidebot_sim::scenario::read_input(path, "venue", Self::names())?;
        let dir = path.parent().map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
        let read = |name: &str| file::read_image(&dir.join(name));
        file::parse(&text, origin, &read)
    }

    /// A built-in venue by name (see [`Venue::names`]).
    pub fn builtin(name: &str) -> Result<Self, ScenarioError> {
        let venue = builtin::find(name).ok_or_else(|| {
            let names = Self::names().collect::<Vec<_>>().join(", ");
            let problem =
                Problem::new("", format!("no built-in venue `{name}`; the built-ins are: {names}"));
            ScenarioError::single(name.to_owned(), problem)
        })?;
        let read = |file: &str| builtin::image(venue, file);
        file::parse(venue.text, format!("builtin:{name}"), &read)
    }

    /// A file if one exists there (or the argument ends in `.toml` or holds a `/`), else a
    /// built-in name.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        let file_like = name_or_path.ends_with(".toml")
            || name_or_path.contains('/')
            || name_or_path.contains(std::path::MAIN_SEPARATOR);
        if Path::new(name_or_path).exists() || file_like {
            Self::from_file(name_or_path)
        } else {
            Self::builtin(name_or_path)
        }
    }

    /// Names of the built-in venues; the first is `guidebot serve`'s default.
    pub fn names() -> impl Iterator<Item = &'static str> {
        builtin::BUILTINS.iter().map(|v| v.name)
    }

    /// Where the venue came from: a file path or `builtin:<name>`.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The destination with this id.
    pub fn destination(&self, id: &str) -> Option<(usize, &Destination)> {
        self.destinations.iter().enumerate().find(|(_, d)| d.id == id)
    }

    /// The home position, m.
    pub fn home_position(&self) -> Point {
        [self.home.pose.x, self.home.pose.y]
    }
}

/// A point as the core's vector.
pub(crate) fn vec2(p: Point) -> Vec2 {
    Vec2::new(p[0], p[1])
}

#[cfg(test)]
mod tests;
