//! Suites: worlds from many sources run as one benchmark, a row per run and a summary per
//! family. This module holds the pure parts (what a source names, the worlds it expands to,
//! a run's row, a family's figures); running them in parallel is the caller's.
//!
//! A source is a scenario file; a folder (its `*.toml`, `*.yaml` and `*.yml`, sorted, not
//! recursive); a built-in scenario; the name of a generated or BARN world (`doorway-17`,
//! `barn-007`); a family spec `FAMILY:COUNT[:SEED]` (worlds generated in memory); or `barn`,
//! `barn:IDS` (`barn:0-49,60`) or `barn=PATH.json`. A row's family is the generator family,
//! `barn`, or for other scenarios their name without a trailing `-NNN`.
//!
//! ```
//! use guidebot_sim::generate::Params;
//! use guidebot_sim::suite::{Row, Source, families};
//! use guidebot_sim::Simulation;
//!
//! let worlds = "u-trap:2:0".parse::<Source>()?.worlds(&Params::default())?;
//! let mut rows = Vec::new();
//! for world in &worlds {
//!     let scenario = world.load(&[])?.with_overrides(["duration=1".parse()?])?;
//!     let metrics = Simulation::new(&scenario)?.without_trace().run().metrics;
//!     rows.push(Row::new(world.family(), &scenario, &metrics));
//! }
//! let stats = families(&rows);
//! assert_eq!((stats[0].family.as_str(), stats[0].worlds), ("u-trap", 2));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;

use crate::barn::{Barn, BarnError};
use crate::generate::{Family, GenerateError, Params, generate};
use crate::scenario::{Override, Scenario, ScenarioError};

mod row;

pub use row::{FamilyStats, Row, families};

/// The family of BARN's worlds.
pub const BARN: &str = "barn";

/// Where a suite's worlds come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A scenario file (TOML, or an IR-SIM world if it ends in `.yaml` or `.yml`).
    File(PathBuf),
    /// Every scenario file in a folder, by name, not in its subfolders.
    Folder(PathBuf),
    /// A built-in scenario, or a generated or BARN world, by name.
    Named(String),
    /// `count` worlds of a family from `seed` on.
    Generated {
        /// The family.
        family: Family,
        /// How many worlds.
        count: u64,
        /// The first world's seed.
        seed: u64,
    },
    /// BARN's worlds: from the embedded data or a file, all or some ids.
    Barn {
        /// Another data file, if not the embedded one.
        file: Option<PathBuf>,
        /// The worlds' ids, all of them if `None`.
        ids: Option<Vec<u32>>,
    },
}

/// A source that cannot be read, or a world that cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub enum SuiteError {
    /// A source that names nothing.
    Source {
        /// The source as given.
        spec: String,
        /// What is wrong with it.
        message: String,
    },
    /// A scenario with problems.
    Scenario(ScenarioError),
    /// A world that cannot be generated.
    Generate(GenerateError),
    /// A BARN data file that cannot be read.
    Barn(BarnError),
}

