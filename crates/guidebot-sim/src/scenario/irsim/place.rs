//! Where a group of `number` objects starts and what it heads for, as IR-SIM's `distribution`
//! places them: as listed (`manual`), drawn uniformly at random within a range (`random`), or
//! evenly round a circle, each heading for the point opposite (`circle`).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_yaml_ng::Value;

use super::Refusal;

/// A group's states and goals, one of each per object.
type Placed = (Vec<Value>, Vec<Value>);

/// The world's extent, m: IR-SIM's `offset` to `offset + [width, height]`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Extent {
    pub low: [f64; 2],
    pub high: [f64; 2],
}

impl Extent {
    /// The extent of a world section (`height` and `width` 10 m and `offset` [0, 0] unless given).
    pub(super) fn of(world: Option<&Value>) -> Self {
        let number = |key: &str, default: f64| {
            world.and_then(|w| w.get(key)).and_then(Value::as_f64).unwrap_or(default)
        };
        let offset = world.and_then(|w| w.get("offset")).and_then(Value::as_sequence);
        let at = |i: usize| offset.and_then(|o| o.get(i)).and_then(Value::as_f64).unwrap_or(0.0);
        let low = [at(0), at(1)];
        Self { low, high: [low[0] + number("width", 10.0), low[1] + number("height", 10.0)] }
    }
}

/// The ranges IR-SIM draws a random polygon's parameters from.
#[derive(Debug, Clone, Copy)]
pub(super) struct PolygonRanges {
    pub center: [f64; 4],
    pub avg_radius: [f64; 2],
    pub irregularity: [f64; 2],
    pub spikeyness: [f64; 2],
    /// Whole numbers, the upper bound excluded.
    pub vertices: [i64; 2],
}

/// Draws placements from one seed, group after group, so a world and a seed always place its
/// objects alike.
pub(super) struct Placer {
    rng: ChaCha8Rng,
}

/// How many draws a random placement makes for one object to keep `min_distance` from the
/// others before it takes the last.
const TRIES: usize = 100;

