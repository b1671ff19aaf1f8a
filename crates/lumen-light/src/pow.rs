//! `pow` for the specular and spot exponents, as `exp2(y log2 x)` with
//! polynomial approximations (as Mesa's llvmpipe evaluates GLSL's `pow`),
//! written branch-free so that eight of them vectorise.

/// `1.5 * 2^23`: adding it to an `|x| < 2^22` rounds `x` to the nearest
/// integer (ties to even), which then sits in the low mantissa bits.
pub(crate) const ROUND_MAGIC: f32 = 12_582_912.0;
/// The bits of `ROUND_MAGIC`.
pub(crate) const ROUND_MAGIC_BITS: i32 = 0x4B40_0000;
/// The bits of `sqrt(1/2)` rounded down: the mantissa split point of
/// [`log2_approx`].
pub(crate) const SQRT_HALF_BITS: u32 = 0x3F35_04F3;

/// The coefficients of `log2(m) / s = L1 + L3 s^2 + L5 s^4` (see
/// [`log2_approx`]): a near-minimax fit (Lawson's iteratively reweighted
/// least squares on Chebyshev nodes, in double, rounded to `f32`) of
/// `(2 / ln 2) atanh(s) / s` over `|s| <= 0.1716`, relative error below
/// `1.2e-7`. The series' own coefficients `(2 / ln 2) / k` (`2.8853901`,
/// `0.9617967`, `0.5770780`) need two more terms for the same accuracy.
pub(crate) const L1: f32 = 2.885_390_5;
pub(crate) const L3: f32 = 0.961_588_26;
pub(crate) const L5: f32 = 0.595_782_46;

/// The coefficients of `(2^f - 1) / f = E1 + E2 f + ... + E5 f^4` (see
/// [`exp2_approx`]): a near-minimax fit (as for `L1`) over `|f| <= 1/2`
/// weighted so that `2^f = 1 + f (E1 + ...)` has relative error below
/// `1e-7`. The Taylor coefficients `ln(2)^k / k!` need degree 7 for it.
/// (`E1 = 0.6931470`, written as bits: it lies three ulp below `ln 2`.)
pub(crate) const E1: f32 = f32::from_bits(0x3F31_7215);
pub(crate) const E2: f32 = 0.240_222_42;
pub(crate) const E3: f32 = 0.055_507_336;
pub(crate) const E4: f32 = 0.009_671_513;
pub(crate) const E5: f32 = 0.001_326_472_7;

/// `log2(x)` for a positive normal `x` (at least `2^-126`, finite), within
/// about `2e-7` absolute of the exact value (`log2(1) = 0` exactly).
///
/// `x = 2^e m` with `m` in `[sqrt(1/2), sqrt(2))`; with `s = (m - 1) / (m + 1)`
/// (`|s| <= 0.1716`), `log2(m) = (2 / ln 2) atanh(s)`, evaluated as
/// `s (L1 + s^2 (L3 + s^2 L5))` (the fitted polynomial of [`L1`], relative
/// error below `1.2e-7`): `log2(x) = e + s (L1 + s^2 (L3 + s^2 L5))`. Other
/// input gives an unspecified finite or infinite value (callers select
/// around it).
#[inline(always)]
fn log2_approx(x: f32) -> f32 {
    let bits = x.to_bits();
    let e = (bits.wrapping_sub(SQRT_HALF_BITS) as i32) >> 23;
    let m = f32::from_bits(bits.wrapping_sub((e as u32) << 23));
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let poly = L1 + s2 * (L3 + s2 * L5);
    e as f32 + s * poly
}

/// `2^z` for `z` in `[-126, 127]`, within about `2e-7` relative; `2^0 = 1`
/// exactly.
///
/// `z = i + f` with `i = round(z)` and `|f| <= 1/2`;
/// `2^f = 1 + f (E1 + f (E2 + f (E3 + f (E4 + f E5))))` (the fitted
/// polynomial of [`E1`], relative error below `1e-7`) and `2^i` is built in
/// the exponent bits.
#[inline(always)]
fn exp2_approx(z: f32) -> f32 {
    let z = z.clamp(-126.0, 127.0);
    let shifted = z + ROUND_MAGIC;
    let i = (shifted.to_bits() as i32).wrapping_sub(ROUND_MAGIC_BITS);
    let f = z - (shifted - ROUND_MAGIC);
    let p = 1.0 + f * (E1 + f * (E2 + f * (E3 + f * (E4 + f * E5))));
    let scale = f32::from_bits((i.wrapping_add(127) as u32) << 23);
    p * scale
}

