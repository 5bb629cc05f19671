//! The command line as clap parses it, before anything is loaded or checked against a
//! scenario (that is [`plan`](crate::plan)'s job).

use std::net::IpAddr;
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use guidebot_sim::Override;
use guidebot_sim::generate::Family;

use crate::plot::FigurePath;
use crate::vary::Vary;

/// The built-in scenario `run` uses when none is given.
pub const DEFAULT_SCENARIO: &str = "table2-test5";

/// The built-in venue `serve` uses when none is given.
pub const DEFAULT_VENUE: &str = "museum";

/// guidebot: run the guide robot's navigation in simulated halls, log runs for Foxglove,
/// sweep many seeded runs, validate scenario files and plot logs.
#[derive(Debug, Parser)]
#[command(name = "guidebot", version, after_help = crate::exit_codes::HELP)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario and print a summary of how it went.
    Run(RunArgs),
    /// List the built-in scenarios (or, with --families, the world families).
    List(ListArgs),
    /// Check scenario files and print every problem with its file, line and field.
    Validate(ValidateArgs),
    /// Run a scenario many times with different seeds, in parallel, and print statistics.
    Sweep(SweepArgs),
    /// Plot a run from its MCAP log: x, y and heading against time, and the path over the world.
    Plot(PlotArgs),
    /// Write scenario files of worlds drawn from a family, each checked solvable.
    Generate(GenerateArgs),
    /// Run many worlds (files, folders, generated families, BARN) and print a table per family.
    Suite(SuiteArgs),
    /// Identify a wheel motor's model from a run's MCAP log or a real robot's CSV record and
    /// print a table of fits like the paper's Table 1.
    Sysid(SysidArgs),
    /// Serve the kiosk: a touch page and API that send the simulated guide robot to a venue's
    /// destinations, with a live map (until Ctrl-C).
    Serve(ServeArgs),
}

/// `guidebot serve`.
#[derive(Debug, Args)]
#[command(after_help = "\
The page is at http://ADDRESS:PORT/; the JSON API (GET /api/venue, GET /api/status, POST \
/api/goto {\"id\": ID}, POST /api/stop, POST /api/home; each POST with Content-Type: \
application/json) and the WebSocket state stream \
(/api/stream, 20 messages a second) are described in crates/guidebot-kiosk/README.md, the venue \
format in crates/guidebot-kiosk/venues/README.md. One trip at a time: a goto or home while the \
robot is on its way is refused (409) until Stop. A trip arrives only when the simulator's true \
position is within the venue's arrival_tolerance of the place.")]
pub struct ServeArgs {
    /// A built-in venue (museum) or a venue file.
    #[arg(value_name = "VENUE", default_value = DEFAULT_VENUE)]
    pub venue: String,
    /// The port to listen on (0: any free one, printed).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// The address to listen on; the default serves this machine only (0.0.0.0: every
    /// network, for a tablet on the same network).
    #[arg(long, value_name = "ADDRESS", default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// How many times real time the robot runs, 0.1 to 100.
    #[arg(long, value_name = "X", default_value_t = 1.0, value_parser = speed)]
    pub speed: f64,
}

/// A speed-up of real time, 0.1 to 100 (the kiosk's own bounds).
fn speed(text: &str) -> Result<f64, String> {
    use guidebot_kiosk::guide::{MAX_SPEED, MIN_SPEED};
    let x: f64 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if (MIN_SPEED..=MAX_SPEED).contains(&x) {
        Ok(x)
    } else {
        Err(format!("must be between {MIN_SPEED} and {MAX_SPEED}, not {x}"))
    }
}

/// `guidebot list`.
#[derive(Debug, Args)]
pub struct ListArgs {
    /// List the world families `guidebot generate` draws from instead.
    #[arg(long)]
    pub families: bool,
}

