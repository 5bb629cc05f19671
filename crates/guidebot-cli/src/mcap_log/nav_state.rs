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
    json.raw("],\"transition\":")?;
    match tick.transition {
        Some(t) => {
            json.raw("{\"from\":")?;
            json.name(t.from.name())?;
            json.raw(",\"to\":")?;
            json.name(t.to.name())?;
            json.raw("}")?;
        }
        None => json.raw("null")?,
    }
    json.raw(",\"target\":")?;
    CompactFormatter.write_u8(json.0, tick.target)?;
    json.raw(",\"dist_to_goal\":")?;
    json.number(tick.dist_to_goal)?;
    json.raw(",\"heading_error\":")?;
    json.number(tick.heading_error)?;
    json.raw(",\"setpoints\":")?;
    json.wheels(tick.setpoints)?;
    json.raw(",\"wheel_speeds\":")?;
    json.wheels(tick.wheel_speeds)?;
    json.raw(",\"true_pose\":")?;
    json.pose(tick.true_pose)?;
    json.raw(",\"estimated_pose\":")?;
    json.pose(tick.estimated_pose)?;
    json.raw(",\"ranges\":")?;
    json.numbers(tick.ranges)?;
    json.raw(",\"true_ranges\":")?;
    json.numbers(tick.true_ranges)?;
    json.raw(",\"compass\":")?;
    json.number(tick.compass)?;
    json.raw(",\"encoders\":{\"left\":")?;
    CompactFormatter.write_i32(json.0, tick.encoders.left)?;
    json.raw(",\"right\":")?;
    CompactFormatter.write_i32(json.0, tick.encoders.right)?;
    json.raw("},\"people\":[")?;
    for (i, person) in tick.people.iter().enumerate() {
        json.raw(if i > 0 { ",[" } else { "[" })?;
        json.number(person[0])?;
        json.raw(",")?;
        json.number(person[1])?;
        json.raw("]")?;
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

    /// A number, `null` when it is not finite (no reading, NaN, nothing within reach).
    fn number(&mut self, x: f32) -> io::Result<()> {
        if x.is_finite() { CompactFormatter.write_f32(self.0, x) } else { self.raw("null") }
    }

    fn numbers(&mut self, xs: &[f32]) -> io::Result<()> {
        self.raw("[")?;
        for (i, x) in xs.iter().enumerate() {
            if i > 0 {
                self.raw(",")?;
            }
            self.number(*x)?;
        }
        self.raw("]")
    }

    fn wheels(&mut self, w: WheelSpeeds) -> io::Result<()> {
        self.raw("{\"left\":")?;
        self.number(w.left)?;
        self.raw(",\"right\":")?;
        self.number(w.right)?;
        self.raw("}")
    }

    fn pose(&mut self, p: Pose2) -> io::Result<()> {
        self.raw("{\"x\":")?;
        self.number(p.x)?;
        self.raw(",\"y\":")?;
        self.number(p.y)?;
        self.raw(",\"heading\":")?;
        self.number(p.heading)?;
        self.raw("}")
    }
}