impl fmt::Display for SuiteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SuiteError::Source { spec, message } => write!(f, "{spec}: {message}"),
            SuiteError::Scenario(e) => e.fmt(f),
            SuiteError::Generate(e) => e.fmt(f),
            SuiteError::Barn(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SuiteError {}

impl From<ScenarioError> for SuiteError {
    fn from(e: ScenarioError) -> Self {
        SuiteError::Scenario(e)
    }
}

impl From<GenerateError> for SuiteError {
    fn from(e: GenerateError) -> Self {
        SuiteError::Generate(e)
    }
}

impl From<BarnError> for SuiteError {
    fn from(e: BarnError) -> Self {
        SuiteError::Barn(e)
    }
}

fn source_error(spec: &str, message: impl Into<String>) -> SuiteError {
    SuiteError::Source { spec: spec.to_owned(), message: message.into() }
}

impl FromStr for Source {
    type Err = SuiteError;

    fn from_str(spec: &str) -> Result<Self, Self::Err> {
        if spec == BARN {
            return Ok(Source::Barn { file: None, ids: None });
        }
        if let Some(path) = spec.strip_prefix("barn=") {
            return Ok(Source::Barn { file: Some(PathBuf::from(path)), ids: None });
        }
        if let Some(ids) = spec.strip_prefix("barn:") {
            let ids = crate::barn::parse_ids(ids, 299).map_err(|m| source_error(spec, m))?;
            return Ok(Source::Barn { file: None, ids: Some(ids) });
        }
        let path = Path::new(spec);
        if path.is_dir() {
            return Ok(Source::Folder(path.to_path_buf()));
        }
        if path.exists() || is_scenario_file(path) {
            return Ok(Source::File(path.to_path_buf()));
        }
        if let Some((family, rest)) = spec.split_once(':') {
            let family: Family = family.parse().map_err(|e| source_error(spec, format!("{e}")))?;
            let (count, seed) = rest.split_once(':').unwrap_or((rest, "0"));
            let number = |text: &str, what: &str| {
                text.parse::<u64>().ok().filter(|n| *n <= i64::MAX as u64).ok_or_else(|| {
                    source_error(spec, format!("the {what} must be a whole number, not `{text}`"))
                })
            };
            let (count, seed) = (number(count, "count")?, number(seed, "seed")?);
            if count == 0 || seed.checked_add(count - 1).is_none_or(|last| last > i64::MAX as u64) {
                return Err(source_error(
                    spec,
                    "the count must be 1 or more, the seeds at most 2^63 - 1",
                ));
            }
            return Ok(Source::Generated { family, count, seed });
        }
        if Scenario::names().any(|n| n == spec) || world_name(spec).is_some() {
            return Ok(Source::Named(spec.to_owned()));
        }
        let families: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
        let builtins: Vec<&str> = Scenario::names().collect();
        Err(source_error(
            spec,
            format!(
                "not a scenario file, a folder, a built-in scenario ({}), a generated or BARN world (doorway-17, barn-007), FAMILY:COUNT[:SEED] (families: {}) or barn[:IDS|=PATH]",
                builtins.join(", "),
                families.join(", ")
            ),
        ))
    }
}

fn is_scenario_file(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| ["toml", "yaml", "yml"].contains(&e))
}

/// One world of a suite, made (generated, or read from BARN's data) when it is loaded.
#[derive(Debug, Clone)]
pub struct World {
    recipe: Recipe,
}

#[derive(Debug, Clone)]
enum Recipe {
    Ready(Box<Scenario>),
    Generated { family: Family, seed: u64, params: Params },
    Barn { barn: Arc<Barn>, index: usize },
}

impl Source {
    /// The worlds the source names, in order; files are read now, generated and BARN worlds
    /// are made when loaded. `params` are the generated worlds'.
    pub fn worlds(&self, params: &Params) -> Result<Vec<World>, SuiteError> {
        let ready = |s: Scenario| World { recipe: Recipe::Ready(Box::new(s)) };
        Ok(match self {
            Source::File(path) => vec![ready(Scenario::from_file(path)?)],
            Source::Folder(path) => scenario_files(path)?
                .iter()
                .map(|file| Scenario::from_file(file).map(ready))
                .collect::<Result<_, _>>()?,
            Source::Named(name) => match world_of_name(name) {
                Some(world) => vec![world?],
                None => vec![ready(Scenario::builtin(name)?)],
            },
            Source::Generated { family, count, seed } => (*seed..*seed + *count)
                .map(|seed| World {
                    recipe: Recipe::Generated { family: *family, seed, params: *params },
                })
                .collect(),
            Source::Barn { file, ids } => {
                let barn = Arc::new(match file {
                    Some(path) => Barn::from_file(path)?,
                    None => Barn::embedded()?,
                });
                let indices: Vec<usize> = match ids {
                    None => (0..barn.worlds().len()).collect(),
                    Some(ids) => ids
                        .iter()
                        .map(|id| {
                            barn.worlds().iter().position(|w| w.id == *id).ok_or_else(|| {
                                BarnError {
                                    origin: "barn".into(),
                                    message: format!("has no world {id}"),
                                }
                            })
                        })
                        .collect::<Result<_, _>>()?,
                };
                indices
                    .into_iter()
                    .map(|index| World { recipe: Recipe::Barn { barn: barn.clone(), index } })
                    .collect()
            }
        })
    }
}

