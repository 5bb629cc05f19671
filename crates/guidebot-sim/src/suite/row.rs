//! A suite's records: a run's row and a family's figures over its rows.

use guidebot_core::Behavior;
use serde::Serialize;

use crate::barn::Scores;
use crate::judge::Failure;
use crate::metrics::Metrics;
use crate::scenario::Scenario;
use crate::stats::{median, percentile};

use super::BARN;

/// One run of a suite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The world's name.
    pub name: String,
    /// Its family.
    pub family: String,
    /// Whether the run succeeded, judged on the true position.
    pub success: bool,
    /// Why it failed (`contact`, `blocked(boxed)`, `timeout`, `missed goal by 0.42 m`,
    /// `waypoints (2 of 5 passed)`), `None` for a success.
    pub failure: Option<String>,
    /// Contacts begun with anything.
    pub collisions: u32,
    /// Why the navigator gave up, if it did.
    pub blocked: Option<&'static str>,
    /// Whether the robot truly reached the goal ([`Metrics::reached`]).
    pub reached: bool,
    /// Whether the navigator believes it reached the goal ([`Metrics::believed_reached`]).
    pub believed_reached: bool,
    /// When the run's end came, s.
    pub time: f64,
    /// Length of the path driven, m.
    pub path_length: f32,
    /// The world's reference (shortest feasible) path length, m, if it has one.
    pub reference_length: Option<f32>,
    /// True distance from the final position to the goal, m.
    pub final_error: f32,
    /// The longest stop, s.
    pub longest_stop: f64,
    /// Behavior changes.
    pub behavior_switches: u32,
    /// Waypoints in the route.
    pub waypoints: usize,
    /// Waypoints the true path passed, in order.
    pub waypoints_visited: usize,
    /// Time spent in each behavior, s, by name.
    #[serde(serialize_with = "per_behavior")]
    pub time_in: [f64; Behavior::ALL.len()],
    /// BARN's score with `t_opt` at 2 m/s (BARN worlds only).
    pub barn_score: Option<f64>,
    /// BARN's score with `t_opt` at the robot's top speed, 0.45 m/s (BARN worlds only).
    pub barn_score_robot: Option<f64>,
}

fn per_behavior<S: serde::Serializer>(
    times: &[f64; Behavior::ALL.len()],
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(times.len()))?;
    for (b, t) in Behavior::ALL.iter().zip(times) {
        map.serialize_entry(b.name(), t)?;
    }
    map.end()
}

impl Row {
    /// The row of a run of a scenario of `family`.
    pub fn new(family: impl Into<String>, scenario: &Scenario, m: &Metrics) -> Self {
        let family = family.into();
        let reference = scenario.success.reference_length;
        let scores = (family == BARN).then(|| reference.map(|r| Scores::of(m, r))).flatten();
        Self {
            name: scenario.name.clone(),
            success: m.success,
            failure: Failure::of(m, scenario.waypoints.len()).map(|f| f.to_string()),
            collisions: m.collisions,
            blocked: m.blocked.map(|b| b.reason.name()),
            reached: m.reached,
            believed_reached: m.believed_reached,
            time: m.time,
            path_length: m.path_length,
            reference_length: reference,
            final_error: m.final_error,
            longest_stop: m.longest_stop,
            behavior_switches: m.behavior_switches,
            waypoints: scenario.waypoints.len(),
            waypoints_visited: m.waypoints_visited,
            time_in: m.time_in,
            barn_score: scores.map(|s| s.barn),
            barn_score_robot: scores.map(|s| s.robot),
            family,
        }
    }

    /// The path driven over the reference length, if there is one.
    pub fn path_ratio(&self) -> Option<f64> {
        self.reference_length.map(|r| f64::from(self.path_length) / f64::from(r))
    }

    /// The CSV header of [`csv`](Self::csv) rows.
    pub fn csv_header() -> String {
        let mut columns: Vec<String> = [
            "name",
            "family",
            "success",
            "failure",
            "collisions",
            "blocked",
            "reached",
            "believed_reached",
            "time",
            "path_length",
            "reference_length",
            "final_error",
            "longest_stop",
            "behavior_switches",
            "waypoints",
            "waypoints_visited",
        ]
        .map(String::from)
        .to_vec();
        columns.extend(Metrics::time_in_columns());
        columns.extend(["barn_score".to_owned(), "barn_score_robot".to_owned()]);
        columns.join(",")
    }

