//! System identification of the wheel motors: from a record of set-points `u` and wheel speeds
//! `y` sampled every `ts` seconds, discrete models of the paper's Table 1 kinds.
//!
//! - [`arx`]: ARX by linear least squares, with the coefficients' standard deviations;
//! - [`oe`]: output-error refinement (Levenberg-Marquardt on the simulated output's error),
//!   started from ARX;
//! - [`hammerstein`]: a Hammerstein-Wiener model, a static input nonlinearity (dead zone and
//!   saturation) before the linear block and a piecewise-linear one after it;
//! - [`model`]: the linear model itself: simulation, poles, zeros, step response and its
//!   transfer function in `z`;
//! - [`fit`]: the paper's fit, NRMSE %, of a simulated output.
//!
//! Everything is `f64` and deterministic; nothing here knows the simulator, so a real robot's
//! record identifies the same way a simulated one does.
#![forbid(unsafe_code)]

pub mod arx;
pub mod error;
pub mod fit;
pub mod hammerstein;
pub mod model;
pub mod oe;
pub mod record;

pub use error::SysidError;
pub use fit::fit_percent;
pub use model::{Estimate, Model, Orders};
pub use record::Record;
