//! A run's results in numbers, and their one schema: [`Metrics::COLUMNS`] names each metric
//! once, in the order every record of them (the sweep CSV, the JSON summary, Python's
//! `to_dict`) lists them.

use guidebot_core::{Behavior, Blockage};
use serde::ser::{Serialize, SerializeMap, Serializer};

/// How a run went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Whether the run succeeded, judged on the robot's true position by the scenario's
    /// `[success]` rules: [`reached`](Self::reached) with no collision, within the duration,
    /// and (under `success.stop_at_goal`, the default) with the navigator stopped at the goal.
    pub success: bool,
    /// Whether the robot really reached the goal: its true path passed every waypoint in order
    /// within `success.waypoint_tolerance` (default 0.5 m), then its true position ended within
    /// `success.goal_tolerance` (default 0.25 m) of the final goal, or under
    /// `success.stop_at_goal = false` came within it. Collisions and time do not count here
    /// (they do in [`success`](Self::success)).
    pub reached: bool,
    /// Whether the navigator believes it passed every waypoint in order and reached the final
    /// goal: its own estimate, which can be wrong (see [`reached`](Self::reached)).
    pub believed_reached: bool,
    /// Where and why the navigator gave up on its goal, if it did.
    pub blocked: Option<Blockage>,
    /// Intermediary waypoints the navigator believes it passed.
    pub waypoints_passed: usize,
    /// Intermediary waypoints the true path passed within the scenario's
    /// `success.waypoint_tolerance`, in order.
    pub waypoints_visited: usize,
    /// When the run's end came, s: the navigator believed it reached its goal or gave up, or (with
    /// `success.stop_at_goal = false`) the true position met the goal; else the whole run.
    pub time: f64,
    /// Length of the path the robot really drove, m.
    pub path_length: f32,
    /// True distance from the robot's final position to the final goal, m.
    pub final_error: f32,
    /// Distance between the robot's true and estimated final positions, m.
    pub estimate_error: f32,
    /// Smallest gap between the robot's footprint and any obstacle or person, m.
    pub min_clearance: f32,
    /// Contacts begun between the robot and anything else.
    pub collisions: u32,
    /// Behavior changes.
    pub behavior_switches: u32,
    /// The longest the robot stood still (true speed under 0.01 m/s) before the run's end, s,
    /// leaving out the compass calibration at the start.
    pub longest_stop: f64,
    /// Time spent in each behavior, s, indexed by [`Behavior::index`].
    pub time_in: [f64; Behavior::ALL.len()],
    /// Control ticks simulated.
    pub ticks: u64,
}

/// One metric's value, as a record holds it: each number keeps its own type, so it prints as
/// it always has (`f32` metrics with `f32`'s shortest digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MetricValue {
    /// A yes or no.
    Bool(bool),
    /// A count.
    Count(u64),
    /// A single-precision number (lengths and errors, m).
    F32(f32),
    /// A double-precision number (times, s).
    F64(f64),
    /// A name, or none.
    Name(Option<&'static str>),
}

impl MetricValue {
    /// The value as a CSV field: Rust's printing of it (`inf` for an unbounded number, the
    /// README's "Outputs" rule for CSV), an empty field for no name.
    pub fn csv_field(&self) -> String {
        match self {
            MetricValue::Bool(b) => b.to_string(),
            MetricValue::Count(n) => n.to_string(),
            MetricValue::F32(x) => x.to_string(),
            MetricValue::F64(x) => x.to_string(),
            MetricValue::Name(name) => name.unwrap_or_default().to_owned(),
        }
    }
}

impl Serialize for MetricValue {
    /// A non-finite number as `null` (JSON has no infinity), a missing name as `null`.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match *self {
            MetricValue::Bool(b) => serializer.serialize_bool(b),
            MetricValue::Count(n) => serializer.serialize_u64(n),
            MetricValue::F32(x) if x.is_finite() => serializer.serialize_f32(x),
            MetricValue::F64(x) if x.is_finite() => serializer.serialize_f64(x),
            MetricValue::F32(_) | MetricValue::F64(_) => serializer.serialize_none(),
            MetricValue::Name(Some(name)) => serializer.serialize_str(name),
            MetricValue::Name(None) => serializer.serialize_none(),
        }
    }
}

