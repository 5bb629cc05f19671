//! Excitation for system identification: a scenario's `[excitation]` table drives the first
//! robot's wheels with a set-point signal instead of its navigator's commands, so a run
//! records the motors' response to a known, rich input.

use guidebot_core::WheelSpeeds;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Which signal drives the wheels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExcitationKind {
    /// A pseudo-random binary sequence: `offset ± amplitude`, each bit held `bit_period`.
    Prbs,
    /// A random level uniform in `offset ± amplitude`, each held `bit_period`: it visits every
    /// set-point, so a dead zone or saturation shows.
    Multilevel,
    /// The `levels` in order, each held `step_duration`, repeated.
    Steps,
}

/// Which wheels the signal drives; the others are held at zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExcitedWheels {
    /// Both, the same set-point.
    #[default]
    Both,
    /// The left wheel only.
    Left,
    /// The right wheel only.
    Right,
    /// Both, the right one the negative of the left: the robot turns in place.
    Opposite,
}

/// A scenario's `[excitation]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// The signal.
    pub kind: ExcitationKind,
    /// Half the peak-to-peak swing of `prbs` and `multilevel`, rad/s.
    #[serde(default = "default_amplitude")]
    pub amplitude: f32,
    /// The level the swing is about, rad/s.
    #[serde(default)]
    pub offset: f32,
    /// How long `prbs` and `multilevel` hold each value, s.
    #[serde(default = "default_bit_period")]
    pub bit_period: f32,
    /// The set-points `steps` goes through, rad/s.
    #[serde(default)]
    pub levels: Vec<f32>,
    /// How long `steps` holds each level, s.
    #[serde(default = "default_step_duration")]
    pub step_duration: f32,
    /// Which wheels it drives.
    #[serde(default)]
    pub wheels: ExcitedWheels,
}

fn default_amplitude() -> f32 {
    4.0
}

fn default_bit_period() -> f32 {
    0.05
}

fn default_step_duration() -> f32 {
    1.0
}

impl Excitation {
    /// Whether the seed changes the signal.
    pub fn is_random(&self) -> bool {
        self.kind != ExcitationKind::Steps
    }

    /// How long each value is held, s.
    pub fn hold(&self) -> f32 {
        match self.kind {
            ExcitationKind::Steps => self.step_duration,
            ExcitationKind::Prbs | ExcitationKind::Multilevel => self.bit_period,
        }
    }
}

/// The signal of an [`Excitation`] tick by tick.
#[derive(Debug, Clone)]
pub struct ExcitationSignal {
    excitation: Excitation,
    /// A stream of its own, so the sensors' noise is the same with or without excitation.
    rng: ChaCha8Rng,
    /// Control ticks each value is held.
    hold_ticks: u64,
    segment: Option<u64>,
    value: f32,
}

/// Distinguishes the excitation's random stream from the others drawn from the seed.
const STREAM: u64 = 0x005E_ED0F_E7C1;

impl ExcitationSignal {
    /// The signal of `excitation`, drawn from `seed`, for ticks of `control_period` s (the
    /// hold is rounded to whole ticks).
    pub fn new(excitation: Excitation, seed: u64, control_period: f32) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(STREAM);
        let hold_ticks = (f64::from(excitation.hold()) / f64::from(control_period)).round();
        let hold_ticks = if hold_ticks.is_finite() { (hold_ticks as u64).max(1) } else { 1 };
        Self { excitation, rng, hold_ticks, segment: None, value: 0.0 }
    }

    /// The wheel set-points at control tick `tick` (called with non-decreasing ticks).
    pub fn setpoints(&mut self, tick: u64) -> WheelSpeeds {
        let e = &self.excitation;
        let segment = tick / self.hold_ticks;
        if self.segment != Some(segment) {
            self.segment = Some(segment);
            self.value = match e.kind {
                ExcitationKind::Prbs => {
                    let sign = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
                    e.offset + sign * e.amplitude
                }
                ExcitationKind::Multilevel => {
                    e.offset + e.amplitude * (2.0 * self.rng.random::<f32>() - 1.0)
                }
                ExcitationKind::Steps => {
                    let n = e.levels.len().max(1) as u64;
                    e.levels.get((segment % n) as usize).copied().unwrap_or(0.0)
                }
            };
        }
        let v = self.value;
        match e.wheels {
            ExcitedWheels::Both => WheelSpeeds::new(v, v),
            ExcitedWheels::Left => WheelSpeeds::new(v, 0.0),
            ExcitedWheels::Right => WheelSpeeds::new(0.0, v),
            ExcitedWheels::Opposite => WheelSpeeds::new(v, -v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn excitation(kind: ExcitationKind) -> Excitation {
        Excitation {
            kind,
            amplitude: 2.0,
            offset: 1.0,
            bit_period: 0.05,
            levels: vec![0.5, -3.0],
            step_duration: 0.1,
            wheels: ExcitedWheels::Opposite,
        }
    }

    #[test]
    fn prbs_takes_two_values_held_a_bit_period() {
        let mut s = ExcitationSignal::new(excitation(ExcitationKind::Prbs), 3, 0.01);
        let values: Vec<f32> = (0..400).map(|k| s.setpoints(k).left).collect();
        assert!(values.iter().all(|v| *v == 3.0 || *v == -1.0));
        assert!(values.chunks(5).all(|c| c.iter().all(|v| *v == c[0])), "{values:?}");
        assert!(values.contains(&3.0) && values.contains(&-1.0));
        let mut again = ExcitationSignal::new(excitation(ExcitationKind::Prbs), 3, 0.01);
        let same: Vec<f32> = (0..400).map(|k| again.setpoints(k).left).collect();
        assert_eq!(values, same, "the seed decides");
    }

    #[test]
    fn steps_cycle_and_opposite_wheels_turn_in_place() {
        let mut s = ExcitationSignal::new(excitation(ExcitationKind::Steps), 0, 0.01);
        assert_eq!(s.setpoints(0), WheelSpeeds::new(0.5, -0.5));
        assert_eq!(s.setpoints(9), WheelSpeeds::new(0.5, -0.5));
        assert_eq!(s.setpoints(10), WheelSpeeds::new(-3.0, 3.0));
        assert_eq!(s.setpoints(20), WheelSpeeds::new(0.5, -0.5));
    }

    #[test]
    fn multilevel_stays_within_its_swing() {
        let mut s = ExcitationSignal::new(excitation(ExcitationKind::Multilevel), 1, 0.01);
        for k in 0..1000 {
            let v = s.setpoints(k).left;
            assert!((-1.0..=3.0).contains(&v), "{v}");
        }
    }
}
