//! The paper's figures of a run: x, y and heading against time, and the path driven over the
//! world, coloured by the behavior that drove it.
//!
//! A [`Figure`] is built either while a run is reported (`guidebot run --plot`, through
//! [`FigureRecorder`]) or from a run's MCAP log (`guidebot plot`, [`read_log`]); both read the
//! world from the same `/scene` entities the log holds, so the two figures of a run are the
//! same.

pub mod decimate;
mod read_log;
mod render;

use std::fmt;
use std::io::Write;
use std::path::PathBuf;
use std::str::FromStr;

use foxglove::messages::SceneEntity;
use guidebot_core::Behavior;
use guidebot_sim::{Metrics, Scenario};

use self::decimate::{Decimated, MAX_POINTS};
pub use self::read_log::{figure_of_log, read_log};
pub use self::render::{encode_png, register_embedded_font as register_font, render};
use crate::atomic_file::AtomicFile;
use crate::error::CliError;
use crate::mcap_log::{heading_of, world_entities};
use crate::run::{RunListener, Tick};

/// An image file format plots can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Scalable vector graphics (text as SVG text).
    Svg,
    /// A PNG bitmap (text drawn with an embedded font).
    Png,
}

/// Where a figure goes and in which format, from the file's extension.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigurePath {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: ImageFormat,
}

impl FromStr for FigurePath {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let path = PathBuf::from(s);
        let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        let format = match extension.as_deref() {
            Some("svg") => ImageFormat::Svg,
            Some("png") => ImageFormat::Png,
            _ => return Err(format!("`{s}` must end in .svg or .png")),
        };
        Ok(Self { path, format })
    }
}

impl fmt::Display for FigurePath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())
    }
}

/// A point of the world, m.
pub type Point = [f64; 2];

/// A route point: a waypoint or the goal.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutePoint {
    /// `waypoint 1`, ..., `goal`.
    pub label: String,
    /// Where it is.
    pub at: Point,
    /// The radius it counts as reached within, m.
    pub radius: f64,
}

/// What the path is drawn over.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct World {
    /// Walls (the hall's and wall obstacles) as outlines.
    pub walls: Vec<Vec<Point>>,
    /// Other obstacles as outlines (circles as polygons).
    pub obstacles: Vec<Vec<Point>>,
    /// Waypoints, then the goal.
    pub route: Vec<RoutePoint>,
}

impl World {
    /// The world of a scene: obstacles from cubes, cylinders and outlines, route points from
    /// `route` entities; the robot and people are left out.
    pub fn from_entities(entities: &[SceneEntity]) -> Self {
        let mut world = World::default();
        for e in entities {
            let kind = e.metadata.iter().find(|kv| kv.key == "kind").map(|kv| kv.value.as_str());
            match kind {
                None | Some("robot" | "person") => {}
                Some("route") => {
                    let at = e.spheres.first().and_then(|s| s.pose).and_then(|p| p.position);
                    let radius =
                        e.cylinders.first().and_then(|c| c.size).map_or(0.0, |s| s.x / 2.0);
                    let label = e.texts.first().map_or_else(|| e.id.clone(), |t| t.text.clone());
                    if let Some(at) = at {
                        world.route.push(RoutePoint { label, at: [at.x, at.y], radius });
                    }
                }
                Some(kind) => {
                    let outlines = outlines(e);
                    if kind == "wall" { &mut world.walls } else { &mut world.obstacles }
                        .extend(outlines);
                }
            }
        }
        world
    }
}