/// A metric's column: its name and how to read it.
type Column = (&'static str, fn(&Metrics) -> MetricValue);

impl Metrics {
    /// Every metric but the time in each behavior, by name, in the order records list them
    /// (the times in each behavior follow, as [`time_in_columns`](Self::time_in_columns)).
    pub const COLUMNS: [Column; 15] = [
        ("reached", |m| MetricValue::Bool(m.reached)),
        ("believed_reached", |m| MetricValue::Bool(m.believed_reached)),
        ("success", |m| MetricValue::Bool(m.success)),
        ("blocked", |m| MetricValue::Name(m.blocked.map(|b| b.reason.name()))),
        ("waypoints_passed", |m| MetricValue::Count(m.waypoints_passed as u64)),
        ("waypoints_visited", |m| MetricValue::Count(m.waypoints_visited as u64)),
        ("time", |m| MetricValue::F64(m.time)),
        ("path_length", |m| MetricValue::F32(m.path_length)),
        ("final_error", |m| MetricValue::F32(m.final_error)),
        ("estimate_error", |m| MetricValue::F32(m.estimate_error)),
        ("min_clearance", |m| MetricValue::F32(m.min_clearance)),
        ("collisions", |m| MetricValue::Count(u64::from(m.collisions))),
        ("behavior_switches", |m| MetricValue::Count(u64::from(m.behavior_switches))),
        ("longest_stop", |m| MetricValue::F64(m.longest_stop)),
        ("ticks", |m| MetricValue::Count(m.ticks)),
    ];

    /// Time spent in one behavior, s.
    pub fn time_in(&self, behavior: Behavior) -> f64 {
        self.time_in[behavior.index()]
    }

    /// The flat columns of the times in each behavior: `time_in_go-to-goal`, ...
    pub fn time_in_columns() -> impl Iterator<Item = String> {
        Behavior::ALL.iter().map(|b| format!("time_in_{}", b.name()))
    }

    /// Every column's name as a flat record (a CSV row) has it: [`COLUMNS`](Self::COLUMNS),
    /// then [`time_in_columns`](Self::time_in_columns).
    pub fn column_names() -> impl Iterator<Item = String> {
        Self::COLUMNS.iter().map(|(name, _)| (*name).to_owned()).chain(Self::time_in_columns())
    }

    /// Every value of a flat record, in [`column_names`](Self::column_names)' order.
    pub fn values(&self) -> impl Iterator<Item = MetricValue> + '_ {
        let times = Behavior::ALL.into_iter().map(|b| MetricValue::F64(self.time_in(b)));
        Self::COLUMNS.iter().map(move |(_, read)| read(self)).chain(times)
    }
}

impl Serialize for Metrics {
    /// Each of [`Metrics::COLUMNS`] by name, then `time_in` as a map from each behavior's name
    /// to its time, s.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        struct TimeIn<'a>(&'a Metrics);
        impl Serialize for TimeIn<'_> {
            fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let mut map = serializer.serialize_map(Some(Behavior::ALL.len()))?;
                for b in Behavior::ALL {
                    map.serialize_entry(b.name(), &MetricValue::F64(self.0.time_in(b)))?;
                }
                map.end()
            }
        }
        let mut map = serializer.serialize_map(Some(Self::COLUMNS.len() + 1))?;
        for (name, read) in Self::COLUMNS {
            map.serialize_entry(name, &read(self))?;
        }
        map.serialize_entry("time_in", &TimeIn(self))?;
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics() -> Metrics {
        Metrics {
            success: false,
            reached: true,
            believed_reached: true,
            blocked: None,
            waypoints_passed: 2,
            waypoints_visited: 1,
            time: 12.5,
            path_length: 3.25,
            final_error: 0.125,
            estimate_error: 0.0625,
            min_clearance: f32::INFINITY,
            collisions: 1,
            behavior_switches: 7,
            longest_stop: 0.5,
            // A distinct time per behavior, so a value under another's name shows.
            time_in: core::array::from_fn(|i| 0.25 * (i + 1) as f64),
            ticks: 1250,
        }
    }

    /// The names of `Metrics`' fields but `time_in`, from a pattern that names every field: a
    /// field added to the struct fails to compile here until it is named.
    macro_rules! scalar_fields {
        ($($field:ident),* $(,)?) => {{
            let Metrics { $($field: _,)* time_in: _ } = metrics();
            [$(stringify!($field)),*]
        }};
    }

    #[test]
    fn every_field_has_its_column() {
        let mut fields = scalar_fields!(
            success,
            reached,
            believed_reached,
            blocked,
            waypoints_passed,
            waypoints_visited,
            time,
            path_length,
            final_error,
            estimate_error,
            min_clearance,
            collisions,
            behavior_switches,
            longest_stop,
            ticks,
        );
        let mut columns: Vec<&str> = Metrics::COLUMNS.iter().map(|(name, _)| *name).collect();
        columns.sort_unstable();
        fields.sort_unstable();
        assert_eq!(columns, fields);
    }

    #[test]
    fn a_flat_record_has_a_value_per_column() {
        let m = metrics();
        let names: Vec<String> = Metrics::column_names().collect();
        let values: Vec<MetricValue> = m.values().collect();
        assert_eq!(names.len(), values.len());
        assert_eq!(names.len(), Metrics::COLUMNS.len() + Behavior::ALL.len());
        let field = |name: &str| values[names.iter().position(|n| n == name).expect(name)];
        assert_eq!(field("path_length"), MetricValue::F32(3.25));
        for b in Behavior::ALL {
            let time = field(&format!("time_in_{}", b.name()));
            assert_eq!(time, MetricValue::F64(m.time_in(b)), "{}", b.name());
        }
        assert_eq!(field("min_clearance").csv_field(), "inf");
        assert_eq!(field("blocked").csv_field(), "");
    }

    #[test]
    fn json_has_the_columns_and_times_by_behavior() {
        let json = serde_json::to_value(metrics()).expect("serializes");
        let object = json.as_object().expect("an object");
        let mut keys: Vec<&str> = object.keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut expected: Vec<&str> = Metrics::COLUMNS.iter().map(|(name, _)| *name).collect();
        expected.push("time_in");
        expected.sort_unstable();
        assert_eq!(keys, expected);
        assert_eq!(json["min_clearance"], serde_json::Value::Null, "JSON has no infinity");
        assert_eq!(json["blocked"], serde_json::Value::Null);
        assert_eq!(json["path_length"], 3.25);
        for b in Behavior::ALL {
            assert_eq!(json["time_in"][b.name()], metrics().time_in(b), "{}", b.name());
        }
        assert_eq!(json["time_in"].as_object().map(|t| t.len()), Some(Behavior::ALL.len()));
    }
}
