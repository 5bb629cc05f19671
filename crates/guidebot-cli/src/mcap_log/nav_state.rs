//! `/nav/state`: everything the navigator decided and saw at a tick, as one JSON object
//! (`LOG_FORMAT.md` documents every field), and the JSON schema Foxglove reads the fields from.

use std::io::{self, Write};

use guidebot_core::{Behavior, Events, Pose2, WheelSpeeds};
use serde_json::ser::{CompactFormatter, Formatter};
use serde_json::{Value, json};

use crate::run::Tick;

/// Schema name of the channel.
pub(crate) const SCHEMA_NAME: &str = "guidebot.NavState";

/// Writes a tick's state as JSON into `out` (cleared first).
///
/// Written by hand rather than through `serde::Serialize`: the fields and names are fixed, so
/// the keys go out as they are (serde_json escapes every key, which cost a third of the
/// encoding). Numbers go through serde_json's own formatter, so the text is what
/// `serde_json::to_writer` gives (a test holds it to that).
pub(crate) fn write(out: &mut Vec<u8>, tick: &Tick<'_>) -> io::Result<()> {
    out.clear();
    let mut json = Json(out);
    json.raw("{\"tick\":")?;
    CompactFormatter.write_u64(json.0, tick.index as u64)?;
    json.raw(",\"time\":")?;
    CompactFormatter.write_f64(json.0, tick.nanos as f64 / 1e9)?;
    json.raw(",\"behavior\":")?;
    json.name(tick.behavior.name())?;
    json.raw(",\"events\":[")?;
    for (i, name) in tick.events.names().enumerate() {
        if i > 0 {
            json.raw(",")?;
        }
        json.name(name)?;
    }
    json.raw("]")?;
    if let Some(t) = tick.transition {
        json.raw(",\"transition\":{\"from\":")?;
        json.name(t.from.name())?;
        json.raw(",\"to\":")?;
        json.name(t.to.name())?;
        json.raw("}")?;
    }
    json.raw(",\"target\":")?;
    CompactFormatter.write_u8(json.0, tick.target)?;
    json.field(",\"dist_to_goal\":", tick.dist_to_goal)?;
    json.field(",\"heading_error\":", tick.heading_error)?;
    json.raw(",\"setpoints\":")?;
    json.wheels(tick.setpoints)?;
    json.raw(",\"wheel_speeds\":")?;
    json.wheels(tick.wheel_speeds)?;
    json.raw(",\"true_pose\":")?;
    json.pose(tick.true_pose)?;
    json.raw(",\"estimated_pose\":")?;
    json.pose(tick.estimated_pose)?;
    json.raw(",\"ranges\":")?;
    json.ranges(tick.ranges)?;
    json.raw(",\"true_ranges\":")?;
    json.ranges(tick.true_ranges)?;
    json.field(",\"compass\":", tick.compass)?;
    json.raw(",\"encoders\":{\"left\":")?;
    CompactFormatter.write_i32(json.0, tick.encoders.left)?;
    json.raw(",\"right\":")?;
    CompactFormatter.write_i32(json.0, tick.encoders.right)?;
    json.raw("},\"people\":[")?;
    for (i, person) in tick.people.iter().enumerate() {
        if i > 0 {
            json.raw(",")?;
        }
        json.object(&[("x", person[0]), ("y", person[1])])?;
    }
    json.raw("],\"collisions\":")?;
    CompactFormatter.write_u32(json.0, tick.collisions)?;
    json.raw("}")
}

/// JSON text being written.
struct Json<'a>(&'a mut Vec<u8>);

impl Json<'_> {
    /// Punctuation and keys, as they are.
    fn raw(&mut self, text: &str) -> io::Result<()> {
        self.0.write_all(text.as_bytes())
    }

    /// One of the core's names: lower-case words and dashes, nothing to escape.
    fn name(&mut self, name: &str) -> io::Result<()> {
        debug_assert!(name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-'), "{name}");
        self.raw("\"")?;
        self.raw(name)?;
        self.raw("\"")
    }

    /// `key` (with its punctuation) and the number, or nothing when the number is not finite
    /// (no reading, NaN, nothing within reach): JSON has no infinity, and a key that may hold
    /// a number or `null` is a type union, which Foxglove's schema reader refuses.
    fn field(&mut self, key: &str, x: f32) -> io::Result<()> {
        if !x.is_finite() {
            return Ok(());
        }
        self.raw(key)?;
        CompactFormatter.write_f32(self.0, x)
    }

    /// An object of the finite ones of these numbers.
    fn object(&mut self, fields: &[(&str, f32)]) -> io::Result<()> {
        self.raw("{")?;
        let mut first = true;
        for (key, x) in fields {
            if x.is_finite() {
                self.raw(if first { "\"" } else { ",\"" })?;
                self.raw(key)?;
                self.raw("\":")?;
                CompactFormatter.write_f32(self.0, *x)?;
                first = false;
            }
        }
        self.raw("}")
    }

    /// Readings in sensor order, each `{"range": r}`, or `{}` where there is none.
    fn ranges(&mut self, xs: &[f32]) -> io::Result<()> {
        self.raw("[")?;
        for (i, x) in xs.iter().enumerate() {
            if i > 0 {
                self.raw(",")?;
            }
            self.object(&[("range", *x)])?;
        }
        self.raw("]")
    }

    fn wheels(&mut self, w: WheelSpeeds) -> io::Result<()> {
        self.object(&[("left", w.left), ("right", w.right)])
    }

    fn pose(&mut self, p: Pose2) -> io::Result<()> {
        self.object(&[("x", p.x), ("y", p.y), ("heading", p.heading)])
    }
}

