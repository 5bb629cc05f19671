//! Many seeded runs of one scenario in parallel, reported as events: the progress bar, the
//! CSV writer and the statistics each listen to the same finished runs.

use std::io::Write;
use std::path::{Path, PathBuf};

use guidebot_sim::{Metrics, Override, Scenario};
use serde::Serialize;

use crate::atomic_file::AtomicFile;
use crate::error::CliError;
use crate::interrupt::Interrupt;
use crate::parallel;
use crate::progress::Progress;
use crate::run::metrics_only;
use crate::vary::{self, Vary};
use guidebot_sim::stats::{median, percentile};

/// A sweep, resolved: the scenario with `--set` applied and what changes from run to run.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    /// The scenario every run starts from.
    pub scenario: Scenario,
    /// Seed of run 0; run `i` uses `base_seed + i`.
    pub base_seed: u64,
    /// How many runs.
    pub runs: usize,
    /// How many at once.
    pub jobs: usize,
    /// Fields drawn per run.
    pub varies: Vec<Vary>,
}

impl SweepPlan {
    /// The scenario of run `index`: its seed, and its draw of every varied field.
    pub fn scenario_of(&self, index: usize) -> Result<(Scenario, RunSetup), CliError> {
        let seed = self.base_seed + index as u64;
        let varied = vary::draw(&self.varies, seed);
        let seed_override = Override::new("seed", toml::Value::Integer(seed as i64));
        let scenario = self
            .scenario
            .with_overrides(varied.iter().cloned().chain([seed_override]))
            .map_err(|e| CliError::SweepRun { run: index, seed, message: e.to_string() })?;
        Ok((scenario, RunSetup { index, seed, varied }))
    }
}

/// Which run it is and what was drawn for it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSetup {
    /// Index of the run, from 0.
    pub index: usize,
    /// Its seed.
    pub seed: u64,
    /// The varied fields' values.
    pub varied: Vec<Override>,
}

/// A finished run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Which run.
    pub setup: RunSetup,
    /// How it went.
    pub metrics: Metrics,
}

/// Something that reports on a sweep.
pub trait SweepListener {
    /// A run finished (runs finish in any order).
    fn run_finished(&mut self, _record: &RunRecord) -> Result<(), CliError> {
        Ok(())
    }

    /// Every run finished. Not called if the sweep fails or is interrupted.
    fn finished(&mut self) -> Result<(), CliError> {
        Ok(())
    }
}

/// Runs every run of the plan, `plan.jobs` at a time, reporting each as it finishes.
pub fn sweep(
    plan: &SweepPlan,
    listeners: &mut [&mut dyn SweepListener],
    interrupt: &Interrupt,
) -> Result<(), CliError> {
    let job = |index| {
        let (scenario, setup) = plan.scenario_of(index)?;
        Ok(metrics_only(&scenario, interrupt)?.map(|metrics| RunRecord { setup, metrics }))
    };
    let report = |record: RunRecord| listeners.iter_mut().try_for_each(|l| l.run_finished(&record));
    parallel::run(plan.jobs, plan.runs, interrupt, job, report)?;
    listeners.iter_mut().try_for_each(|l| l.finished())
}

impl SweepListener for Progress {
    fn run_finished(&mut self, _record: &RunRecord) -> Result<(), CliError> {
        self.advance();
        Ok(())
    }

    fn finished(&mut self) -> Result<(), CliError> {
        self.finish();
        Ok(())
    }
}

/// Writes one CSV row per run, in run order, when the sweep is over.
pub struct CsvWriter {
    file: Option<AtomicFile>,
    path: PathBuf,
    keys: Vec<String>,
    records: Vec<RunRecord>,
}

impl CsvWriter {
    /// Starts the CSV file (it appears when the sweep finishes).
    pub fn create(path: &Path, varies: &[Vary]) -> Result<Self, CliError> {
        let file = AtomicFile::create(path).map_err(|e| CliError::output(path, e))?;
        Ok(Self {
            file: Some(file),
            path: path.to_path_buf(),
            keys: varies.iter().map(|v| v.key.clone()).collect(),
            records: Vec::new(),
        })
    }
}

/// The CSV header: the run, its varied fields, then every metric ([`Metrics::column_names`]).
fn csv_header(keys: &[String]) -> Vec<String> {
    let run = ["run", "seed"].map(String::from);
    run.into_iter().chain(keys.iter().cloned()).chain(Metrics::column_names()).collect()
}

