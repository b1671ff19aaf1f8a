//! The depth buffer's number format: 24-bit unsigned normalised depth, as
//! OpenGL's usual default framebuffer (and glref's Mesa llvmpipe context,
//! `Z24`).
//!
//! A fragment's window depth `z_w` (already clamped to `[0, 1]`) is stored
//! and compared as the integer `D = round(z_w (2^24 - 1))`, the product taken
//! in `f32` and rounded half to even, which is how llvmpipe converts it
//! (`lp_build_clamped_float_to_unsigned_norm` for a destination of 24 bits,
//! the float's mantissa plus one: multiply by `2^24 - 1`, then `iround`).
//! Two fragments whose depths round to the same `D` tie, so under
//! [`DepthFunc::Less`](crate::DepthFunc::Less) the first one drawn keeps the
//! pixel, as on a GPU; with `f32` depths the later one would win or lose by
//! a difference the buffer cannot hold.
//!
//! lumen keeps the depth buffer in `f32` and stores `D / (2^24 - 1)`
//! ([`quantize_depth`]): for distinct `D` these quotients are distinct and in
//! the same order (their spacing, `1 / (2^24 - 1)`, is more than one `f32`
//! ulp below 1), `0` and `1` stay exact (a cleared buffer of 1 is the
//! largest depth, `D = 2^24 - 1`), and every depth test on them gives the
//! result of the integer test.

/// `2^24 - 1`, the largest 24-bit depth.
pub(crate) const DEPTH_MAX: f32 = 16_777_215.0;

/// The depth `z` (in `[0, 1]`, or NaN) as the 24-bit depth buffer holds it:
///
/// ```text
/// D = round_half_even(fl(z (2^24 - 1)));   quantize_depth(z) = fl(D / (2^24 - 1))
/// ```
///
/// The rounding is written as `(y + 2^23) - 2^23` below `2^23` (above it
/// every `f32` is an integer), two selects that vectorise. NaN stays NaN.
#[inline(always)]
pub(crate) fn quantize_depth(z: f32) -> f32 {
    const BIG: f32 = 8_388_608.0; // 2^23
    let y = z * DEPTH_MAX;
    let r = if y < BIG { (y + BIG) - BIG } else { y };
    r / DEPTH_MAX
}

/// [`quantize_depth`] of eight lanes (AVX2): the same operations, with the
/// hardware's round-to-nearest-even.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn quantize_depth_avx2(z: std::arch::x86_64::__m256) -> std::arch::x86_64::__m256 {
    use std::arch::x86_64::*;
    #[allow(unsafe_code)]
    // SAFETY: only called from the AVX2 kernels, which run when AVX2 was
    // detected.
    unsafe {
        let max = _mm256_set1_ps(DEPTH_MAX);
        let y = _mm256_mul_ps(z, max);
        let r = _mm256_round_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(y);
        _mm256_div_ps(r, max)
    }
}

/// [`quantize_depth`] of sixteen lanes (AVX-512).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn quantize_depth_avx512(z: std::arch::x86_64::__m512) -> std::arch::x86_64::__m512 {
    use std::arch::x86_64::*;
    #[allow(unsafe_code)]
    // SAFETY: only called from the AVX-512 kernels, which run when AVX-512F
    // was detected.
    unsafe {
        let max = _mm512_set1_ps(DEPTH_MAX);
        let y = _mm512_mul_ps(z, max);
        let r = _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(y);
        _mm512_div_ps(r, max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integer llvmpipe stores.
    fn d24(z: f32) -> u32 {
        (z * DEPTH_MAX).round_ties_even() as u32
    }

    #[test]
    fn ends_stay_exact() {
        assert_eq!(quantize_depth(0.0), 0.0);
        assert_eq!(quantize_depth(1.0), 1.0);
        assert!(quantize_depth(f32::NAN).is_nan());
    }

    #[test]
    fn ties_and_order_are_the_integer_ones() {
        // Near 1 (the densest f32 values against the 24-bit steps), near 0.5
        // (where the rounding of the product changes) and near 0.
        let mut zs = Vec::new();
        for base in [1.0f32, 0.5, 0.25, 1e-3, 0.999_9] {
            let mut z = base;
            for _ in 0..2000 {
                zs.push(z);
                z = f32::from_bits(z.to_bits() - 1);
            }
        }
        for w in zs.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (qa, qb) = (quantize_depth(a), quantize_depth(b));
            assert_eq!(qa == qb, d24(a) == d24(b), "{a} {b}");
            assert_eq!(qa < qb, d24(a) < d24(b), "{a} {b}");
            assert_eq!(qa, d24(a) as f32 / DEPTH_MAX);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_is_the_scalar() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        use std::arch::x86_64::*;
        let zs = [0.0f32, 1.0, 0.5, 0.123_456_78, 0.999_999_9, 1e-7, 0.75, 0.3];
        let mut out = [0.0f32; 8];
        #[allow(unsafe_code)]
        // SAFETY: AVX2 was detected above; the arrays hold eight lanes.
        unsafe {
            let v = quantize_depth_avx2(_mm256_loadu_ps(zs.as_ptr()));
            _mm256_storeu_ps(out.as_mut_ptr(), v);
        }
        for (z, o) in zs.iter().zip(out) {
            assert_eq!(o, quantize_depth(*z), "{z}");
        }
    }
}
