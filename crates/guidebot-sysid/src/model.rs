//! A discrete linear model `y = q^-nk B(q) / F(q) u` and what can be read from it.

/// A complex number (a pole or zero).
pub use nalgebra::Complex;
use nalgebra::DMatrix;

use crate::SysidError;

/// Most poles or zeros a model may have (beyond, the least-squares problem is ill-posed for a
/// motor and the companion matrices' roots lose accuracy).
pub const MAX_ORDER: usize = 10;
/// Longest delay, samples.
pub const MAX_DELAY: usize = 50;

/// A model's structure, as the paper's Table 1 counts it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Orders {
    /// Number of poles: the denominator's degree (`na`).
    pub poles: usize,
    /// Number of zeros: the numerator has `zeros + 1` coefficients (`nb = zeros + 1`).
    pub zeros: usize,
    /// Input delay, samples (`nk`).
    pub delay: usize,
}

impl Orders {
    /// Checks the orders are within [`MAX_ORDER`] and [`MAX_DELAY`] and have a pole.
    pub fn check(self) -> Result<Self, SysidError> {
        if self.poles == 0 || self.poles > MAX_ORDER {
            return Err(SysidError::Orders(format!(
                "poles must be between 1 and {MAX_ORDER}, not {}",
                self.poles
            )));
        }
        if self.zeros > MAX_ORDER {
            return Err(SysidError::Orders(format!(
                "zeros must be at most {MAX_ORDER}, not {}",
                self.zeros
            )));
        }
        if self.delay > MAX_DELAY {
            return Err(SysidError::Orders(format!(
                "the delay must be at most {MAX_DELAY} samples, not {}",
                self.delay
            )));
        }
        Ok(self)
    }

    /// Samples before the first one whose prediction uses only samples of the record.
    pub fn warm_up(self) -> usize {
        self.poles.max(self.delay + self.zeros)
    }

    /// Number of coefficients: `poles + zeros + 1`.
    pub fn parameters(self) -> usize {
        self.poles + self.zeros + 1
    }
}

/// A linear model: `y[k] = -Σ a[i] y[k-1-i] + Σ b[j] u[k-nk-j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Denominator `F(q) = 1 + a1 q^-1 + ...`: `a1, a2, ...`.
    pub a: Vec<f64>,
    /// Numerator `B(q) = b0 + b1 q^-1 + ...`: `b0, b1, ...`.
    pub b: Vec<f64>,
    /// Input delay `nk`, samples.
    pub delay: usize,
    /// Sample time, s.
    pub ts: f64,
}

/// A model with the uncertainty of its coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The model.
    pub model: Model,
    /// Standard deviation of each coefficient, in the order `a1.., b0..`.
    pub std_dev: Vec<f64>,
    /// Variance of the residuals the deviations are scaled by.
    pub noise_variance: f64,
}

impl Model {
    /// The orders of this model.
    pub fn orders(&self) -> Orders {
        Orders { poles: self.a.len(), zeros: self.b.len().saturating_sub(1), delay: self.delay }
    }

    /// The coefficients in the order `a1.., b0..` (as [`Estimate::std_dev`]).
    pub fn parameters(&self) -> Vec<f64> {
        self.a.iter().chain(&self.b).copied().collect()
    }