/// One run's CSV row (numbers as Rust prints them: `inf` for an unbounded clearance, the
/// README's "Outputs" rule for CSV).
fn csv_row(r: &RunRecord) -> Vec<String> {
    let run = [r.setup.index.to_string(), r.setup.seed.to_string()];
    let varied = r.setup.varied.iter().map(|o| o.value.to_string());
    let metrics = r.metrics.values().map(|v| v.csv_field());
    run.into_iter().chain(varied).chain(metrics).collect()
}

/// The CSV file's text: the header and a row per record, quoted where a field needs it.
fn csv_text(keys: &[String], records: &[RunRecord]) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(csv_header(keys))?;
    for r in records {
        writer.write_record(csv_row(r))?;
    }
    writer.into_inner().map_err(|e| e.into_error().into())
}

impl SweepListener for CsvWriter {
    fn run_finished(&mut self, record: &RunRecord) -> Result<(), CliError> {
        self.records.push(record.clone());
        Ok(())
    }

    fn finished(&mut self) -> Result<(), CliError> {
        let Some(mut file) = self.file.take() else { return Ok(()) };
        self.records.sort_by_key(|r| r.setup.index);
        let text = csv_text(&self.keys, &self.records).map_err(std::io::Error::other);
        text.and_then(|text| file.write_all(&text))
            .and_then(|()| file.commit())
            .map_err(|e| CliError::output(&self.path, e))
    }
}

/// Median and worse-tail p95 of one quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// The median.
    pub median: Option<f64>,
    /// The value 95% of runs did at least as well as.
    pub p95: Option<f64>,
    /// The worst value.
    pub worst: Option<f64>,
}

impl Spread {
    /// The spread of values where more is worse (`higher_is_worse`) or less is.
    fn of(values: &[f64], higher_is_worse: bool) -> Self {
        // Where less is worse, the worse tail of the values is the upper tail of their negation.
        let sign = if higher_is_worse { 1.0 } else { -1.0 };
        let signed: Vec<f64> = values.iter().map(|x| sign * x).collect();
        Self {
            median: median(values),
            p95: percentile(&signed, 95.0).map(|x| sign * x),
            worst: percentile(&signed, 100.0).map(|x| sign * x),
        }
    }
}

/// A sweep's statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepStats {
    /// The scenario's name.
    pub scenario: String,
    /// Runs finished.
    pub runs: usize,
    /// Seeds used: `base_seed .. base_seed + runs`.
    pub base_seed: u64,
    /// The varied fields, as given.
    pub varied: Vec<String>,
    /// Whether the seed changes a run (the scenario has noise); without noise or varied
    /// fields every run is the same.
    pub random: bool,
    /// Runs that succeeded, judged on the true position (`Metrics::success`).
    pub success: usize,
    /// Runs that truly reached the goal (`Metrics::reached`).
    pub reached: usize,
    /// Runs whose navigator believes it reached the goal (`Metrics::believed_reached`).
    pub believed_reached: usize,
    /// Runs whose navigator gave up.
    pub blocked: usize,
    /// Runs with at least one collision.
    pub collided: usize,
    /// `success / runs`.
    pub success_rate: f64,
    /// `collided / runs`.
    pub collision_rate: f64,
    /// Time to goal over the runs that succeeded, s.
    pub time: Spread,
    /// Final error over all runs, m.
    pub final_error: Spread,
    /// Minimum clearance over all runs, m: infinite (`inf` in the table, `null` in JSON) when
    /// nothing came within 2 m.
    pub min_clearance: Spread,
}

/// Collects the runs and prints the statistics when the sweep is over.
pub struct StatsTable<'w> {
    out: &'w mut dyn Write,
    json: bool,
    scenario: String,
    base_seed: u64,
    varied: Vec<String>,
    random: bool,
    metrics: Vec<Metrics>,
}

impl<'w> StatsTable<'w> {
    /// Statistics of a sweep of `plan`, printed as a table or as JSON.
    pub fn new(out: &'w mut dyn Write, json: bool, plan: &SweepPlan) -> Self {
        Self {
            out,
            json,
            scenario: plan.scenario.name.clone(),
            base_seed: plan.base_seed,
            varied: plan.varies.iter().map(|v| v.to_string()).collect(),
            random: plan.scenario.is_random(),
            metrics: Vec::new(),
        }
    }

