//! The AVX2 lanes of [`super`]: one `__m256` register, each operation one
//! instruction (or a few for `pow`), the same IEEE operations as the scalar
//! code.
use super::{LANES, Lanes};
use crate::pow as c;
use core::arch::x86_64::*;

/// Eight lanes in an AVX register.
///
/// Only created inside `groups_avx2`, which runs only after
/// `is_x86_feature_detected!("avx2")` and `("fma")` returned true: every
/// `unsafe` block below calls an AVX, AVX2 or FMA intrinsic, which needs
/// exactly that.
#[derive(Clone, Copy, Debug)]
pub(super) struct Y8(__m256);

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl core::ops::$tr for Y8 {
            type Output = Y8;
            #[inline(always)]
            fn $f(self, o: Y8) -> Y8 {
                // SAFETY: AVX is present (see `Y8`).
                Y8(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binop!(Add, add, _mm256_add_ps);
binop!(Sub, sub, _mm256_sub_ps);
binop!(Mul, mul, _mm256_mul_ps);
binop!(Div, div, _mm256_div_ps);

impl Y8 {
    #[inline(always)]
    fn cmp<const P: i32>(self, o: Y8) -> __m256 {
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_cmp_ps::<P>(self.0, o.0) }
    }
    #[inline(always)]
    fn mask_bits(m: __m256) -> i32 {
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_movemask_ps(m) }
    }
    #[inline(always)]
    fn bits(self) -> __m256i {
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_castps_si256(self.0) }
    }
    #[inline(always)]
    fn from_bits(b: __m256i) -> Self {
        // SAFETY: AVX is present (see `Y8`).
        Self(unsafe { _mm256_castsi256_ps(b) })
    }
    #[inline(always)]
    fn isplat(x: i32) -> __m256i {
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_set1_epi32(x) }
    }
    /// `max_ps(a, b)`: `a > b ? a : b` per lane.
    #[inline(always)]
    fn maxps(a: Y8, b: Y8) -> Y8 {
        // SAFETY: AVX is present (see `Y8`).
        Y8(unsafe { _mm256_max_ps(a.0, b.0) })
    }
    /// `min_ps(a, b)`: `a < b ? a : b` per lane.
    #[inline(always)]
    fn minps(a: Y8, b: Y8) -> Y8 {
        // SAFETY: AVX is present (see `Y8`).
        Y8(unsafe { _mm256_min_ps(a.0, b.0) })
    }
    /// The lanes of either mask.
    #[inline(always)]
    fn or_mask(a: __m256, b: __m256) -> __m256 {
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_or_ps(a, b) }
    }
    #[inline(always)]
    fn blend(m: __m256, a: Y8, b: Y8) -> Y8 {
        // SAFETY: AVX is present (see `Y8`).
        Y8(unsafe { _mm256_blendv_ps(b.0, a.0, m) })
    }

    /// `log2_approx` of `pow.rs`, the same operations per lane.
    #[inline(always)]
    fn log2(self) -> Y8 {
        // SAFETY: AVX2 is present (see `Y8`).
        let (e, m) = unsafe {
            let bits = self.bits();
            let e = _mm256_srai_epi32::<23>(_mm256_sub_epi32(
                bits,
                Self::isplat(c::SQRT_HALF_BITS as i32),
            ));
            let m = Self::from_bits(_mm256_sub_epi32(bits, _mm256_slli_epi32::<23>(e)));
            (Y8(_mm256_cvtepi32_ps(e)), m)
        };
        let one = Y8::splat(1.0);
        let s = (m - one) / (m + one);
        let s2 = s * s;
        let poly = Y8::splat(c::L1) + s2 * (Y8::splat(c::L3) + s2 * Y8::splat(c::L5));
        e + s * poly
    }

    /// `exp2_approx` of `pow.rs`, the same operations per lane.
    #[inline(always)]
    fn exp2(self) -> Y8 {
        // `z.clamp(-126, 127)`: `if z < -126 { -126 }`, then
        // `if z > 127 { 127 }` (NaN stays NaN).
        let z = Y8::minps(Y8::splat(127.0), Y8::maxps(Y8::splat(-126.0), self));
        let shifted = z + Y8::splat(c::ROUND_MAGIC);
        // SAFETY: AVX2 is present (see `Y8`).
        let i = unsafe { _mm256_sub_epi32(shifted.bits(), Self::isplat(c::ROUND_MAGIC_BITS)) };
        let f = z - (shifted - Y8::splat(c::ROUND_MAGIC));
        let s = Y8::splat;
        let p = s(1.0)
            + f * (s(c::E1) + f * (s(c::E2) + f * (s(c::E3) + f * (s(c::E4) + f * s(c::E5)))));
        // SAFETY: AVX2 is present (see `Y8`).
        let scale = Self::from_bits(unsafe {
            _mm256_slli_epi32::<23>(_mm256_add_epi32(i, Self::isplat(127)))
        });
        p * scale
    }
}