/// The JSON schema of the messages, with the behavior and event names the core has.
///
/// It keeps to what Foxglove's JSON-schema reader takes: every property has one type (no
/// `["number", "null"]`), and array items are numbers, strings or objects (no arrays of
/// arrays). A number that is not finite is left out, so those are not `required`.
pub(crate) fn schema() -> Value {
    let number = |what: &str| json!({"type": "number", "description": what});
    let numbers = |what: &str, keys: &[&str]| {
        let properties: serde_json::Map<String, Value> =
            keys.iter().map(|k| ((*k).to_owned(), json!({"type": "number"}))).collect();
        json!({"type": "object", "description": what, "properties": properties})
    };
    let wheels = |what: &str| numbers(what, &["left", "right"]);
    let pose = |what: &str| numbers(what, &["x", "y", "heading"]);
    let ranges = |what: &str| {
        json!({"type": "array", "description": what,
               "items": numbers("one sensor's; no `range` where there is none", &["range"])})
    };
    let behaviors: Vec<&str> = Behavior::ALL.iter().map(|b| b.name()).collect();
    let events: Vec<&str> = Events::NAMES.iter().map(|(_, name)| *name).collect();
    let behavior = json!({"type": "string", "enum": behaviors});
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": SCHEMA_NAME,
        "description": "The guidebot navigator's state at one control tick. SI units (m, rad, s, rad/s); a number that is not finite is left out.",
        "type": "object",
        "properties": {
            "tick": {"type": "integer", "description": "control tick from 0"},
            "time": number("simulation time, s (the log time)"),
            "behavior": behavior,
            "events": {"type": "array", "items": {"type": "string", "enum": events}},
            "transition": {
                "type": "object",
                "description": "the behavior change this tick; left out when there is none",
                "properties": {"from": behavior, "to": behavior},
                "required": ["from", "to"]
            },
            "target": {"type": "integer", "description": "index of the route point driven to"},
            "dist_to_goal": number("navigator's distance to the target, m"),
            "heading_error": number("navigator's heading error, rad"),
            "setpoints": wheels("wheel set-points, rad/s"),
            "wheel_speeds": wheels("wheel speeds the motors turned at, rad/s"),
            "true_pose": pose("where the robot really was, world frame"),
            "estimated_pose": pose("where the navigator believed it was"),
            "ranges": ranges("readings in sensor order, m"),
            "true_ranges": ranges("true ranges along the sensors' axes, m; no `range` where nothing is within reach"),
            "compass": number("compass reading, rad; left out when there is none"),
            "encoders": {"type": "object", "properties": {"left": {"type": "integer"}, "right": {"type": "integer"}}, "required": ["left", "right"]},
            "people": {"type": "array", "items": numbers("a person's position, world frame, m", &["x", "y"])},
            "collisions": {"type": "integer", "description": "contacts begun during the tick"}
        },
        "required": ["tick", "time", "behavior", "events", "target", "setpoints", "wheel_speeds",
                     "true_pose", "estimated_pose", "ranges", "true_ranges", "encoders", "people",
                     "collisions"]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CliError;
    use crate::interrupt::Interrupt;
    use crate::run::{self, RunListener};
    use guidebot_core::{EncoderCounts, Transition};
    use guidebot_sim::Scenario;

    /// The fields through derived `Serialize` impls, as they would be written by serde: the
    /// hand-written text must not differ from this by a byte.
    mod derived {
        use guidebot_core::{Events, Pose2, WheelSpeeds};
        use serde::Serialize;
        use serde::ser::Serializer;

        use crate::run::Tick;

        /// A number when it is finite; left out otherwise.
        fn finite(x: f32) -> Option<f32> {
            x.is_finite().then_some(x)
        }

        /// The names of the events set.
        struct EventNames(Events);

        impl Serialize for EventNames {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_seq(self.0.names())
            }
        }

        #[derive(Serialize)]
        struct Wheels {
            #[serde(skip_serializing_if = "Option::is_none")]
            left: Option<f32>,
            #[serde(skip_serializing_if = "Option::is_none")]
            right: Option<f32>,
        }

        impl From<WheelSpeeds> for Wheels {
            fn from(w: WheelSpeeds) -> Self {
                Self { left: finite(w.left), right: finite(w.right) }
            }
        }

        #[derive(Serialize)]
        struct Pose {
            #[serde(skip_serializing_if = "Option::is_none")]
            x: Option<f32>,
            #[serde(skip_serializing_if = "Option::is_none")]
            y: Option<f32>,
            #[serde(skip_serializing_if = "Option::is_none")]
            heading: Option<f32>,
        }

        impl From<Pose2> for Pose {
            fn from(p: Pose2) -> Self {
                Self { x: finite(p.x), y: finite(p.y), heading: finite(p.heading) }
            }
        }

        #[derive(Serialize)]
        struct Range {
            #[serde(skip_serializing_if = "Option::is_none")]
            range: Option<f32>,
        }

        fn ranges(xs: &[f32]) -> Vec<Range> {
            xs.iter().map(|x| Range { range: finite(*x) }).collect()
        }

        #[derive(Serialize)]
        struct Person {
            #[serde(skip_serializing_if = "Option::is_none")]
            x: Option<f32>,
            #[serde(skip_serializing_if = "Option::is_none")]
            y: Option<f32>,
        }

        #[derive(Serialize)]
        struct TransitionNames {
            from: &'static str,
            to: &'static str,
        }

        #[derive(Serialize)]
        struct Encoders {
            left: i32,
            right: i32,
        }

        #[derive(Serialize)]
        struct NavState {
            tick: usize,
            time: f64,
            behavior: &'static str,
            events: EventNames,
            #[serde(skip_serializing_if = "Option::is_none")]
            transition: Option<TransitionNames>,
            target: u8,
            #[serde(skip_serializing_if = "Option::is_none")]
            dist_to_goal: Option<f32>,
            #[serde(skip_serializing_if = "Option::is_none")]
            heading_error: Option<f32>,
            setpoints: Wheels,
            wheel_speeds: Wheels,
            true_pose: Pose,
            estimated_pose: Pose,
            ranges: Vec<Range>,
            true_ranges: Vec<Range>,
            #[serde(skip_serializing_if = "Option::is_none")]
            compass: Option<f32>,
            encoders: Encoders,
            people: Vec<Person>,
            collisions: u32,
        }

        /// Writes a tick's state as JSON into `out` (cleared first), through `Serialize`.
        pub(super) fn write(out: &mut Vec<u8>, tick: &Tick<'_>) -> serde_json::Result<()> {
            out.clear();
            let state = NavState {
                tick: tick.index,
                time: tick.nanos as f64 / 1e9,
                behavior: tick.behavior.name(),
                events: EventNames(tick.events),
                transition: tick
                    .transition
                    .map(|t| TransitionNames { from: t.from.name(), to: t.to.name() }),
                target: tick.target,
                dist_to_goal: finite(tick.dist_to_goal),
                heading_error: finite(tick.heading_error),
                setpoints: tick.setpoints.into(),
                wheel_speeds: tick.wheel_speeds.into(),
                true_pose: tick.true_pose.into(),
                estimated_pose: tick.estimated_pose.into(),
                ranges: ranges(tick.ranges),
                true_ranges: ranges(tick.true_ranges),
                compass: finite(tick.compass),
                encoders: Encoders { left: tick.encoders.left, right: tick.encoders.right },
                people: tick
                    .people
                    .iter()
                    .map(|p| Person { x: finite(p[0]), y: finite(p[1]) })
                    .collect(),
                collisions: tick.collisions,
            };
            serde_json::to_writer(out, &state)
        }
    }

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

    fn same_as_derived(tick: &Tick<'_>) {
        let (mut by_hand, mut derived) = (Vec::new(), Vec::new());
        write(&mut by_hand, tick).expect("written");
        derived::write(&mut derived, tick).expect("serialized");
        assert_eq!(String::from_utf8_lossy(&by_hand), String::from_utf8_lossy(&derived));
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

    #[test]
    fn the_text_is_what_serde_json_makes_of_the_same_fields() {
        let odd = [-0.0, f32::MIN_POSITIVE / 2.0, f32::MAX, -1e-7, f32::NEG_INFINITY, 1e10];
        let people = [[f32::NAN, -0.0], [1e-3, 12.5]];
        let mut tick = sample(&odd, &odd[..2], &people);
        same_as_derived(&tick);
        tick.people = &[];
        tick.transition = None;
        tick.compass = -std::f32::consts::PI;
        tick.encoders = EncoderCounts::new(i32::MIN, i32::MAX);
        tick.collisions = u32::MAX;
        tick.target = u8::MAX;
        same_as_derived(&tick);
        for behavior in Behavior::ALL {
            tick.behavior = behavior;
            tick.transition = Some(Transition { from: behavior, to: Behavior::GoToGoal });
            tick.events = Events::all();
            same_as_derived(&tick);
            tick.events = Events::empty();
            same_as_derived(&tick);
        }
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
            same_as_derived(tick);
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