    /// The statistics of the runs so far.
    pub fn stats(&self) -> SweepStats {
        let runs = self.metrics.len();
        let count = |keep: fn(&Metrics) -> bool| self.metrics.iter().filter(|m| keep(m)).count();
        let success = count(|m| m.success);
        let collided = count(|m| m.collisions > 0);
        let rate = |n: usize| if runs == 0 { 0.0 } else { n as f64 / runs as f64 };
        let times: Vec<f64> = self.metrics.iter().filter(|m| m.success).map(|m| m.time).collect();
        let errors: Vec<f64> = self.metrics.iter().map(|m| f64::from(m.final_error)).collect();
        let clearances: Vec<f64> =
            self.metrics.iter().map(|m| f64::from(m.min_clearance)).collect();
        SweepStats {
            scenario: self.scenario.clone(),
            runs,
            base_seed: self.base_seed,
            varied: self.varied.clone(),
            random: self.random,
            success,
            reached: count(|m| m.reached),
            believed_reached: count(|m| m.believed_reached),
            blocked: count(|m| m.blocked.is_some()),
            collided,
            success_rate: rate(success),
            collision_rate: rate(collided),
            time: Spread::of(&times, true),
            final_error: Spread::of(&errors, true),
            min_clearance: Spread::of(&clearances, false),
        }
    }
}

impl SweepListener for StatsTable<'_> {
    fn run_finished(&mut self, record: &RunRecord) -> Result<(), CliError> {
        self.metrics.push(record.metrics);
        Ok(())
    }

    fn finished(&mut self) -> Result<(), CliError> {
        let stats = self.stats();
        let text = if self.json {
            let mut json =
                serde_json::to_string(&stats).map_err(|e| CliError::output("stdout", e))?;
            json.push('\n');
            json
        } else {
            table(&stats)
        };
        self.out.write_all(text.as_bytes()).map_err(|e| CliError::output("stdout", e))
    }
}

