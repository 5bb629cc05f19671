//! From the parsed command line to a plan: scenarios loaded and overridden, seeds and ranges
//! checked, outputs named. Everything the user can get wrong is caught here, before any run.

use std::ops::Range;
use std::path::PathBuf;

use guidebot_sim::generate::{Family, Params};
use guidebot_sim::suite::{self, Source, World};
use guidebot_sim::{Override, Scenario};

use crate::args::{
    Cli, Command, GenerateArgs, PlotArgs, RunArgs, ScenarioArgs, SuiteArgs, SweepArgs,
};
use crate::error::CliError;
use crate::live::LiveOptions;
use crate::plot::FigurePath;
use crate::summary::Format;
use crate::sweep::SweepPlan;

/// What a command will do.
#[derive(Debug)]
pub enum Plan {
    /// One run.
    Run(RunPlan),
    /// List the built-in scenarios.
    List,
    /// List the world families.
    Families,
    /// Check scenario files (paths or built-in names).
    Validate(Vec<String>),
    /// Many runs.
    Sweep(SweepCommand),
    /// Plot a log.
    Plot(PlotArgs),
    /// Write generated worlds.
    Generate(GenerateCommand),
    /// Run a suite of worlds.
    Suite(SuiteCommand),
    /// Serve the kiosk.
    Serve(ServePlan),
    /// `guidebot sysid`: the arguments are its plan (the record is read when it runs).
    Sysid(crate::args::SysidArgs),
}

/// The kiosk to serve.
#[derive(Debug)]
pub struct ServePlan {
    /// The venue, read and checked.
    pub venue: guidebot_kiosk::Venue,
    /// Where to listen.
    pub addr: std::net::SocketAddr,
    /// Robot seconds per real second.
    pub speed: f64,
}

/// A suite and what to make of it.
#[derive(Debug)]
pub struct SuiteCommand {
    /// The sources as given.
    pub sources: Vec<String>,
    /// Every world, in the sources' order.
    pub worlds: Vec<World>,
    /// Applied to every scenario.
    pub overrides: Vec<Override>,
    /// How many runs at once.
    pub jobs: usize,
    /// Where the per-run CSV goes, if anywhere.
    pub csv: Option<PathBuf>,
    /// Where the per-run JSON goes, if anywhere.
    pub json: Option<PathBuf>,
    /// The least success rate every family must reach, if any.
    pub min_success: Option<f64>,
    /// Whether the progress bar may be drawn.
    pub progress: bool,
}

/// Worlds to generate and where they go.
#[derive(Debug)]
pub struct GenerateCommand {
    /// The family.
    pub family: Family,
    /// The worlds' seeds, one world each.
    pub seeds: Range<u64>,
    /// What the family takes besides the seed.
    pub params: Params,
    /// The folder the files go to.
    pub out: PathBuf,
}

impl GenerateCommand {
    /// Where the world of `seed` goes.
    pub fn path_of(&self, seed: u64) -> PathBuf {
        self.out.join(format!("{}-{seed}.toml", self.family))
    }
}

/// One run and what to make of it.
#[derive(Debug)]
pub struct RunPlan {
    /// The scenario with every override and the seed applied.
    pub scenario: Scenario,
    /// Where the MCAP log goes, if anywhere.
    pub log: Option<PathBuf>,
    /// Where the figure goes, if anywhere.
    pub plot: Option<FigurePath>,
    /// Where the live view is served and how fast the run goes, with `--live`.
    pub live: Option<LiveOptions>,
    /// How the summary is printed.
    pub format: Format,
    /// Whether a run that is not a success fails the command.
    pub require_success: bool,
    /// Whether the progress bar may be drawn (on standard error, when it is a terminal).
    pub progress: bool,
}

/// A sweep and what to make of it.
#[derive(Debug)]
pub struct SweepCommand {
    /// The runs.
    pub plan: SweepPlan,
    /// Where the per-run CSV goes, if anywhere.
    pub csv: Option<PathBuf>,
    /// Whether the statistics are printed as JSON.
    pub json: bool,
    /// Whether a run that is not a success fails the command.
    pub require_success: bool,
}

impl Plan {
    /// Resolves the command line.
    pub fn resolve(cli: Cli) -> Result<Self, CliError> {
        match cli.command {
            Command::Run(args) => resolve_run(args).map(Plan::Run),
            Command::List(args) => Ok(if args.families { Plan::Families } else { Plan::List }),
            Command::Validate(args) => Ok(Plan::Validate(args.files)),
            Command::Sweep(args) => resolve_sweep(args).map(Plan::Sweep),
            Command::Plot(args) => {
                distinct(&[("the log", &args.log)], &[("--out", &args.out.path)])?;
                Ok(Plan::Plot(args))
            }
            Command::Generate(args) => resolve_generate(args),
            Command::Suite(args) => resolve_suite(args).map(Plan::Suite),
            Command::Sysid(args) => {
                let outputs: Vec<(&str, &PathBuf)> = [
                    ("--plot", args.plot.as_ref().map(|p| &p.path)),
                    ("--write-motor-model", args.write_motor_model.as_ref()),
                ]
                .into_iter()
                .filter_map(|(n, p)| Some((n, p?)))
                .collect();
                distinct(&[("the input", &args.input)], &outputs)?;
                Ok(Plan::Sysid(args))
            }
            Command::Serve(args) => Ok(Plan::Serve(ServePlan {
                venue: guidebot_kiosk::Venue::load(&args.venue)?,
                addr: std::net::SocketAddr::new(args.bind, args.port),
                speed: args.speed,
            })),
        }
    }
}

