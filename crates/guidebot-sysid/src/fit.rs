//! The paper's measure of a model: how much of the output's variation its simulation explains.

/// NRMSE fit, %: `100 (1 - ‖y - ŷ‖ / ‖y - mean(y)‖)`, with `ŷ` the simulated output (100 is
/// perfect, 0 no better than the mean, negative worse). A constant `y` gives `-inf` unless
/// matched exactly (then 100).
pub fn fit_percent(y: &[f64], simulated: &[f64]) -> f64 {
    let n = y.len().min(simulated.len());
    if n == 0 {
        return f64::NAN;
    }
    let mean = y[..n].iter().sum::<f64>() / n as f64;
    let error: f64 = y[..n].iter().zip(simulated).map(|(a, b)| (a - b).powi(2)).sum();
    let spread: f64 = y[..n].iter().map(|a| (a - mean).powi(2)).sum();
    if spread == 0.0 {
        return if error == 0.0 { 100.0 } else { f64::NEG_INFINITY };
    }
    100.0 * (1.0 - (error / spread).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_mean_and_half() {
        let y = [1.0, 2.0, 3.0];
        assert_eq!(fit_percent(&y, &y), 100.0);
        assert!((fit_percent(&y, &[2.0; 3])).abs() < 1e-12);
        let half = [1.5, 2.0, 2.5];
        assert!((fit_percent(&y, &half) - 50.0).abs() < 1e-9);
    }
}
