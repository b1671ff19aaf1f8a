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
/// Written without branches (only selects) so that a loop over eight lanes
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