/// The largest whole exponent [`pow`] computes by repeated multiplication
/// (OpenGL's largest shininess and spot exponent).
pub(crate) const MAX_CHAIN: u32 = 128;

/// `Some(n)` when `y` is a whole number `n` in `1..=`[`MAX_CHAIN`]: the
/// exponents of nearly every scene (shininess 20 or 32, spot exponent 4).
#[inline(always)]
pub(crate) fn chain_exponent(y: f32) -> Option<u32> {
    if (1.0..=MAX_CHAIN as f32).contains(&y) && (y as u32) as f32 == y {
        Some(y as u32)
    } else {
        None
    }
}

/// The base below which [`pow_chain`]`(x, n)` is 0: `t = 2^-ceil(126 / n)`,
/// so that `x < t` gives `x^n < 2^-126` (and the chain never multiplies
/// subnormal numbers there).
#[inline(always)]
pub(crate) fn chain_floor(n: u32) -> f32 {
    f32::from_bits((127 - 126u32.div_ceil(n.max(1))) << 23)
}

/// `x^n` for a whole `n` in `1..=128` and `x >= 0` (or NaN), by binary
/// exponentiation: `x^n = prod_{bit k of n set} x^(2^k)`, the squares
/// `x^(2^k)` made by repeated squaring, multiplied into the product from
/// the lowest set bit up (the same operations in the same order on every
/// path, so the same bits). At most 13 multiplications for `n <= 128`
/// instead of a `log2` (with a division) and an `exp2`. Each squaring
/// doubles the relative error of its base and each product adds one
/// rounding, so the relative error is at most about `(n + 1) 2^-24`
/// (`1.3e-6` for `n = 20`; tested with a tenth of margin), against
/// `1e-6 (1 + |n log2 x|)` for the polynomials.
///
/// Defined results: `x < 2^-ceil(126/n)` ([`chain_floor`]: `0`, subnormal
/// and tiny bases) and any result below `2^-126` give 0, as for the
/// general exponents; `1^n = 1` exactly; results past `f32::MAX` are
/// `+inf`; NaN stays NaN.
#[inline(always)]
pub(crate) fn pow_chain(x: f32, n: u32) -> f32 {
    let small = x < chain_floor(n);
    let mut base = if small { 1.0 } else { x };
    let mut r = 1.0f32;
    let mut k = n;
    loop {
        if k & 1 == 1 {
            r *= base;
        }
        k >>= 1;
        if k == 0 {
            break;
        }
        base *= base;
    }
    if small || r < f32::MIN_POSITIVE {
        0.0
    } else {
        r
    }
}

