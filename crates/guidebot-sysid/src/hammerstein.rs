//! Hammerstein-Wiener models: a static input nonlinearity `f` (dead zone, then saturation),
//! the linear output-error block, then a static piecewise-linear output nonlinearity `g`:
//! `ŷ = g(B/F f(u))`.
//!
//! Fitted in three documented steps rather than one joint search:
//! 1. a grid over `f`: dead-zone widths from 0 to half the largest set-point (30 steps, then
//!    10 finer ones around the best), both dead-zone shapes ([`DeadZone`]) and saturations at
//!    none or 70, 80, 90 and 95 % of the largest set-point; each candidate is scored by the
//!    simulated fit of the ARX model of `f(u)` (one least-squares solve);
//! 2. the best three candidates are refined as output-error models of `f(u)`, the best kept;
//! 3. `g` by least squares on the linear block's simulated output: `c0 + c1 x` plus hinges
//!    `max(0, x - k)` at the 20, 40, 60 and 80 % quantiles of `x` (identity if that is
//!    singular). It can only raise the estimation fit; the validation fit says whether it
//!    generalises.

use nalgebra::{DMatrix, DVector};

use crate::arx::{self, least_squares};
use crate::fit::fit_percent;
use crate::{Estimate, Orders, Record, SysidError, oe};

/// Dead-zone widths tried on the coarse grid.
const COARSE_STEPS: usize = 30;
/// Finer widths tried around the best coarse one.
const FINE_STEPS: usize = 10;
/// Saturations tried, as shares of the largest set-point magnitude (1 = none).
const SATURATIONS: [f64; 5] = [1.0, 0.95, 0.9, 0.8, 0.7];
/// Candidates refined as output-error models.
const REFINED: usize = 3;
/// Quantiles of the linear block's output the output nonlinearity bends at.
const KNOTS: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

/// What a dead zone does to a set-point inside and beyond it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeadZone {
    /// Zero inside, the set-point unchanged beyond: a motor that stalls under a threshold
    /// (the simulator's `motor_stall_speed`).
    Stall,
    /// Zero inside, the set-point less the width beyond: friction to overcome.
    Shifted,
}

/// The static input nonlinearity `f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputNonlinearity {
    /// Half-width of the dead zone, in the input's units.
    pub dead_zone: f64,
    /// Its shape.
    pub shape: DeadZone,
    /// Largest magnitude passed on (infinite: none).
    pub saturation: f64,
}

impl InputNonlinearity {
    /// `f(u)`.
    pub fn apply(&self, u: f64) -> f64 {
        let inside = u.abs() < self.dead_zone;
        let v = match (inside, self.shape) {
            (true, _) => 0.0,
            (false, DeadZone::Stall) => u,
            (false, DeadZone::Shifted) => u - self.dead_zone * u.signum(),
        };
        v.clamp(-self.saturation, self.saturation)
    }
}

/// The static output nonlinearity `g`: `c0 + c1 x + Σ c(2+j) max(0, x - knot j)`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputNonlinearity {
    /// Where the slope changes.
    pub knots: Vec<f64>,
    /// `c0, c1, c2, ...`.
    pub coefficients: Vec<f64>,
}

impl OutputNonlinearity {
    /// `g(x) = x`.
    pub fn identity() -> Self {
        Self { knots: Vec::new(), coefficients: vec![0.0, 1.0] }
    }

    /// `g(x)`.
    pub fn apply(&self, x: f64) -> f64 {
        let hinges: f64 =
            self.knots.iter().zip(&self.coefficients[2..]).map(|(k, c)| c * (x - k).max(0.0)).sum();
        self.coefficients[0] + self.coefficients[1] * x + hinges
    }
}

/// A Hammerstein-Wiener model.
#[derive(Debug, Clone, PartialEq)]
pub struct HammersteinWiener {
    /// `f`.
    pub input: InputNonlinearity,
    /// The linear block, an output-error model of `f(u)`.
    pub linear: Estimate,
    /// `g`.
    pub output: OutputNonlinearity,
}

impl HammersteinWiener {
    /// The model's output for `u`, the linear block started from the measured `y`'s first
    /// samples (as [`crate::Model::simulate_from`]).
    pub fn simulate_from(&self, u: &[f64], y: &[f64]) -> Vec<f64> {
        let v: Vec<f64> = u.iter().map(|u| self.input.apply(*u)).collect();
        let x = self.linear.model.simulate_from(&v, y);
        x.iter().map(|x| self.output.apply(*x)).collect()
    }
}

