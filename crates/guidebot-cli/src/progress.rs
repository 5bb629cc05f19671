//! The progress bar of many runs, or of one long run's simulated time, on standard error.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar on standard error; it hides itself when that is not a terminal.
pub struct Progress(ProgressBar);

impl Progress {
    /// A bar for `runs` runs, drawn only if `shown` (and standard error is a terminal).
    pub fn new(runs: usize, shown: bool) -> Self {
        let target =
            if shown { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let bar = ProgressBar::with_draw_target(Some(runs as u64), target);
        let style = ProgressStyle::with_template(
            "{spinner} {elapsed_precise} [{bar:40}] {pos}/{len} runs, {per_sec}, ETA {eta}",
        )
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        Self(bar)
    }

    /// A bar for one run of `duration` simulated seconds, drawn only if `shown` (and standard
    /// error is a terminal).
    pub fn simulated(duration: f32, shown: bool) -> Self {
        let target =
            if shown { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let bar = ProgressBar::with_draw_target(Some(duration.ceil() as u64), target);
        let style = ProgressStyle::with_template(
            "{spinner} {elapsed_precise} [{bar:40}] {pos}/{len} s simulated, ETA {eta}",
        )
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        Self(bar)
    }

    /// The run has simulated `seconds`.
    pub fn simulated_until(&self, seconds: f64) {
        // Whole seconds: the bar is redrawn (and its lock taken) only when one has passed.
        let whole = seconds as u64;
        if whole != self.0.position() {
            self.0.set_position(whole);
        }
    }

    /// One more run is done.
    pub fn advance(&self) {
        self.0.inc(1);
    }

    /// Every run is done: the bar goes.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if !self.0.is_finished() {
            self.0.abandon();
        }
    }
}