/// `x^y` as the lighting equation uses it (the specular factor
/// `max(n . h, 0)^shininess` and the spot factor `sd^exponent`), computed
/// as `2^(y log2 x)` with the polynomial approximations of `log2` and
/// `exp2` (Mesa's llvmpipe also evaluates `pow` as `exp2(y * log2(x))`
/// with approximations rather than C's `powf`).
///
/// Accuracy: for `x` in `[2^-126, 1]` and `y` in `[0, 128]`, the relative
/// error against the exact power is at most `1e-6 * (1 + |y log2 x|)`
/// (the `f32` rounding of the product `y log2 x` dominates where the result is
/// small); `x^0 = 1`, `1^y = 1` and `0^y = 0` (`y > 0`) exactly (tested).
///
/// Defined results elsewhere, never a panic: `y = 0` gives 1 for every `x`
/// (as IEEE `pow`, also for NaN); `x = 0` gives 0 for `y > 0` and `+inf` for
/// `y < 0`; `x` below `2^-126` (subnormal) is taken as 0; a negative or NaN
/// `x`, or a NaN `y`, gives NaN; results beyond `2^127` or below `2^-126`
/// (after rounding `y log2 x`) become `+inf` and 0.
///
/// A whole exponent `y = n` in `1..=128` (shininess 20, spot exponent 4:
/// nearly every scene) is computed as the product of repeated squares
/// instead (see `pow_chain` in this file's source: a third of the
/// operations, relative error about `(n + 1) 2^-24` at most), with the same
/// defined results.
///
/// Written without branches on `x` (only selects; the one branch is on
/// `y`, the same for every lane) so that a loop over eight lanes
/// vectorises; the scalar and vector paths run the same operations and give
/// identical bits.
///
/// ```
/// let x = lumen_light::pow(0.9, 32.0);
/// assert!((x - 0.9f32.powf(32.0)).abs() < 1e-6 * x);
/// assert_eq!(lumen_light::pow(1.0, 77.0), 1.0);
/// assert_eq!(lumen_light::pow(0.3, 0.0), 1.0);
/// ```
#[must_use]
#[inline(always)]
pub fn pow(x: f32, y: f32) -> f32 {
    if let Some(n) = chain_exponent(y) {
        let r = pow_chain(x, n);
        return if x < 0.0 || x.is_nan() { f32::NAN } else { r };
    }
    let z = y * log2_approx(x);
    let r = exp2_approx(z);
    let r = if z > 127.0 { f32::INFINITY } else { r };
    let r = if z < -126.0 { 0.0 } else { r };
    // x = 0 or subnormal: 0^y.
    let zero_base = if y > 0.0 { 0.0 } else { f32::INFINITY };
    let r = if x < f32::MIN_POSITIVE { zero_base } else { r };
    let r = if x < 0.0 || x.is_nan() || y.is_nan() {
        f32::NAN
    } else {
        r
    };
    if y == 0.0 { 1.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn exact(x: f32, y: f32) -> f64 {
        f64::from(x).powf(f64::from(y))
    }

    fn within(x: f32, y: f32) -> Result<(), String> {
        let got = f64::from(pow(x, y));
        let want = exact(x, y);
        let z = (f64::from(y) * f64::from(x).log2()).abs();
        let tol = 1e-6 * (1.0 + z) * want;
        if want < f64::from(f32::MIN_POSITIVE) * 4.0 {
            // Result near or below the smallest normal: absolute check.
            return if (got - want).abs() <= 1e-37 {
                Ok(())
            } else {
                Err(format!("pow({x}, {y}) = {got}, want {want}"))
            };
        }
        if (got - want).abs() <= tol {
            Ok(())
        } else {
            Err(format!(
                "pow({x}, {y}) = {got}, want {want}, rel {}",
                (got - want).abs() / want
            ))
        }
    }

    #[test]
    fn exact_cases() {
        for y in [0.5f32, 1.0, 2.0, 20.0, 32.0, 128.0] {
            assert_eq!(pow(1.0, y), 1.0);
            assert_eq!(pow(0.0, y), 0.0);
        }
        for x in [0.0f32, 1e-30, 0.5, 1.0, 3.0, f32::INFINITY, f32::NAN, -1.0] {
            assert_eq!(pow(x, 0.0), 1.0);
        }
        assert_eq!(pow(0.0, -1.0), f32::INFINITY);
        assert!(pow(-0.5, 2.0).is_nan());
        assert!(pow(f32::NAN, 2.0).is_nan());
        assert!(pow(0.5, f32::NAN).is_nan());
        assert_eq!(pow(1e-40, 2.0), 0.0);
        assert_eq!(pow(0.5, 1.0), 0.5);
        assert_eq!(pow(0.25, 0.5), 0.5);
        assert_eq!(pow(1e-20, 10.0), 0.0);
        assert_eq!(pow(2.0, 200.0), f32::INFINITY);
    }

    /// Whole exponents take the multiplication chain: within
    /// `1.1 (n + 1) 2^-24` relative of the exact power wherever the result is a normal number,
    /// 0 where it would be below `2^-126`, exact at 1.
    #[test]
    fn whole_exponents_by_repeated_squaring() {
        for n in 1..=MAX_CHAIN {
            let y = n as f32;
            assert_eq!(chain_exponent(y), Some(n));
            assert_eq!(pow(1.0, y), 1.0);
            for i in 0..=4000 {
                let x = i as f32 / 4000.0 * 1.001;
                let got = f64::from(pow(x, y));
                let want = exact(x, y);
                if want < f64::from(f32::MIN_POSITIVE) {
                    assert!(got < f64::from(f32::MIN_POSITIVE) * 2.0, "{x}^{n} = {got}");
                    continue;
                }
                if got == 0.0 {
                    // Flushed: only just above the normal range.
                    assert!(
                        want < f64::from(f32::MIN_POSITIVE) * 4.0,
                        "{x}^{n}: 0 for {want}"
                    );
                    continue;
                }
                let bound = (f64::from(n) + 1.0) * 1.1 * f64::from(f32::EPSILON) / 2.0;
                assert!(
                    ((got - want) / want).abs() <= bound,
                    "{x}^{n} = {got}, want {want}"
                );
            }
        }
        assert_eq!(chain_exponent(0.0), None);
        assert_eq!(chain_exponent(20.5), None);
        assert_eq!(chain_exponent(129.0), None);
        assert_eq!(chain_exponent(f32::NAN), None);
        assert!(pow(f32::NAN, 4.0).is_nan());
        assert!(pow(-0.5, 4.0).is_nan());
        assert_eq!(pow(f32::INFINITY, 4.0), f32::INFINITY);
        assert_eq!(pow(1e-30, 4.0), 0.0);
    }

    /// The fitted polynomials keep the documented bounds: `log2` within
    /// `2e-7` absolute, `exp2` within `2e-7` relative, on dense sweeps.
    #[test]
    fn fitted_log2_and_exp2_are_within_their_bounds() {
        for i in 0..=200_000 {
            let x = 0.25 + i as f32 * (3.75 / 200_000.0);
            let err = (f64::from(log2_approx(x)) - f64::from(x).log2()).abs();
            assert!(err <= 2e-7, "log2({x}): error {err}");
        }
        for i in 0..=200_000 {
            let z = -20.0 + i as f32 * (40.0 / 200_000.0);
            let want = 2f64.powf(f64::from(z));
            let err = (f64::from(exp2_approx(z)) - want).abs() / want;
            assert!(err <= 2e-7, "exp2({z}): relative error {err}");
        }
        assert_eq!(exp2_approx(0.0), 1.0);
        assert_eq!(log2_approx(1.0), 0.0);
    }

    #[test]
    fn powers_of_two_are_close() {
        for k in -20..=20 {
            let x = 2f32.powi(k);
            within(x, 1.0).unwrap();
            within(x, 3.0).unwrap();
        }
    }

    #[test]
    fn dense_sweep_of_the_specular_range() {
        // Every cosine step of 1/4096 at the common exponents.
        for i in 1..=4096 {
            let x = i as f32 / 4096.0;
            for y in [1.0f32, 4.0, 8.0, 20.0, 32.0, 64.0, 128.0, 0.3] {
                within(x, y).unwrap();
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]

        #[test]
        fn close_to_the_exact_power(x in 1e-12f32..=1.0, y in 0.0f32..=128.0) {
            within(x, y).map_err(TestCaseError::fail)?;
        }

        #[test]
        fn close_on_all_normal_bases(e in -126i32..100, m in 1.0f32..2.0, y in 0.0f32..1.2) {
            // Log-uniform over the normal floats; results stay below 2^120.
            let x = m * 2f32.powi(e);
            within(x, y).map_err(TestCaseError::fail)?;
        }

        #[test]
        fn monotone_in_the_base_for_positive_exponents(
            a in 1e-6f32..=1.0, b in 1e-6f32..=1.0, y in 0.5f32..128.0,
        ) {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            // Up to the approximation's error, never grossly non-monotone.
            prop_assert!(pow(lo, y) <= pow(hi, y) * (1.0 + 4e-6 * (1.0 + y * 20.0)));
        }
    }
}