    /// The row as CSV (an empty field for what it lacks).
    pub fn csv(&self) -> String {
        let opt = |x: Option<String>| x.unwrap_or_default();
        let mut fields = vec![
            quoted(&self.name),
            quoted(&self.family),
            self.success.to_string(),
            quoted(self.failure.as_deref().unwrap_or_default()),
            self.collisions.to_string(),
            self.blocked.unwrap_or_default().to_owned(),
            self.reached.to_string(),
            self.believed_reached.to_string(),
            self.time.to_string(),
            self.path_length.to_string(),
            opt(self.reference_length.map(|r| r.to_string())),
            self.final_error.to_string(),
            self.longest_stop.to_string(),
            self.behavior_switches.to_string(),
            self.waypoints.to_string(),
            self.waypoints_visited.to_string(),
        ];
        fields.extend(self.time_in.iter().map(|t| t.to_string()));
        fields.push(opt(self.barn_score.map(|s| s.to_string())));
        fields.push(opt(self.barn_score_robot.map(|s| s.to_string())));
        fields.join(",")
    }
}

/// A CSV field: quoted, its quotes doubled, if it holds a comma, a quote or a line break.
fn quoted(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// A family's figures over its runs in a suite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyStats {
    /// The family.
    pub family: String,
    /// Runs (one per world).
    pub worlds: usize,
    /// Runs that succeeded.
    pub successes: usize,
    /// `successes / worlds`.
    pub success_rate: f64,
    /// Runs with at least one contact.
    pub contacts: usize,
    /// Runs whose navigator gave up.
    pub blocked: usize,
    /// Runs that ran out of time.
    pub timeouts: usize,
    /// Mean time of the successes, s.
    pub time_mean: Option<f64>,
    /// Median time of the successes, s.
    pub time_median: Option<f64>,
    /// Mean of path length over reference length, of the successes with a reference.
    pub path_ratio_mean: Option<f64>,
    /// Median final true distance to the goal over all runs, m.
    pub final_error_median: Option<f64>,
    /// 95th percentile of it, m.
    pub final_error_p95: Option<f64>,
    /// Mean BARN score (`t_opt` at 2 m/s) over the family's BARN runs, if it has any.
    pub barn_score: Option<f64>,
    /// Mean BARN score with `t_opt` at the robot's top speed.
    pub barn_score_robot: Option<f64>,
}

/// Each family's figures, in the order the families first appear in `rows`.
pub fn families(rows: &[Row]) -> Vec<FamilyStats> {
    let mut names: Vec<&str> = Vec::new();
    for row in rows {
        if !names.contains(&row.family.as_str()) {
            names.push(&row.family);
        }
    }
    names
        .into_iter()
        .map(|name| family_stats(name, rows.iter().filter(|r| r.family == name).collect()))
        .collect()
}