impl Y8 {
    /// `a b + c` with one rounding.
    #[inline(always)]
    fn fma(a: Y8, b: Y8, c: Y8) -> Y8 {
        // SAFETY: FMA is present (see `Y8`).
        Y8(unsafe { _mm256_fmadd_ps(a.0, b.0, c.0) })
    }

    /// `poly` of `pow_llvmpipe.rs`, the same fused operations per lane.
    #[inline(always)]
    fn poly_llvmpipe<const N: usize>(u: Y8, c: &[f32; N]) -> Y8 {
        let u2 = u * u;
        let mut even: Option<Y8> = None;
        let mut odd: Option<Y8> = None;
        let mut k = N;
        while k > 0 {
            k -= 1;
            let slot = if k.is_multiple_of(2) {
                &mut even
            } else {
                &mut odd
            };
            *slot = Some(match *slot {
                Some(acc) => Y8::fma(u2, acc, Y8::splat(c[k])),
                None => Y8::splat(c[k]),
            });
        }
        match (odd, even) {
            (Some(o), Some(e)) => Y8::fma(o, u, e),
            (None, Some(e)) => e,
            _ => Y8::splat(0.0),
        }
    }

    /// `pow_llvmpipe(x, y)` of `pow_llvmpipe.rs` for lanes `x >= 0`, the
    /// same operations per lane.
    #[inline(always)]
    fn pow_llvmpipe_lanes(self, y: f32) -> Y8 {
        use crate::pow_llvmpipe::{EXP2_POLY, LOG2_POLY};
        // SAFETY: AVX2 is present (see `Y8`).
        let (e, m) = unsafe {
            let bits = self.bits();
            let e = _mm256_sub_epi32(
                _mm256_srli_epi32::<23>(_mm256_and_si256(bits, Self::isplat(0x7f80_0000))),
                Self::isplat(127),
            );
            let m = Self::from_bits(_mm256_or_si256(
                _mm256_and_si256(bits, Self::isplat(0x007f_ffff)),
                Self::isplat(0x3f80_0000),
            ));
            (Y8(_mm256_cvtepi32_ps(e)), m)
        };
        let one = Y8::splat(1.0);
        let s = (m - one) / (m + one);
        let l = Y8::fma(s, Y8::poly_llvmpipe(s * s, &LOG2_POLY), e);
        let t = l * Y8::splat(y);
        let t = Y8::minps(Y8::splat(128.0), Y8::maxps(Y8::splat(-126.999_99), t));
        // SAFETY: AVX is present (see `Y8`).
        let fl = Y8(unsafe { _mm256_floor_ps(t.0) });
        let f = t - fl;
        // SAFETY: AVX2 is present (see `Y8`).
        let scale = Self::from_bits(unsafe {
            _mm256_slli_epi32::<23>(_mm256_add_epi32(
                _mm256_cvttps_epi32(fl.0),
                Self::isplat(127),
            ))
        });
        let r = scale * Y8::poly_llvmpipe(f, &EXP2_POLY);
        Y8::blend(
            self.cmp::<_CMP_LT_OQ>(Y8::splat(f32::MIN_POSITIVE)),
            Y8::splat(0.0),
            r,
        )
    }
}

