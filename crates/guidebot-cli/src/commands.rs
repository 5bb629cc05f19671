//! Carrying out a plan: each command wires its listeners to a run or a sweep, or does its
//! one small job, and says which exit code it ends with.

use std::io::Write;

use guidebot_sim::generate::{self, Family, GeneratedWorld};
use guidebot_sim::{Problem, Scenario};
use rayon::prelude::*;

use crate::args::{DEFAULT_SCENARIO, PlotArgs};
use crate::atomic_file::AtomicFile;
use crate::background::Background;
use crate::error::CliError;
use crate::exit_codes;
use crate::interrupt::Interrupt;
use crate::live::Pacer;
use crate::mcap_log::Publisher;
use crate::plan::{GenerateCommand, Plan, RunPlan, ServePlan, SuiteCommand, SweepCommand};
use crate::plot::{FigureRecorder, read_log, write_figure};
use crate::progress::Progress;
use crate::run::{self, RunListener};
use crate::suite::{self, RowsFile};
use crate::summary::Summary;
use crate::sweep::{self, CsvWriter, StatsTable, SweepListener};

/// Carries out a plan, printing to `out`; returns the exit code.
pub fn execute(plan: Plan, out: &mut dyn Write, interrupt: &Interrupt) -> Result<u8, CliError> {
    match plan {
        Plan::Run(plan) => run(plan, out, interrupt),
        Plan::List => list(out),
        Plan::Families => families(out),
        Plan::Generate(command) => generate(&command, out, interrupt),
        Plan::Suite(command) => run_suite(&command, out, interrupt),
        Plan::Validate(files) => validate(&files, out),
        Plan::Sweep(command) => sweep(command, out, interrupt),
        Plan::Plot(args) => plot(&args, out),
        Plan::Serve(plan) => serve(plan, out, interrupt),
        Plan::Sysid(args) => crate::sysid::run(&args, out),
    }
}

fn stdout_error(e: std::io::Error) -> CliError {
    CliError::output("stdout", e)
}

fn run(plan: RunPlan, out: &mut dyn Write, interrupt: &Interrupt) -> Result<u8, CliError> {
    let scenario = &plan.scenario;
    eprint!("{}", warnings(scenario.origin(), scenario.warnings(), "warning: "));
    // Outputs are created before the run: a path that cannot be written, or an address that
    // cannot be listened on, fails at once. The log and the live view are one publisher,
    // encoding (and compressing) on a thread of its own while the run goes on.
    let mut waiter = None;
    let mut publisher = None;
    if plan.log.is_some() || plan.live.is_some() {
        let topics = Publisher::create(scenario, plan.log.as_deref(), plan.live.as_ref())?;
        if let (Some(live), Some(options)) = (topics.live(), &plan.live) {
            let url = live.url();
            let wait = if options.wait { "; the run starts when a viewer subscribes" } else { "" };
            eprintln!(
                "live view at {url} (Foxglove: Open connection > Foxglove WebSocket > {url}), \
                 {}x real time{wait}; Ctrl-C stops it",
                options.speed
            );
            waiter = options.wait.then(|| live.waiter());
        }
        // A live view is sent each tick as it happens, not in batches.
        let spawned = if plan.live.is_some() {
            Background::spawn_batching(topics, 1)
        } else {
            Background::spawn(topics)
        };
        let label = plan.log.clone().unwrap_or_else(|| "the live view".into());
        publisher = Some(spawned.map_err(|e| CliError::output(label, e))?);
    }
    let mut figure =
        plan.plot.clone().map(|path| FigureRecorder::new(scenario, path)).transpose()?;
    let plot_path = plan.plot.as_ref().map(|p| p.path.clone());
    let mut summary = Summary::new(out, plan.format, scenario, plan.log.clone(), plot_path);
    // The pacer goes first: it holds each tick back until it is due, then the others have it.
    let mut pacer = plan.live.map(|live| Pacer::new(live.speed, interrupt));
    let mut listeners: Vec<&mut dyn RunListener> = Vec::new();
    if let Some(pacer) = pacer.as_mut() {
        listeners.push(pacer);
    }
    if let Some(publisher) = publisher.as_mut() {
        listeners.push(publisher);
    }
    if let Some(figure) = figure.as_mut() {
        listeners.push(figure);
    }
    listeners.push(&mut summary);
    if let Some(waiter) = waiter {
        waiter.wait(interrupt)?;
    }
    let progress = Progress::simulated(scenario.duration, plan.progress);
    let metrics = run::run_showing(scenario, &mut listeners, interrupt, &progress)?;
    Ok(if plan.require_success && !metrics.success {
        exit_codes::GOAL_NOT_REACHED
    } else {
        exit_codes::OK
    })
}