fn family_stats(family: &str, rows: Vec<&Row>) -> FamilyStats {
    let count = |keep: &dyn Fn(&Row) -> bool| rows.iter().filter(|r| keep(r)).count();
    let successes: Vec<&&Row> = rows.iter().filter(|r| r.success).collect();
    let times: Vec<f64> = successes.iter().map(|r| r.time).collect();
    let ratios: Vec<f64> = successes.iter().filter_map(|r| r.path_ratio()).collect();
    let errors: Vec<f64> = rows.iter().map(|r| f64::from(r.final_error)).collect();
    let mean_of = |values: Vec<f64>| {
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    };
    let worlds = rows.len();
    FamilyStats {
        family: family.to_owned(),
        worlds,
        successes: successes.len(),
        success_rate: if worlds == 0 { 0.0 } else { successes.len() as f64 / worlds as f64 },
        contacts: count(&|r| r.collisions > 0),
        blocked: count(&|r| r.blocked.is_some()),
        timeouts: count(&|r| r.failure.as_deref() == Some("timeout")),
        time_mean: mean_of(times.clone()),
        time_median: median(&times),
        path_ratio_mean: mean_of(ratios),
        final_error_median: median(&errors),
        final_error_p95: percentile(&errors, 95.0),
        barn_score: mean_of(rows.iter().filter_map(|r| r.barn_score).collect()),
        barn_score_robot: mean_of(rows.iter().filter_map(|r| r.barn_score_robot).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barn::Barn;

    fn row(family: &str, success: bool, time: f64, final_error: f32) -> Row {
        Row {
            name: format!("{family}-1"),
            family: family.to_owned(),
            success,
            failure: (!success).then(|| "timeout".to_owned()),
            collisions: 0,
            blocked: None,
            reached: success,
            believed_reached: success,
            time,
            path_length: 12.0,
            reference_length: Some(10.0),
            final_error,
            longest_stop: 0.0,
            behavior_switches: 3,
            waypoints: 0,
            waypoints_visited: 0,
            time_in: [0.0; Behavior::ALL.len()],
            barn_score: None,
            barn_score_robot: None,
        }
    }

    #[test]
    fn families_are_summed_up_in_order_of_appearance() {
        let mut rows = vec![
            row("doorway", true, 30.0, 0.1),
            row("u-trap", false, 90.0, 3.0),
            row("doorway", true, 40.0, 0.2),
            row("doorway", false, 99.0, 5.0),
        ];
        rows[3].collisions = 2;
        rows[3].failure = Some("contact".into());
        let stats = families(&rows);
        assert_eq!(
            stats.iter().map(|s| s.family.as_str()).collect::<Vec<_>>(),
            ["doorway", "u-trap"]
        );
        let d = &stats[0];
        assert_eq!((d.worlds, d.successes, d.contacts, d.timeouts), (3, 2, 1, 0));
        assert!((d.success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!((d.time_mean, d.time_median), (Some(35.0), Some(35.0)));
        assert_eq!(d.path_ratio_mean, Some(1.2));
        assert_eq!(d.final_error_median.map(|e| (e * 1e3).round()), Some(200.0));
        assert_eq!(d.final_error_p95, Some(5.0));
        assert_eq!((d.barn_score, stats[1].time_mean, stats[1].timeouts), (None, None, 1));
    }

    #[test]
    fn a_row_holds_the_run_and_its_csv_matches_the_header() {
        let s = Scenario::builtin("paper-sim").expect("builtin");
        let metrics = crate::Simulation::new(&s).expect("valid").without_trace().run().metrics;
        let r = Row::new("paper-sim", &s, &metrics);
        assert_eq!((r.success, r.waypoints, r.reference_length), (metrics.success, 1, None));
        assert_eq!(r.failure.is_none(), metrics.success);
        assert_eq!(Row::csv_header().split(',').count(), r.csv().split(',').count());
        let odd = Row { name: "hall, \"big\"".into(), ..r.clone() };
        assert!(odd.csv().starts_with("\"hall, \"\"big\"\"\",paper-sim,"), "{}", odd.csv());
        let json = serde_json::to_value(&r).expect("JSON");
        assert_eq!(json["time_in"]["at-goal"], metrics.time_in(Behavior::AtGoal));
        assert_eq!(json["barn_score"], serde_json::Value::Null);
    }

    #[test]
    fn barn_rows_carry_both_scores() {
        let world = Barn::embedded().expect("embedded").worlds()[7].clone();
        let s = world.scenario().expect("valid");
        let success = Metrics { success: true, time: 30.0, ..fake_metrics() };
        let r = Row::new(BARN, &s, &success);
        // 30 s lies between 2 and 8 times BARN's t_opt; under twice the robot's.
        let t_opt = f64::from(world.reference_length) / 2.0;
        assert_eq!(r.barn_score, Some(t_opt / 30.0));
        assert_eq!(r.barn_score_robot, Some(0.5));
        let failed = Row::new(BARN, &s, &Metrics { success: false, ..success });
        assert_eq!((failed.barn_score, failed.barn_score_robot), (Some(0.0), Some(0.0)));
        assert_eq!(Row::new("other", &s, &success).barn_score, None);
    }

    fn fake_metrics() -> Metrics {
        Metrics {
            success: false,
            reached: false,
            believed_reached: false,
            blocked: None,
            waypoints_passed: 0,
            waypoints_visited: 0,
            time: 0.0,
            path_length: 0.0,
            final_error: 0.0,
            estimate_error: 0.0,
            min_clearance: f32::INFINITY,
            collisions: 0,
            behavior_switches: 0,
            longest_stop: 0.0,
            time_in: [0.0; Behavior::ALL.len()],
            ticks: 0,
        }
    }
}
