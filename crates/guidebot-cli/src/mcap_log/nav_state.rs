//! `/nav/state`: everything the navigator decided and saw at a tick, as one JSON object
//! (`LOG_FORMAT.md` documents every field), and the JSON schema Foxglove reads the fields from,
//! both from one record: [`NavState`] is serialized, and the schema is derived from it.

use std::borrow::Cow;

use guidebot_core::{Behavior, Events, Pose2, WheelSpeeds};
use schemars::generate::{Contract, SchemaSettings};
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::ser::{Serialize, Serializer};
use serde_json::Value;

use crate::run::Tick;

/// Schema name of the channel.
pub(crate) const SCHEMA_NAME: &str = "guidebot.NavState";

/// Writes a tick's state as JSON into `out` (cleared first).
pub(crate) fn write(out: &mut Vec<u8>, tick: &Tick<'_>) -> serde_json::Result<()> {
    out.clear();
    serde_json::to_writer(out, &NavState::from(tick))
}

/// The JSON schema of the messages (JSON Schema 2020-12), derived from [`NavState`], with the
/// behavior and event names the core has.
///
/// It keeps to what Foxglove's JSON-schema reader takes: every property has one type (a number
/// that is not finite is left out rather than `null`, so no `["number", "null"]`), array items
/// are numbers, strings or objects (no arrays of arrays), and subschemas are inline (no `$ref`).
pub(crate) fn schema() -> Value {
    let mut settings = SchemaSettings::draft2020_12();
    settings.inline_subschemas = true;
    settings.contract = Contract::Serialize;
    settings.into_generator().into_root_schema_for::<NavState<'_>>().to_value()
}

/// The guidebot navigator's state at one control tick (SI units; no number that is not finite).
#[derive(serde::Serialize, JsonSchema)]
#[schemars(title = "guidebot.NavState")]
struct NavState<'a> {
    /// Control tick from 0.
    tick: usize,
    /// Simulation time, s (the log time).
    time: f64,
    /// The active behavior.
    behavior: BehaviorName,
    /// The events that fired.
    #[schemars(with = "Vec<EventName>")]
    events: EventNames,
    /// The behavior change this tick; left out when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "TransitionNames")]
    transition: Option<TransitionNames>,
    /// Index of the route point driven to.
    target: u8,
    /// The navigator's distance to the target, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    dist_to_goal: Option<f32>,
    /// The navigator's heading error, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    heading_error: Option<f32>,
    /// Wheel set-points, rad/s.
    setpoints: Wheels,
    /// Wheel speeds the motors turned at, rad/s.
    wheel_speeds: Wheels,
    /// Where the robot really was, world frame.
    true_pose: Pose,
    /// Where the navigator believed it was.
    estimated_pose: Pose,
    /// Readings in sensor order, m; no `range` where there is none.
    #[schemars(with = "Vec<Range>")]
    ranges: Ranges<'a>,
    /// True ranges along the sensors' axes, m; no `range` where nothing is within reach.
    #[schemars(with = "Vec<Range>")]
    true_ranges: Ranges<'a>,
    /// Compass reading, rad; left out when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    compass: Option<f32>,
    /// Encoder counts.
    encoders: Encoders,
    /// Where the people were, world frame, m.
    #[schemars(with = "Vec<Point>")]
    people: People<'a>,
    /// Contacts begun during the tick.
    collisions: u32,
}

impl<'a> From<&Tick<'a>> for NavState<'a> {
    fn from(tick: &Tick<'a>) -> Self {
        Self {
            tick: tick.index,
            time: tick.nanos as f64 / 1e9,
            behavior: BehaviorName(tick.behavior),
            events: EventNames(tick.events),
            transition: tick
                .transition
                .map(|t| TransitionNames { from: BehaviorName(t.from), to: BehaviorName(t.to) }),
            target: tick.target,
            dist_to_goal: finite(tick.dist_to_goal),
            heading_error: finite(tick.heading_error),
            setpoints: tick.setpoints.into(),
            wheel_speeds: tick.wheel_speeds.into(),
            true_pose: tick.true_pose.into(),
            estimated_pose: tick.estimated_pose.into(),
            ranges: Ranges(tick.ranges),
            true_ranges: Ranges(tick.true_ranges),
            compass: finite(tick.compass),
            encoders: Encoders { left: tick.encoders.left, right: tick.encoders.right },
            people: People(tick.people),
            collisions: tick.collisions,
        }
    }
}

/// A number when it is finite; left out otherwise (JSON has no infinity).
fn finite(x: f32) -> Option<f32> {
    x.is_finite().then_some(x)
}

/// `JsonSchema` for `$ty`: a string, one of `$names` (the core's names), inline.
macro_rules! name_schema {
    ($ty:ty, $title:literal, $names:expr) => {
        impl JsonSchema for $ty {
            fn schema_name() -> Cow<'static, str> {
                $title.into()
            }

            fn inline_schema() -> bool {
                true
            }

            fn json_schema(_: &mut SchemaGenerator) -> Schema {
                let names: Vec<&str> = $names.collect();
                json_schema!({"type": "string", "enum": names})
            }
        }
    };
}

