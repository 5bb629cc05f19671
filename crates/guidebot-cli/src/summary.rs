//! The summary of a run, printed when it finishes: readable text, or one JSON object.

use std::io::Write;
use std::path::PathBuf;

use guidebot_core::Behavior;
use guidebot_sim::{Failure, Metrics, Scenario};
use serde::Serialize;

use crate::error::CliError;
use crate::run::RunListener;

/// How the summary is printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Aligned text for people.
    Text,
    /// One JSON object on one line.
    Json,
}

/// Prints a run's summary when it finishes.
pub struct Summary<'w> {
    out: &'w mut dyn Write,
    format: Format,
    run: RunInfo,
}

/// What the summary says about the run besides its metrics.
#[derive(Debug, Clone, Serialize)]
struct RunInfo {
    scenario: String,
    description: String,
    origin: String,
    seed: u64,
    overrides: Vec<String>,
    waypoints: usize,
    /// Robots in the world; the metrics are the first one's.
    robots: usize,
    duration: f32,
    log: Option<PathBuf>,
    plot: Option<PathBuf>,
}

/// The JSON summary: the run, why it failed, then every metric as [`Metrics`] serializes
/// it (infinite numbers are `null`, as JSON has no infinity; see the README's "Outputs").
#[derive(Serialize)]
struct Report<'a> {
    #[serde(flatten)]
    run: &'a RunInfo,
    /// Why the run failed (`contact`, `blocked(boxed)`, `timeout`, ...), `null` for a success.
    failure: Option<String>,
    #[serde(flatten)]
    metrics: &'a Metrics,
}

impl<'w> Summary<'w> {
    /// A summary of a run of `scenario`, naming the files it writes.
    pub fn new(
        out: &'w mut dyn Write,
        format: Format,
        scenario: &Scenario,
        log: Option<PathBuf>,
        plot: Option<PathBuf>,
    ) -> Self {
        let run = RunInfo {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            origin: scenario.origin().to_owned(),
            seed: scenario.seed,
            overrides: scenario.overrides().iter().map(|o| o.to_string()).collect(),
            waypoints: scenario.waypoints.len(),
            robots: 1 + scenario.robots.len(),
            duration: scenario.duration,
            log,
            plot,
        };
        Self { out, format, run }
    }

    fn json(&self, m: &Metrics) -> serde_json::Result<String> {
        let failure = Failure::of(m, self.run.waypoints).map(|f| f.to_string());
        serde_json::to_string(&Report { run: &self.run, failure, metrics: m })
    }
}

impl RunListener for Summary<'_> {
    fn finished(&mut self, metrics: &Metrics) -> Result<(), CliError> {
        let text = match self.format {
            Format::Text => text(&self.run, metrics),
            Format::Json => {
                let mut json = self.json(metrics).map_err(|e| CliError::output("stdout", e))?;
                json.push('\n');
                json
            }
        };
        self.out.write_all(text.as_bytes()).map_err(|e| CliError::output("stdout", e))
    }
}

/// The text summary.
fn text(run: &RunInfo, m: &Metrics) -> String {
    let mut lines = Vec::new();
    // A scenario's name and description are the file's text: escape what would drive the
    // terminal.
    let name = guidebot_sim::scenario::printable(&run.scenario);
    lines.push(match run.description.as_str() {
        "" => name.into_owned(),
        description => format!("{name}: {}", guidebot_sim::scenario::printable(description)),
    });
    let mut how = format!("seed {}", run.seed);
    if !run.overrides.is_empty() {
        how.push_str(&format!(", with {}", run.overrides.join(" ")));
    }
    if run.robots > 1 {
        how.push_str(&format!("; {} robots, the figures are the first one's", run.robots));
    }
    lines.push(how);
    lines.push(String::new());
    for (name, value) in rows(run, m) {
        lines.push(format!("  {name:<19}{value}"));
    }
    lines.push(String::new());
    lines.push("  time per behavior".to_owned());
    let total: f64 = m.time_in.iter().sum();
    for b in Behavior::ALL {
        let t = m.time_in(b);
        if t > 0.0 {
            let share = if total > 0.0 { 100.0 * t / total } else { 0.0 };
            lines.push(format!("    {:<19}{t:>8.2} s {share:>6.1}%", b.name()));
        }
    }
    let files = [("log", &run.log), ("plot", &run.plot)];
    if files.iter().any(|(_, f)| f.is_some()) {
        lines.push(String::new());
    }
    for (what, file) in files {
        if let Some(path) = file {
            let hint =
                if what == "log" { " (open it in Foxglove: File > Open local file)" } else { "" };
            lines.push(format!("  {what:<19}{}{hint}", path.display()));
        }
    }
    let mut text = lines.join("\n");
    text.push('\n');
    text
}

/// The outcome's rows of the summary: name and value.
fn rows(run: &RunInfo, m: &Metrics) -> Vec<(&'static str, String)> {
    let reached = if m.reached {
        format!("yes (true position), after {:.2} s", m.time)
    } else {
        format!("NO (true position), stopped after {:.2} s", m.time)
    };
    let believed = if m.believed_reached { "yes" } else { "no" };
    let success = match Failure::of(m, run.waypoints) {
        None => "yes (judged on the true position)".to_owned(),
        Some(failure) => format!("NO: {failure}"),
    };
    let mut rows = vec![
        ("success", success),
        ("reached the goal", reached),
        ("navigator believed", believed.to_owned()),
    ];
    if let Some(blockage) = m.blocked {
        let at = blockage.position;
        let gave_up = format!(
            "{} at ({:.2}, {:.2}) m (estimate), short of route point {}",
            blockage.reason.name(),
            at.x,
            at.y,
            blockage.target
        );
        rows.push(("blocked", gave_up));
    }
    if run.waypoints > 0 {
        rows.push(("waypoints passed", format!("{} of {}", m.waypoints_passed, run.waypoints)));
    }
    rows.extend([
        ("path length", format!("{:.2} m", m.path_length)),
        ("final error", format!("{:.3} m from the goal (true position)", m.final_error)),
        (
            "estimate error",
            format!("{:.3} m between true and estimated position", m.estimate_error),
        ),
        ("min clearance", clearance(m.min_clearance)),
        ("collisions", m.collisions.to_string()),
        ("behavior switches", m.behavior_switches.to_string()),
    ]);
    rows
}

