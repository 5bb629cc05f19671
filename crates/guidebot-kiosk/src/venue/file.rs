//! Reading a venue file: its own keys typed here, its world keys handed to the scenario loader
//! once per destination, every problem located in the venue's text.

use std::path::Path;
use std::sync::Arc;

use guidebot_core::Pose2;
use guidebot_sim::scenario::{self, line_column, locate_nearest};
use guidebot_sim::{Problem, Scenario, ScenarioError};
use serde::Deserialize;
use toml::{Table, Value};

use super::{
    Destination, Home, Image, MAX_DESTINATIONS, MAX_IMAGE_BYTES, MAX_ROUTE_WAYPOINTS, Point, Venue,
};

/// The keys a venue file has of its own.
const VENUE_KEYS: &[&str] = &["name", "description", "home", "destinations", "arrival_tolerance"];
/// The scenario keys a venue file may have: its world and its robot.
const WORLD_KEYS: &[&str] = &[
    "world",
    "obstacles",
    "people",
    "robot",
    "config",
    "faults",
    "lidar",
    "seed",
    "control_period",
    "physics_substeps",
];
/// How long one simulated world lasts before it is made again at the robot's pose, s (the
/// scenario loader's longest duration).
pub(crate) const WORLD_DURATION: f32 = scenario::limits::MAX_DURATION;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VenueFile {
    name: String,
    #[serde(default)]
    description: String,
    home: HomeFile,
    destinations: Vec<DestinationFile>,
    #[serde(default = "default_tolerance")]
    arrival_tolerance: f32,
}