/// A behavior, by the core's name for it.
struct BehaviorName(Behavior);

impl Serialize for BehaviorName {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0.name())
    }
}

name_schema!(BehaviorName, "Behavior", Behavior::ALL.iter().map(|b| b.name()));

/// The names of the events set.
struct EventNames(Events);

impl Serialize for EventNames {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.names())
    }
}

/// One event's name, in the schema only (an [`EventNames`] is a list of them).
struct EventName;

name_schema!(EventName, "Event", Events::NAMES.iter().map(|(_, name)| *name));

/// A behavior change.
#[derive(serde::Serialize, JsonSchema)]
struct TransitionNames {
    /// The behavior before.
    from: BehaviorName,
    /// The behavior after.
    to: BehaviorName,
}

/// A pair of wheel speeds, rad/s.
#[derive(serde::Serialize, JsonSchema)]
struct Wheels {
    /// Left wheel.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    left: Option<f32>,
    /// Right wheel.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    right: Option<f32>,
}

impl From<WheelSpeeds> for Wheels {
    fn from(w: WheelSpeeds) -> Self {
        Self { left: finite(w.left), right: finite(w.right) }
    }
}

/// A position, m.
#[derive(serde::Serialize, JsonSchema)]
struct Point {
    /// Along x, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    x: Option<f32>,
    /// Along y, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    y: Option<f32>,
}

impl Point {
    fn new(x: f32, y: f32) -> Self {
        Self { x: finite(x), y: finite(y) }
    }
}

/// A pose: position, m, and heading, rad.
#[derive(serde::Serialize, JsonSchema)]
struct Pose {
    #[serde(flatten)]
    position: Point,
    /// Heading, rad, counter-clockwise from x.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    heading: Option<f32>,
}

impl From<Pose2> for Pose {
    fn from(p: Pose2) -> Self {
        Self { position: Point::new(p.x, p.y), heading: finite(p.heading) }
    }
}

/// One sensor's reading.
#[derive(serde::Serialize, JsonSchema)]
struct Range {
    /// The range, m; left out where there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f32")]
    range: Option<f32>,
}

/// Readings in sensor order, written as [`Range`]s without a list of them being made.
struct Ranges<'a>(&'a [f32]);

impl Serialize for Ranges<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|x| Range { range: finite(*x) }))
    }
}

/// Encoder counts.
#[derive(serde::Serialize, JsonSchema)]
struct Encoders {
    /// Left wheel's count.
    left: i32,
    /// Right wheel's count.
    right: i32,
}

/// People's positions, written as [`Point`]s without a list of them being made.
struct People<'a>(&'a [[f32; 2]]);

