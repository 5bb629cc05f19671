//! Which keys of an IR-SIM world guidebot reads, which only change how IR-SIM draws it, and
//! which it refuses, with the check that walks a world for the first refused one.

use serde_yaml_ng::Value;

use super::Refusal;
use super::yaml::list;

/// What guidebot does with a key of an IR-SIM world.
#[derive(Clone, Copy)]
enum Key {
    /// Read into the scenario (its value is checked where it is read).
    Read,
    /// Only changes how IR-SIM draws or records the world, not what happens in it.
    Display,
    /// Read as IR-SIM's auto mode would run the world, with the warning given.
    Warn(&'static str),
    /// Would change what happens, and guidebot cannot do it: the world is refused.
    Refused(&'static str),
}

/// What a world's display-only keys (`gui`, colours, plot options) are told, as a warning.
pub(crate) const DISPLAY_ONLY: &str =
    "ignored (display only: how IR-SIM draws or records the world)";

/// What keyboard control is told: the world runs as IR-SIM runs it in its auto mode.
pub(crate) const KEYBOARD: &str = "keyboard control read as `auto` (nobody is at the keys): \
     each robot follows its behaviour, or stands still without one, as in IR-SIM's auto mode";

/// What a field of view is told: only IR-SIM's scripts ask who is in it.
pub(crate) const FOV: &str = "ignored (a field of view only answers IR-SIM's scripts' question \
     of who sees whom; no behaviour, sensor or collision uses it)";

/// The keys of each part of a world IR-SIM reads, and what guidebot does with each; a key in
/// none of them is refused as unknown.
///
/// Longer than this project's 80 lines on purpose: it is a table, one arm per key of IR-SIM's,
/// read against IR-SIM's own list; split, it would be harder to check.
fn key_of(part: &str, key: &str) -> Option<Key> {
    use Key::{Display, Read, Refused, Warn};
    const GROUP: &str = "group behaviours (flocking, formations, ORCA crowds) are not supported";
    Some(match (part, key) {
        ("top", "world" | "robot" | "obstacle") => Read,
        ("top", "gui") => Display,
        ("world", "step_time" | "collision_mode" | "control_mode" | "obstacle_map") => Read,
        ("world", "height" | "width" | "offset" | "mdownsample") => Read,
        // A fog map records what the lidars have seen, for IR-SIM's drawing and as an
        // observation; it changes nothing that happens.
        ("world", "sample_time" | "plot" | "fog_map" | "fog_map_resolution") => Display,
        ("robot", "name" | "number" | "distribution" | "kinematics" | "shape" | "state")
        | ("robot", "goal" | "goal_threshold" | "vel_max" | "vel_min" | "behavior" | "sensors")
        | ("robot", "acce" | "static") => Read,
        ("robot" | "obstacle", "color" | "plot") => Display,
        ("robot", "group_behavior") => Refused(GROUP),
        ("robot" | "obstacle", "fov" | "fov_radius") => Warn(FOV),
        // Their values are checked where they are read: the one guidebot does is accepted.
        ("robot" | "obstacle", "arrive_mode" | "unobstructed" | "state_dim") => Read,
        ("obstacle", "name" | "number" | "distribution" | "shape" | "state" | "kinematics")
        | ("obstacle", "goal" | "goal_threshold" | "vel_max" | "vel_min" | "behavior")
        | ("obstacle", "static" | "acce") => Read,
        ("shape", "name" | "radius" | "length" | "width" | "vertices" | "wheelbase") => Read,
        ("shape", "center") => Read,
        ("shape", "parts") => Refused("compound shapes are not supported"),
        // Drawn where the object is read, from the world's seed.
        ("shape", "random_shape" | "center_range" | "avg_radius_range" | "radius_range") => Read,
        ("shape", "irregularity_range" | "spikeyness_range" | "num_vertices_range") => Read,
        ("kinematics", "name" | "mode") => Read,
        ("kinematics", "alpha" | "noise") => Refused("motion noise is not supported"),
        ("behavior", "name" | "loop" | "angle_tolerance" | "wander") => Read,
        ("behavior", "range_low" | "range_high" | "target_roles") => Read,
        // `rvo`'s parameters (read for `rvo` only; `dash` has none of them).
        ("rvo", "vxmax" | "vymax" | "acce" | "factor" | "mode" | "neighbor_threshold") => Read,
        ("sensor", "name" | "type" | "range_min" | "range_max" | "angle_range" | "number") => Read,
        ("sensor", "noise" | "std" | "offset") => Read,
        // IR-SIM's lidar2d draws no angle noise (only `std`, in range), whatever `angle_std`.
        ("sensor", "angle_std") => Read,
        ("sensor", "alpha" | "plot") => Display,
        ("sensor", "motion_compensate") => Refused("not supported"),
        ("distribution", "name" | "range_low" | "range_high" | "radius" | "center") => Read,
        ("distribution", "min_distance") => Read,
        ("distribution", "non_overlapping") => {
            Refused("non-overlapping placement is not supported")
        }
        _ => return None,
    })
}

/// The first key of the world that guidebot would have to drop or change silently, with its
/// field: a feature it does not have or a key it does not know (the values are checked where
/// they are read). The keys read past on the way are added to `warnings` with what they are
/// told.
pub(super) fn refused(
    value: &Value,
    warnings: &mut Vec<(String, &'static str)>,
) -> Option<Refusal> {
    Walk { warnings }.world(value).err()
}

/// A walk over a world's keys in the order IR-SIM's parts nest, collecting warnings.
struct Walk<'a> {
    /// The keys read past, with what each is told.
    warnings: &'a mut Vec<(String, &'static str)>,
}

impl Walk<'_> {
    /// The top level, the `world` section, then each robot and obstacle with its parts; two
    /// objects of one name are refused too, as IR-SIM refuses them.
    fn world(&mut self, value: &Value) -> Result<(), Refusal> {
        self.keys("top", value, "")?;
        if let Some(world) = value.get("world") {
            self.keys("world", world, "world")?;
        }
        let mut names = std::collections::HashSet::new();
        for part in ["robot", "obstacle"] {
            let Some(entries) = value.get(part) else { continue };
            for (i, entry) in list(entries).iter().enumerate() {
                let at = format!("{part}[{i}]");
                self.keys(part, entry, &at)?;
                if let Some(name) = entry.get("name").and_then(Value::as_str)
                    && !names.insert(name)
                {
                    return Err((format!("{at}.name"), format!("`{name}` names two objects")));
                }
                self.parts(entry, &at)?;
            }
        }
        Ok(())
    }

