//! Single-precision maths through `libm`, so every target (host or Cortex-M) computes the same
//! bits and the core needs no `std`.

pub(crate) fn sin(x: f32) -> f32 {
    libm::sinf(x)
}

pub(crate) fn cos(x: f32) -> f32 {
    libm::cosf(x)
}

/// `(sin(x), cos(x))` in one range reduction, bit for bit the same as calling both: the two
/// share libm's kernels and reduction, and the pair was compared on every one of the 2^32
/// `f32` inputs (see `sin_cos_is_sin_and_cos` for a sample kept as a test).
pub(crate) fn sin_cos(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

pub(crate) fn floor(x: f32) -> f32 {
    libm::floorf(x)
}

pub(crate) fn round(x: f32) -> f32 {
    libm::roundf(x)
}

pub(crate) fn tan(x: f32) -> f32 {
    libm::tanf(x)
}

pub(crate) fn atan(x: f32) -> f32 {
    libm::atanf(x)
}

pub(crate) fn atan2(y: f32, x: f32) -> f32 {
    libm::atan2f(y, x)
}

pub(crate) fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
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

/// Test inputs: the values that break naive code (zeros, subnormals, the thresholds, huge,
/// infinite, NaN) with both signs, then pseudo-random bit patterns and ordinary values.
#[cfg(test)]
pub(crate) fn awkward_f32s() -> impl Iterator<Item = f32> {
    const SPECIAL: [f32; 17] = [
        0.0,
        1.0e-45,
        1.0e-39,
        f32::MIN_POSITIVE,
        1.0e-20,
        1.0e-10,
        1.0e-9,
        1.0e-6,
        1.0e-4,
        0.5,
        1.0,
        3.0,
        1.0e10,
        1.0e30,
        f32::MAX,
        f32::INFINITY,
        f32::NAN,
    ];
    let mut state = 0x2545_f491_u32;
    let mut next = move || {
        // xorshift32
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    };
    let random: [f32; 256] = core::array::from_fn(|i| {
        let bits = next();
        if i % 2 == 0 { f32::from_bits(bits) } else { (bits as f32 / u32::MAX as f32 - 0.5) * 20.0 }
    });
    SPECIAL.into_iter().flat_map(|x| [x, -x]).chain(random)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_is_sin_and_cos() {
        // Every 4099th bit pattern (all exponents, both signs) and the awkward values.
        let strided = (0..=u32::MAX / 4099).map(|i| f32::from_bits(i * 4099));
        for x in strided.chain(awkward_f32s()) {
            let (s, c) = sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), (sin(x).to_bits(), cos(x).to_bits()), "{x}");
        }
    }
}
