//! An input-output record: set-points and wheel speeds at a fixed sample time.

use crate::SysidError;

/// Set-points `u` and outputs `y` sampled every `ts` seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Input (wheel-speed set-point), rad/s.
    pub u: Vec<f64>,
    /// Output (wheel speed), rad/s.
    pub y: Vec<f64>,
    /// Sample time, s.
    pub ts: f64,
}

impl Record {
    /// A record, checked: equal lengths, finite samples, a positive sample time.
    pub fn new(u: Vec<f64>, y: Vec<f64>, ts: f64) -> Result<Self, SysidError> {
        if u.len() != y.len() {
            return Err(SysidError::LengthMismatch { input: u.len(), output: y.len() });
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(SysidError::SampleTime(ts));
        }
        for (signal, xs) in [("input", &u), ("output", &y)] {
            if let Some(index) = xs.iter().position(|x| !x.is_finite()) {
                return Err(SysidError::NotFinite { signal, index });
            }
        }
        Ok(Self { u, y, ts })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.u.len()
    }

    /// Whether it holds no samples.
    pub fn is_empty(&self) -> bool {
        self.u.is_empty()
    }

    /// The first `1 - validation` of the samples for estimation and the rest for validation.
    pub fn split(&self, validation: f64) -> (Record, Record) {
        let share = if validation.is_finite() { validation.clamp(0.0, 1.0) } else { 0.0 };
        let at = ((1.0 - share) * self.len() as f64).round() as usize;
        let part = |r: std::ops::Range<usize>| Record {
            u: self.u[r.clone()].to_vec(),
            y: self.y[r].to_vec(),
            ts: self.ts,
        };
        (part(0..at), part(at..self.len()))
    }
}

/// Wheel speeds, rad/s, from cumulative encoder counts sampled every `ts`: the mean speed over
/// each sample's preceding interval (the first sample's is zero, as a record starting at rest).
pub fn speed_from_ticks(ticks: &[f64], ts: f64, ticks_per_rev: f64) -> Vec<f64> {
    let per_tick = std::f64::consts::TAU / ticks_per_rev / ts;
    std::iter::once(0.0).chain(ticks.windows(2).map(|w| (w[1] - w[0]) * per_tick)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_and_splits() {
        assert!(matches!(
            Record::new(vec![0.0], vec![], 0.01),
            Err(SysidError::LengthMismatch { .. })
        ));
        assert!(matches!(
            Record::new(vec![0.0], vec![f64::NAN], 0.01),
            Err(SysidError::NotFinite { .. })
        ));
        assert!(matches!(Record::new(vec![], vec![], 0.0), Err(SysidError::SampleTime(_))));
        let r = Record::new((0..10).map(f64::from).collect(), vec![0.0; 10], 0.01).expect("valid");
        let (e, v) = r.split(0.3);
        assert_eq!((e.len(), v.len(), v.u[0]), (7, 3, 7.0));
    }

    #[test]
    fn ticks_become_speeds() {
        let speeds = speed_from_ticks(&[0.0, 100.0, 300.0], 0.01, 8400.0);
        let expected = 200.0 * std::f64::consts::TAU / 8400.0 / 0.01;
        assert!((speeds[2] - expected).abs() < 1e-9 && speeds[0] == 0.0);
    }
}
