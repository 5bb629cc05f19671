//! Reading an IR-SIM object's fields with IR-SIM's defaults: numbers, flags, points, its shape
//! (random ones drawn from the world's seed), its goals and its lidar.

use serde_yaml_ng::Value;

use super::Refusal;
use super::object::Shape;
use super::place::{Placer, PolygonRanges};
use super::yaml::is_numbers;
use crate::scenario::limits::MAX_POLYGON_POINTS;

pub(super) fn number(v: &Value, key: &str, at: &str) -> Result<Option<f32>, Refusal> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(x) => x
            .as_f64()
            .map(|x| Some(x as f32))
            .ok_or_else(|| (format!("{at}.{key}"), "must be a number".into())),
    }
}

pub(super) fn numbers(v: &Value, key: &str, at: &str) -> Result<Option<Vec<f32>>, Refusal> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(x) if is_numbers(x) => Ok(Some(
            x.as_sequence()
                .into_iter()
                .flatten()
                .filter_map(Value::as_f64)
                .map(|x| x as f32)
                .collect(),
        )),
        Some(_) => Err((format!("{at}.{key}"), "must be a list of numbers".into())),
    }
}

pub(super) fn flag(v: &Value, key: &str, at: &str) -> Result<bool, Refusal> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(false),
        Some(x) => {
            x.as_bool().ok_or_else(|| (format!("{at}.{key}"), "must be true or false".into()))
        }
    }
}

pub(super) fn points(v: &Value, at: &str) -> Result<Vec<[f32; 2]>, Refusal> {
    let bad = || (format!("{at}.vertices"), "must be a list of [x, y] points".to_owned());
    let items = v.get("vertices").and_then(Value::as_sequence).ok_or_else(bad)?;
    if items.len() > MAX_POLYGON_POINTS {
        let why = format!("at most {MAX_POLYGON_POINTS} points to a polygon, not {}", items.len());
        return Err((format!("{at}.vertices"), why));
    }
    items
        .iter()
        .map(|p| {
            let xy = p.as_sequence().filter(|_| is_numbers(p)).ok_or_else(bad)?;
            match xy.as_slice() {
                [x, y, ..] => {
                    Ok([x.as_f64().unwrap_or(0.0) as f32, y.as_f64().unwrap_or(0.0) as f32])
                }
                _ => Err(bad()),
            }
        })
        .collect()
}

pub(super) fn range<const N: usize>(
    v: &Value,
    key: &str,
    at: &str,
    default: [f64; N],
) -> Result<[f64; N], Refusal> {
    match numbers(v, key, at)? {
        None => Ok(default),
        Some(xs) if xs.len() == N => Ok(std::array::from_fn(|i| f64::from(xs[i]))),
        Some(_) => Err((format!("{at}.{key}"), format!("must be {N} numbers"))),
    }
}

pub(super) fn shape(v: Option<&Value>, at: &str, placer: &mut Placer) -> Result<Shape, Refusal> {
    let at = format!("{at}.shape");
    let Some(v) = v.filter(|v| !v.is_null()) else {
        return Ok(Shape::Circle { radius: 0.2, center: [0.0; 2] });
    };
    let name = v.get("name").and_then(Value::as_str).unwrap_or("circle");
    let size = |key: &str| -> Result<f32, Refusal> {
        number(v, key, &at)?.ok_or_else(|| (format!("{at}.{key}"), "missing".to_owned()))
    };
    // IR-SIM draws a random shape's size from its ranges, here from the world's seed.
    if flag(v, "random_shape", &at)? {
        return match name {
            "circle" => {
                let [low, high] = range(v, "radius_range", &at, [0.1, 1.0])?;
                Ok(Shape::Circle { radius: placer.uniform(low, high) as f32, center: [0.0; 2] })
            }
            "polygon" => {
                let whole = range(v, "num_vertices_range", &at, [4.0, 10.0])?;
                let ranges = PolygonRanges {
                    center: range(v, "center_range", &at, [0.0; 4])?,
                    avg_radius: range(v, "avg_radius_range", &at, [0.1, 1.0])?,
                    irregularity: range(v, "irregularity_range", &at, [0.0, 1.0])?,
                    spikeyness: range(v, "spikeyness_range", &at, [0.0, 1.0])?,
                    vertices: whole.map(|x| x as i64),
                };
                let (c, points) = placer.polygon(&ranges);
                let f = |p: [f64; 2]| [p[0] as f32, p[1] as f32];
                Ok(Shape::Star { center: f(c), vertices: points.into_iter().map(f).collect() })
            }
            other => {
                let why = format!("a random `{other}` is not supported; only circles and polygons");
                Err((format!("{at}.random_shape"), why))
            }
        };
    }
    Ok(match name {
        "circle" => {
            let center = numbers(v, "center", &at)?.unwrap_or_default();
            let c = |i: usize| center.get(i).copied().unwrap_or(0.0);
            Shape::Circle { radius: number(v, "radius", &at)?.unwrap_or(0.2), center: [c(0), c(1)] }
        }
        "rectangle" => Shape::Rectangle { length: size("length")?, width: size("width")? },
        "polygon" => Shape::Polygon { vertices: points(v, &at)? },
        "linestring" => Shape::Linestring { vertices: points(v, &at)? },
        other => {
            return Err((format!("{at}.name"), format!("a shape `{other}` is not supported")));
        }
    })
}

