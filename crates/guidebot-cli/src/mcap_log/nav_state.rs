//! `/nav/state`: everything the navigator decided and saw at a tick, as one JSON object
//! (`LOG_FORMAT.md` documents every field), and the JSON schema Foxglove reads the fields from.

use guidebot_core::{Behavior, Events, Pose2, WheelSpeeds};
use serde::Serialize;
use serde::ser::{SerializeSeq, Serializer};
use serde_json::{Value, json};

use crate::run::Tick;

/// Schema name of the channel.
pub(crate) const SCHEMA_NAME: &str = "guidebot.NavState";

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

/// Writes a tick's state as JSON into `out` (cleared first).
pub(crate) fn write(out: &mut Vec<u8>, tick: &Tick<'_>) -> serde_json::Result<()> {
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
    use guidebot_core::{EncoderCounts, Transition};

    #[test]
    fn non_finite_values_are_null_and_names_are_the_cores() {
        let ranges = [0.42, f32::NAN, 1.1];
        let true_ranges = [0.41, f32::INFINITY, 1.09];
        let people = [[3.0, 1.25]];
        let tick = Tick {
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
            ranges: &ranges,
            true_ranges: &true_ranges,
            compass: f32::NAN,
            encoders: EncoderCounts::new(10234, 10480),
            people: &people,
            collisions: 0,
        };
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
}
