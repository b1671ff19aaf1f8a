//! `pow` exactly as Mesa's llvmpipe computes it (its `lp_build_pow`, which
//! evaluates the fixed-function `LIT` and `POW` instructions and GLSL's
//! `pow`), so that the OpenGL preset gives Mesa's bits.
//!
//! llvmpipe computes `x^y = 2^(y log2 x)` with two polynomial
//! approximations, every multiply-add of them fused (`llvm.fmuladd`, one
//! FMA instruction on the CPUs it runs on):
//!
//! - `log2 x`: `x = 2^e m` with `m` in `[1, 2)` (the exponent and mantissa
//!   bits), `s = (m - 1) / (m + 1)`, `z = s^2` and
//!   `log2 x = fma(s, P(z), e)` with `P` of degree 4 in `z`;
//! - `2^t`: `t` clamped to `[-126.99999, 128]`, `i = floor(t)`,
//!   `f = t - i` in `[0, 1)`, `2^t = 2^i Q(f)` with `Q` of degree 5 and
//!   `Q(0) = 1`;
//! - a polynomial `c0 + c1 u + c2 u^2 + ...` is evaluated as even and odd
//!   halves in `u^2` (Horner, fused) and `fma(odd, u, even)`;
//! - `x = 0` (and, as llvmpipe flushes denormals to zero, `x < 2^-126`)
//!   gives 0, for every `y` (also `y = 0`: `pow(0, 0) = 0`, which the
//!   lighting code relies on for `LIT`).
//!
//! The coefficients are llvmpipe's (`lp_bld_arit.c`: the minimax fits it
//! names `lp_build_log2_polynomial` at degree 4 and
//! `lp_build_exp2_polynomial` at degree 5 with its constant term 1), each
//! rounded to `f32` as llvmpipe rounds its constants. Measured against
//! glref (a flat-shaded probe reading a float framebuffer back, one distant
//! light on `+z` and eye-space normals with `n.z = x`, so the colour is the
//! `LIT` power itself): 24,576 powers `max(x, 0)^s` for random `x` in
//! `(0, 1]` and `s` in `{0.37, 1, 7.3, 20, 64, 128}`, and 80 powers `0.5^s`
//! for random `s` in `[0.01, 40]`, every one identical to the bit; 600 of
//! them are kept in `tests/data/llvmpipe_pow.txt` and checked by
//! `tests/llvmpipe_pow.rs`. (Without the fused multiply-adds, or with the
//! `exp2` fit's own constant term `0.99999992`, a third to a half of them
//! are one or more ulps off.)

#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

/// `P(z)`, `log2 m = s P(s^2)`: llvmpipe's degree-4 coefficients.
pub(crate) const LOG2_POLY: [f32; 5] = [
    2.885_39,
    0.961_791_6,
    0.577_440_3,
    0.403_343_86,
    0.406_718_05,
];

/// `Q(f) ~ 2^f` on `[0, 1)`: llvmpipe's degree-5 coefficients, `Q(0) = 1`.
pub(crate) const EXP2_POLY: [f32; 6] = [
    1.0,
    0.693_153_1,
    0.240_153_61,
    0.055_826_318,
    0.008_989_34,
    0.001_877_576_7,
];

/// `c0 + c1 u + c2 u^2 + ...` as llvmpipe's `lp_build_polynomial`
/// evaluates it: `u2 = u u`; the even coefficients by Horner in `u2` from
/// the highest (`even = fma(u2, even, c_k)`), the odd ones likewise, then
/// `fma(odd, u, even)`.
#[inline(always)]
fn poly<const N: usize>(u: f32, c: &[f32; N]) -> f32 {
    let u2 = u * u;
    let mut even: Option<f32> = None;
    let mut odd: Option<f32> = None;
    let mut k = N;
    while k > 0 {
        k -= 1;
        let slot = if k.is_multiple_of(2) {
            &mut even
        } else {
            &mut odd
        };
        *slot = Some(match *slot {
            Some(acc) => u2.mul_add(acc, c[k]),
            None => c[k],
        });
    }
    match (odd, even) {
        (Some(o), Some(e)) => o.mul_add(u, e),
        (None, Some(e)) => e,
        _ => 0.0,
    }
}

/// llvmpipe's `log2 x` for a positive normal `x`: `fma(s, P(s^2), e)`
/// with `x = 2^e m`, `m` in `[1, 2)`, `s = (m - 1) / (m + 1)`.
#[inline(always)]
pub(crate) fn log2_llvmpipe(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = ((bits & 0x7f80_0000) >> 23) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let s = (m - 1.0) / (m + 1.0);
    s.mul_add(poly(s * s, &LOG2_POLY), e as f32)
}