impl Placer {
    /// A placer drawing from `seed`.
    pub(super) fn new(seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// The states and goals of a group placed by `distribution` (`None` for `manual`: the
    /// listed ones stand), or the field and problem of a distribution it cannot read.
    pub(super) fn place(
        &mut self,
        distribution: Option<&Value>,
        number: usize,
        extent: Extent,
        at: &str,
    ) -> Result<Option<Placed>, Refusal> {
        let Some(d) = distribution else { return Ok(None) };
        let name = d.get("name").and_then(Value::as_str).unwrap_or("manual");
        let triple = |key: &str, default: [f64; 3]| -> Result<[f64; 3], (String, String)> {
            let Some(v) = d.get(key) else { return Ok(default) };
            let xs: Option<Vec<f64>> = v
                .as_sequence()
                .map(|s| s.iter().map(Value::as_f64).collect())
                .and_then(|xs: Option<Vec<f64>>| xs);
            match xs {
                Some(xs) if (2..=3).contains(&xs.len()) => {
                    Ok([xs[0], xs[1], xs.get(2).copied().unwrap_or(default[2])])
                }
                _ => Err((
                    format!("{at}.distribution.{key}"),
                    "must be [x, y] or [x, y, heading]".into(),
                )),
            }
        };
        let pi = std::f64::consts::PI;
        match name {
            "manual" => Ok(None),
            "random" => {
                let low = triple("range_low", [extent.low[0] + 0.5, extent.low[1] + 0.5, -pi])?;
                let high = triple("range_high", [extent.high[0] - 0.5, extent.high[1] - 0.5, pi])?;
                // The numbers are finite (the world is checked for others first).
                if (0..3).any(|i| low[i] > high[i]) {
                    let why = "range_low must not exceed range_high".to_owned();
                    return Err((format!("{at}.distribution.range_low"), why));
                }
                let spacing = d.get("min_distance").and_then(Value::as_f64).unwrap_or(1.0);
                let states = self.scatter(number, low, high, spacing);
                let goals = self.scatter(number, low, high, spacing);
                Ok(Some((states, goals)))
            }
            "circle" => {
                let middle = [
                    (extent.low[0] + extent.high[0]) / 2.0,
                    (extent.low[1] + extent.high[1]) / 2.0,
                    0.0,
                ];
                let centre = triple("center", middle)?;
                let size = (extent.high[0] - extent.low[0]).min(extent.high[1] - extent.low[1]);
                let radius = d.get("radius").and_then(Value::as_f64).unwrap_or(size / 2.0 - 0.5);
                let point = |xs: [f64; 3]| Value::Sequence(xs.map(Value::from).to_vec());
                let mut states = Vec::with_capacity(number);
                let mut goals = Vec::with_capacity(number);
                for i in 0..number {
                    let theta = 2.0 * pi * i as f64 / number as f64;
                    let (c, s) = (theta.cos(), theta.sin());
                    // Facing the centre, heading for the point opposite.
                    states.push(point([
                        centre[0] + radius * c,
                        centre[1] + radius * s,
                        theta - pi,
                    ]));
                    goals.push(point([centre[0] - radius * c, centre[1] - radius * s, 0.0]));
                }
                Ok(Some((states, goals)))
            }
            other => Err((
                format!("{at}.distribution.name"),
                format!(
                    "distribution `{other}` is not supported; only `manual`, `random` and `circle`"
                ),
            )),
        }
    }

    /// A number drawn uniformly in [low, high) (`low` if the range is empty).
    pub(super) fn uniform(&mut self, low: f64, high: f64) -> f64 {
        if high > low { self.rng.random_range(low..high) } else { low }
    }

    /// A whole number drawn uniformly in [low, high) (`low` if the range is empty).
    pub(super) fn whole(&mut self, low: i64, high: i64) -> i64 {
        if high > low { self.rng.random_range(low..high) } else { low }
    }

    /// A number drawn from a normal distribution (`mean` if `spread` is not positive).
    pub(super) fn normal(&mut self, mean: f64, spread: f64) -> f64 {
        match rand_distr::Normal::new(mean, spread) {
            Ok(n) if spread > 0.0 => rand_distr::Distribution::sample(&n, &mut self.rng),
            _ => mean,
        }
    }

    /// IR-SIM's random polygon (`random_shape: true`): a centre drawn in `center_range`
    /// ([x0, y0, x1, y1]), an average radius, irregularity, spikeyness and a number of vertices
    /// drawn in their ranges, then vertices at random angle steps round the centre at radii
    /// drawn about the average. The polygon is star-shaped about its centre (returned first).
    pub(super) fn polygon(&mut self, ranges: &PolygonRanges) -> ([f64; 2], Vec<[f64; 2]>) {
        let r = ranges;
        let centre =
            [self.uniform(r.center[0], r.center[2]), self.uniform(r.center[1], r.center[3])];
        let average = self.uniform(r.avg_radius[0], r.avg_radius[1]);
        let irregularity = self.uniform(r.irregularity[0], r.irregularity[1]).clamp(0.0, 1.0);
        let spikeyness = self.uniform(r.spikeyness[0], r.spikeyness[1]).clamp(0.0, 1.0);
        let n = self.whole(r.vertices[0], r.vertices[1]).max(3) as usize;
        let tau = std::f64::consts::TAU;
        let irregularity = irregularity * tau / n as f64;
        let spikeyness = spikeyness * average;
        let mut steps: Vec<f64> = (0..n)
            .map(|_| self.uniform(tau / n as f64 - irregularity, tau / n as f64 + irregularity))
            .collect();
        let total: f64 = steps.iter().sum::<f64>() / tau;
        for s in &mut steps {
            *s /= total;
        }
        let mut angle = self.uniform(0.0, tau);
        let mut points = Vec::with_capacity(n);
        for step in steps {
            let radius = self.normal(average, spikeyness).clamp(0.0, 2.0 * average);
            points.push([centre[0] + radius * angle.cos(), centre[1] + radius * angle.sin()]);
            angle += step;
        }
        (centre, points)
    }

    /// `number` points drawn uniformly in [low, high), each redrawn (up to [`TRIES`] times)
    /// while nearer than `spacing` to one drawn before.
    fn scatter(
        &mut self,
        number: usize,
        low: [f64; 3],
        high: [f64; 3],
        spacing: f64,
    ) -> Vec<Value> {
        let mut points: Vec<[f64; 3]> = Vec::with_capacity(number);
        for _ in 0..number {
            let mut point = [0.0; 3];
            for _ in 0..TRIES {
                for i in 0..3 {
                    point[i] = if high[i] > low[i] {
                        self.rng.random_range(low[i]..high[i])
                    } else {
                        low[i]
                    };
                }
                let clear =
                    points.iter().all(|p| (p[0] - point[0]).hypot(p[1] - point[1]) >= spacing);
                if clear {
                    break;
                }
            }
            points.push(point);
        }
        points.into_iter().map(|p| Value::Sequence(p.map(Value::from).to_vec())).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extent() -> Extent {
        Extent { low: [0.0, 0.0], high: [10.0, 10.0] }
    }

    fn xy(v: &Value) -> [f64; 3] {
        let s = v.as_sequence().expect("a point");
        [0, 1, 2].map(|i| s[i].as_f64().expect("a number"))
    }

    #[test]
    fn random_placement_is_seeded_in_range_and_spaced() {
        let d: Value =
            serde_yaml_ng::from_str("{name: random, range_low: [2, 3, -1], range_high: [8, 9, 1]}")
                .expect("yaml");
        let place = |seed| Placer::new(seed).place(Some(&d), 6, extent(), "robot[0]");
        let (states, goals) = place(7).expect("placed").expect("random");
        assert_eq!((states.len(), goals.len()), (6, 6));
        let again = place(7).expect("placed").expect("random");
        assert_eq!((states.clone(), goals.clone()), again, "the same seed places alike");
        assert_ne!(place(8).expect("placed").expect("random").0, states, "another seed");
        let points: Vec<[f64; 3]> = states.iter().chain(&goals).map(xy).collect();
        for p in &points {
            assert!((2.0..8.0).contains(&p[0]) && (3.0..9.0).contains(&p[1]), "{p:?}");
            assert!((-1.0..1.0).contains(&p[2]), "{p:?}");
        }
        for (i, a) in points[..6].iter().enumerate() {
            for b in &points[i + 1..6] {
                assert!((a[0] - b[0]).hypot(a[1] - b[1]) >= 1.0, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn random_placement_defaults_to_the_world_less_half_a_metre() {
        let d: Value = serde_yaml_ng::from_str("{name: random}").expect("yaml");
        let wide = Extent { low: [-5.0, 0.0], high: [5.0, 20.0] };
        let (states, _) = Placer::new(1).place(Some(&d), 20, wide, "r").expect("ok").expect("r");
        for p in states.iter().map(xy) {
            assert!((-4.5..4.5).contains(&p[0]) && (0.5..19.5).contains(&p[1]), "{p:?}");
        }
    }

    #[test]
    fn random_polygons_are_seeded_and_within_their_ranges() {
        let ranges = PolygonRanges {
            center: [5.0, 10.0, 40.0, 30.0],
            avg_radius: [0.5, 2.0],
            irregularity: [0.0, 1.0],
            spikeyness: [0.0, 1.0],
            vertices: [4, 6],
        };
        let draw = |seed| Placer::new(seed).polygon(&ranges);
        assert_eq!(draw(3), draw(3), "the same seed draws the same polygon");
        for seed in 0..50 {
            let (c, points) = draw(seed);
            assert!((5.0..40.0).contains(&c[0]) && (10.0..30.0).contains(&c[1]), "{c:?}");
            assert!((4..6).contains(&points.len()), "{}", points.len());
            for p in &points {
                assert!((p[0] - c[0]).hypot(p[1] - c[1]) <= 4.0 + 1e-9, "within twice the radius");
            }
        }
    }

    #[test]
    fn a_circle_faces_its_centre_and_heads_across() {
        let d: Value =
            serde_yaml_ng::from_str("{name: circle, radius: 4, center: [5, 5]}").expect("yaml");
        let (states, goals) =
            Placer::new(0).place(Some(&d), 4, extent(), "r").expect("ok").expect("c");
        let (s, g) = (xy(&states[1]), xy(&goals[1]));
        assert!((s[0] - 5.0).abs() < 1e-9 && (s[1] - 9.0).abs() < 1e-9, "{s:?}");
        assert!((g[0] - 5.0).abs() < 1e-9 && (g[1] - 1.0).abs() < 1e-9, "{g:?}");
        assert!((s[2] + std::f64::consts::FRAC_PI_2).abs() < 1e-9, "faces the centre");
        let bad: Value = serde_yaml_ng::from_str("{name: grid}").expect("yaml");
        let e = Placer::new(0).place(Some(&bad), 2, extent(), "robot[1]").expect_err("grid");
        assert_eq!(e.0, "robot[1].distribution.name");
    }
}