    /// The model's output for `u` from rest.
    pub fn simulate(&self, u: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; u.len()];
        for k in 0..u.len() {
            y[k] = self.next(&y, u, k);
        }
        y
    }

    /// The model's output for `u`, its first [`Orders::warm_up`] samples taken from the
    /// measured `y` (the state the record starts in), the rest simulated from them alone.
    pub fn simulate_from(&self, u: &[f64], y: &[f64]) -> Vec<f64> {
        let n0 = self.orders().warm_up().min(u.len());
        let mut sim = y[..n0].to_vec();
        sim.resize(u.len(), 0.0);
        for k in n0..u.len() {
            sim[k] = self.next(&sim, u, k);
        }
        sim
    }

    /// Sample `k` of the output given the samples before it (those before 0 are zero).
    fn next(&self, y: &[f64], u: &[f64], k: usize) -> f64 {
        let past = |i: usize| if k > i { y[k - 1 - i] } else { 0.0 };
        let input = |j: usize| k.checked_sub(self.delay + j).map_or(0.0, |i| u[i]);
        let ar: f64 = self.a.iter().enumerate().map(|(i, a)| a * past(i)).sum();
        let x: f64 = self.b.iter().enumerate().map(|(j, b)| b * input(j)).sum();
        x - ar
    }

    /// The response to a unit step at sample 0, `n` samples.
    pub fn step_response(&self, n: usize) -> Vec<f64> {
        self.simulate(&vec![1.0; n])
    }

    /// The steady-state gain `B(1) / F(1)` (infinite with a pole at 1).
    pub fn dc_gain(&self) -> f64 {
        self.b.iter().sum::<f64>() / (1.0 + self.a.iter().sum::<f64>())
    }

    /// The poles: roots of `z^n + a1 z^(n-1) + ... + an`, largest first.
    pub fn poles(&self) -> Vec<Complex<f64>> {
        let coefficients: Vec<f64> = std::iter::once(1.0).chain(self.a.iter().copied()).collect();
        roots(&coefficients)
    }

    /// The zeros: roots of `b0 z^m + b1 z^(m-1) + ... + bm`, largest first (the delay's
    /// poles at the origin are not listed as poles, nor zeros at infinity as zeros).
    pub fn zeros(&self) -> Vec<Complex<f64>> {
        roots(&self.b)
    }

    /// The transfer function in `z`, as coefficients of descending powers: `(numerator,
    /// denominator)`, the denominator monic and `delay` degrees above the numerator's
    /// leading term.
    pub fn transfer_function(&self) -> (Vec<f64>, Vec<f64>) {
        let degree = self.a.len().max(self.delay + self.b.len().saturating_sub(1));
        let mut denominator = vec![0.0; degree + 1];
        denominator[0] = 1.0;
        denominator[1..=self.a.len()].copy_from_slice(&self.a);
        // b_j multiplies z^(degree - delay - j); leading powers below the delay are zero.
        let numerator = self.b.clone();
        let trailing = degree - self.delay - self.b.len().saturating_sub(1);
        let mut numerator = numerator;
        numerator.extend(std::iter::repeat_n(0.0, trailing));
        (numerator, denominator)
    }

    /// The same model with `samples` less delay (`None` if it has less).
    pub fn advanced(&self, samples: usize) -> Option<Self> {
        let delay = self.delay.checked_sub(samples)?;
        Some(Self { delay, ..self.clone() })
    }
}

/// Roots of the polynomial `c[0] z^n + ... + c[n]` (leading zeros dropped), from its companion
/// matrix's eigenvalues, sorted by decreasing magnitude then angle.
pub fn roots(coefficients: &[f64]) -> Vec<Complex<f64>> {
    let Some(lead) = coefficients.iter().position(|c| *c != 0.0) else {
        return Vec::new();
    };
    let c = &coefficients[lead..];
    let n = c.len() - 1;
    if n == 0 {
        return Vec::new();
    }
    let companion = DMatrix::from_fn(n, n, |i, j| {
        if i == 0 {
            -c[j + 1] / c[0]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let mut roots: Vec<Complex<f64>> = companion.complex_eigenvalues().iter().copied().collect();
    roots.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im)));
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order() -> Model {
        Model { a: vec![-0.8], b: vec![0.2], delay: 1, ts: 0.01 }
    }

    #[test]
    fn simulates_the_difference_equation() {
        let y = first_order().simulate(&[1.0; 4]);
        assert_eq!(y[0], 0.0);
        assert!((y[1] - 0.2).abs() < 1e-12 && (y[2] - 0.36).abs() < 1e-12, "{y:?}");
    }

    #[test]
    fn step_response_reaches_the_dc_gain() {
        let m = first_order();
        let step = m.step_response(200);
        assert!((step[199] - m.dc_gain()).abs() < 1e-9);
    }

    #[test]
    fn poles_and_zeros_are_the_roots() {
        let m = Model { a: vec![-1.843, 0.8431], b: vec![1.0, -0.5], delay: 1, ts: 0.01 };
        let p = m.poles();
        assert!((p[0].re - 0.99938).abs() < 1e-4 && p[0].im.abs() < 1e-9, "{p:?}");
        assert!((p[1].re - 0.84362).abs() < 1e-4, "{p:?}");
        let z = m.zeros();
        assert_eq!(z.len(), 1);
        assert!((z[0].re - 0.5).abs() < 1e-12);
        let complex = roots(&[1.0, 0.0, 1.0]);
        assert!((complex[0].im - 1.0).abs() < 1e-12 && (complex[1].im + 1.0).abs() < 1e-12);
    }

    #[test]
    fn transfer_function_puts_the_delay_in_the_degrees() {
        let (num, den) = first_order().transfer_function();
        assert_eq!((num, den), (vec![0.2], vec![1.0, -0.8]));
        let m = Model { a: vec![-0.5], b: vec![1.0, 2.0], delay: 2, ts: 0.01 };
        let (num, den) = m.transfer_function();
        // z^-2 (1 + 2 z^-1) / (1 - 0.5 z^-1) = (z + 2) / (z^3 - 0.5 z^2).
        assert_eq!((num, den), (vec![1.0, 2.0], vec![1.0, -0.5, 0.0, 0.0]));
    }

    #[test]
    fn warm_start_continues_the_record() {
        let m = first_order();
        let u = [1.0; 50];
        let y = m.simulate(&u);
        let from = m.simulate_from(&u[10..], &y[10..]);
        for (a, b) in from.iter().zip(&y[10..]) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