fn list(out: &mut dyn Write) -> Result<u8, CliError> {
    let mut text = String::from("Built-in scenarios (`guidebot run NAME`; files: scenarios/):\n");
    let width = Scenario::names().map(str::len).max().unwrap_or(0);
    for name in Scenario::names() {
        let description = Scenario::builtin(name)?.description;
        let default = if name == DEFAULT_SCENARIO { " (the default)" } else { "" };
        text.push_str(&format!("  {name:<width$}  {description}{default}\n"));
    }
    out.write_all(text.as_bytes()).map_err(stdout_error)?;
    Ok(exit_codes::OK)
}

fn families(out: &mut dyn Write) -> Result<u8, CliError> {
    let mut text = String::from("World families (`guidebot generate FAMILY --out DIR`):\n");
    let width = Family::ALL.iter().map(|f| f.name().len()).max().unwrap_or(0);
    for family in Family::ALL {
        text.push_str(&format!("  {:<width$}  {}\n", family.name(), family.description()));
    }
    out.write_all(text.as_bytes()).map_err(stdout_error)?;
    Ok(exit_codes::OK)
}

/// Every world is made before any file is written: a world that cannot be made, or Ctrl-C,
/// leaves the folder as it was.
fn generate(
    command: &GenerateCommand,
    out: &mut dyn Write,
    interrupt: &Interrupt,
) -> Result<u8, CliError> {
    let worlds = command
        .seeds
        .clone()
        .into_par_iter()
        .map(|seed| {
            interrupt.check()?;
            Ok((seed, generate::generate(command.family, seed, &command.params)?))
        })
        .collect::<Result<Vec<(u64, GeneratedWorld)>, CliError>>()?;
    interrupt.check()?;
    std::fs::create_dir_all(&command.out).map_err(|e| CliError::output(&command.out, e))?;
    let width = worlds.iter().map(|(_, w)| w.name.len()).max().unwrap_or(0);
    for (seed, world) in &worlds {
        let path = command.path_of(*seed);
        let mut file = AtomicFile::create(&path).map_err(|e| CliError::output(&path, e))?;
        file.write_all(world.toml.as_bytes())
            .and_then(|()| file.commit())
            .map_err(|e| CliError::output(&path, e))?;
        writeln!(
            out,
            "{:<width$}  reference {:>7.3} m  time limit {:>6.1} s  {}",
            world.name,
            world.reference_length,
            world.time_limit(),
            path.display()
        )
        .map_err(stdout_error)?;
    }
    Ok(exit_codes::OK)
}

/// Nothing is written unless every run is done: the files appear complete or not at all.
fn run_suite(
    command: &SuiteCommand,
    out: &mut dyn Write,
    interrupt: &Interrupt,
) -> Result<u8, CliError> {
    let csv = command.csv.as_deref().map(RowsFile::create).transpose()?;
    let json = command.json.as_deref().map(RowsFile::create).transpose()?;
    for world in &command.worlds {
        eprint!("{}", warnings(&world.rerun(), world.warnings(), "warning: "));
    }
    let rows = suite::run(command, interrupt)?;
    let stats = guidebot_sim::suite::families(&rows);
    let reruns: Vec<String> = command.worlds.iter().map(|w| w.rerun()).collect();
    let text = suite::report(command, &stats, &rows, &reruns);
    if let Some(file) = csv {
        file.commit(&suite::csv(&rows))?;
    }
    if let Some(file) = json {
        file.commit(&suite::json(&rows)?)?;
    }
    out.write_all(text.as_bytes()).map_err(stdout_error)?;
    let short =
        command.min_success.is_some_and(|least| stats.iter().any(|s| s.success_rate < least));
    Ok(if short { exit_codes::GOAL_NOT_REACHED } else { exit_codes::OK })
}

