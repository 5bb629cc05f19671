//! Output-error models: `y = q^-nk B(q) / F(q) u + e`, fitted by prediction-error
//! minimisation of the *simulated* output's error (what the paper's fit measures), where ARX
//! minimises the one-step equation error.
//!
//! Levenberg-Marquardt from the ARX estimate: the simulated output's sensitivities to the
//! coefficients are themselves filtered by `1 / F` (`∂ŷ/∂b_j = q^-nk-j u / F`,
//! `∂ŷ/∂a_i = -q^-i ŷ / F`), so each iteration costs one pass over the record. The first
//! [`Orders::warm_up`] samples are the measured state the simulation starts from.

use nalgebra::{DMatrix, DVector};

use crate::arx::{self, checked_inverse};
use crate::{Estimate, Model, Orders, Record, SysidError};

/// Iterations at most.
const MAX_ITERATIONS: usize = 100;
/// Stop when an accepted step lowers the cost by less than this share.
const TOLERANCE: f64 = 1e-12;

/// The output-error model of `orders` for `record`, started from its ARX estimate.
pub fn fit(record: &Record, orders: Orders) -> Result<Estimate, SysidError> {
    let start = arx::fit(record, orders)?;
    refine(record, &start.model)
}

/// Refines `start` (a model of the orders wanted) to minimise `‖y - ŷ‖²`, `ŷ` its
/// simulation over `record`.
pub fn refine(record: &Record, start: &Model) -> Result<Estimate, SysidError> {
    let orders = start.orders().check()?;
    let n0 = orders.warm_up();
    let d = orders.parameters();
    if record.len() < n0 + 2 * d {
        return Err(SysidError::TooLittleData { needed: n0 + 2 * d, got: record.len() });
    }
    let mut theta = start.parameters();
    let mut cost = simulate(record, orders, &theta, None);
    let mut lambda = 1e-3;
    let mut jacobian = DMatrix::zeros(record.len() - n0, d);
    let mut residual = DVector::zeros(record.len() - n0);
    for _ in 0..MAX_ITERATIONS {
        simulate(record, orders, &theta, Some((&mut jacobian, &mut residual)));
        let normal = jacobian.transpose() * &jacobian;
        let gradient = jacobian.transpose() * &residual;
        let mut improved = false;
        while lambda < 1e12 {
            let mut damped = normal.clone();
            for i in 0..d {
                damped[(i, i)] += lambda * normal[(i, i)].max(1e-12);
            }
            let Some(step) = damped.cholesky().map(|c| c.solve(&gradient)) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = theta.iter().zip(step.iter()).map(|(t, s)| t + s).collect();
            let trial_cost = simulate(record, orders, &trial, None);
            if trial_cost.is_finite() && trial_cost < cost {
                let gain = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
                theta = trial;
                cost = trial_cost;
                lambda = (lambda / 10.0).max(1e-12);
                improved = gain > TOLERANCE;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    simulate(record, orders, &theta, Some((&mut jacobian, &mut residual)));
    let dof = (residual.len() - d).max(1) as f64;
    let noise_variance = residual.norm_squared() / dof;
    let covariance = checked_inverse(jacobian.transpose() * &jacobian)?;
    let std_dev =
        covariance.diagonal().iter().map(|c| (c * noise_variance).max(0.0).sqrt()).collect();
    Ok(Estimate { model: arx::model_of(&theta, orders, record.ts), std_dev, noise_variance })
}

/// The squared simulation error of coefficients `theta` (`a1.., b0..`); with `derivatives`,
/// also fills the sensitivities `∂ŷ/∂θ` and the residuals `y - ŷ` from sample `warm_up` on.
fn simulate(
    record: &Record,
    orders: Orders,
    theta: &[f64],
    mut derivatives: Option<(&mut DMatrix<f64>, &mut DVector<f64>)>,
) -> f64 {
    let model = arx::model_of(theta, orders, record.ts);
    let sim = model.simulate_from(&record.u, &record.y);
    let n0 = orders.warm_up();
    let na = orders.poles;
    let mut cost = 0.0;
    for k in n0..record.len() {
        let e = record.y[k] - sim[k];
        cost += e * e;
        if let Some((jacobian, residual)) = derivatives.as_mut() {
            let r = k - n0;
            residual[r] = e;
            for c in 0..theta.len() {
                let direct =
                    if c < na { -sim[k - 1 - c] } else { record.u[k - orders.delay - (c - na)] };
                // The filter 1/F over the sensitivities, zero before the warm-up ends.
                let filtered: f64 =
                    (0..na).filter(|i| r > *i).map(|i| model.a[i] * jacobian[(r - 1 - i, c)]).sum();
                jacobian[(r, c)] = direct - filtered;
            }
        }
    }
    if cost.is_finite() { cost } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [-1, 1) (a 64-bit LCG).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    #[test]
    fn output_error_removes_the_arx_bias_under_measurement_noise() {
        let truth = Model { a: vec![-0.9], b: vec![0.1], delay: 1, ts: 0.01 };
        let u: Vec<f64> = noise(3000, 1).iter().map(|x| 4.0 * x.signum()).collect();
        let clean = truth.simulate(&u);
        let y: Vec<f64> = clean.iter().zip(noise(3000, 2)).map(|(y, e)| y + 0.3 * e).collect();
        let record = Record::new(u, y, 0.01).expect("valid");
        let orders = Orders { poles: 1, zeros: 0, delay: 1 };
        let arx = arx::fit(&record, orders).expect("arx");
        let oe = fit(&record, orders).expect("oe");
        let error = |m: &Model| (m.a[0] - truth.a[0]).abs();
        assert!(error(&oe.model) < error(&arx.model) / 3.0, "{arx:?} {oe:?}");
        assert!(error(&oe.model) < 3.0 * oe.std_dev[0] + 1e-3, "{oe:?}");
    }
}
