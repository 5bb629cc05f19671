//! Operations on a scenario's TOML document before it becomes typed: `key=value` overrides
//! and merging a file's partial tables over a preset, catching unknown keys by path.

use std::fmt;
use std::str::FromStr;

use toml::{Table, Value};

use super::error::{Problem, Segment, segments};

/// One `key=value` override of a scenario field (`config.alpha=0.6`, `seed=3`).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted path of the field.
    pub key: String,
    /// The value to set.
    pub value: Value,
}

impl Override {
    /// An override of `key` with a value.
    pub fn new(key: impl Into<String>, value: impl Into<Value>) -> Self {
        Self { key: key.into(), value: value.into() }
    }
}

impl FromStr for Override {
    type Err = String;

    /// Parses `key=value`; the value is read as TOML (`0.6`, `true`, `[1, 2]`, `"text"`), and
    /// anything that is not TOML is taken as a string.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (key, raw) = s.split_once('=').ok_or_else(|| format!("`{s}` is not key=value"))?;
        let key = key.trim();
        if key.is_empty() || segments(key).is_empty() {
            return Err(format!("`{s}` has no key before `=`"));
        }
        let indexes = key.split('[').skip(1).map(|rest| rest.split(']').next().unwrap_or(rest));
        if let Some(bad) = indexes.into_iter().find(|i| i.trim().parse::<usize>().is_err()) {
            return Err(format!(
                "`{key}`: the index `[{bad}]` is not a whole number from 0 (negative and \
                 appending indexes are not supported)"
            ));
        }
        let raw = raw.trim();
        let value = toml::from_str::<Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| Value::String(raw.to_owned()));
        Ok(Self { key: key.to_owned(), value })
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key, Short(&self.value))
    }
}

/// A value as TOML with floats in their shortest form: `1e308` (as a user writes it), where
/// TOML's own printing spells out 309 digits.
struct Short<'v>(&'v Value);

impl fmt::Display for Short<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Value::Float(x) if x.is_nan() => f.write_str("nan"),
            Value::Float(x) if x.is_infinite() => {
                f.write_str(if *x > 0.0 { "inf" } else { "-inf" })
            }
            // Debug is the shortest text that reads back as `x`, in exponent form when long.
            Value::Float(x) => write!(f, "{x:?}"),
            Value::Array(items) => {
                f.write_str("[")?;
                for (i, item) in items.iter().enumerate() {
                    let comma = if i == 0 { "" } else { ", " };
                    write!(f, "{comma}{}", Short(item))?;
                }
                f.write_str("]")
            }
            Value::Table(table) => {
                f.write_str("{ ")?;
                for (i, (key, value)) in table.iter().enumerate() {
                    let comma = if i == 0 { "" } else { ", " };
                    let bare = !key.is_empty()
                        && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                    if bare {
                        write!(f, "{comma}{key} = {}", Short(value))?;
                    } else {
                        write!(f, "{comma}{} = {}", Value::from(key.as_str()), Short(value))?;
                    }
                }
                f.write_str(" }")
            }
            other => write!(f, "{other}"),
        }
    }
}

/// Sets the field at `key` in `doc`, creating tables on the way.
pub(crate) fn apply(doc: &mut Table, o: &Override) -> Result<(), Problem> {
    let bad = |why: &str| {
        let mut p = Problem::new(o.key.clone(), why.to_owned());
        p.set_by = Some(o.to_string());
        p
    };
    let path = segments(&o.key);
    let Some((Segment::Key(first), rest)) = path.split_first() else {
        return Err(bad("must start with a field name"));
    };
    let slot = doc.entry(first.clone()).or_insert_with(|| Value::Table(Table::new()));
    if rest.is_empty() {
        *slot = o.value.clone();
        return Ok(());
    }
    set_in(slot, rest, &o.value).map_err(bad)
}

