//! A suite's runs in parallel, and what is made of them: the table per family, the failures,
//! the CSV and JSON rows. The worlds, the rows and the families' figures are the simulator's
//! (`guidebot_sim::suite`).

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use guidebot_sim::suite::{FamilyStats, Row};

use crate::atomic_file::AtomicFile;
use crate::error::CliError;
use crate::interrupt::Interrupt;
use crate::parallel;
use crate::plan::SuiteCommand;
use crate::progress::Progress;
use crate::run::metrics_only;

/// Runs every world of the suite, `command.jobs` at a time; the rows in the worlds' order.
pub fn run(command: &SuiteCommand, interrupt: &Interrupt) -> Result<Vec<Row>, CliError> {
    let progress = Progress::new(command.worlds.len(), command.progress);
    let mut rows: Vec<Option<Row>> = vec![None; command.worlds.len()];
    let job = |index: usize| {
        let world = &command.worlds[index];
        let scenario = world.load(&command.overrides)?;
        let metrics = metrics_only(&scenario, interrupt)?;
        Ok(metrics.map(|m| (index, Row::new(world.family(), &scenario, &m))))
    };
    let report = |(index, row): (usize, Row)| {
        rows[index] = Some(row);
        progress.advance();
        Ok(())
    };
    parallel::run(command.jobs, command.worlds.len(), interrupt, job, report)?;
    progress.finish();
    Ok(rows.into_iter().flatten().collect())
}

/// A file that appears, complete, only when [`commit`](Self::commit)ted: the CSV or JSON rows.
pub struct RowsFile {
    file: AtomicFile,
    path: PathBuf,
}

impl RowsFile {
    /// Starts the file (made before the runs, so a path that cannot be written fails at once).
    pub fn create(path: &Path) -> Result<Self, CliError> {
        let file = AtomicFile::create(path).map_err(|e| CliError::output(path, e))?;
        Ok(Self { file, path: path.to_path_buf() })
    }

    /// Writes `text` and links the file in.
    pub fn commit(mut self, text: &str) -> Result<(), CliError> {
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.commit())
            .map_err(|e| CliError::output(&self.path, e))
    }
}

/// The rows as CSV, a header first.
pub fn csv(rows: &[Row]) -> String {
    let mut text = Row::csv_header();
    text.push('\n');
    for row in rows {
        text.push_str(&row.csv());
        text.push('\n');
    }
    text
}

/// The rows as a JSON array, one object per line.
pub fn json(rows: &[Row]) -> Result<String, CliError> {
    let lines = rows
        .iter()
        .map(serde_json::to_string)
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::output("the JSON rows", e))?;
    Ok(format!("[\n{}\n]\n", lines.join(",\n")))
}

/// The table per family, then the failures, each as `guidebot run` takes it (`reruns[i]` for
/// `rows[i]`).
pub fn report(
    command: &SuiteCommand,
    stats: &[FamilyStats],
    rows: &[Row],
    reruns: &[String],
) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "suite: {} runs from {}", rows.len(), command.sources.join(" "));
    let overrides: Vec<String> = command.overrides.iter().map(|o| format!("--set {o}")).collect();
    if !overrides.is_empty() {
        let _ = writeln!(t, "with {}", overrides.join(" "));
    }
    t.push('\n');
    family_table(&mut t, stats);
    let failed: Vec<(&Row, &String)> =
        rows.iter().zip(reruns).filter(|(r, _)| !r.success).collect();
    if failed.is_empty() {
        t.push_str("\nno failures\n");
        return t;
    }
    let again =
        if overrides.is_empty() { String::new() } else { format!(" {}", overrides.join(" ")) };
    let count = match failed.len() {
        1 => "1 failure".to_owned(),
        n => format!("{n} failures"),
    };
    let _ = writeln!(t, "\n{count} (run one again with `guidebot run NAME{again}`):");
    let width = failed.iter().map(|(_, name)| name.len()).max().unwrap_or(0);
    for (row, name) in failed {
        let _ = writeln!(t, "  {name:<width$}  {}", row.failure.as_deref().unwrap_or("failed"));
    }
    t
}

/// The table of the families (one line each) and its notes, appended to `t`.
fn family_table(t: &mut String, stats: &[FamilyStats]) {
    let barn = stats.iter().any(|s| s.barn_score.is_some());
    let width = stats.iter().map(|s| s.family.len()).chain([6]).max().unwrap_or(6);
    let mut header = format!(
        "{:<width$}  {:>6}  {:>7}  {:>7}  {:>7}  {:>7}  {:>9}  {:>8}  {:>8}  {:>8}  {:>8}",
        "family",
        "worlds",
        "success",
        "contact",
        "blocked",
        "timeout",
        "time mean",
        "median",
        "path/ref",
        "error",
        "p95"
    );
    if barn {
        header.push_str(&format!("  {:>10}  {:>11}", "BARN score", "robot score"));
    }
    let _ = writeln!(t, "{}", header.trim_end());
    let cell = |x: Option<f64>, unit: &str, digits: usize| match x {
        Some(x) => format!("{x:.digits$}{unit}"),
        None => "-".to_owned(),
    };
    for s in stats {
        let mut line = format!(
            "{:<width$}  {:>6}  {:>6.1}%  {:>7}  {:>7}  {:>7}  {:>9}  {:>8}  {:>8}  {:>8}  {:>8}",
            s.family,
            s.worlds,
            100.0 * s.success_rate,
            s.contacts,
            s.blocked,
            s.timeouts,
            cell(s.time_mean, " s", 1),
            cell(s.time_median, " s", 1),
            cell(s.path_ratio_mean, "", 2),
            cell(s.final_error_median, " m", 2),
            cell(s.final_error_p95, " m", 2),
        );
        if barn {
            line.push_str(&format!(
                "  {:>10}  {:>11}",
                cell(s.barn_score, "", 4),
                cell(s.barn_score_robot, "", 4)
            ));
        }
        let _ = writeln!(t, "{line}");
    }
    t.push_str(
        "\ntime: of the successes; path/ref: path length over the reference length, mean of the\n\
         successes; error: the final true distance to the goal, median and 95th percentile of all runs\n",
    );
    if barn {
        t.push_str(
            "BARN score: t_opt / clip(t, 2 t_opt, 8 t_opt) of a success (0 of a failure), mean of the\n\
             worlds, with t_opt = reference length / 2 m/s (robot score: / 0.45 m/s)\n",
        );
    }
}