/// The scenario files of a folder, sorted by name.
fn scenario_files(folder: &Path) -> Result<Vec<PathBuf>, SuiteError> {
    let spec = folder.display().to_string();
    let entries = std::fs::read_dir(folder)
        .map_err(|e| source_error(&spec, format!("cannot read the folder: {e}")))?;
    let mut files = Vec::new();
    for entry in entries {
        let path =
            entry.map_err(|e| source_error(&spec, format!("cannot read the folder: {e}")))?.path();
        if path.is_file() && is_scenario_file(&path) {
            files.push(path);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(source_error(&spec, "holds no scenario file (*.toml, *.yaml, *.yml)"));
    }
    Ok(files)
}

/// A world a name can give: `doorway-17` or `barn-007`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum WorldName {
    Generated(Family, u64),
    Barn(u32),
}

/// What a name like `doorway-17` or `barn-007` names, if it is such a name.
fn world_name(name: &str) -> Option<WorldName> {
    let (stem, number) = name.rsplit_once('-')?;
    if number.is_empty() || !number.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let number: u64 = number.parse().ok().filter(|n| *n <= i64::MAX as u64)?;
    if stem == BARN {
        return u32::try_from(number).ok().map(WorldName::Barn);
    }
    stem.parse().ok().map(|family| WorldName::Generated(family, number))
}

/// The generated or BARN world a name like `doorway-17` or `barn-007` names, if it is one.
fn world_of_name(name: &str) -> Option<Result<World, SuiteError>> {
    Some(match world_name(name)? {
        WorldName::Generated(family, seed) => {
            Ok(World { recipe: Recipe::Generated { family, seed, params: Params::default() } })
        }
        WorldName::Barn(id) => Barn::embedded().map_err(SuiteError::from).and_then(|barn| {
            let index =
                barn.worlds().iter().position(|w| w.id == id).ok_or_else(|| {
                    source_error(name, format!("BARN has no world {id} (0 to 299)"))
                })?;
            Ok(World { recipe: Recipe::Barn { barn: Arc::new(barn), index } })
        }),
    })
}

/// A generated world (`doorway-17`, made as `guidebot generate` makes it at the default
/// density) or a BARN world (`barn-007`) by name, if the name is one's.
pub fn named_world(name: &str) -> Option<Result<Scenario, SuiteError>> {
    world_of_name(name).map(|world| world?.load(&[]))
}

impl World {
    /// The world's name.
    pub fn name(&self) -> String {
        match &self.recipe {
            Recipe::Ready(s) => s.name.clone(),
            Recipe::Generated { family, seed, .. } => format!("{family}-{seed}"),
            Recipe::Barn { barn, index } => barn.worlds()[*index].name(),
        }
    }

    /// What of its file was read past without changing what happens in it (see
    /// [`Scenario::warnings`]); none for generated and BARN worlds.
    pub fn warnings(&self) -> &[crate::Problem] {
        match &self.recipe {
            Recipe::Ready(s) => s.warnings(),
            Recipe::Generated { .. } | Recipe::Barn { .. } => &[],
        }
    }

    /// Its family: the generator's, `barn`, or the scenario's name without a trailing `-NNN`.
    pub fn family(&self) -> String {
        match &self.recipe {
            Recipe::Ready(s) => family_of_name(&s.name).to_owned(),
            Recipe::Generated { family, .. } => family.name().to_owned(),
            Recipe::Barn { .. } => BARN.to_owned(),
        }
    }

    /// What `guidebot run` takes to run the world again: its file, or its name.
    pub fn rerun(&self) -> String {
        match &self.recipe {
            Recipe::Ready(s) => {
                s.origin().strip_prefix("builtin:").unwrap_or(s.origin()).to_owned()
            }
            _ => self.name(),
        }
    }

    /// The world's scenario with `overrides` applied (later ones win).
    pub fn load(&self, overrides: &[Override]) -> Result<Scenario, SuiteError> {
        let scenario = match &self.recipe {
            Recipe::Ready(s) => (**s).clone(),
            Recipe::Generated { family, seed, params } => {
                generate(*family, *seed, params)?.scenario()?
            }
            Recipe::Barn { barn, index } => barn.worlds()[*index].scenario()?,
        };
        if overrides.is_empty() {
            Ok(scenario)
        } else {
            Ok(scenario.with_overrides(overrides.iter().cloned())?)
        }
    }
}