/// How a scenario is chosen and adjusted, shared by `run` and `sweep`.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// Override a scenario or navigator configuration field, as `key=value` with the value in
    /// TOML (repeatable; later ones win): `--set config.alpha=0.6 --set faults.skid.friction=0.2`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Seed of every random draw (sensor, compass and lidar noise, dropout) instead of the
    /// scenario's own `seed`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(..=i64::MAX as u64))]
    pub seed: Option<u64>,
    /// Run the motor model of FILE (a `[robot]` table with `motor_model`, as `guidebot sysid
    /// --write-motor-model` writes) instead of the scenario's.
    #[arg(long, value_name = "FILE.toml")]
    pub motor_model: Option<std::path::PathBuf>,
}

/// `guidebot run`.
#[derive(Debug, Args)]
#[command(after_help = "\
Live view: with --live the run serves its topics (the same topics, schemas and messages as the \
--out log) over the Foxglove WebSocket protocol and runs at --speed times real time. The address \
to connect to is printed on standard error; in Foxglove: Open connection > Foxglove WebSocket > \
ws://localhost:8765. A viewer that connects during the run is sent the world and the sensors' \
frames when it subscribes; --wait holds the run back until the first viewer subscribes. The \
server stops when the run ends, or on Ctrl-C (exit 130). An address that cannot be listened on \
(a port in use) is an error, exit 2.")]
pub struct RunArgs {
    /// A built-in scenario (`guidebot list`) or a scenario file.
    #[arg(value_name = "SCENARIO", default_value = DEFAULT_SCENARIO)]
    pub scenario: String,
    /// Which scenario fields to change.
    #[command(flatten)]
    pub scenario_args: ScenarioArgs,
    /// Write the run's MCAP log to FILE (open it in Foxglove); it appears only when complete.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Serve the run live to Foxglove over its WebSocket protocol, at real time (see below);
    /// with --out the log is written too.
    #[arg(long)]
    pub live: bool,
    /// With --live: the port to listen on (0: any free one, printed).
    #[arg(long, default_value_t = crate::live::DEFAULT_PORT, requires = "live")]
    pub port: u16,
    /// With --live: the address to listen on; the default serves this machine only (0.0.0.0:
    /// every network).
    #[arg(long, value_name = "ADDRESS", default_value = "127.0.0.1", requires = "live")]
    pub host: IpAddr,
    /// With --live: how many times real time the run goes (2: twice as fast), 0.1 to 100.
    #[arg(long, value_name = "X", default_value_t = 1.0, value_parser = speed, requires = "live")]
    pub speed: f64,
    /// With --live: start the run only once a viewer has subscribed to a topic.
    #[arg(long, requires = "live")]
    pub wait: bool,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Plot the run to FILE: SVG or PNG, chosen by the extension.
    #[arg(long, value_name = "FILE.svg|png")]
    pub plot: Option<FigurePath>,
    /// Exit with code 1 if the run is not a success (judged on the robot's true position by
    /// the scenario's `[success]` rules).
    #[arg(long)]
    pub require_success: bool,
    /// No progress bar of the simulated time (it is never drawn when standard error is not a
    /// terminal).
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// `guidebot validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Scenario files (or built-in names) to check.
    #[arg(value_name = "FILE", required = true)]
    pub files: Vec<String>,
}

/// `guidebot sweep`.
#[derive(Debug, Args)]
#[command(after_help = "\
Seeds: run i (from 0) uses seed BASE + i, where BASE is --seed or the scenario's own seed, so \
any run of a sweep can be repeated alone with `guidebot run SCENARIO --seed BASE+i` plus the \
--set and --vary values the CSV lists for it.