fn default_tolerance() -> f32 {
    0.5
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HomeFile {
    #[serde(default = "default_home_name")]
    name: String,
    x: f32,
    y: f32,
    #[serde(default)]
    heading: f32,
}

fn default_home_name() -> String {
    "Home".to_owned()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DestinationFile {
    id: String,
    name: String,
    #[serde(default)]
    description: String,
    image: Option<String>,
    position: Point,
    #[serde(default)]
    waypoints: Vec<Point>,
}

/// Reads a destination's image file, refusing one that is too big or of an unknown kind.
pub(super) fn read_image(path: &Path) -> Result<Image, String> {
    let content_type = content_type(&path.to_string_lossy())?;
    let bytes = guidebot_sim::input::read_limited(path, MAX_IMAGE_BYTES)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Ok(Image { content_type, bytes: Arc::from(bytes) })
}

/// The media type of an image file, by its extension.
pub(super) fn content_type(name: &str) -> Result<&'static str, String> {
    let extension = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
    Ok(match extension.as_deref() {
        Some("png") => "image/png",
        Some("jpg" | "jpeg") => "image/jpeg",
        Some("gif") => "image/gif",
        Some("webp") => "image/webp",
        Some("svg") => "image/svg+xml",
        _ => return Err("must be a .png, .jpg, .jpeg, .gif, .webp or .svg file".to_owned()),
    })
}

/// Reads a venue; `read_image` fetches an image named in the file.
pub(super) fn parse(
    text: &str,
    origin: String,
    read_image: &dyn Fn(&str) -> Result<Image, String>,
) -> Result<Venue, ScenarioError> {
    let fail = |problems: Vec<Problem>| Err(located(text, &origin, problems));
    let mut doc: Table = match toml::from_str(text) {
        Ok(doc) => doc,
        Err(e) => {
            let mut p = Problem::new("", format!("invalid TOML: {}", e.message()));
            p.location = e.span().map(|s| line_column(text, s.start));
            return Err(ScenarioError::single(origin, p));
        }
    };
    let (world, mut problems) = take_world(&mut doc);
    if !problems.is_empty() {
        return fail(problems);
    }
    let file: VenueFile = match scenario::typed(Value::Table(doc), "") {
        Ok(file) => file,
        Err(p) => return fail(vec![p]),
    };
    check_own(&file, &mut problems);
    let destinations = read_destinations(&file, read_image, &mut problems);
    if !problems.is_empty() {
        return fail(problems);
    }
    let home = Pose2::new(file.home.x, file.home.y, file.home.heading);
    let world = first_world(&world, &file.name, home, &destinations, &origin, &mut problems);
    let Some(world) = world.filter(|_| problems.is_empty()) else {
        return fail(problems);
    };
    Ok(Venue {
        name: file.name,
        description: file.description,
        home: Home { name: file.home.name, pose: home },
        destinations,
        arrival_tolerance: file.arrival_tolerance,
        world,
        origin,
    })
}

/// Takes the world's keys out of the venue document, as a table of their own; the problems are
/// keys neither a venue nor a world has, and too many destinations.
fn take_world(doc: &mut Table) -> (Table, Vec<Problem>) {
    let mut world = Table::new();
    let mut problems = Vec::new();
    for key in doc.keys().cloned().collect::<Vec<_>>() {
        if WORLD_KEYS.contains(&key.as_str()) {
            if let Some(value) = doc.remove(&key) {
                world.insert(key, value);
            }
        } else if !VENUE_KEYS.contains(&key.as_str()) {
            let known = [VENUE_KEYS, WORLD_KEYS].concat().join(", ");
            problems.push(Problem::new(
                key.as_str(),
                format!("not a venue field; a venue has: {known} (venues/README.md)"),
            ));
        }
    }
    if let Some(n) = doc.get("destinations").and_then(Value::as_array).map(Vec::len)
        && n > MAX_DESTINATIONS
    {
        problems.push(Problem::new(
            "destinations",
            format!("{n} destinations; a venue has at most {MAX_DESTINATIONS}"),
        ));
    }
    (world, problems)
}

/// The venue's destinations with their images read; an image that cannot be read is a problem.
fn read_destinations(
    file: &VenueFile,
    read_image: &dyn Fn(&str) -> Result<Image, String>,
    problems: &mut Vec<Problem>,
) -> Vec<Destination> {
    let mut destinations = Vec::with_capacity(file.destinations.len());
    for (i, d) in file.destinations.iter().enumerate() {
        let image = match &d.image {
            None => None,
            Some(name) => match read_image(name) {
                Ok(image) => Some(image),
                Err(message) => {
                    problems.push(Problem::new(format!("destinations[{i}].image"), message));
                    None
                }
            },
        };
        destinations.push(Destination {
            id: d.id.clone(),
            name: d.name.clone(),
            description: d.description.clone(),
            image,
            position: d.position,
            waypoints: d.waypoints.clone(),
        });
    }
    destinations
}

/// The world as a scenario for the first destination, every destination's scenario checked:
/// each problem is reported once, under the venue's field for it.
fn first_world(
    world: &Table,
    name: &str,
    home: Pose2,
    destinations: &[Destination],
    origin: &str,
    problems: &mut Vec<Problem>,
) -> Option<Scenario> {
    let mut first = None;
    for (i, d) in destinations.iter().enumerate() {
        match world_scenario(world, name, home, d, origin) {
            Ok(scenario) => {
                first.get_or_insert(scenario);
            }
            Err(e) => {
                for mut p in e.problems {
                    p.field = venue_field(&p.field, i);
                    p.location = None;
                    if !problems.iter().any(|q| q.field == p.field && q.message == p.message) {
                        problems.push(p);
                    }
                }
            }
        }
    }
    first
}

/// The checks on the venue's own keys.
fn check_own(file: &VenueFile, problems: &mut Vec<Problem>) {
    let mut problem = |field: String, message: String| problems.push(Problem::new(field, message));
    if file.name.trim().is_empty() {
        problem("name".into(), "must not be empty".into());
    }
    if file.home.name.trim().is_empty() {
        problem("home.name".into(), "must not be empty".into());
    }
    let tolerance = file.arrival_tolerance;
    if !(tolerance > 0.0 && tolerance <= 2.0) {
        problem(
            "arrival_tolerance".into(),
            format!("must be more than 0 and at most 2 m, not {tolerance}"),
        );
    }
    if file.destinations.is_empty() {
        problem("destinations".into(), "a venue needs at least one destination".into());
    }
    for (i, d) in file.destinations.iter().enumerate() {
        let field = |name: &str| format!("destinations[{i}].{name}");
        let id_ok = !d.id.is_empty()
            && d.id.len() <= 40
            && d.id.starts_with(|c: char| c.is_ascii_lowercase() || c.is_ascii_digit())
            && d.id
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
        if !id_ok {
            problem(
                field("id"),
                format!(
                    "`{}` is not an id: 1 to 40 lower-case letters, digits, `-` and `_`, starting with a letter or digit",
                    scenario::printable(&d.id)
                ),
            );
        } else if d.id == "home" {
            problem(field("id"), "`home` is the robot's base, not a destination's id".into());
        } else if let Some(j) = file.destinations[..i].iter().position(|e| e.id == d.id) {
            problem(field("id"), format!("`{}` is also destinations[{j}]'s id", d.id));
        }
        if d.name.trim().is_empty() || d.name.chars().count() > 80 {
            problem(field("name"), "must be 1 to 80 characters".into());
        }
        if d.description.chars().count() > 2000 {
            problem(field("description"), "must be at most 2000 characters".into());
        }
        if d.waypoints.len() > MAX_ROUTE_WAYPOINTS {
            problem(
                field("waypoints"),
                format!(
                    "{} waypoints; a route from home has at most {MAX_ROUTE_WAYPOINTS}",
                    d.waypoints.len()
                ),
            );
        }
    }
}

/// The scenario of a trip from home to a destination, for the scenario loader's checks.
fn world_scenario(
    world: &Table,
    name: &str,
    home: Pose2,
    d: &Destination,
    origin: &str,
) -> Result<Scenario, ScenarioError> {
    let mut doc = world.clone();
    let number = |x: f32| Value::Float(f64::from(x));
    let point = |p: &Point| Value::Array(vec![number(p[0]), number(p[1])]);
    let mut start = Table::new();
    start.insert("x".into(), number(home.x));
    start.insert("y".into(), number(home.y));
    start.insert("heading".into(), number(home.heading));
    let mut route = Table::new();
    route.insert("waypoints".into(), Value::Array(d.waypoints.iter().map(point).collect()));
    route.insert("goal".into(), point(&d.position));
    doc.insert("name".into(), Value::String(name.to_owned()));
    doc.insert("duration".into(), number(WORLD_DURATION));
    doc.insert("start".into(), Value::Table(start));
    doc.insert("route".into(), Value::Table(route));
    let text = toml::to_string(&doc).map_err(|e| {
        ScenarioError::single(origin.to_owned(), Problem::new("", format!("internal: {e}")))
    })?;
    Scenario::from_toml(&text, origin.to_owned())
}

/// A scenario field of destination `i`'s trip as the venue file names it.
fn venue_field(field: &str, i: usize) -> String {
    if let Some(rest) = field.strip_prefix("start") {
        format!("home{rest}")
    } else if let Some(rest) = field.strip_prefix("route.goal") {
        format!("destinations[{i}].position{rest}")
    } else if let Some(rest) = field.strip_prefix("route.waypoints") {
        format!("destinations[{i}].waypoints{rest}")
    } else if field.starts_with("route") {
        format!("destinations[{i}]")
    } else {
        field.to_owned()
    }
}

/// Every problem located in the venue's text, in file order.
fn located(text: &str, origin: &str, mut problems: Vec<Problem>) -> ScenarioError {
    for p in &mut problems {
        if p.location.is_none() && !p.field.is_empty() {
            p.location = locate_nearest(text, &p.field);
        }
    }
    problems.sort_by_key(|p| p.location.map_or(usize::MAX, |l| l.0));
    ScenarioError { origin: origin.to_owned(), problems }
}
