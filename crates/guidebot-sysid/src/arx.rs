//! ARX models by linear least squares: `F(q) y = q^-nk B(q) u + e`, the equation error `e`
//! white.

use nalgebra::{DMatrix, DVector};

use crate::{Estimate, Model, Orders, Record, SysidError};

/// Smallest ratio of the normal matrix's eigenvalues accepted: below, the input does not tell
/// the coefficients apart.
const MIN_CONDITION: f64 = 1e-13;

/// The ARX model of `orders` that minimises the squared equation error over `record`, with
/// each coefficient's standard deviation `sqrt(σ² [(ΦᵀΦ)⁻¹]ii)`, σ² the residuals' variance.
pub fn fit(record: &Record, orders: Orders) -> Result<Estimate, SysidError> {
    let orders = orders.check()?;
    let (phi, target) = regressors(record, orders)?;
    let (theta, covariance) = least_squares(&phi, &target)?;
    let residual = &target - &phi * &theta;
    let dof = (phi.nrows() - phi.ncols()).max(1) as f64;
    let noise_variance = residual.norm_squared() / dof;
    let model = model_of(theta.as_slice(), orders, record.ts);
    let std_dev =
        covariance.diagonal().iter().map(|c| (c * noise_variance).max(0.0).sqrt()).collect();
    Ok(Estimate { model, std_dev, noise_variance })
}

/// The model of coefficients `a1.., b0..`.
pub(crate) fn model_of(theta: &[f64], orders: Orders, ts: f64) -> Model {
    Model {
        a: theta[..orders.poles].to_vec(),
        b: theta[orders.poles..].to_vec(),
        delay: orders.delay,
        ts,
    }
}

/// The rows `[-y[k-1] .. -y[k-na], u[k-nk] .. u[k-nk-nb+1]]` and targets `y[k]` for every `k`
/// whose regressors lie in the record.
fn regressors(record: &Record, orders: Orders) -> Result<(DMatrix<f64>, DVector<f64>), SysidError> {
    let n0 = orders.warm_up();
    let d = orders.parameters();
    let needed = n0 + 2 * d;
    if record.len() < needed {
        return Err(SysidError::TooLittleData { needed, got: record.len() });
    }
    let rows = record.len() - n0;
    let phi = DMatrix::from_fn(rows, d, |r, c| {
        let k = r + n0;
        if c < orders.poles {
            -record.y[k - 1 - c]
        } else {
            record.u[k - orders.delay - (c - orders.poles)]
        }
    });
    let target = DVector::from_fn(rows, |r, _| record.y[r + n0]);
    Ok((phi, target))
}

/// `θ` minimising `‖target - Φ θ‖` and `(ΦᵀΦ)⁻¹`.
pub(crate) fn least_squares(
    phi: &DMatrix<f64>,
    target: &DVector<f64>,
) -> Result<(DVector<f64>, DMatrix<f64>), SysidError> {
    let normal = phi.transpose() * phi;
    let inverse = checked_inverse(normal)?;
    let theta = &inverse * (phi.transpose() * target);
    Ok((theta, inverse))
}

/// The inverse of a symmetric positive semi-definite matrix, refused when near singular.
pub(crate) fn checked_inverse(normal: DMatrix<f64>) -> Result<DMatrix<f64>, SysidError> {
    let eigen = normal.clone().symmetric_eigenvalues();
    let largest = eigen.iter().copied().fold(0.0f64, f64::max);
    let smallest = eigen.iter().copied().fold(f64::INFINITY, f64::min);
    if !(largest > 0.0 && smallest / largest > MIN_CONDITION) {
        return Err(SysidError::NotExcited);
    }
    normal.cholesky().map(|c| c.inverse()).ok_or(SysidError::NotExcited)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic, rich input: a maximal-length 7-bit LFSR, one bit per 3 samples.
    pub(crate) fn prbs(n: usize) -> Vec<f64> {
        let mut state = 0x5Au8;
        (0..n)
            .map(|k| {
                if k % 3 == 0 {
                    let bit = ((state >> 6) ^ (state >> 5)) & 1;
                    state = ((state << 1) | bit) & 0x7F;
                }
                if state & 1 == 1 { 3.0 } else { -3.0 }
            })
            .collect()
    }

    #[test]
    fn recovers_a_noise_free_second_order_model() {
        let truth = Model { a: vec![-1.5, 0.7], b: vec![0.5, 0.3], delay: 1, ts: 0.01 };
        let u = prbs(600);
        let y = truth.simulate(&u);
        let record = Record::new(u, y, 0.01).expect("valid");
        let e = fit(&record, Orders { poles: 2, zeros: 1, delay: 1 }).expect("fits");
        for (got, want) in e.model.parameters().iter().zip(truth.parameters()) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
        assert!(e.std_dev.iter().all(|s| *s < 1e-6), "{:?}", e.std_dev);
    }

    #[test]
    fn a_constant_input_is_not_exciting() {
        let record = Record::new(vec![1.0; 100], vec![0.5; 100], 0.01).expect("valid");
        let e = fit(&record, Orders { poles: 2, zeros: 1, delay: 1 });
        assert_eq!(e, Err(SysidError::NotExcited));
    }

    #[test]
    fn too_short_a_record_is_an_error() {
        let record = Record::new(vec![1.0; 5], vec![0.5; 5], 0.01).expect("valid");
        let e = fit(&record, Orders { poles: 2, zeros: 1, delay: 1 });
        assert!(matches!(e, Err(SysidError::TooLittleData { .. })), "{e:?}");
    }
}