--vary KEY=LO..HI draws the field's value for each run uniformly from LO..HI with a generator \
seeded by that run's seed (a ChaCha8 stream of its own, so the draw does not disturb the \
simulator's noise): the same sweep gives the same values. Integer bounds (`physics_substeps=1..4`) \
draw integers from LO to HI inclusive; otherwise a real number in [LO, HI). Several --vary \
flags draw in the order given.

Statistics: success rate is the share of runs that succeeded, judged on the robot's true \
position by the scenario's `[success]` rules (goal and waypoints met, no contact, in time); \
reached the goal the share whose true path met the waypoints and ended within \
`success.goal_tolerance` of the goal, navigator believed the share whose navigator believes it \
reached the goal, blocked the share whose navigator gave up, collision rate the share with at least one contact. Time to goal is \
over the runs that succeeded; final error and \
clearance over all runs. p95 is the worse tail: the value 95% of runs did at least as well as \
(for time and final error, the 95th percentile; for clearance, the 5th).")]
pub struct SweepArgs {
    /// A built-in scenario (`guidebot list`) or a scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: String,
    /// Which scenario fields to change in every run.
    #[command(flatten)]
    pub scenario_args: ScenarioArgs,
    /// How many runs.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub runs: u64,
    /// How many runs at once (default: one per CPU).
    #[arg(long, short = 'j', value_name = "J", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Draw a field's value per run, uniformly from LO..HI (repeatable; see below).
    #[arg(long, value_name = "KEY=LO..HI")]
    pub vary: Vec<Vary>,
    /// Write one CSV row per run to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print the statistics as one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Exit with code 1 if any run is not a success.
    #[arg(long)]
    pub require_success: bool,
}

/// `guidebot generate`.
#[derive(Debug, Args)]
#[command(after_help = "\
World i (from 0) has seed SEED + i and is named FAMILY-(SEED+i), in the file FAMILY-(SEED+i).toml, \
so any world can be made again alone with --count 1 --seed SEED+i: the same arguments give the \
same bytes. Each world is checked solvable for the robot's footprint (a path on a 0.05 m grid \
with the obstacles grown by the radius its body sweeps turning in place plus 0.03 m, 0.30 m for \
the paper's robot) and gets that path's length as \
[success] reference_length and a time limit (duration) of 30 s + 3 x reference_length / \
0.35 m/s. docs/worlds.md describes the families.")]
pub struct GenerateArgs {
    /// The family to draw from (`guidebot generate --list`).
    #[arg(value_name = "FAMILY", required_unless_present = "list")]
    pub family: Option<Family>,
    /// How many worlds.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub count: u64,
    /// Seed of the first world; world i has seed SEED + i.
    #[arg(long, value_name = "S", default_value_t = 0, value_parser = clap::value_parser!(u64).range(..=i64::MAX as u64))]
    pub seed: u64,
    /// The folder to write the files to (made if missing).
    #[arg(long, value_name = "DIR", required_unless_present = "list")]
    pub out: Option<PathBuf>,
    /// Share of the floor `clutter` covers with obstacles, 0 to 0.3.
    #[arg(long, value_name = "D", default_value_t = 0.08, value_parser = density)]
    pub density: f32,
    /// Replace files of the same names (without it, an existing file is an error).
    #[arg(long)]
    pub force: bool,
    /// List the families instead, with what their worlds hold.
    #[arg(long, conflicts_with_all = ["family", "out"])]
    pub list: bool,
}

/// `guidebot suite`.
#[derive(Debug, Args)]
#[command(after_help = "\
SOURCE is any of: a scenario file; a folder (every *.toml, *.yaml and *.yml in it, sorted, not \
in its subfolders); a built-in scenario (`guidebot list`); a generated world or a BARN world by \
name (doorway-17, barn-007); FAMILY:COUNT[:SEED], COUNT worlds of a family generated in memory \
from seed SEED (default 0), as `guidebot generate` makes them (`guidebot generate --list`); \
barn, BARN's 300 worlds, barn:IDS some of them (barn:0-49, barn:3,7,10-12), or barn=PATH.json \
another file of BARN worlds.