fn set_in(here: &mut Value, path: &[Segment], value: &Value) -> Result<(), &'static str> {
    let Some((first, rest)) = path.split_first() else {
        *here = value.clone();
        return Ok(());
    };
    let child = match first {
        Segment::Key(k) => here
            .as_table_mut()
            .ok_or("a parent of this key is not a table")?
            .entry(k.clone())
            .or_insert_with(|| Value::Table(Table::new())),
        Segment::Index(i) => {
            here.as_array_mut().and_then(|a| a.get_mut(*i)).ok_or("no such array element")?
        }
    };
    set_in(child, rest, value)
}

/// Merges `over` onto `base` key by key (tables recursively, everything else replaced) and
/// reports every key of `over` that `base` does not have, as `prefix.key`.
pub(crate) fn merge(base: &mut Table, over: &Table, prefix: &str) -> Vec<Problem> {
    let mut problems = Vec::new();
    for (key, value) in over {
        let path = format!("{prefix}.{key}");
        match (base.get_mut(key), value) {
            (None, _) => problems.push(Problem::new(path, unknown_field(key, base))),
            (Some(Value::Table(inner)), Value::Table(over_inner)) => {
                problems.extend(merge(inner, over_inner, &path));
            }
            (Some(slot), _) => *slot = value.clone(),
        }
    }
    problems
}

fn unknown_field(key: &str, known: &Table) -> String {
    let names: Vec<&str> = known.keys().map(String::as_str).collect();
    format!("unknown field `{key}`, expected one of {}", names.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_print_floats_as_written() {
        for text in [
            "config.alpha=1e308",
            "config.alpha=0.6",
            "duration=3",
            "config.alpha=-1e-7",
            "route.goal=[1e300, 2.5]",
            "config.heading_pid={ kp = 1e40, \"odd key\" = inf }",
            "name=\"hall\"",
        ] {
            let o: Override = text.parse().expect("an override");
            assert_eq!(o.to_string(), text);
            let again: Override = o.to_string().parse().expect("reads back");
            assert_eq!(again, o);
        }
    }

    #[test]
    fn parses_overrides() {
        let o: Override = "config.alpha=0.6".parse().expect("valid");
        assert_eq!((o.key.as_str(), o.value.as_float()), ("config.alpha", Some(0.6)));
        let o: Override = "name = my run".parse().expect("valid");
        assert_eq!(o.value.as_str(), Some("my run"));
        let o: Override = "route.goal=[1, 2.5]".parse().expect("valid");
        assert!(o.value.is_array());
        assert!("novalue".parse::<Override>().is_err());
        assert!("=3".parse::<Override>().is_err());
        let e = "obstacles[-1].radius=0.4".parse::<Override>().expect_err("negative");
        assert!(e.contains("the index `[-1]` is not a whole number from 0"), "{e}");
        assert!("obstacles[].radius=0.4".parse::<Override>().is_err());
    }

    #[test]
    fn applies_into_nested_tables_and_arrays() {
        let mut doc: Table = toml::from_str("[[obstacles]]\nradius = 1.0\n").expect("toml");
        apply(&mut doc, &"config.heading_pid.kp=5".parse().expect("valid")).expect("applies");
        apply(&mut doc, &"obstacles[0].radius=2.0".parse().expect("valid")).expect("applies");
        assert_eq!(doc["config"]["heading_pid"]["kp"].as_integer(), Some(5));
        assert_eq!(doc["obstacles"][0]["radius"].as_float(), Some(2.0));
        let e = apply(&mut doc, &"obstacles[3].radius=2.0".parse().expect("valid"));
        assert!(e.is_err());
        assert!(doc.contains_key("config"), "document survives a failed override");
    }

    #[test]
    fn merge_reports_unknown_keys() {
        let mut base: Table = toml::from_str("a = 1\n[b]\nc = 2\n").expect("toml");
        let over: Table = toml::from_str("a = 5\n[b]\nc = 3\nd = 4\n").expect("toml");
        let problems = merge(&mut base, &over, "config");
        assert_eq!(base["a"].as_integer(), Some(5));
        assert_eq!(base["b"]["c"].as_integer(), Some(3));
        assert_eq!(problems.len(), 1);
        assert_eq!(problems[0].field, "config.b.d");
        assert!(problems[0].message.contains("unknown field `d`"));
    }
}