fn resolve_suite(args: SuiteArgs) -> Result<SuiteCommand, CliError> {
    let params = Params { density: args.density };
    let mut worlds = Vec::new();
    for spec in &args.sources {
        let found = spec.parse::<Source>()?.worlds(&params)?;
        // The overrides must fit every source's worlds before any run is spent.
        if let Some(first) = found.first() {
            first.load(&args.overrides)?;
        }
        worlds.extend(found);
    }
    let outputs: Vec<(&str, &PathBuf)> = [("--csv", &args.csv), ("--json", &args.json)]
        .into_iter()
        .filter_map(|(n, p)| Some((n, p.as_ref()?)))
        .collect();
    distinct(&[], &outputs)?;
    Ok(SuiteCommand {
        sources: args.sources,
        worlds,
        overrides: args.overrides,
        jobs: jobs(args.jobs),
        csv: args.csv,
        json: args.json,
        min_success: args.min_success,
        progress: !args.quiet && std::io::IsTerminal::is_terminal(&std::io::stdout()),
    })
}

/// `--jobs`, or one per CPU.
fn jobs(jobs: Option<u64>) -> usize {
    match jobs {
        Some(jobs) => jobs as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

fn resolve_generate(args: GenerateArgs) -> Result<Plan, CliError> {
    let (Some(family), Some(out)) = (args.family, args.out) else {
        // Clap requires both unless --list is given.
        return Ok(Plan::Families);
    };
    let last = args.seed.checked_add(args.count - 1).filter(|last| *last <= i64::MAX as u64);
    let Some(last) = last else {
        return Err(CliError::Argument(format!(
            "--seed {} with --count {} passes the largest seed, {}",
            args.seed,
            args.count,
            i64::MAX
        )));
    };
    let command = GenerateCommand {
        family,
        seeds: args.seed..last + 1,
        params: Params { density: args.density },
        out,
    };
    if !args.force {
        let taken = command.seeds.clone().map(|seed| command.path_of(seed)).find(|p| p.exists());
        if let Some(path) = taken {
            return Err(CliError::OutputExists { path });
        }
    }
    Ok(Plan::Generate(command))
}

/// A scenario by name or path with `--set` and `--seed` applied (the seed as an override, so
/// the scenario's record of its overrides says how to repeat the run).
pub fn load_scenario(name: &str, args: &ScenarioArgs) -> Result<Scenario, CliError> {
    let scenario = match suite::named_world(name) {
        Some(world) if !std::path::Path::new(name).exists() => world?,
        _ => Scenario::load(name)?,
    };
    let seed = args.seed.map(|seed| Override::new("seed", toml::Value::Integer(seed as i64)));
    let motor = args.motor_model.as_deref().map(crate::sysid::motor_model_override).transpose()?;
    let overrides: Vec<Override> =
        args.overrides.iter().cloned().chain(seed).chain(motor).collect();
    if overrides.is_empty() { Ok(scenario) } else { Ok(scenario.with_overrides(overrides)?) }
}

fn resolve_run(args: RunArgs) -> Result<RunPlan, CliError> {
    let scenario = PathBuf::from(&args.scenario);
    let outputs: Vec<(&str, &PathBuf)> =
        [("--out", args.out.as_ref()), ("--plot", args.plot.as_ref().map(|p| &p.path))]
            .into_iter()
            .filter_map(|(n, p)| Some((n, p?)))
            .collect();
    // A built-in scenario's name is no file to protect.
    let inputs: &[(&str, &PathBuf)] =
        if scenario.exists() { &[("the scenario file", &scenario)] } else { &[] };
    distinct(inputs, &outputs)?;
    Ok(RunPlan {
        scenario: load_scenario(&args.scenario, &args.scenario_args)?,
        log: args.out,
        plot: args.plot,
        live: args.live.then(|| LiveOptions {
            addr: std::net::SocketAddr::new(args.host, args.port),
            speed: args.speed,
            wait: args.wait,
        }),
        format: if args.json { Format::Json } else { Format::Text },
        require_success: args.require_success,
        progress: !args.quiet,
    })
}

/// Refuses an output that is one of the inputs, or another output: writing it would destroy
/// the input (a scenario overwritten with its own log) or lose the other output. Outputs that
/// are not regular files (a device, a pipe) are streamed, not replaced, and may be shared.
fn distinct(inputs: &[(&str, &PathBuf)], outputs: &[(&str, &PathBuf)]) -> Result<(), CliError> {
    for (k, (flag, out)) in outputs.iter().enumerate() {
        if std::fs::metadata(out).is_ok_and(|m| !m.is_file()) {
            continue;
        }
        let earlier = outputs[..k].iter().map(|(name, path)| (*name, *path));
        let clash = inputs
            .iter()
            .map(|(name, path)| (*name, *path))
            .chain(earlier)
            .find(|(_, p)| same_file(p, out));
        if let Some((what, _)) = clash {
            return Err(CliError::Argument(format!(
                "{flag} {}: that is also {what}; give it a path of its own",
                guidebot_sim::scenario::printable(&out.display().to_string())
            )));
        }
    }
    Ok(())
}

/// Whether two paths name one file: the same inode if both exist, else the same directory
/// (symbolic links resolved) and name.
fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    #[cfg(unix)]
    if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return x.dev() == y.dev() && x.ino() == y.ino();
    }
    let resolve = |p: &std::path::Path| {
        let dir = match p.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
            _ => PathBuf::from("."),
        };
        Some((dir.canonicalize().ok()?, p.file_name()?.to_os_string()))
    };
    resolve(a).is_some_and(|x| Some(x) == resolve(b))
}

