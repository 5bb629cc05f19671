//! The random draws the families make, all from one ChaCha8 stream per world.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A world's stream of random draws.
pub(crate) struct Draw(pub(crate) ChaCha8Rng);

impl Draw {
    /// A real number drawn uniformly from `lo..hi` (`lo` when the range is empty).
    pub(crate) fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        if hi > lo { self.0.random_range(lo..hi) } else { lo }
    }

    /// An integer drawn uniformly from `lo..=hi`.
    pub(crate) fn int(&mut self, lo: usize, hi: usize) -> usize {
        if hi > lo { self.0.random_range(lo..=hi) } else { lo }
    }

    /// `true` with probability `p`.
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        self.0.random_bool(p.clamp(0.0, 1.0))
    }

    /// +1 or -1, evenly.
    pub(crate) fn sign(&mut self) -> f32 {
        if self.chance(0.5) { 1.0 } else { -1.0 }
    }

    /// A magnitude from `lo..hi` with a random sign.
    pub(crate) fn signed(&mut self, lo: f32, hi: f32) -> f32 {
        self.sign() * self.uniform(lo, hi)
    }

    /// An angle drawn uniformly from the whole circle, rad.
    pub(crate) fn angle(&mut self) -> f32 {
        self.uniform(-std::f32::consts::PI, std::f32::consts::PI)
    }
}