/// The statistics as a table.
fn table(s: &SweepStats) -> String {
    let last_seed = s.base_seed + s.runs.saturating_sub(1) as u64;
    let mut lines =
        vec![format!("{}: {} runs, seeds {}..={}", s.scenario, s.runs, s.base_seed, last_seed)];
    if !s.varied.is_empty() {
        lines.push(format!("varying {}", s.varied.join(", ")));
    } else if !s.random {
        lines.push(
            "note: the scenario has no noise, so every seed gives the same run; add some \
             (--set faults.sensors.ir_noise=0.02) or draw a field (--vary key=lo..hi)"
                .to_owned(),
        );
    }
    lines.push(String::new());
    let percent = |rate: f64, n: usize| format!("{:.1}% ({n} of {})", 100.0 * rate, s.runs);
    let share = |n: usize| if s.runs == 0 { 0.0 } else { n as f64 / s.runs as f64 };
    lines.push(format!(
        "  {:<22}{} judged on the true position",
        "success rate",
        percent(s.success_rate, s.success)
    ));
    let reached = percent(share(s.reached), s.reached);
    lines.push(format!("  {:<22}{reached} on the true position", "reached the goal"));
    let believed = percent(share(s.believed_reached), s.believed_reached);
    lines.push(format!("  {:<22}{believed}", "navigator believed"));
    lines.push(format!("  {:<22}{}", "blocked", percent(share(s.blocked), s.blocked)));
    lines.push(format!("  {:<22}{}", "collision rate", percent(s.collision_rate, s.collided)));
    lines.push(String::new());
    lines.push(format!("  {:<22}{:>10}{:>10}{:>10}", "", "median", "p95", "worst"));
    let cell = |x: Option<f64>, unit: &str, digits: usize| match x {
        Some(x) if x.is_finite() => format!("{x:.digits$} {unit}"),
        Some(x) => x.to_string(),
        None => "-".to_owned(),
    };
    let rows = [
        (format!("time to goal ({} runs)", s.success), &s.time, "s", 2),
        ("final error".to_owned(), &s.final_error, "m", 3),
        ("min clearance".to_owned(), &s.min_clearance, "m", 3),
    ];
    for (name, spread, unit, digits) in rows {
        lines.push(format!(
            "  {name:<22}{:>10}{:>10}{:>10}",
            cell(spread.median, unit, digits),
            cell(spread.p95, unit, digits),
            cell(spread.worst, unit, digits)
        ));
    }
    lines.push(String::new());
    lines.push(
        "  p95 is the worse tail: 95% of runs did at least this well (for clearance, the 5th percentile)"
            .to_owned(),
    );
    let mut text = lines.join("\n");
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use guidebot_core::Behavior;

    use super::*;

    fn plan(runs: usize, varies: &[&str]) -> SweepPlan {
        let scenario = Scenario::builtin("table2-test5")
            .and_then(|s| s.with_overrides(["duration=0.3".parse().expect("valid")]))
            .expect("valid");
        SweepPlan {
            scenario,
            base_seed: 40,
            runs,
            jobs: 2,
            varies: varies.iter().map(|v| v.parse().expect("valid")).collect(),
        }
    }

    #[derive(Default)]
    struct Collect(Vec<RunRecord>, bool);

    impl SweepListener for Collect {
        fn run_finished(&mut self, record: &RunRecord) -> Result<(), CliError> {
            self.0.push(record.clone());
            Ok(())
        }

        fn finished(&mut self) -> Result<(), CliError> {
            self.1 = true;
            Ok(())
        }
    }

    #[test]
    fn every_run_is_reported_with_its_seed_and_draws() {
        let plan = plan(5, &["config.alpha=0.2..0.6"]);
        let mut collect = Collect::default();
        sweep(&plan, &mut [&mut collect], &Interrupt::new()).expect("sweeps");
        assert!(collect.1);
        let mut records = collect.0;
        records.sort_by_key(|r| r.setup.index);
        let seeds: Vec<u64> = records.iter().map(|r| r.setup.seed).collect();
        assert_eq!(seeds, [40, 41, 42, 43, 44]);
        for r in &records {
            let alpha = r.setup.varied[0].value.as_float().expect("float");
            assert!((0.2..0.6).contains(&alpha));
            // Each run is the run `guidebot run --seed` would make with the same values.
            let (scenario, setup) = plan.scenario_of(r.setup.index).expect("valid");
            assert_eq!(setup, r.setup);
            assert_eq!(scenario.seed, r.setup.seed);
            assert_eq!(scenario.config.alpha, alpha as f32);
        }
    }

    #[test]
    fn a_run_the_scenario_rejects_fails_the_sweep() {
        let plan = plan(3, &["config.goal_radius=-2..-1"]);
        let mut collect = Collect::default();
        let e = sweep(&plan, &mut [&mut collect], &Interrupt::new()).expect_err("rejected");
        assert!(matches!(e, CliError::SweepRun { .. }), "{e}");
        assert!(!collect.1, "a failed sweep does not finish its listeners");
    }

    #[test]
    fn an_interrupted_sweep_writes_no_csv() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("runs.csv");
        let plan = plan(3, &[]);
        let mut csv = CsvWriter::create(&path, &plan.varies).expect("created");
        let interrupt = Interrupt::new();
        interrupt.set();
        let e = sweep(&plan, &mut [&mut csv], &interrupt).expect_err("interrupted");
        assert!(matches!(e, CliError::Interrupted));
        drop(csv);
        assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 0);
    }

    fn record(index: usize, reached: bool, time: f64, collisions: u32) -> RunRecord {
        RunRecord {
            setup: RunSetup { index, seed: index as u64, varied: Vec::new() },
            metrics: Metrics {
                success: reached,
                reached,
                believed_reached: reached,
                blocked: None,
                waypoints_passed: 0,
                waypoints_visited: 0,
                time,
                path_length: 1.0,
                final_error: index as f32 / 100.0,
                estimate_error: 0.0,
                min_clearance: 0.5 - index as f32 / 100.0,
                collisions,
                behavior_switches: 0,
                longest_stop: 0.0,
                time_in: [0.0; Behavior::ALL.len()],
                ticks: 10,
            },
        }
    }

    #[test]
    fn statistics_of_twenty_runs() {
        let plan = plan(20, &[]);
        let mut out = Vec::new();
        let mut table = StatsTable::new(&mut out, false, &plan);
        for i in 0..20 {
            table.run_finished(&record(i, i != 7, 10.0 + i as f64, u32::from(i == 3))).expect("ok");
        }
        let s = table.stats();
        assert_eq!((s.reached, s.believed_reached, s.collided), (19, 19, 1));
        assert_eq!((s.success_rate, s.collision_rate), (0.95, 0.05));
        // Time over the 19 that reached: 10..=29 without 17, so the tenth is 20.
        assert_eq!(s.time.median, Some(20.0));
        assert_eq!(s.time.worst, Some(29.0));
        assert_eq!(s.final_error.p95, Some(f64::from(18.0_f32 / 100.0)));
        // Clearance: lower is worse; 19 of the 20 runs kept at least p95.
        let clearance = |i: usize| Some(f64::from(0.5 - i as f32 / 100.0));
        assert_eq!(s.min_clearance.worst, clearance(19));
        assert_eq!(s.min_clearance.p95, clearance(18));
        table.finished().expect("printed");
        let text = String::from_utf8(out).expect("utf-8");
        assert!(text.contains("success rate          95.0% (19 of 20)"), "{text}");
        assert!(text.contains("time to goal (19 runs)"), "{text}");
        assert!(text.contains("note: the scenario has no noise"), "{text}");
    }

    /// The CSV's columns are the metrics' one schema, after the run and its varied fields;
    /// a field that needs quoting (a varied array) is quoted.
    #[test]
    fn the_csv_columns_are_the_metrics_schema() {
        let keys = ["config.alpha".to_owned()];
        let header = csv_header(&keys);
        // The column order is a file format users' scripts read: spelt out here.
        let expected = "run,seed,config.alpha,reached,believed_reached,success,blocked,\
            waypoints_passed,waypoints_visited,time,path_length,final_error,estimate_error,\
            min_clearance,collisions,behavior_switches,longest_stop,ticks,time_in_go-to-goal,\
            time_in_blended,time_in_avoid-obstacles,time_in_follow-wall-left,\
            time_in_follow-wall-right,time_in_unsafe,time_in_double-unsafe,time_in_escape,\
            time_in_at-goal,time_in_blocked";
        assert_eq!(header.join(","), expected);
        let mut r = record(0, true, 5.0, 0);
        assert_eq!(csv_row(&r).len(), header.len() - 1, "no varied field in the record");
        r.setup.varied = vec!["config.alpha=[1, 2]".parse().expect("an override")];
        let text = String::from_utf8(csv_text(&keys, &[r]).expect("CSV")).expect("utf-8");
        let row = text.lines().nth(1).expect("a row");
        assert!(row.starts_with("0,") && row.contains(",\"[1, 2]\","), "{row}");
    }

    /// The README's rule for infinities: `inf` in text and CSV, `null` in JSON.
    #[test]
    fn an_infinite_clearance_is_inf_in_text_and_csv_and_null_in_json() {
        let mut open = record(0, true, 5.0, 0);
        open.metrics.min_clearance = f32::INFINITY;
        let header = csv_header(&[]);
        let column = header.iter().position(|c| c == "min_clearance").expect("a column");
        assert_eq!(csv_row(&open)[column], "inf");
        assert_eq!("inf".parse::<f32>(), Ok(f32::INFINITY), "and it reads back");

        let plan = plan(1, &[]);
        let printed = |json: bool| {
            let mut out = Vec::new();
            let mut table = StatsTable::new(&mut out, json, &plan);
            table.run_finished(&open).expect("ok");
            table.finished().expect("printed");
            String::from_utf8(out).expect("utf-8")
        };
        let text = printed(false);
        let row = text.lines().find(|l| l.contains("min clearance")).expect("a row");
        assert_eq!(
            row.split_whitespace().collect::<Vec<_>>(),
            ["min", "clearance", "inf", "inf", "inf"]
        );
        let v: serde_json::Value = serde_json::from_str(&printed(true)).expect("JSON");
        assert_eq!(v["min_clearance"]["median"], serde_json::Value::Null, "{v}");
        assert_eq!(v["final_error"]["median"], 0.0, "finite values stay numbers");
    }

    #[test]
    fn a_sweep_says_when_seeds_change_nothing() {
        let printed = |plan: &SweepPlan| {
            let mut out = Vec::new();
            StatsTable::new(&mut out, false, plan).finished().expect("printed");
            String::from_utf8(out).expect("utf-8").contains("every seed gives the same run")
        };
        let mut noisy = plan(2, &[]);
        noisy.scenario = noisy
            .scenario
            .with_overrides(["faults.sensors.ir_noise=0.02".parse().expect("valid")])
            .expect("valid");
        assert!(printed(&plan(2, &[])));
        assert!(!printed(&noisy));
        assert!(!printed(&plan(2, &["config.alpha=0.2..0.6"])));
    }

    #[test]
    fn csv_has_a_row_per_run_in_order() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("runs.csv");
        let vary: Vary = "config.alpha=0.2..0.6".parse().expect("valid");
        let mut csv = CsvWriter::create(&path, std::slice::from_ref(&vary)).expect("created");
        for i in [2, 0, 1] {
            let mut r = record(i, true, 5.0, 0);
            r.setup.varied = vary::draw(std::slice::from_ref(&vary), i as u64);
            csv.run_finished(&r).expect("ok");
        }
        assert!(!path.exists());
        csv.finished().expect("written");
        let text = std::fs::read_to_string(&path).expect("read");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(
            lines[0].starts_with("run,seed,config.alpha,reached,believed_reached,success,blocked,"),
            "{}",
            lines[0]
        );
        let header = lines[0].split(',').count();
        for (i, line) in lines[1..].iter().enumerate() {
            assert!(line.starts_with(&format!("{i},{i},0.")), "{line}");
            assert_eq!(line.split(',').count(), header);
        }
    }
}