fn resolve_sweep(args: SweepArgs) -> Result<SweepCommand, CliError> {
    let scenario_file = PathBuf::from(&args.scenario);
    if let Some(csv) = args.csv.as_ref().filter(|_| scenario_file.exists()) {
        distinct(&[("the scenario file", &scenario_file)], &[("--csv", csv)])?;
    }
    let scenario = load_scenario(&args.scenario, &args.scenario_args)?;
    let runs = usize::try_from(args.runs).unwrap_or(usize::MAX);
    let base_seed = scenario.seed;
    if base_seed.checked_add(args.runs - 1).is_none_or(|last| last > i64::MAX as u64) {
        return Err(CliError::SweepRun {
            run: runs - 1,
            seed: base_seed,
            message: format!(
                "seeds {base_seed} + {} runs pass the largest seed, {}",
                args.runs,
                i64::MAX
            ),
        });
    }
    // Both ends of every range must make a valid scenario before any run is spent.
    for vary in &args.vary {
        for bound in vary.bounds() {
            scenario.with_overrides([bound])?;
        }
    }
    Ok(SweepCommand {
        plan: SweepPlan { scenario, base_seed, runs, jobs: jobs(args.jobs), varies: args.vary },
        csv: args.csv,
        json: args.json,
        require_success: args.require_success,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn plan(args: &[&str]) -> Result<Plan, CliError> {
        Plan::resolve(Cli::try_parse_from([&["guidebot"], args].concat()).expect("parses"))
    }

    #[test]
    fn seed_and_overrides_reach_the_scenario() {
        let Ok(Plan::Run(run)) =
            plan(&["run", "paper-sim", "--set", "config.alpha=0.6", "--seed", "9"])
        else {
            panic!("a run")
        };
        assert_eq!(run.scenario.seed, 9);
        assert_eq!(run.scenario.config.alpha, 0.6);
        let overrides: Vec<String> =
            run.scenario.overrides().iter().map(|o| o.to_string()).collect();
        assert_eq!(overrides, ["config.alpha=0.6", "seed=9"]);
    }

    #[test]
    fn unknown_scenarios_list_the_builtins() {
        let e = plan(&["run", "table2-test9"]).expect_err("unknown");
        assert_eq!(e.exit_code(), crate::exit_codes::BAD_INPUT);
        let message = e.to_string();
        for name in Scenario::names() {
            assert!(message.contains(name), "{message}");
        }
    }

    #[test]
    fn a_bad_override_names_itself() {
        let e = plan(&["run", "--set", "config.alpha=-3"]).expect_err("rejected");
        assert!(e.to_string().contains("set by `config.alpha=-3`"), "{e}");
        let e = plan(&["run", "--set", "config.no_such_field=1"]).expect_err("rejected");
        assert!(e.to_string().contains("no_such_field"), "{e}");
    }

    #[test]
    fn sweep_ranges_are_checked_at_both_ends() {
        let e =
            plan(&["sweep", "paper-sim", "--runs", "3", "--vary", "config.goal_radius=-1..0.1"])
                .expect_err("the low end is invalid");
        assert!(e.to_string().contains("config.goal_radius"), "{e}");
        let Ok(Plan::Sweep(sweep)) = plan(&[
            "sweep",
            "paper-sim",
            "--runs",
            "3",
            "--seed",
            "5",
            "--vary",
            "config.alpha=0.2..0.6",
        ]) else {
            panic!("a sweep")
        };
        assert_eq!((sweep.plan.base_seed, sweep.plan.runs), (5, 3));
    }
}