/// llvmpipe's `2^t`: `t` clamped to `[-126.99999, 128]` (NaN stays NaN),
/// `i = floor(t)`, `2^i Q(t - i)` with `2^i` made in the exponent bits
/// (`2^-127` is the bits of 0 and `2^128` those of infinity).
#[inline(always)]
pub(crate) fn exp2_llvmpipe(t: f32) -> f32 {
    if t.is_nan() {
        return t;
    }
    let t = t.clamp(-126.999_99, 128.0);
    let mut i = t as i32;
    if (i as f32) > t {
        i -= 1;
    }
    let f = t - i as f32;
    let scale = f32::from_bits(((i + 127) as u32) << 23);
    scale * poly(f, &EXP2_POLY)
}

/// `x^y` as Mesa's llvmpipe computes it (see the module doc): `0` for
/// `0 <= x < 2^-126` (any `y`), NaN for a negative or NaN `x`,
/// `2^(y log2 x)` otherwise (`x = +inf` reads as `2^128`, so `+inf` for
/// `y >= 1`). Relative error against the exact power at most
/// `1e-5 (1 + |y log2 x|)` for `x` in `(0, 1]`, `y` in `[0.5, 128]` (tested).
///
/// Used by the OpenGL preset ([`LightModel::llvmpipe_arithmetic`](crate::LightModel))
/// for the specular power `max(n . h, 0)^shininess` and the spot power
/// `(-l . s)^exponent`; lumen's own [`pow`](crate::pow) is faster for whole
/// exponents and more accurate (`1e-6 (1 + |y log2 x|)`), but differs
/// from llvmpipe in the last bits, which moves an interpolated colour
/// across a rounding boundary now and then.
///
/// ```
/// use lumen_light::pow_llvmpipe;
/// assert_eq!(pow_llvmpipe(0.0, 0.0), 0.0); // llvmpipe's pow(0, y) = 0
/// assert_eq!(pow_llvmpipe(1.0, 20.0), 1.0);
/// let x = pow_llvmpipe(0.9, 32.0);
/// assert!((x - 0.9f32.powf(32.0)).abs() < 1e-5 * x);
/// ```
#[must_use]
#[inline(always)]
pub fn pow_llvmpipe(x: f32, y: f32) -> f32 {
    if x.is_nan() || x < 0.0 {
        return f32::NAN;
    }
    if x < f32::MIN_POSITIVE {
        return 0.0;
    }
    exp2_llvmpipe(log2_llvmpipe(x) * y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_are_the_doubles_rounded() {
        let log = [
            2.8853900934330916_f64,
            0.9617915504041842,
            0.5774403394387364,
            0.4033438582513299,
            0.40671805249884624,
        ];
        let exp = [
            1.0_f64,
            0.693153073200169,
            0.24015361704437538,
            0.055826318053295666,
            0.008989340090494664,
            0.001877576675191479,
        ];
        for (a, b) in LOG2_POLY.iter().zip(log) {
            assert_eq!(*a, b as f32);
        }
        for (a, b) in EXP2_POLY.iter().zip(exp) {
            assert_eq!(*a, b as f32);
        }
    }

    #[test]
    fn exact_at_powers_of_two_and_one() {
        assert_eq!(log2_llvmpipe(1.0), 0.0);
        assert_eq!(log2_llvmpipe(0.25), -2.0);
        assert_eq!(exp2_llvmpipe(-3.0), 0.125);
        assert_eq!(pow_llvmpipe(1.0, 77.0), 1.0);
        assert_eq!(pow_llvmpipe(0.5, 3.0), 0.125);
    }

    #[test]
    fn defined_results() {
        assert!(pow_llvmpipe(-0.5, 2.0).is_nan());
        assert!(pow_llvmpipe(f32::NAN, 2.0).is_nan());
        assert_eq!(pow_llvmpipe(1e-40, 2.0), 0.0);
        assert_eq!(pow_llvmpipe(0.0, 0.0), 0.0);
        assert_eq!(pow_llvmpipe(0.3, 0.0), 1.0);
        assert_eq!(pow_llvmpipe(1e-30, 128.0), 0.0);
        assert_eq!(pow_llvmpipe(f32::INFINITY, 2.0), f32::INFINITY);
        assert_eq!(pow_llvmpipe(3.0, 1e9), f32::INFINITY);
    }

    #[test]
    fn close_to_the_exact_power() {
        let mut worst = 0.0f64;
        for i in 1..=1000 {
            let x = i as f32 / 1000.0;
            for y in [0.5f32, 1.0, 7.3, 20.0, 64.0, 128.0] {
                let exact = f64::from(x).powf(f64::from(y));
                if exact < 1e-30 {
                    continue;
                }
                let rel = (f64::from(pow_llvmpipe(x, y)) - exact).abs() / exact;
                worst = worst.max(rel / (1.0 + (f64::from(y) * f64::from(x).log2()).abs()));
            }
        }
        assert!(worst < 1e-5, "worst scaled relative error {worst}");
    }
}
