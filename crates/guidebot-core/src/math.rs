//! Single-precision maths through `libm`, so every target (host or Cortex-M) computes the same
//! bits and the core needs no `std`.

pub(crate) fn sin(x: f32) -> f32 {
    libm::sinf(x)
}

pub(crate) fn cos(x: f32) -> f32 {
    libm::cosf(x)
}

pub(crate) fn atan2(y: f32, x: f32) -> f32 {
    libm::atan2f(y, x)
}

pub(crate) fn hypot(x: f32, y: f32) -> f32 {
    libm::hypotf(x, y)
}

pub(crate) fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}

pub(crate) fn remainder(x: f32, y: f32) -> f32 {
    libm::remainderf(x, y)
}

/// `sin(x) / x`, exact to f32 near zero where the quotient would lose every digit.
pub(crate) fn sinc(x: f32) -> f32 {
    if x.abs() < 1.0e-3 { 1.0 - x * x / 6.0 } else { sin(x) / x }
}

/// The value if finite, else `fallback`.
pub(crate) fn finite_or(x: f32, fallback: f32) -> f32 {
    if x.is_finite() { x } else { fallback }
}

/// Clamps to `[lo, hi]`, mapping NaN to `lo`.
pub(crate) fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x.is_nan() || x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}