/// A scenario name without a trailing `-NNN`: `doorway-17` is a `doorway`.
pub fn family_of_name(name: &str) -> &str {
    match name.rsplit_once('-') {
        Some((stem, n))
            if !stem.is_empty() && !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) =>
        {
            stem
        }
        _ => name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(spec: &str) -> Source {
        spec.parse().unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn sources_are_told_apart() {
        assert_eq!(parsed("barn"), Source::Barn { file: None, ids: None });
        assert_eq!(parsed("barn:0-2,9"), Source::Barn { file: None, ids: Some(vec![0, 1, 2, 9]) });
        assert_eq!(
            parsed("barn=my.json"),
            Source::Barn { file: Some("my.json".into()), ids: None }
        );
        assert_eq!(
            parsed("doorway:100:7"),
            Source::Generated { family: Family::Doorway, count: 100, seed: 7 }
        );
        assert_eq!(
            parsed("u-trap:3"),
            Source::Generated { family: Family::UTrap, count: 3, seed: 0 }
        );
        assert_eq!(parsed("table2-test5"), Source::Named("table2-test5".into()));
        assert_eq!(parsed("doorway-17"), Source::Named("doorway-17".into()));
        assert_eq!(parsed("barn-007"), Source::Named("barn-007".into()));
        assert_eq!(parsed("missing.toml"), Source::File("missing.toml".into()));
        let scenarios = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
        assert_eq!(parsed(scenarios), Source::Folder(scenarios.into()));
    }

    #[test]
    fn bad_sources_say_what_would_do() {
        let error = |spec: &str| spec.parse::<Source>().expect_err(spec).to_string();
        assert!(error("dorway:10").contains("no world family `dorway`; the families are: u-trap"));
        assert!(error("doorway:ten").contains("the count must be a whole number, not `ten`"));
        assert!(error("doorway:0").contains("the count must be 1 or more"));
        assert!(error("barn:300").contains("not a BARN world id"));
        let e = error("nothing");
        assert!(e.starts_with("nothing: not a scenario file") && e.contains("table2-test5"), "{e}");
        assert!(e.contains("FAMILY:COUNT[:SEED] (families: u-trap, doorway"), "{e}");
    }

    #[test]
    fn families_come_from_generators_barn_and_names() {
        assert_eq!(family_of_name("doorway-17"), "doorway");
        assert_eq!(family_of_name("u-trap-3"), "u-trap");
        assert_eq!(family_of_name("table2-test5"), "table2-test5");
        assert_eq!(family_of_name("hall"), "hall");
        let worlds = parsed("u-trap:2:5").worlds(&Params::default()).expect("worlds");
        let names: Vec<String> = worlds.iter().map(World::name).collect();
        assert_eq!(names, ["u-trap-5", "u-trap-6"]);
        assert_eq!(worlds[0].family(), "u-trap");
        assert_eq!(worlds[1].rerun(), "u-trap-6");
        let barn = parsed("barn:7").worlds(&Params::default()).expect("worlds");
        assert_eq!((barn[0].name(), barn[0].family()), ("barn-007".to_owned(), BARN.to_owned()));
        let builtin = parsed("table2-test5").worlds(&Params::default()).expect("worlds");
        assert_eq!(
            (builtin[0].family(), builtin[0].rerun()),
            ("table2-test5".to_owned(), "table2-test5".to_owned())
        );
    }

    #[test]
    fn a_folder_gives_its_scenario_files_in_order() {
        let scenarios = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
        let worlds = parsed(scenarios).worlds(&Params::default()).expect("worlds");
        let names: Vec<String> = worlds.iter().map(World::name).collect();
        assert_eq!(names[0], "paper-sim");
        assert_eq!(names.len(), 10, "{names:?}");
        assert!(
            worlds[2].rerun().ends_with("scenarios/table2-test1.toml"),
            "{}",
            worlds[2].rerun()
        );
    }

    #[test]
    fn named_worlds_are_the_generated_and_barn_ones() {
        let s = named_world("doorway-17").expect("a name").expect("made");
        assert_eq!(s.name, "doorway-17");
        let generated = generate(Family::Doorway, 17, &Params::default()).expect("made");
        assert_eq!(s.source_text(), generated.toml);
        assert_eq!(named_world("barn-7").expect("a name").expect("made").name, "barn-007");
        assert!(named_world("barn-300").expect("a name").is_err());
        assert!(named_world("table2-test5").is_none());
        assert!(named_world("hallway-3").is_none());
    }
}
