//! How many of each thing a scenario may hold, and how large its numbers may be, checked on the
//! parsed document before anything is built from it: a hostile file gets an error naming the
//! field and the limit instead of minutes of checks or an allocation that aborts the process.

use guidebot_core::MAX_WAYPOINTS;
use toml::{Table, Value};

use super::error::Problem;

/// Robots in a scenario, the first (`start` and `route`) and those of `[[robots]]` together.
pub const MAX_ROBOTS: usize = 100;
/// Fixed obstacles (`[[obstacles]]`), not counting the hall's walls.
pub const MAX_OBSTACLES: usize = 10_000;
/// Moving obstacles (`[[people]]`).
pub const MAX_PEOPLE: usize = 1_000;
/// Points of one person's path.
pub const MAX_PATH_POINTS: usize = 1_000;
/// Vertices of one polygon obstacle.
pub const MAX_POLYGON_POINTS: usize = 64;
/// Compass disturbances (`[[faults.compass.disturbances]]`).
pub const MAX_DISTURBANCES: usize = 1_000;
/// The longest `duration` a scenario may have: a simulated day, s.
pub const MAX_DURATION: f32 = 86_400.0;

/// A problem for every list in the document longer than its limit.
pub(crate) fn check(doc: &Table) -> Vec<Problem> {
    let mut problems = Vec::new();
    let mut at_most = |field: String, list: Option<&Value>, limit: usize, what: &str| {
        let n = list.and_then(Value::as_array).map_or(0, Vec::len);
        if n > limit {
            problems.push(Problem::new(field, format!("at most {limit} {what}, not {n}")));
        }
    };
    let waypoints = "waypoints fit a route with its goal";
    let route = get(doc, &["route", "waypoints"]);
    at_most("route.waypoints".into(), route, MAX_WAYPOINTS - 1, waypoints);
    let robots = get(doc, &["robots"]);
    at_most("robots".into(), robots, MAX_ROBOTS - 1, "more robots besides the first");
    for (i, robot) in items(robots).take(MAX_ROBOTS) {
        let field = format!("robots[{i}].waypoints");
        at_most(field, robot.get("waypoints"), MAX_WAYPOINTS - 1, waypoints);
    }
    let obstacles = get(doc, &["obstacles"]);
    at_most("obstacles".into(), obstacles, MAX_OBSTACLES, "obstacles");
    for (i, obstacle) in items(obstacles).take(MAX_OBSTACLES) {
        let field = format!("obstacles[{i}].points");
        at_most(field, obstacle.get("points"), MAX_POLYGON_POINTS, "points to a polygon");
    }
    let people = get(doc, &["people"]);
    at_most("people".into(), people, MAX_PEOPLE, "people");
    for (i, person) in items(people).take(MAX_PEOPLE) {
        let field = format!("people[{i}].path");
        at_most(field, person.get("path"), MAX_PATH_POINTS, "points to a path");
    }
    let disturbances = get(doc, &["faults", "compass", "disturbances"]);
    at_most("faults.compass.disturbances".into(), disturbances, MAX_DISTURBANCES, "disturbances");
    problems
}

/// A problem for every finite number too large for the `f32` every real field is: typed,
/// it would become infinite and be reported as "must be finite" or out of its range.
pub(crate) fn beyond_f32(doc: &Table) -> Vec<Problem> {
    fn walk(value: &Value, path: &mut String, problems: &mut Vec<Problem>) {
        match value {
            Value::Float(x) if x.is_finite() && x.abs() > f64::from(f32::MAX) => {
                let message = format!("{x:e} is out of range for f32 (at most ±{:e})", f32::MAX);
                problems.push(Problem::new(path.clone(), message));
            }
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let len = path.len();
                    path.push_str(&format!("[{i}]"));
                    walk(item, path, problems);
                    path.truncate(len);
                }
            }
            Value::Table(table) => {
                for (key, item) in table {
                    let len = path.len();
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(key);
                    walk(item, path, problems);
                    path.truncate(len);
                }
            }
            _ => {}
        }
    }
    let mut problems = Vec::new();
    for (key, value) in doc {
        walk(value, &mut key.clone(), &mut problems);
    }
    problems
}

/// The value at a path of keys, if every step is a table holding the next.
fn get<'a>(doc: &'a Table, path: &[&str]) -> Option<&'a Value> {
    let (last, parents) = path.split_last()?;
    let mut table = doc;
    for key in parents {
        table = table.get(*key)?.as_table()?;
    }
    table.get(*last)
}

/// The tables of an array of tables, with their indexes.
fn items(list: Option<&Value>) -> impl Iterator<Item = (usize, &Table)> {
    let items = list.and_then(Value::as_array).map_or(&[][..], Vec::as_slice);
    items.iter().enumerate().filter_map(|(i, v)| Some((i, v.as_table()?)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problems(text: &str) -> Vec<String> {
        let doc: Table = toml::from_str(text).expect("TOML");
        check(&doc).into_iter().map(|p| format!("{}: {}", p.field, p.message)).collect()
    }

    #[test]
    fn long_lists_are_refused_with_their_limit() {
        let circles =
            "{ kind = \"circle\", centre = [0, 0], radius = 1 }, ".repeat(MAX_OBSTACLES + 1);
        let text = format!("obstacles = [{circles}]\n[route]\ngoal = [1, 1]\n");
        assert_eq!(problems(&text), ["obstacles: at most 10000 obstacles, not 10001"]);
        let points = "[0, 0], ".repeat(MAX_POLYGON_POINTS + 1);
        let text = format!("[[obstacles]]\nkind = \"polygon\"\npoints = [{points}]\n");
        assert_eq!(
            problems(&text),
            ["obstacles[0].points: at most 64 points to a polygon, not 65"]
        );
        let text = format!("[[robots]]\nwaypoints = [{}]\n", "[1, 1], ".repeat(MAX_WAYPOINTS));
        assert_eq!(
            problems(&text),
            ["robots[0].waypoints: at most 63 waypoints fit a route with its goal, not 64"]
        );
    }

    #[test]
    fn numbers_too_large_for_f32_are_named() {
        let doc: Table = toml::from_str(
            "[config]\nalpha = 1e308\nbeta = 3e38\n[[obstacles]]\ncentre = [0, -1e39]\n",
        )
        .expect("TOML");
        let found: Vec<String> =
            beyond_f32(&doc).into_iter().map(|p| format!("{}: {}", p.field, p.message)).collect();
        assert_eq!(
            found,
            [
                "config.alpha: 1e308 is out of range for f32 (at most ±3.4028235e38)",
                "obstacles[0].centre[1]: -1e39 is out of range for f32 (at most ±3.4028235e38)"
            ]
        );
    }

    #[test]
    fn lists_at_their_limit_pass() {
        let points = "[0, 0], ".repeat(MAX_POLYGON_POINTS);
        let text = format!("[[obstacles]]\nkind = \"polygon\"\npoints = [{points}]\n");
        assert!(problems(&text).is_empty());
    }
}