/// The JSON schema of the messages, with the behavior and event names the core has.
pub(crate) fn schema() -> Value {
    let number = json!({"type": "number"});
    let maybe = json!({"type": ["number", "null"]});
    let wheels = |what: &str| {
        json!({"type": "object", "description": what,
               "properties": {"left": maybe, "right": maybe}, "required": ["left", "right"]})
    };
    let pose = |what: &str| {
        json!({"type": "object", "description": what,
               "properties": {"x": maybe, "y": maybe, "heading": maybe},
               "required": ["x", "y", "heading"]})
    };
    let behaviors: Vec<&str> = Behavior::ALL.iter().map(|b| b.name()).collect();
    let events: Vec<&str> = Events::NAMES.iter().map(|(_, name)| *name).collect();
    let behavior = json!({"type": "string", "enum": behaviors});
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": SCHEMA_NAME,
        "description": "The guidebot navigator's state at one control tick. SI units (m, rad, s, rad/s); null where a value is not finite.",
        "type": "object",
        "properties": {
            "tick": {"type": "integer", "description": "control tick from 0"},
            "time": {"type": "number", "description": "simulation time, s (the log time)"},
            "behavior": behavior,
            "events": {"type": "array", "items": {"type": "string", "enum": events}},
            "transition": {
                "type": ["object", "null"],
                "properties": {"from": behavior, "to": behavior},
                "required": ["from", "to"]
            },
            "target": {"type": "integer", "description": "index of the route point driven to"},
            "dist_to_goal": {"type": ["number", "null"], "description": "navigator's distance to the target, m"},
            "heading_error": {"type": ["number", "null"], "description": "navigator's heading error, rad"},
            "setpoints": wheels("wheel set-points, rad/s"),
            "wheel_speeds": wheels("wheel speeds the motors turned at, rad/s"),
            "true_pose": pose("where the robot really was, world frame"),
            "estimated_pose": pose("where the navigator believed it was"),
            "ranges": {"type": "array", "items": maybe, "description": "readings in sensor order, m; null = no reading"},
            "true_ranges": {"type": "array", "items": maybe, "description": "true ranges along the sensors' axes, m; null = nothing within reach"},
            "compass": {"type": ["number", "null"], "description": "compass reading, rad"},
            "encoders": {"type": "object", "properties": {"left": {"type": "integer"}, "right": {"type": "integer"}}},
            "people": {"type": "array", "items": {"type": "array", "items": number, "minItems": 2, "maxItems": 2}},
            "collisions": {"type": "integer", "description": "contacts begun during the tick"}
        },
        "required": ["tick", "time", "behavior", "events", "transition", "target", "dist_to_goal",
                     "heading_error", "setpoints", "wheel_speeds", "true_pose", "estimated_pose",
                     "ranges", "true_ranges", "compass", "encoders", "people", "collisions"]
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

    /// The fields through derived `Serialize` impls, as the log first wrote them: the
    /// hand-written text must not differ from this by a byte.
    mod derived {
        use guidebot_core::{Events, Pose2, WheelSpeeds};
        use serde::Serialize;
        use serde::ser::{SerializeSeq, Serializer};

        use crate::run::Tick;

        /// A number that is `null` when it is not finite (no reading, NaN, nothing within reach).
        #[derive(Clone, Copy)]
        struct Finite(f32);

        impl Serialize for Finite {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                if self.0.is_finite() { s.serialize_f32(self.0) } else { s.serialize_none() }
            }
        }

        /// A list of numbers, each `null` when not finite.
        struct Finites<'a>(&'a [f32]);

        impl Serialize for Finites<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut seq = s.serialize_seq(Some(self.0.len()))?;
                for x in self.0 {
                    seq.serialize_element(&Finite(*x))?;
                }
                seq.end()
            }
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
            left: Finite,
            right: Finite,
        }

        impl From<WheelSpeeds> for Wheels {
            fn from(w: WheelSpeeds) -> Self {
                Self { left: Finite(w.left), right: Finite(w.right) }
            }
        }

        #[derive(Serialize)]
        struct Pose {
            x: Finite,
            y: Finite,
            heading: Finite,
        }

        impl From<Pose2> for Pose {
            fn from(p: Pose2) -> Self {
                Self { x: Finite(p.x), y: Finite(p.y), heading: Finite(p.heading) }
            }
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
        struct NavState<'a> {
            tick: usize,
            time: f64,
            behavior: &'static str,
            events: EventNames,
            transition: Option<TransitionNames>,
            target: u8,
            dist_to_goal: Finite,
            heading_error: Finite,
            setpoints: Wheels,
            wheel_speeds: Wheels,
            true_pose: Pose,
            estimated_pose: Pose,
            ranges: Finites<'a>,
            true_ranges: Finites<'a>,
            compass: Finite,
            encoders: Encoders,
            people: &'a [[f32; 2]],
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
                dist_to_goal: Finite(tick.dist_to_goal),
                heading_error: Finite(tick.heading_error),
                setpoints: tick.setpoints.into(),
                wheel_speeds: tick.wheel_speeds.into(),
                true_pose: tick.true_pose.into(),
                estimated_pose: tick.estimated_pose.into(),
                ranges: Finites(tick.ranges),
                true_ranges: Finites(tick.true_ranges),
                compass: Finite(tick.compass),
                encoders: Encoders { left: tick.encoders.left, right: tick.encoders.right },
                people: tick.people,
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
    fn non_finite_values_are_null_and_names_are_the_cores() {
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
        assert_eq!(v["ranges"], json!([0.42, null, 1.1]));
        assert_eq!(v["true_ranges"], json!([0.41, null, 1.09]));
        assert_eq!(v["compass"], Value::Null);
        assert_eq!(v["setpoints"], json!({"left": 6.75, "right": 7.25}));
        assert_eq!(v["encoders"], json!({"left": 10234, "right": 10480}));
        assert_eq!(v["people"], json!([[3.0, 1.25]]));
        let schema = schema();
        let keys: Vec<&String> = v.as_object().expect("object").keys().collect();
        let required: Vec<&str> = schema["required"]
            .as_array()
            .expect("array")
            .iter()
            .filter_map(|k| k.as_str())
            .collect();
        assert_eq!(keys.len(), required.len());
        assert!(keys.iter().all(|k| required.contains(&k.as_str())), "{keys:?}");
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

    /// Checks every tick of a run.
    struct Checker(usize);

    impl RunListener for Checker {
        fn wants_ticks(&self) -> bool {
            true
        }

        fn tick(&mut self, tick: &Tick<'_>) -> Result<(), CliError> {
            same_as_derived(tick);
            self.0 += 1;
            Ok(())
        }
    }

    #[test]
    fn every_tick_of_a_run_reads_as_serde_json_writes_it() {
        let scenario = Scenario::builtin("table2-test5").expect("builtin");
        let scenario =
            scenario.with_overrides(["duration=8".parse().expect("valid")]).expect("valid");
        let mut checker = Checker(0);
        run::run(&scenario, &mut [&mut checker], &Interrupt::new()).expect("runs");
        assert_eq!(checker.0, 800);
    }
}