/// The outlines of an entity's cubes, cylinders and line loops, seen from above.
fn outlines(e: &SceneEntity) -> Vec<Vec<Point>> {
    let mut all = Vec::new();
    for cube in &e.cubes {
        if let (Some(pose), Some(size)) = (cube.pose, cube.size) {
            let (at, heading) = planar(&pose);
            let (c, s) = (heading.cos(), heading.sin());
            let (hx, hy) = (size.x / 2.0, size.y / 2.0);
            all.push(
                [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                    .map(|(x, y)| [at[0] + c * x - s * y, at[1] + s * x + c * y])
                    .to_vec(),
            );
        }
    }
    for cylinder in &e.cylinders {
        if let (Some(pose), Some(size)) = (cylinder.pose, cylinder.size) {
            all.push(circle(planar(&pose).0, size.x / 2.0));
        }
    }
    for line in &e.lines {
        all.push(line.points.iter().map(|p| [p.x, p.y]).collect());
    }
    all
}

/// A circle as a polygon of 48 sides.
fn circle(centre: Point, radius: f64) -> Vec<Point> {
    (0..48)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 48.0;
            [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
        })
        .collect()
}

fn planar(pose: &foxglove::messages::Pose) -> (Point, f64) {
    let at = pose.position.map_or([0.0, 0.0], |p| [p.x, p.y]);
    (at, pose.orientation.as_ref().map_or(0.0, heading_of))
}

/// A pose in the plane: x, y (m) and heading (rad).
pub type Planar = [f64; 3];

/// One tick of the run as the figure needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Simulation time, s.
    pub time: f64,
    /// Where the robot really was.
    pub true_pose: Planar,
    /// Where the navigator believed it was.
    pub estimated_pose: Planar,
    /// The behavior driving it.
    pub behavior: Behavior,
}

/// Everything a figure shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The scenario's name and seed.
    pub title: String,
    /// What the path is drawn over.
    pub world: World,
    /// The ticks: every one, or of a long run every k-th and the last (at most
    /// [`MAX_POINTS`] + 1).
    pub samples: Vec<Sample>,
    /// Each person's positions at the same ticks.
    pub people: Vec<Vec<Point>>,
}

impl Figure {
    /// The headline: whether the navigator believed it reached the goal (read from its
    /// behaviors), and how far from the goal the robot truly ended.
    pub fn outcome(&self) -> String {
        let last = self.samples.last();
        let end = last.map_or(0.0, |s| s.time);
        let belief = match self.samples.iter().find(|s| s.behavior == Behavior::AtGoal) {
            Some(s) => format!("navigator at the goal after {:.1} s", s.time),
            None => format!("navigator did not reach the goal ({end:.1} s)"),
        };
        match (last, self.world.route.last()) {
            (Some(s), Some(goal)) => {
                let error = (s.true_pose[0] - goal.at[0]).hypot(s.true_pose[1] - goal.at[1]);
                format!("{belief}, truly {error:.2} m from it")
            }
            _ => belief,
        }
    }
}

/// A figure's ticks as they come, thinned to a bounded number.
#[derive(Debug, Clone)]
pub struct Series {
    samples: Decimated<Sample>,
    people: Vec<Decimated<Point>>,
}

impl Series {
    /// No ticks yet, of `people` people.
    pub fn new(people: usize) -> Self {
        Self {
            samples: Decimated::new(MAX_POINTS),
            people: vec![Decimated::new(MAX_POINTS); people],
        }
    }

    /// The next tick, with the people's positions at it (a person first seen now is taken
    /// as having stood there from the start, so the series stay in step).
    pub fn push(&mut self, sample: Sample, people: impl IntoIterator<Item = Point>) {
        for (i, p) in people.into_iter().enumerate() {
            if i == self.people.len() {
                let mut path = Decimated::new(MAX_POINTS);
                (0..self.samples.pushed()).for_each(|_| path.push(p));
                self.people.push(path);
            }
            self.people[i].push(p);
        }
        self.samples.push(sample);
    }

    /// Whether no tick was pushed.
    pub fn is_empty(&self) -> bool {
        self.samples.pushed() == 0
    }

    /// The samples and the people's paths kept.
    pub fn into_parts(self) -> (Vec<Sample>, Vec<Vec<Point>>) {
        (self.samples.into_vec(), self.people.into_iter().map(Decimated::into_vec).collect())
    }
}