/// The Hammerstein-Wiener model of linear `orders` for `record` (see the module's steps).
pub fn fit(record: &Record, orders: Orders) -> Result<HammersteinWiener, SysidError> {
    let orders = orders.check()?;
    let reach = record.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    let mut scored = Vec::new();
    let score = |f: InputNonlinearity, scored: &mut Vec<(f64, InputNonlinearity)>| {
        let transformed = transform(record, &f);
        if let Ok(e) = arx::fit(&transformed, orders) {
            let fit = fit_percent(&record.y, &e.model.simulate_from(&transformed.u, &record.y));
            if fit.is_finite() {
                scored.push((fit, f));
            }
        }
    };
    let step = 0.5 * reach / COARSE_STEPS as f64;
    for shape in [DeadZone::Stall, DeadZone::Shifted] {
        for share in SATURATIONS {
            let saturation = if share == 1.0 { f64::INFINITY } else { share * reach };
            for i in 0..=COARSE_STEPS {
                let f = InputNonlinearity { dead_zone: i as f64 * step, shape, saturation };
                score(f, &mut scored);
            }
        }
    }
    let best = best_of(&scored).ok_or(SysidError::NotExcited)?;
    for i in 0..=2 * FINE_STEPS {
        let offset = (i as f64 / FINE_STEPS as f64 - 1.0) * step;
        let dead_zone = (best.dead_zone + offset).max(0.0);
        score(InputNonlinearity { dead_zone, ..best }, &mut scored);
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut chosen: Option<(f64, InputNonlinearity, Estimate)> = None;
    for (_, f) in scored.iter().take(REFINED) {
        let transformed = transform(record, f);
        let Ok(linear) = oe::fit(&transformed, orders) else { continue };
        let fit = fit_percent(&record.y, &linear.model.simulate_from(&transformed.u, &record.y));
        if chosen.as_ref().is_none_or(|(best, ..)| fit > *best) {
            chosen = Some((fit, *f, linear));
        }
    }
    let (_, input, linear) = chosen.ok_or(SysidError::NotExcited)?;
    let transformed = transform(record, &input);
    let x = linear.model.simulate_from(&transformed.u, &record.y);
    let output = output_nonlinearity(&x, &record.y);
    Ok(HammersteinWiener { input, linear, output })
}

fn best_of(scored: &[(f64, InputNonlinearity)]) -> Option<InputNonlinearity> {
    scored.iter().max_by(|a, b| a.0.total_cmp(&b.0)).map(|(_, f)| *f)
}

fn transform(record: &Record, f: &InputNonlinearity) -> Record {
    Record { u: record.u.iter().map(|u| f.apply(*u)).collect(), ..record.clone() }
}

/// `g` fitted by least squares to map `x` onto `y`.
fn output_nonlinearity(x: &[f64], y: &[f64]) -> OutputNonlinearity {
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut knots: Vec<f64> =
        KNOTS.iter().map(|q| sorted[((sorted.len() - 1) as f64 * q).round() as usize]).collect();
    knots.dedup();
    let basis = |x: f64, c: usize| match c {
        0 => 1.0,
        1 => x,
        c => (x - knots[c - 2]).max(0.0),
    };
    let phi = DMatrix::from_fn(x.len(), knots.len() + 2, |r, c| basis(x[r], c));
    let target = DVector::from_column_slice(y);
    match least_squares(&phi, &target) {
        Ok((theta, _)) => OutputNonlinearity {
            knots: knots.clone(),
            coefficients: theta.iter().copied().collect(),
        },
        Err(_) => OutputNonlinearity::identity(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Model;

    #[test]
    fn the_nonlinearities_do_what_they_say() {
        let stall = InputNonlinearity { dead_zone: 1.0, shape: DeadZone::Stall, saturation: 5.0 };
        assert_eq!([stall.apply(0.5), stall.apply(-2.0), stall.apply(9.0)], [0.0, -2.0, 5.0]);
        let shifted = InputNonlinearity { shape: DeadZone::Shifted, ..stall };
        assert_eq!([shifted.apply(0.5), shifted.apply(-2.0)], [0.0, -1.0]);
        assert_eq!(OutputNonlinearity::identity().apply(3.5), 3.5);
    }

    #[test]
    fn finds_a_dead_zone_the_linear_model_cannot_see() {
        let motor = Model { a: vec![-0.85], b: vec![0.15], delay: 1, ts: 0.01 };
        let stall = InputNonlinearity { dead_zone: 1.5, shape: DeadZone::Stall, saturation: 100.0 };
        // A staircase of levels across the dead zone, 20 samples each.
        let levels = [0.0, 1.0, 3.0, -1.2, -4.0, 0.8, 2.0, -2.5, 1.4, -0.5, 5.0, -1.6];
        let u: Vec<f64> = (0..2400)
            .map(|k| levels[(k / 20) % levels.len()] * (1.0 + (k / 240) as f64 * 0.05))
            .collect();
        let v: Vec<f64> = u.iter().map(|u| stall.apply(*u)).collect();
        let y = motor.simulate(&v);
        let record = Record::new(u, y, 0.01).expect("valid");
        let orders = Orders { poles: 1, zeros: 0, delay: 1 };
        let hw = fit(&record, orders).expect("fits");
        let fit_hw = fit_percent(&record.y, &hw.simulate_from(&record.u, &record.y));
        let linear = oe::fit(&record, orders).expect("fits");
        let fit_linear = fit_percent(&record.y, &linear.model.simulate_from(&record.u, &record.y));
        assert!(fit_hw > 99.0 && fit_hw > fit_linear + 5.0, "{fit_hw} vs {fit_linear}");
        assert!((hw.input.dead_zone - 1.5).abs() < 0.2, "{:?}", hw.input);
    }
}