impl Lanes for Y8 {
    type Mask = __m256;
    const WIDTH: usize = LANES;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        // SAFETY: AVX is present (see `Y8`).
        Self(unsafe { _mm256_set1_ps(x) })
    }
    #[inline(always)]
    fn load(s: &[f32], start: usize) -> Self {
        let a: &[f32] = &s[start..start + LANES];
        // SAFETY: AVX is present (see `Y8`); `a` holds exactly eight
        // `f32`, read unaligned.
        Self(unsafe { _mm256_loadu_ps(a.as_ptr()) })
    }
    #[inline(always)]
    fn write(self, out: &mut [f32]) {
        let a: &mut [f32] = &mut out[..LANES];
        // SAFETY: AVX is present (see `Y8`); `a` holds exactly eight
        // `f32`, written unaligned.
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: AVX is present (see `Y8`).
        Self(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: AVX is present (see `Y8`).
        Self(unsafe { _mm256_sqrt_ps(self.0) })
    }
    #[inline(always)]
    fn max0(self) -> Self {
        Y8::maxps(self, Y8::splat(0.0))
    }
    #[inline(always)]
    fn clamp01(self) -> Self {
        Y8::minps(Y8::maxps(self, Y8::splat(0.0)), Y8::splat(1.0))
    }
    #[inline(always)]
    fn gt(self, t: f32) -> __m256 {
        self.cmp::<_CMP_GT_OQ>(Y8::splat(t))
    }
    #[inline(always)]
    fn within(self, lo: f32, hi: f32) -> __m256 {
        let a = self.cmp::<_CMP_GE_OQ>(Y8::splat(lo));
        let b = self.cmp::<_CMP_LE_OQ>(Y8::splat(hi));
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_and_ps(a, b) }
    }
    #[inline(always)]
    fn positive_finite(self) -> __m256 {
        let a = self.cmp::<_CMP_GT_OQ>(Y8::splat(0.0));
        let b = self.cmp::<_CMP_LT_OQ>(Y8::splat(f32::INFINITY));
        // SAFETY: AVX is present (see `Y8`).
        unsafe { _mm256_and_ps(a, b) }
    }
    #[inline(always)]
    fn select(m: __m256, a: Self, b: Self) -> Self {
        Y8::blend(m, a, b)
    }
    #[inline(always)]
    fn any(m: __m256) -> bool {
        Y8::mask_bits(m) != 0
    }
    #[inline(always)]
    fn all(m: __m256) -> bool {
        Y8::mask_bits(m) == 0xff
    }
    #[inline(always)]
    fn any_nonzero(self) -> bool {
        Y8::mask_bits(self.cmp::<_CMP_NEQ_UQ>(Y8::splat(0.0))) != 0
    }
    #[inline(always)]
    fn all_le(self, t: f32) -> bool {
        Y8::mask_bits(self.cmp::<_CMP_LE_OQ>(Y8::splat(t))) == 0xff
    }
    /// [`pow`](crate::pow) with its selects in the same order.
    #[inline(always)]
    fn pow(self, y: f32) -> Self {
        let r = self.pow_nonneg(y);
        if y == 0.0 || y.is_nan() {
            return r;
        }
        // `x < 0 || x.is_nan()`: not `x >= 0`.
        Y8::blend(
            self.cmp::<_CMP_NGE_UQ>(Y8::splat(0.0)),
            Y8::splat(f32::NAN),
            r,
        )
    }
    #[inline(always)]
    fn pow_llvmpipe_nonneg(self, y: f32) -> Self {
        self.pow_llvmpipe_lanes(y)
    }
    #[inline(always)]
    fn pow_nonneg(self, y: f32) -> Self {
        if y == 0.0 {
            return Y8::splat(1.0);
        }
        if y.is_nan() {
            return Y8::splat(f32::NAN);
        }
        let x = self;
        if let Some(n) = crate::pow::chain_exponent(y) {
            // `pow_chain`, lane for lane.
            let small = x.cmp::<_CMP_LT_OQ>(Y8::splat(crate::pow::chain_floor(n)));
            let mut base = Y8::blend(small, Y8::splat(1.0), x);
            let mut r = Y8::splat(1.0);
            let mut k = n;
            loop {
                if k & 1 == 1 {
                    r = r * base;
                }
                k >>= 1;
                if k == 0 {
                    break;
                }
                base = base * base;
            }
            let tiny = r.cmp::<_CMP_LT_OQ>(Y8::splat(f32::MIN_POSITIVE));
            return Y8::blend(Y8::or_mask(small, tiny), Y8::splat(0.0), r);
        }
        let z = Y8::splat(y) * x.log2();
        let r = z.exp2();
        let r = Y8::blend(
            z.cmp::<_CMP_GT_OQ>(Y8::splat(127.0)),
            Y8::splat(f32::INFINITY),
            r,
        );
        let r = Y8::blend(z.cmp::<_CMP_LT_OQ>(Y8::splat(-126.0)), Y8::splat(0.0), r);
        let zero_base = if y > 0.0 { 0.0 } else { f32::INFINITY };
        Y8::blend(
            x.cmp::<_CMP_LT_OQ>(Y8::splat(f32::MIN_POSITIVE)),
            Y8::splat(zero_base),
            r,
        )
    }
}