/// Builds the figure of a run from its ticks and draws it when the run finishes.
pub struct FigureRecorder {
    out: FigurePath,
    file: Option<AtomicFile>,
    figure: Figure,
    series: Series,
}

impl FigureRecorder {
    /// A recorder for a run of `scenario`, drawing to `out` (created now, so a path that cannot
    /// be written fails before the run).
    pub fn new(scenario: &Scenario, out: FigurePath) -> Result<Self, CliError> {
        let file = AtomicFile::create(&out.path).map_err(|e| CliError::output(&out.path, e))?;
        let entities = world_entities(scenario);
        let figure = Figure {
            title: format!("{}, seed {}", scenario.name, scenario.seed),
            world: World::from_entities(&entities),
            samples: Vec::new(),
            people: Vec::new(),
        };
        let series = Series::new(scenario.people.len());
        Ok(Self { out, file: Some(file), figure, series })
    }
}

/// Draws a figure into a file created for it.
pub fn write_figure(
    figure: &Figure,
    out: &FigurePath,
    mut file: AtomicFile,
) -> Result<(), CliError> {
    let bytes = render(figure, out.format).map_err(|e| CliError::output(&out.path, e))?;
    file.write_all(&bytes).and_then(|()| file.commit()).map_err(|e| CliError::output(&out.path, e))
}

fn planar_of(p: guidebot_core::Pose2) -> Planar {
    [f64::from(p.x), f64::from(p.y), f64::from(p.heading)]
}

impl RunListener for FigureRecorder {
    fn wants_ticks(&self) -> bool {
        true
    }

    fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
        let sample = Sample {
            time: tick.nanos as f64 / 1e9,
            true_pose: planar_of(tick.true_pose),
            estimated_pose: planar_of(tick.estimated_pose),
            behavior: tick.behavior,
        };
        self.series.push(sample, tick.people.iter().map(|p| p.map(f64::from)));
        Ok(())
    }

    fn finished(&mut self, _metrics: &Metrics) -> Result<(), CliError> {
        let series = std::mem::replace(&mut self.series, Series::new(0));
        (self.figure.samples, self.figure.people) = series.into_parts();
        match self.file.take() {
            Some(file) => write_figure(&self.figure, &self.out, file),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_come_from_extensions() {
        let svg: FigurePath = "out/run.SVG".parse().expect("svg");
        assert_eq!(svg.format, ImageFormat::Svg);
        assert_eq!("run.png".parse::<FigurePath>().map(|f| f.format), Ok(ImageFormat::Png));
        assert!("run.pdf".parse::<FigurePath>().is_err());
        assert!("run".parse::<FigurePath>().is_err());
    }

    #[test]
    fn the_world_comes_back_from_the_scene() {
        let scenario = Scenario::builtin("table2-test5").expect("builtin");
        let entities = world_entities(&scenario);
        let world = World::from_entities(&entities);
        // Four hall walls and the wall alongside the path; the box.
        assert_eq!((world.walls.len(), world.obstacles.len()), (5, 1));
        assert_eq!(world.route.len(), 1);
        let goal = &world.route[0];
        assert_eq!(goal.label, "goal");
        assert!((goal.at[0] - 13.6).abs() < 1e-6 && (goal.at[1] - 8.3).abs() < 1e-6);
        // The box: 0.6 m square centred at (7.48, 4.565).
        let corners = &world.obstacles[0];
        let centre = corners.iter().fold([0.0, 0.0], |c, p| [c[0] + p[0] / 4.0, c[1] + p[1] / 4.0]);
        assert!((centre[0] - 7.48).abs() < 1e-5 && (centre[1] - 4.565).abs() < 1e-5, "{centre:?}");
        let side = ((corners[1][0] - corners[0][0]).powi(2)
            + (corners[1][1] - corners[0][1]).powi(2))
        .sqrt();
        assert!((side - 0.6).abs() < 1e-5, "{side}");
    }
}