A run's family is its generator family, barn, or for other scenarios their name without a \
trailing -NNN (doorway-17.toml counts as doorway). Success is judged on the robot's true \
position by each scenario's [success] rules. The table gives, per family: the worlds; the \
success rate; the runs with a contact, whose navigator gave up (blocked), or that ran out of \
time; the mean and median time of the successes; the mean path length over the reference \
length of the successes; the median and 95th percentile of the final true distance to the \
goal over all runs; and for barn, BARN's score t_opt / clip(t, 2 t_opt, 8 t_opt) of a success \
(0 for a failure), mean over the worlds, with t_opt the reference length at 2 m/s (BARN's) and \
at 0.45 m/s (the robot's top speed). Then every failure, one per line with its reason, as \
`guidebot run` takes its name or file.")]
pub struct SuiteArgs {
    /// Where the worlds come from (see below).
    #[arg(value_name = "SOURCE", required = true)]
    pub sources: Vec<String>,
    /// Override a field of every scenario, as `key=value` with the value in TOML (repeatable;
    /// later ones win).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// How many runs at once (default: one per CPU).
    #[arg(long, short = 'j', value_name = "J", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Share of the floor generated `clutter` worlds cover, 0 to 0.3.
    #[arg(long, value_name = "D", default_value_t = 0.08, value_parser = density)]
    pub density: f32,
    /// Write one CSV row per run to FILE.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Write one JSON object per run, as an array, to FILE.
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
    /// Exit with code 1 if any family's success rate is under F (0 to 1).
    #[arg(long, value_name = "F", value_parser = share)]
    pub min_success: Option<f64>,
    /// No progress bar (it is never drawn when standard output is not a terminal).
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// A share from 0 to 1.
fn share(text: &str) -> Result<f64, String> {
    let f: f64 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if (0.0..=1.0).contains(&f) { Ok(f) } else { Err(format!("must be between 0 and 1, not {f}")) }
}

/// A clutter density: a share of the floor from 0 to 0.3.
fn density(text: &str) -> Result<f32, String> {
    let d: f32 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if (0.0..=0.3).contains(&d) {
        Ok(d)
    } else {
        Err(format!("must be between 0 and 0.3, not {d}"))
    }
}

/// `guidebot sysid`.
#[derive(Debug, Args)]
#[command(after_help = "\
INPUT is an MCAP log of `guidebot run --out` (a scenario with [excitation]: the chosen wheel's \
set-points and true speeds) or a CSV file with a header row (--time, --input and --output name \
its columns; with --ticks-per-rev the output is cumulative encoder counts, differenced into \
speeds). The first 1 - SPLIT of the samples estimate, the rest validate. Fit is the paper's: \
100 (1 - |y - y_sim| / |y - mean(y)|), y_sim the model's simulation. A model's delay counts the \
sample a measured speed lags its set-point by (a log's speed is the one over the tick before): \
--write-motor-model removes that one sample. docs/sysid.md has the method and an example.")]
pub struct SysidArgs {
    /// The record: a `.mcap` log or a `.csv` file.
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// Which wheel of a log to identify.
    #[arg(long, value_name = "left|right", default_value = "left", value_parser = ["left", "right"])]
    pub wheel: String,
    /// The CSV's time column, s (the sample time is its mean step unless --ts is given).
    #[arg(long, value_name = "COLUMN", default_value = "t")]
    pub time: String,
    /// The CSV's set-point column, rad/s.
    #[arg(long, value_name = "COLUMN", default_value = "u")]
    pub input_column: String,
    /// The CSV's output column: wheel speed, rad/s, or encoder counts with --ticks-per-rev.
    #[arg(long = "output", value_name = "COLUMN", default_value = "y")]
    pub output_column: String,
    /// The output column holds cumulative encoder counts, this many a wheel revolution.
    #[arg(long, value_name = "N")]
    pub ticks_per_rev: Option<f64>,
    /// The sample time, s, instead of the one the data gives.
    #[arg(long, value_name = "S")]
    pub ts: Option<f64>,
    /// Poles of the model.
    #[arg(long, default_value_t = 1)]
    pub poles: usize,
    /// Zeros of the model.
    #[arg(long, default_value_t = 0)]
    pub zeros: usize,
    /// Input delay, samples.
    #[arg(long, default_value_t = 2)]
    pub delay: usize,
    /// More model orders to compare, as POLES,ZEROS,DELAY (repeatable).
    #[arg(long = "orders", value_name = "P,Z,D")]
    pub more_orders: Vec<String>,
    /// Share of the record kept back for validation, 0 to 0.9.
    #[arg(long, value_name = "SPLIT", default_value_t = 0.3)]
    pub validation_split: f64,
    /// Plot measured and simulated output to FILE: SVG or PNG, chosen by the extension.
    #[arg(long, value_name = "FILE.svg|png")]
    pub plot: Option<FigurePath>,
    /// Write the first orders' output-error model as the simulator's motor model (a
    /// `[robot]` table; `guidebot run --motor-model FILE` runs it).
    #[arg(long, value_name = "FILE.toml")]
    pub write_motor_model: Option<PathBuf>,
}

/// `guidebot plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The MCAP log of a run (`guidebot run --out`).
    #[arg(value_name = "RUN.mcap")]
    pub log: PathBuf,
    /// Where to write the figure: SVG or PNG, chosen by the extension.
    #[arg(long, short = 'o', value_name = "FILE.svg|png")]
    pub out: FigurePath,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn run_defaults_to_table2_test5() {
        let cli = Cli::try_parse_from(["guidebot", "run"]).expect("parses");
        let Command::Run(run) = cli.command else { panic!("not run") };
        assert_eq!(run.scenario, DEFAULT_SCENARIO);
        assert!(run.out.is_none() && !run.json && !run.require_success && !run.quiet);
        let cli = Cli::try_parse_from(["guidebot", "run", "-q"]).expect("parses");
        assert!(matches!(cli.command, Command::Run(RunArgs { quiet: true, .. })));
    }

    #[test]
    fn serve_defaults_to_the_museum_on_localhost() {
        let cli = Cli::try_parse_from(["guidebot", "serve"]).expect("parses");
        let Command::Serve(serve) = cli.command else { panic!("not serve") };
        assert_eq!((serve.venue.as_str(), serve.port, serve.speed), (DEFAULT_VENUE, 8080, 1.0));
        assert!(serve.bind.is_loopback());
    }

    #[test]
    fn overrides_and_varies_parse() {
        let cli = Cli::try_parse_from([
            "guidebot",
            "sweep",
            "paper-sim",
            "--runs",
            "4",
            "--vary",
            "config.alpha=0.2..0.6",
            "--set",
            "duration=30",
            "--seed",
            "7",
        ])
        .expect("parses");
        let Command::Sweep(sweep) = cli.command else { panic!("not sweep") };
        assert_eq!(sweep.runs, 4);
        assert_eq!(sweep.vary[0].key, "config.alpha");
        assert_eq!(sweep.scenario_args.overrides[0].key, "duration");
        assert_eq!(sweep.scenario_args.seed, Some(7));
    }

    #[test]
    fn bad_flags_are_usage_errors() {
        for args in [
            &["guidebot", "run", "--set", "novalue"][..],
            &["guidebot", "run", "--plot", "figure.pdf"],
            &["guidebot", "sweep", "paper-sim"],
            &["guidebot", "sweep", "paper-sim", "--runs", "0"],
            &["guidebot", "sweep", "paper-sim", "--runs", "2", "--vary", "config.alpha=0.6..0.2"],
            &["guidebot", "run", "--seed", "-1"],
            &["guidebot", "validate"],
            &["guidebot", "fly"],
            &["guidebot", "serve", "--speed", "0"],
            &["guidebot", "serve", "--speed", "1000"],
            &["guidebot", "serve", "--port", "70000"],
            &["guidebot", "serve", "--bind", "localhost:80"],
        ] {
            let e = Cli::try_parse_from(args).expect_err("rejected");
            assert_eq!(e.exit_code(), 2, "{args:?}");
        }
    }
}
