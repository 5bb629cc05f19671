//! Position fix sources (`[fixes]`): markers at known places that the robot sees while it
//! is over them, and an indoor positioning system (UWB-like) that fixes it anywhere. Each
//! gives the navigator the robot's true position with noise, at its rate, through
//! [`Navigator::observe_fix`](guidebot_core::Navigator::observe_fix).

use guidebot_core::{FixOutcome, Pose2, PositionFix, Vec2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::world::Point;

/// The stream the fix sources draw their noise from (the sensors draw from stream 0 of the
/// same seed and the serial line from 1 and 2).
const FIX_STREAM: u64 = 3;

/// The fix sources of a scenario; none by default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fixes {
    /// Markers at known places (`[[fixes.markers]]`).
    pub markers: Vec<Marker>,
    /// An indoor positioning system (`[fixes.positioning]`), if any.
    pub positioning: Option<Positioning>,
}

/// A marker on the floor (or a short-range beacon) at a known place: while the robot's centre
/// is within `range` of it, the robot measures its own position from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    /// Where the marker is, world frame, m.
    pub at: Point,
    /// The robot sees it while its centre is this near, m.
    #[serde(default = "Marker::default_range")]
    pub range: f32,
    /// Standard deviation of the position it gives, per axis, m.
    #[serde(default = "Marker::default_noise")]
    pub noise: f32,
    /// Standard deviation of the heading it gives, rad; no heading if absent.
    #[serde(default)]
    pub heading_noise: Option<f32>,
    /// Fixes per second while it is seen, Hz.
    #[serde(default = "Marker::default_rate")]
    pub rate: f32,
}

impl Marker {
    fn default_range() -> f32 {
        0.5
    }
    fn default_noise() -> f32 {
        0.005
    }
    fn default_rate() -> f32 {
        10.0
    }

    /// A marker at `at` with the default range, noise and rate.
    pub fn at(at: Point) -> Self {
        Self {
            at,
            range: Self::default_range(),
            noise: Self::default_noise(),
            heading_noise: None,
            rate: Self::default_rate(),
        }
    }
}

/// An indoor positioning system (ultra-wideband anchors, say): a fix anywhere in the hall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Positioning {
    /// Standard deviation of the position it gives, per axis, m.
    pub noise: f32,
    /// Fixes per second, Hz.
    pub rate: f32,
}

impl Default for Positioning {
    fn default() -> Self {
        Self { noise: 0.10, rate: 2.0 }
    }
}

impl Fixes {
    /// Whether there is any source.
    pub fn is_empty(&self) -> bool {
        self.markers.is_empty() && self.positioning.is_none()
    }
}

/// What the fix sources gave the navigator so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FixTally {
    /// Fixes fused into the estimate.
    pub fused: u32,
    /// Fixes the navigator rejected as implausible.
    pub rejected: u32,
}

impl FixTally {
    /// Counts what became of one fix.
    pub(crate) fn count(&mut self, outcome: FixOutcome) {
        match outcome {
            FixOutcome::Fused { .. } => self.fused += 1,
            FixOutcome::Rejected { .. } => self.rejected += 1,
            FixOutcome::Invalid => {}
        }
    }
}

/// A robot's fix sources while a run goes on.
#[derive(Debug, Clone)]
pub(crate) struct FixSources {
    fixes: Fixes,
    /// Time since each source's last fix (markers, then the positioning system), s.
    since: Vec<f32>,
    rng: ChaCha8Rng,
}

impl FixSources {
    /// The sources of `fixes` drawing their noise from `seed`; `None` if there are none.
    pub(crate) fn new(fixes: &Fixes, seed: u64) -> Option<Self> {
        if fixes.is_empty() {
            return None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(FIX_STREAM);
        let count = fixes.markers.len() + usize::from(fixes.positioning.is_some());
        // Each source is due at once: the first fix comes on the first tick it can.
        Some(Self { fixes: fixes.clone(), since: vec![f32::INFINITY; count], rng })
    }

    /// Advances `dt` s with the robot at `truth`, and hands each fix that falls due to
    /// `deliver`.
    pub(crate) fn each_due(&mut self, truth: Pose2, dt: f32, mut deliver: impl FnMut(PositionFix)) {
        let here = truth.position();
        let markers = self.fixes.markers.iter().map(|m| {
            let seen = (Vec2::new(m.at[0], m.at[1]) - here).norm() <= m.range;
            (seen, m.rate, m.noise, m.heading_noise)
        });
        let positioning = self.fixes.positioning.iter().map(|p| (true, p.rate, p.noise, None));
        for ((seen, rate, noise, heading_noise), since) in
            markers.chain(positioning).zip(&mut self.since)
        {
            if !seen {
                *since = f32::INFINITY;
                continue;
            }
            // Due on the tick nearest its time, keeping the phase: 2 Hz at 0.01 s ticks is
            // every 50 ticks, not every 51 as rounding would have it.
            *since += dt;
            let period = 1.0 / rate;
            if *since < period - 0.5 * dt {
                continue;
            }
            *since = if since.is_finite() { *since - period } else { 0.0 };
            let mut normal = || -> f32 { StandardNormal.sample(&mut self.rng) };
            let position = here + Vec2::new(noise * normal(), noise * normal());
            let fix = PositionFix::at(position, noise);
            let fix = match heading_noise {
                Some(sd) => fix.with_heading(truth.heading + sd * normal(), sd),
                None => fix,
            };
            deliver(fix);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_marker_fixes_only_while_the_robot_is_over_it_and_at_its_rate() {
        let fixes = Fixes { markers: vec![Marker::at([1.0, 0.0])], positioning: None };
        let mut sources = FixSources::new(&fixes, 7).expect("one source");
        let mut count = 0;
        let far = Pose2::new(0.0, 0.0, 0.0);
        for _ in 0..100 {
            sources.each_due(far, 0.01, |_| count += 1);
        }
        assert_eq!(count, 0, "1 m away, out of its 0.5 m range");
        let near = Pose2::new(0.8, 0.1, 0.0);
        let mut seen = Vec::new();
        for _ in 0..100 {
            sources.each_due(near, 0.01, |fix| seen.push(fix));
        }
        // One on arrival, then one every 0.1 s.
        assert!((10..=11).contains(&seen.len()), "{}", seen.len());
        assert!(seen.iter().all(|f| (f.position - near.position()).norm() < 0.03));
        assert!(seen.iter().all(|f| f.std_dev == 0.005 && f.heading.is_none()));
    }

    #[test]
    fn positioning_fixes_anywhere_with_its_noise() {
        let fixes = Fixes { markers: Vec::new(), positioning: Some(Positioning::default()) };
        let mut sources = FixSources::new(&fixes, 1).expect("one source");
        let mut errors = Vec::new();
        let truth = Pose2::new(3.0, -2.0, 1.0);
        for _ in 0..100_000 {
            sources.each_due(truth, 0.01, |fix| errors.push((fix.position - truth.position()).x));
        }
        // 1000 s at 2 Hz; the x errors' spread is the noise.
        assert!((1999..=2001).contains(&errors.len()), "{}", errors.len());
        let sd = (errors.iter().map(|e| e * e).sum::<f32>() / errors.len() as f32).sqrt();
        assert!((sd - 0.10).abs() < 0.01, "{sd}");
        assert!(FixSources::new(&Fixes::default(), 1).is_none());
    }
}