impl Serialize for People<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|p| Point::new(p[0], p[1])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CliError;
    use crate::interrupt::Interrupt;
    use crate::run::{self, RunListener};
    use guidebot_core::{EncoderCounts, Transition};
    use guidebot_sim::Scenario;
    use serde_json::json;

    fn sample<'a>(ranges: &'a [f32], true_ranges: &'a [f32], people: &'a [[f32; 2]]) -> Tick<'a> {
        Tick {
            index: 412,
            nanos: 4_120_000_000,
            true_pose: Pose2::new(1.5, 0.25, 0.5),
            estimated_pose: Pose2::new(1.5, 0.25, 0.5),
            setpoints: WheelSpeeds::new(6.75, 7.25),
            wheel_speeds: WheelSpeeds::new(6.5, 7.0),
            behavior: Behavior::FollowWallLeft,
            events: Events::AT_OBSTACLE | Events::BLOCKED,
            transition: Some(Transition { from: Behavior::GoToGoal, to: Behavior::FollowWallLeft }),
            target: 0,
            dist_to_goal: 3.5,
            heading_error: -0.125,
            ranges,
            true_ranges,
            compass: f32::NAN,
            encoders: EncoderCounts::new(10234, 10480),
            people,
            lidar: &[],
            others: &[],
            collisions: 0,
        }
    }

    #[test]
    fn non_finite_values_are_left_out_and_names_are_the_cores() {
        let ranges = [0.42, f32::NAN, 1.1];
        let true_ranges = [0.41, f32::INFINITY, 1.09];
        let people = [[3.0, 1.25]];
        let tick = sample(&ranges, &true_ranges, &people);
        let mut out = Vec::new();
        write(&mut out, &tick).expect("serializes");
        let v: Value = serde_json::from_slice(&out).expect("valid JSON");
        assert_eq!(v["tick"], 412);
        assert_eq!(v["time"], 4.12);
        assert_eq!(v["behavior"], "follow-wall-left");
        assert_eq!(v["events"], json!(["at-obstacle", "blocked"]));
        assert_eq!(v["transition"], json!({"from": "go-to-goal", "to": "follow-wall-left"}));
        assert_eq!(v["ranges"], json!([{"range": 0.42}, {}, {"range": 1.1}]));
        assert_eq!(v["true_ranges"], json!([{"range": 0.41}, {}, {"range": 1.09}]));
        assert!(v.get("compass").is_none(), "no compass reading: no key");
        assert_eq!(v["setpoints"], json!({"left": 6.75, "right": 7.25}));
        assert_eq!(v["encoders"], json!({"left": 10234, "right": 10480}));
        assert_eq!(v["people"], json!([{"x": 3.0, "y": 1.25}]));
        let schema = schema();
        let keys: Vec<&String> = v.as_object().expect("object").keys().collect();
        let properties = schema["properties"].as_object().expect("object");
        assert!(keys.iter().all(|k| properties.contains_key(k.as_str())), "{keys:?}");
        let required = schema["required"].as_array().expect("array");
        assert!(required.iter().all(|k| v.get(k.as_str().expect("a key")).is_some()));
        assert_eq!(keys.len(), properties.len() - 1, "all but the compass");
    }

    /// Whether Foxglove's JSON-schema reader takes `schema` (its rules: an object's every
    /// property has one type, boolean, string, number, integer, object or array; an array's
    /// items are one of those but array), naming what it would refuse.
    fn foxglove_takes(schema: &Value, at: &str) -> Result<(), String> {
        if schema["type"] != "object" {
            return Err(format!("{at}: not an object"));
        }
        let properties = schema["properties"].as_object().ok_or(format!("{at}: no properties"))?;
        for (name, property) in properties {
            let at = format!("{at}.{name}");
            match property["type"].as_str() {
                Some("boolean" | "string" | "number" | "integer") => {}
                Some("object") => foxglove_takes(property, &at)?,
                Some("array") => match property["items"]["type"].as_str() {
                    Some("boolean" | "string" | "number" | "integer") => {}
                    Some("object") => foxglove_takes(&property["items"], &at)?,
                    other => return Err(format!("{at}: array items of type {other:?}")),
                },
                _ => return Err(format!("{at}: type {}", property["type"])),
            }
        }
        Ok(())
    }

    /// Whether `value` keeps to `schema` (the parts of JSON Schema this one uses: types,
    /// properties and no others, required, items, enum).
    fn conforms(value: &Value, schema: &Value, at: &str) -> Result<(), String> {
        let fits = match schema["type"].as_str() {
            Some("object") => {
                let object = value.as_object().ok_or(format!("{at}: not an object"))?;
                let properties = schema["properties"].as_object().ok_or("no properties")?;
                for key in schema["required"].as_array().into_iter().flatten() {
                    let key = key.as_str().ok_or("a key")?;
                    if !object.contains_key(key) {
                        return Err(format!("{at}: no {key}"));
                    }
                }
                for (key, v) in object {
                    let property = properties.get(key).ok_or(format!("{at}: unknown {key}"))?;
                    conforms(v, property, &format!("{at}.{key}"))?;
                }
                true
            }
            Some("array") => {
                let items = value.as_array().ok_or(format!("{at}: not an array"))?;
                for (i, item) in items.iter().enumerate() {
                    conforms(item, &schema["items"], &format!("{at}[{i}]"))?;
                }
                true
            }
            Some("number") => value.is_number(),
            Some("integer") => value.is_i64() || value.is_u64(),
            Some("string") => schema["enum"].as_array().is_none_or(|names| names.contains(value)),
            other => return Err(format!("{at}: schema type {other:?}")),
        };
        if fits { Ok(()) } else { Err(format!("{at}: {value} is not a {}", schema["type"])) }
    }

    #[test]
    fn foxglove_takes_the_schema_and_not_a_union_or_an_array_of_arrays() {
        assert_eq!(foxglove_takes(&schema(), "NavState"), Ok(()));
        let union =
            json!({"type": "object", "properties": {"compass": {"type": ["number", "null"]}}});
        assert!(foxglove_takes(&union, "s").is_err());
        let nested = json!({"type": "object", "properties": {"people": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}}}});
        assert!(foxglove_takes(&nested, "s").is_err());
    }

    /// Checks every tick of a run.
    struct Checker(usize);

    impl RunListener for Checker {
        fn wants_ticks(&self) -> bool {
            true
        }

        fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
            let mut out = Vec::new();
            write(&mut out, tick).expect("written");
            let value: Value = serde_json::from_slice(&out).expect("JSON");
            assert_eq!(conforms(&value, &schema(), "NavState"), Ok(()), "tick {}", tick.index);
            self.0 += 1;
            Ok(())
        }
    }

    #[test]
    fn every_tick_of_a_run_reads_as_serde_json_writes_it_and_keeps_to_the_schema() {
        let scenario = Scenario::builtin("table2-test5").expect("builtin");
        let scenario =
            scenario.with_overrides(["duration=8".parse().expect("valid")]).expect("valid");
        let mut checker = Checker(0);
        run::run(&scenario, &mut [&mut checker], &Interrupt::new()).expect("runs");
        assert_eq!(checker.0, 800);
    }
}