/// Its goals: one `[x, y, ...]`, or a list of them.
pub(super) fn goals(v: Option<&Value>, at: &str) -> Result<Vec<[f32; 2]>, Refusal> {
    let bad = || (format!("{at}.goal"), "must be [x, y, heading] or a list of them".to_owned());
    let Some(v) = v.filter(|v| !v.is_null()) else { return Ok(vec![[1.0, 9.0]]) };
    let one = |g: &Value| -> Result<[f32; 2], Refusal> {
        let xs = g.as_sequence().filter(|_| is_numbers(g)).ok_or_else(bad)?;
        match xs.as_slice() {
            [x, y, ..] => Ok([x.as_f64().unwrap_or(0.0) as f32, y.as_f64().unwrap_or(0.0) as f32]),
            _ => Err(bad()),
        }
    };
    if is_numbers(v) {
        return Ok(vec![one(v)?]);
    }
    let items = v.as_sequence().filter(|s| !s.is_empty()).ok_or_else(bad)?;
    items.iter().map(one).collect()
}

/// A robot's lidar, as `[lidar]` table lines: IR-SIM's defaults, its range noise only with
/// `noise: true` (IR-SIM's lidar2d draws no angle noise, whatever `angle_std`).
pub(super) fn lidar(sensors: Option<&Value>, at: &str) -> Result<Option<String>, Refusal> {
    let Some(sensors) = sensors.filter(|s| !s.is_null()) else { return Ok(None) };
    let sensors = super::yaml::list(sensors);
    let Some(s) = sensors.first() else { return Ok(None) };
    let at = format!("{at}.sensors[0]");
    if sensors.len() > 1 {
        let why = format!("a robot has at most one `lidar2d`, not {}", sensors.len());
        return Err((at.replace("[0]", ""), why));
    }
    let kind = s
        .get("type")
        .and_then(Value::as_str)
        .or(s.get("name").and_then(Value::as_str))
        .unwrap_or("lidar2d");
    if kind != "lidar2d" {
        let why = format!("sensor `{kind}` is not supported; only `lidar2d`");
        return Err((at, why));
    }
    let noisy = flag(s, "noise", &at)?;
    let noise = if noisy { number(s, "std", &at)?.unwrap_or(0.2) } else { 0.0 };
    let offset = numbers(s, "offset", &at)?.unwrap_or_default();
    let o = |i: usize| offset.get(i).copied().unwrap_or(0.0);
    let beams = s.get("number").map_or(Some(100), Value::as_u64);
    let beams =
        beams.ok_or_else(|| (format!("{at}.number"), "must be a whole number".to_owned()))?;
    Ok(Some(format!(
        "beams = {beams}\nrange_min = {}\nrange_max = {}\nangle_range = {}\nnoise = {noise}\noffset = [{}, {}, {}]",
        number(s, "range_min", &at)?.unwrap_or(0.0),
        number(s, "range_max", &at)?.unwrap_or(10.0),
        number(s, "angle_range", &at)?.unwrap_or(std::f32::consts::PI),
        o(0),
        o(1),
        o(2)
    )))
}