fn validate(files: &[String], out: &mut dyn Write) -> Result<u8, CliError> {
    let (mut bad, mut problems) = (0, 0);
    let mut text = String::new();
    for file in files {
        match Scenario::load(file) {
            Ok(scenario) => {
                text.push_str(&format!("{file}: ok ({})\n", scenario.name));
                text.push_str(&warnings("", scenario.warnings(), "  warning: "));
            }
            Err(e) => {
                bad += 1;
                problems += e.problems.len();
                text.push_str(&format!("{e}\n"));
            }
        }
    }
    if bad == 0 {
        let are = if files.len() == 1 { "file is" } else { "files are" };
        text.push_str(&format!("{} {are} valid\n", files.len()));
    } else {
        let s = |n: usize| if n == 1 { "" } else { "s" };
        text.push_str(&format!(
            "{problems} problem{} in {bad} of {} file{}\n",
            s(problems),
            files.len(),
            s(files.len())
        ));
    }
    out.write_all(text.as_bytes()).map_err(stdout_error)?;
    Ok(if bad == 0 { exit_codes::OK } else { exit_codes::BAD_INPUT })
}

fn sweep(
    command: SweepCommand,
    out: &mut dyn Write,
    interrupt: &Interrupt,
) -> Result<u8, CliError> {
    let plan = &command.plan;
    eprint!("{}", warnings(plan.scenario.origin(), plan.scenario.warnings(), "warning: "));
    let mut csv =
        command.csv.as_deref().map(|path| CsvWriter::create(path, &plan.varies)).transpose()?;
    let mut progress = Progress::new(plan.runs, true);
    let mut table = StatsTable::new(out, command.json, plan);
    let mut listeners: Vec<&mut dyn SweepListener> = vec![&mut progress];
    if let Some(csv) = csv.as_mut() {
        listeners.push(csv);
    }
    listeners.push(&mut table);
    sweep::sweep(plan, &mut listeners, interrupt)?;
    let all_succeeded = table.stats().success == plan.runs;
    Ok(if command.require_success && !all_succeeded {
        exit_codes::GOAL_NOT_REACHED
    } else {
        exit_codes::OK
    })
}

fn plot(args: &PlotArgs, out: &mut dyn Write) -> Result<u8, CliError> {
    let file =
        AtomicFile::create(&args.out.path).map_err(|e| CliError::output(&args.out.path, e))?;
    let figure = read_log(&args.log)?;
    write_figure(&figure, &args.out, file)?;
    writeln!(out, "{}: {} ({})", args.out, figure.title, figure.outcome()).map_err(stdout_error)?;
    Ok(exit_codes::OK)
}

/// Serves the kiosk until Ctrl-C, which ends it normally (exit 0).
fn serve(plan: ServePlan, out: &mut dyn Write, interrupt: &Interrupt) -> Result<u8, CliError> {
    let venue = std::sync::Arc::new(plan.venue);
    let robot = guidebot_kiosk::SimRobot::new(&venue)
        .map_err(|e| CliError::Argument(format!("{}: {e}", venue.origin())))?;
    let guide = guidebot_kiosk::Guide::new(venue.clone(), Box::new(robot), plan.speed);
    let mut printed = Ok(());
    guidebot_kiosk::serve_until(
        plan.addr,
        guide,
        |addr| {
            printed = writeln!(
                out,
                "{}: the kiosk is at http://{addr}/ (the robot at {}x real time); Ctrl-C stops it",
                guidebot_sim::scenario::printable(&venue.name),
                plan.speed
            )
            .and_then(|()| out.flush());
        },
        || interrupt.is_set(),
    )
    .map_err(|source| CliError::Serve { addr: plan.addr, source })?;
    printed.map_err(stdout_error)?;
    Ok(exit_codes::OK)
}

/// A scenario's warnings as lines starting with `prefix` and `origin` (unless empty), one per
/// message with the fields it applies to, so a world with many display-only keys is told
/// about them once.
fn warnings(origin: &str, warnings: &[Problem], prefix: &str) -> String {
    let origin = if origin.is_empty() { String::new() } else { format!("{origin}: ") };
    let mut messages: Vec<(&str, Vec<&str>)> = Vec::new();
    for w in warnings {
        match messages.iter_mut().find(|(message, _)| *message == w.message) {
            Some((_, fields)) => fields.push(&w.field),
            None => messages.push((&w.message, vec![&w.field])),
        }
    }
    messages
        .iter()
        .map(|(message, fields)| format!("{prefix}{origin}{}: {message}\n", fields.join(", ")))
        .collect()
}