/// The minimum clearance; infinite (printed `inf`, as text prints every infinity) when
/// nothing ever came within the simulator's horizon.
fn clearance(min_clearance: f32) -> String {
    if min_clearance.is_finite() {
        format!("{min_clearance:.3} m")
    } else {
        format!("{min_clearance} (nothing came within 2 m)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics() -> Metrics {
        let mut time_in = [0.0; Behavior::ALL.len()];
        time_in[Behavior::GoToGoal.index()] = 30.0;
        time_in[Behavior::FollowWallLeft.index()] = 10.0;
        Metrics {
            success: true,
            reached: true,
            believed_reached: true,
            blocked: None,
            waypoints_passed: 0,
            waypoints_visited: 0,
            time: 40.0,
            path_length: 12.5,
            final_error: 0.0421,
            estimate_error: 0.01,
            min_clearance: f32::INFINITY,
            collisions: 0,
            behavior_switches: 2,
            longest_stop: 1.5,
            time_in,
            ticks: 4000,
        }
    }

    fn printed(format: Format) -> String {
        printed_for(&Scenario::builtin("paper-sim").expect("builtin"), format)
    }

    fn printed_for(scenario: &Scenario, format: Format) -> String {
        let mut out = Vec::new();
        let mut summary = Summary::new(&mut out, format, scenario, Some("run.mcap".into()), None);
        summary.finished(&metrics()).expect("printed");
        String::from_utf8(out).expect("utf-8")
    }

    #[test]
    fn text_shows_metrics_and_time_per_behavior() {
        let text = printed(Format::Text);
        assert!(text.contains("success            yes (judged on the true position)"), "{text}");
        assert!(text.contains("reached the goal   yes (true position), after 40.00 s"), "{text}");
        assert!(text.contains("navigator believed yes"), "{text}");
        assert!(!text.contains("blocked"), "{text}");
        assert!(text.contains("final error        0.042 m"), "{text}");
        assert!(text.contains("min clearance      inf (nothing came within 2 m)"), "{text}");
        assert!(text.contains("go-to-goal            30.00 s   75.0%"), "{text}");
        assert!(text.contains("follow-wall-left      10.00 s   25.0%"), "{text}");
        assert!(!text.contains("blended"), "behaviors never used are left out");
        assert!(text.contains("run.mcap (open it in Foxglove"), "{text}");
    }

    #[test]
    fn json_has_every_metric() {
        let v: serde_json::Value = serde_json::from_str(&printed(Format::Json)).expect("JSON");
        assert_eq!(v["scenario"], "paper-sim");
        assert_eq!(
            (v["reached"].as_bool(), v["believed_reached"].as_bool()),
            (Some(true), Some(true))
        );
        assert_eq!((v["success"].as_bool(), v["failure"].is_null()), (Some(true), true));
        assert_eq!(v["blocked"], serde_json::Value::Null);
        assert_eq!(v["longest_stop"], 1.5);
        assert_eq!(v["ticks"], 4000);
        assert_eq!(v["min_clearance"], serde_json::Value::Null);
        assert_eq!(v["time_in"]["go-to-goal"], 30.0);
        assert_eq!(v["time_in"]["at-goal"], 0.0);
        assert_eq!(v["log"], "run.mcap");
        assert_eq!(v["plot"], serde_json::Value::Null);
        assert_eq!(v["robots"], 1);
    }

    #[test]
    fn a_navigator_that_gave_up_says_why_and_where() {
        let blocked = Metrics {
            success: false,
            reached: false,
            believed_reached: false,
            blocked: Some(guidebot_core::Blockage {
                reason: guidebot_core::BlockReason::Boxed,
                position: guidebot_core::Vec2::new(1.5, -2.0),
                target: 0,
            }),
            ..metrics()
        };
        let scenario = Scenario::builtin("paper-sim").expect("builtin");
        let mut out = Vec::new();
        Summary::new(&mut out, Format::Text, &scenario, None, None)
            .finished(&blocked)
            .expect("printed");
        let text = String::from_utf8(out).expect("utf-8");
        assert!(text.contains("success            NO: blocked(boxed)"), "{text}");
        assert!(
            text.contains(
                "blocked            boxed at (1.50, -2.00) m (estimate), short of route point 0"
            ),
            "{text}"
        );
        let mut out = Vec::new();
        Summary::new(&mut out, Format::Json, &scenario, None, None)
            .finished(&blocked)
            .expect("printed");
        let v: serde_json::Value = serde_json::from_slice(&out).expect("JSON");
        assert_eq!(
            (v["blocked"].as_str(), v["failure"].as_str()),
            (Some("boxed"), Some("blocked(boxed)"))
        );
    }

    #[test]
    fn a_world_of_several_robots_says_whose_figures_they_are() {
        let world = concat!(env!("CARGO_MANIFEST_DIR"), "/../../benches/peer/worlds/r10.yaml");
        let scenario = Scenario::load(world).expect("the peer world loads");
        let text = printed_for(&scenario, Format::Text);
        let header = text.lines().next().expect("a header");
        assert_eq!(header, "r10", "no empty description after the name");
        assert!(text.contains("; 10 robots, the figures are the first one's"), "{text}");
    }
}
