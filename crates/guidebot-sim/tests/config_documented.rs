//! The `[config]` table of `scenarios/README.md` lists exactly the fields `Config` has, with the
//! defaults it has: a field added, removed or changed in the code and not in the README (as
//! `clear_bearing` and `blocked_distance` once were) fails here.

use guidebot_core::Config;

const README: &str = include_str!("../../../scenarios/README.md");

/// The rows of the `[config]` table: (field, default column).
fn documented() -> Vec<(String, String)> {
    let start = README.find("| `drive` | |").expect("the [config] table's first row");
    README[start..]
        .lines()
        .take_while(|line| line.starts_with("| `"))
        .map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            (cells[1].trim_matches('`').to_string(), cells[3].to_string())
        })
        .collect()
}

#[test]
fn every_config_field_is_documented_once_and_no_other() {
    let table = toml::Table::try_from(Config::paper_robot()).expect("Config serializes");
    let mut fields: Vec<&str> = table.keys().map(String::as_str).collect();
    let rows = documented();
    let mut listed: Vec<&str> = rows.iter().map(|(f, _)| f.as_str()).collect();
    fields.sort_unstable();
    listed.sort_unstable();
    assert_eq!(listed, fields, "scenarios/README.md's [config] table against Config's fields");
}

#[test]
fn documented_defaults_are_the_code_s() {
    let table = toml::Table::try_from(Config::paper_robot()).expect("Config serializes");
    for (field, default) in documented() {
        let Some(value) = table.get(&field) else { continue };
        // Numbers are written bare, small tables as inline TOML in backticks; the rest
        // ("the paper's 16", "below") are described, not listed.
        let written = if default.starts_with("`{") {
            let inline = format!("v = {}", default.trim_matches('`'));
            let parsed: toml::Table = inline.parse().unwrap_or_else(|e| panic!("{field}: {e}"));
            parsed["v"].clone()
        } else if let Ok(x) = default.parse::<f64>() {
            toml::Value::Float(x)
        } else {
            continue;
        };
        assert!(same(&written, value), "{field}: the README says {written}, the code {value}");
    }
}

/// Whether two TOML values are equal, numbers compared as numbers.
fn same(a: &toml::Value, b: &toml::Value) -> bool {
    use toml::Value::{Boolean, Float, Integer, Table};
    match (a, b) {
        (Float(_) | Integer(_), Float(_) | Integer(_)) => {
            let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|n| n as f64));
            let (x, y) = (number(a).unwrap_or(f64::NAN), number(b).unwrap_or(f64::NAN));
            (x - y).abs() <= 1e-6 * y.abs().max(1.0)
        }
        (Boolean(x), Boolean(y)) => x == y,
        (Table(x), Table(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w)))
        }
        _ => false,
    }
}