    /// An object's shape, kinematics, placement, behaviour and sensors.
    fn parts(&mut self, entry: &Value, at: &str) -> Result<(), Refusal> {
        for shape in entry.get("shape").into_iter().flat_map(list) {
            self.keys("shape", shape, &format!("{at}.shape"))?;
        }
        for part in ["kinematics", "distribution"] {
            for v in entry.get(part).into_iter().flat_map(list) {
                self.keys(part, v, &format!("{at}.{part}"))?;
            }
        }
        for b in entry.get("behavior").into_iter().flat_map(list) {
            behavior_keys(b, &format!("{at}.behavior"))?;
        }
        for (k, sensor) in entry.get("sensors").into_iter().flat_map(list).enumerate() {
            self.keys("sensor", sensor, &format!("{at}.sensors[{k}]"))?;
        }
        Ok(())
    }

    /// Every key of a mapping against its part's table.
    fn keys(&mut self, part: &str, v: &Value, at: &str) -> Result<(), Refusal> {
        for (key, value) in v.as_mapping().into_iter().flatten() {
            let name = key.as_str().map_or_else(|| format!("{key:?}"), str::to_owned);
            let field = if at.is_empty() { name.clone() } else { format!("{at}.{name}") };
            // A feature given as `null` or `false` is off (`fog_map: null`).
            let off = value.is_null() || value.as_bool() == Some(false);
            let mut kind = key_of(part, &name);
            if (part, name.as_str()) == ("world", "control_mode")
                && value.as_str() == Some("keyboard")
            {
                kind = Some(Key::Warn(KEYBOARD));
            }
            match kind {
                Some(Key::Read) => {}
                Some(Key::Display) => self.warnings.push((field, DISPLAY_ONLY)),
                Some(Key::Warn(why)) => self.warnings.push((field, why)),
                Some(Key::Refused(_)) if off => {}
                Some(Key::Refused(why)) => return Err((field, why.to_owned())),
                None => return Err((field, UNREAD.to_owned())),
            }
        }
        Ok(())
    }
}

/// The refusal of a key guidebot does not read.
const UNREAD: &str = "is not supported (guidebot does not read it)";

/// A behaviour's keys (`at` is its field): those of the behaviour it names, `dash`'s or
/// `rvo`'s (the translation names any other).
fn behavior_keys(b: &Value, at: &str) -> Result<(), Refusal> {
    let name = b.get("name").and_then(Value::as_str);
    for (key, value) in b.as_mapping().into_iter().flatten() {
        let key = key.as_str().unwrap_or_default();
        let read = match name {
            Some("dash") => key_of("behavior", key).is_some(),
            Some("rvo") => key_of("behavior", key).or(key_of("rvo", key)).is_some(),
            _ => true,
        };
        if !read && !value.is_null() {
            return Err((format!("{at}.{key}"), UNREAD.to_owned()));
        }
    }
    Ok(())
}
