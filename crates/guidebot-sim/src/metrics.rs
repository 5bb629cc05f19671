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
pub enum Value {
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

impl Value {
    /// The value as a CSV field: Rust's printing of it (`inf` for an unbounded number, the
    /// README's "Outputs" rule for CSV), an empty field for no name.
    pub fn csv_field(&self) -> String {
        match self {
            Value::Bool(b) => b.to_string(),
            Value::Count(n) => n.to_string(),
            Value::F32(x) => x.to_string(),
            Value::F64(x) => x.to_string(),
            Value::Name(name) => name.unwrap_or_default().to_owned(),
        }
    }
}

impl Serialize for Value {
    /// A non-finite number as `null` (JSON has no infinity), a missing name as `null`.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match *self {
            Value::Bool(b) => serializer.serialize_bool(b),
            Value::Count(n) => serializer.serialize_u64(n),
            Value::F32(x) if x.is_finite() => serializer.serialize_f32(x),
            Value::F64(x) if x.is_finite() => serializer.serialize_f64(x),
            Value::F32(_) | Value::F64(_) => serializer.serialize_none(),
            Value::Name(Some(name)) => serializer.serialize_str(name),
            Value::Name(None) => serializer.serialize_none(),
        }
    }
}

/// A metric's column: its name and how to read it.
type Column = (&'static str, fn(&Metrics) -> Value);

impl Metrics {
    /// Every metric but the time in each behavior, by name, in the order records list them
    /// (the times in each behavior follow, as [`time_in_columns`](Self::time_in_columns)).
    pub const COLUMNS: [Column; 15] = [
        ("reached", |m| Value::Bool(m.reached)),
        ("believed_reached", |m| Value::Bool(m.believed_reached)),
        ("success", |m| Value::Bool(m.success)),
        ("blocked", |m| Value::Name(m.blocked.map(|b| b.reason.name()))),
        ("waypoints_passed", |m| Value::Count(m.waypoints_passed as u64)),
        ("waypoints_visited", |m| Value::Count(m.waypoints_visited as u64)),
        ("time", |m| Value::F64(m.time)),
        ("path_length", |m| Value::F32(m.path_length)),
        ("final_error", |m| Value::F32(m.final_error)),
        ("estimate_error", |m| Value::F32(m.estimate_error)),
        ("min_clearance", |m| Value::F32(m.min_clearance)),
        ("collisions", |m| Value::Count(u64::from(m.collisions))),
        ("behavior_switches", |m| Value::Count(u64::from(m.behavior_switches))),
        ("longest_stop", |m| Value::F64(m.longest_stop)),
        ("ticks", |m| Value::Count(m.ticks)),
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
    pub fn values(&self) -> impl Iterator<Item = Value> + '_ {
        let times = self.time_in.iter().map(|t| Value::F64(*t));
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
                    map.serialize_entry(b.name(), &Value::F64(self.0.time_in(b)))?;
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
            time_in: [0.25; Behavior::ALL.len()],
            ticks: 1250,
        }
    }

    #[test]
    fn every_field_has_its_column() {
        // No `..`: a field added to `Metrics` fails to compile here until it is named, and
        // then this test until `COLUMNS` has it.
        let Metrics {
            success: _,
            reached: _,
            believed_reached: _,
            blocked: _,
            waypoints_passed: _,
            waypoints_visited: _,
            time: _,
            path_length: _,
            final_error: _,
            estimate_error: _,
            min_clearance: _,
            collisions: _,
            behavior_switches: _,
            longest_stop: _,
            time_in: _,
            ticks: _,
        } = metrics();
        let fields = [
            "success",
            "reached",
            "believed_reached",
            "blocked",
            "waypoints_passed",
            "waypoints_visited",
            "time",
            "path_length",
            "final_error",
            "estimate_error",
            "min_clearance",
            "collisions",
            "behavior_switches",
            "longest_stop",
            "ticks",
        ];
        let mut columns: Vec<&str> = Metrics::COLUMNS.iter().map(|(name, _)| *name).collect();
        columns.sort_unstable();
        let mut fields = fields.to_vec();
        fields.sort_unstable();
        assert_eq!(columns, fields);
    }

    #[test]
    fn a_flat_record_has_a_value_per_column() {
        let m = metrics();
        let names: Vec<String> = Metrics::column_names().collect();
        let values: Vec<Value> = m.values().collect();
        assert_eq!(names.len(), values.len());
        assert_eq!(names.len(), Metrics::COLUMNS.len() + Behavior::ALL.len());
        let field = |name: &str| values[names.iter().position(|n| n == name).expect(name)];
        assert_eq!(field("path_length"), Value::F32(3.25));
        assert_eq!(field("time_in_unsafe").csv_field(), "0.25");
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
        assert_eq!(json["time_in"]["go-to-goal"], 0.25);
        assert_eq!(json["time_in"].as_object().map(|t| t.len()), Some(Behavior::ALL.len()));
    }
}
