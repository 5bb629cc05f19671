//! `--vary key=lo..hi`: a field drawn afresh for each run of a sweep, reproducibly from the
//! run's seed.

use std::fmt;
use std::str::FromStr;

use guidebot_sim::Override;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml::Value;

/// The stream of the run's ChaCha8 generator the draws come from: the simulator seeds its
/// noise from the same seed, and a stream of our own keeps the two independent.
const VARY_STREAM: u64 = 0x7661_7279; // "vary"

/// A field and the range its value is drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Dotted path of the field, as for `--set`.
    pub key: String,
    /// Where the value is drawn from.
    pub range: Range,
}

/// A range of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Integers from `lo` to `hi`, both included.
    Integer {
        /// Smallest value.
        lo: i64,
        /// Largest value.
        hi: i64,
    },
    /// Real numbers in `[lo, hi)` (just `lo` when they are equal).
    Real {
        /// Smallest value.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Vary {
    /// The overrides setting the field to each end of its range: checking both before a sweep
    /// catches a range the scenario rejects before any run is spent.
    pub fn bounds(&self) -> [Override; 2] {
        let (lo, hi) = match self.range {
            Range::Integer { lo, hi } => (Value::Integer(lo), Value::Integer(hi)),
            Range::Real { lo, hi } => (Value::Float(lo), Value::Float(hi)),
        };
        [Override::new(self.key.clone(), lo), Override::new(self.key.clone(), hi)]
    }
}

/// Draws every varied field's value for the run with this seed, in the order given.
pub fn draw(varies: &[Vary], seed: u64) -> Vec<Override> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(VARY_STREAM);
    varies
        .iter()
        .map(|v| {
            let value = match v.range {
                Range::Integer { lo, hi } => Value::Integer(rng.random_range(lo..=hi)),
                Range::Real { lo, hi } if lo < hi => Value::Float(rng.random_range(lo..hi)),
                Range::Real { lo, .. } => Value::Float(lo),
            };
            Override::new(v.key.clone(), value)
        })
        .collect()
}

impl FromStr for Vary {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (key, range) = s.split_once('=').ok_or_else(|| format!("`{s}` is not key=lo..hi"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(format!("`{s}` has no key before `=`"));
        }
        let (lo, hi) = range
            .split_once("..")
            .map(|(lo, hi)| (lo.trim(), hi.trim()))
            .ok_or_else(|| format!("`{range}` is not a range lo..hi"))?;
        let range = match (lo.parse::<i64>(), hi.parse::<i64>()) {
            (Ok(lo), Ok(hi)) => Range::Integer { lo, hi },
            _ => {
                let number = |text: &str| {
                    text.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("`{text}` is not a finite number"))
                };
                Range::Real { lo: number(lo)?, hi: number(hi)? }
            }
        };
        let ordered = match range {
            Range::Integer { lo, hi } => lo <= hi,
            Range::Real { lo, hi } => lo <= hi,
        };
        if !ordered {
            return Err(format!("the range `{lo}..{hi}` runs backwards"));
        }
        Ok(Self { key: key.to_owned(), range })
    }
}

impl fmt::Display for Vary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.range {
            Range::Integer { lo, hi } => write!(f, "{}={lo}..{hi}", self.key),
            Range::Real { lo, hi } => write!(f, "{}={lo}..{hi}", self.key),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_real_and_integer_ranges() {
        let v: Vary = "config.alpha=0.2..0.6".parse().expect("valid");
        assert_eq!(v.range, Range::Real { lo: 0.2, hi: 0.6 });
        let v: Vary = "physics_substeps = 1..4".parse().expect("valid");
        assert_eq!(
            (v.key.as_str(), v.range),
            ("physics_substeps", Range::Integer { lo: 1, hi: 4 })
        );
        let v: Vary = "start.heading=-0.5..0.5".parse().expect("valid");
        assert_eq!(v.range, Range::Real { lo: -0.5, hi: 0.5 });
        for bad in ["alpha", "=1..2", "a=1", "a=x..2", "a=2..1", "a=0.5..0.1", "a=1..inf"] {
            assert!(bad.parse::<Vary>().is_err(), "{bad}");
        }
    }

    #[test]
    fn draws_are_reproducible_in_range_and_differ_between_seeds() {
        let varies: Vec<Vary> = ["config.alpha=0.2..0.6", "physics_substeps=1..4"]
            .map(|s| s.parse().expect("valid"))
            .to_vec();
        let a = draw(&varies, 11);
        assert_eq!(a, draw(&varies, 11));
        let alpha = |o: &[Override]| o[0].value.as_float().expect("float");
        let mut alphas = Vec::new();
        for seed in 0..200 {
            let o = draw(&varies, seed);
            let x = alpha(&o);
            assert!((0.2..0.6).contains(&x), "{x}");
            let n = o[1].value.as_integer().expect("integer");
            assert!((1..=4).contains(&n), "{n}");
            alphas.push(x);
        }
        alphas.sort_by(f64::total_cmp);
        alphas.dedup();
        assert!(alphas.len() > 190, "seeds give different draws");
        // Uniform: about a quarter of the draws in each quarter of the range.
        let low = alphas.iter().filter(|&&x| x < 0.3).count();
        assert!((25..=75).contains(&low), "{low} of ~200 in the lowest quarter");
    }

    #[test]
    fn a_point_range_is_constant() {
        let varies = vec!["config.alpha=0.4..0.4".parse::<Vary>().expect("valid")];
        assert_eq!(draw(&varies, 3)[0].value.as_float(), Some(0.4));
        assert_eq!(varies[0].to_string(), "config.alpha=0.4..0.4");
    }
}
