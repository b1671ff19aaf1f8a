//! Hand-written AVX2 kernels for the hottest loop of the traversal: one
//! 8x8 block of a triangle whose colour the rasterizer writes itself
//! (Gouraud's interpolated colour or flat shading's constant colour, see
//! [`BlockColor`](crate::BlockColor)).
//!
//! LLVM vectorises most of the portable lane loops of `raster.rs`, but not
//! the coverage and depth-test masks (bits gathered one lane at a time), the
//! masked writes or the float-to-int quantisation; here each of those is one
//! or two instructions (`vpcmpgtd`, `vcmpps`, `vmovmskps`, `vpmaskmovd`).
//! Every value is computed with the same operations in the same order as
//! the portable code (no fused multiply-add), so the pixels are the same
//! bits; the tests compare the two builds.
//!
//! Only called when the CPU has AVX2 (the renderer's `simd` flag, set from
//! `is_x86_feature_detected!`).
#![allow(unsafe_code)]

use std::arch::x86_64::*;

use crate::state::DepthFunc;

/// The colour of a direct block: packed RGBA8, or the three colour lanes'
/// varying setup `a = base + b1 d1 + b2 d2` (alpha 255).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Color {
    Constant(u32),
    Varyings {
        base: [f32; 3],
        d1: [f32; 3],
        d2: [f32; 3],
    },
}

/// One block of a direct-colour triangle: what `Band::block` computes per
/// row, 8 lanes at a time.
pub(crate) struct DirectBlock<'a> {
    /// Colour buffer of the band, from the block's first pixel: row `y` of
    /// the block starts at `y * width`; every row has 8 pixels.
    pub color: &'a mut [[u8; 4]],
    /// Depth buffer, laid out as `color`.
    pub depth: &'a mut [f32],
    pub width: usize,
    /// Rows in the block (1..=8).
    pub rows: u32,
    /// Per edge: `E - 1` at the block's first pixel, and its steps per
    /// column and per row (all i32, wrapping as in the portable code).
    pub start: [i32; 3],
    pub step_x: [i32; 3],
    pub step_y: [i32; 3],
    /// Lanes `0..=last_col` are inside the block's rectangle.
    pub last_col: u32,
    /// Depth plane and interpolation planes (`c`, `dx`, `dy`) relative to
    /// the triangle's bounding-box corner, and the block's first pixel's
    /// offset from that corner.
    pub z: [f32; 3],
    pub f: [[f32; 3]; 3],
    pub fx0: f32,
    pub fy0: f32,
    pub func: DepthFunc,
    pub depth_write: bool,
    pub colour: Color,
}

/// Rasterizes `b` and returns the number of fragments written, or `None`
/// (before writing anything) when `b.color` or `b.depth` holds fewer than
/// `(b.rows - 1) * b.width + 8` entries or `rows` is not in `1..=8`.
///
/// Callers outside AVX2 code must ensure that the CPU supports AVX2.
#[target_feature(enable = "avx2")]
pub(crate) fn block(b: DirectBlock<'_>) -> Option<u32> {
    let rows = b.rows as usize;
    let need = (rows.max(1) - 1) * b.width + 8;
    if b.color.len() < need || b.depth.len() < need || rows == 0 || rows > 8 {
        return None;
    }
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let lanef = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
    // Lanes past the rectangle: all-ones (the sign bit hides them).
    let col = _mm256_cmpgt_epi32(lane, _mm256_set1_epi32(b.last_col as i32));
    let mut w: [__m256i; 3] = std::array::from_fn(|k| {
        _mm256_add_epi32(
            _mm256_set1_epi32(b.start[k]),
            _mm256_mullo_epi32(_mm256_set1_epi32(b.step_x[k]), lane),
        )
    });
    let sy: [__m256i; 3] = std::array::from_fn(|k| _mm256_set1_epi32(b.step_y[k]));
    // fx per lane: (r[0] - ox + i) as f32, exact (small integers).
    let fx = _mm256_add_ps(_mm256_set1_ps(b.fx0), lanef);
    let zero = _mm256_setzero_ps();
    let one = _mm256_set1_ps(1.0);
    let zdx = _mm256_mul_ps(_mm256_set1_ps(b.z[1]), fx);
    let fdx: [__m256; 3] = std::array::from_fn(|k| _mm256_mul_ps(_mm256_set1_ps(b.f[k][1]), fx));
    let minus_one = _mm256_set1_epi32(-1);
    let mut written = 0u32;
    for y in 0..rows {
        let v = _mm256_or_si256(_mm256_or_si256(w[0], w[1]), _mm256_or_si256(w[2], col));
        for k in 0..3 {
            w[k] = _mm256_add_epi32(w[k], sy[k]);
        }
        // Covered: v >= 0.
        let cover = _mm256_cmpgt_epi32(v, minus_one);
        if _mm256_testz_si256(cover, cover) != 0 {
            continue;
        }
        let fy = b.fy0 + y as f32;
        let zr = b.z[0] + b.z[2] * fy;
        // clamp_depth: (v < 0 ? 0 : v), then (v > 1 ? 1 : v): maxps/minps
        // return their second operand unless the first is strictly
        // greater/less, which keeps NaN and -0 as the selects do.
        let z = _mm256_add_ps(_mm256_set1_ps(zr), zdx);
        let z = _mm256_min_ps(one, _mm256_max_ps(zero, z));
        let at = y * b.width;
        let dp = b.depth[at..at + 8].as_mut_ptr();
        // SAFETY: `dp` points at 8 f32 of `b.depth` (bounds checked above).
        let d = unsafe { _mm256_loadu_ps(dp) };
        let pass = depth_test(b.func, z, d);
        let m = _mm256_and_si256(cover, _mm256_castps_si256(pass));
        let bits = _mm256_movemask_ps(_mm256_castsi256_ps(m));
        if bits == 0 {
            continue;
        }
        written += bits.count_ones();
        let packed = match b.colour {
            Color::Constant(c) => _mm256_set1_epi32(c as i32),
            Color::Varyings { base, d1, d2 } => {
                let fr: [f32; 3] = std::array::from_fn(|k| b.f[k][0] + b.f[k][2] * fy);
                let f0 = _mm256_add_ps(_mm256_set1_ps(fr[0]), fdx[0]);
                let f1 = _mm256_add_ps(_mm256_set1_ps(fr[1]), fdx[1]);
                let f2 = _mm256_add_ps(_mm256_set1_ps(fr[2]), fdx[2]);
                let inv = _mm256_div_ps(one, _mm256_add_ps(_mm256_add_ps(f0, f1), f2));
                // Finite: |inv| < inf (false for NaN).
                let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), inv);
                let finite = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY));
                let third = _mm256_set1_ps(1.0 / 3.0);
                let b1 = _mm256_blendv_ps(third, _mm256_mul_ps(f1, inv), finite);
                let b2 = _mm256_blendv_ps(third, _mm256_mul_ps(f2, inv), finite);
                let ch = |j: usize| {
                    let a = _mm256_add_ps(
                        _mm256_set1_ps(base[j]),
                        _mm256_mul_ps(b1, _mm256_set1_ps(d1[j])),
                    );
                    quantize(_mm256_add_ps(a, _mm256_mul_ps(b2, _mm256_set1_ps(d2[j]))))
                };
                let (r, g, bl) = (ch(0), ch(1), ch(2));
                _mm256_or_si256(
                    _mm256_or_si256(r, _mm256_slli_epi32::<8>(g)),
                    _mm256_or_si256(
                        _mm256_slli_epi32::<16>(bl),
                        _mm256_set1_epi32(0xFF00_0000_u32 as i32),
                    ),
                )
            }
        };
        let cp = b.color[at..at + 8].as_mut_ptr().cast::<i32>();
        // SAFETY: `cp` points at 8 pixels (8 x 4 bytes) of `b.color`
        // (bounds checked above); only the lanes of `m` are written.
        unsafe { _mm256_maskstore_epi32(cp, m, packed) };
        if b.depth_write {
            // SAFETY: as the load above.
            unsafe { _mm256_maskstore_ps(dp, m, z) };
        }
    }
    Some(written)
}

/// The depth test of 8 lanes as a lane mask: `incoming OP stored`, false
/// for NaN except `!=` (as [`DepthFunc::test`]).
#[inline]
#[target_feature(enable = "avx2")]
fn depth_test(func: DepthFunc, z: __m256, d: __m256) -> __m256 {
    match func {
        DepthFunc::Never => _mm256_setzero_ps(),
        DepthFunc::Less => _mm256_cmp_ps::<_CMP_LT_OQ>(z, d),
        DepthFunc::Equal => _mm256_cmp_ps::<_CMP_EQ_OQ>(z, d),
        DepthFunc::LessEqual => _mm256_cmp_ps::<_CMP_LE_OQ>(z, d),
        DepthFunc::Greater => _mm256_cmp_ps::<_CMP_GT_OQ>(z, d),
        DepthFunc::NotEqual => _mm256_cmp_ps::<_CMP_NEQ_UQ>(z, d),
        DepthFunc::GreaterEqual => _mm256_cmp_ps::<_CMP_GE_OQ>(z, d),
        DepthFunc::Always => _mm256_castsi256_ps(_mm256_set1_epi32(-1)),
    }
}

/// `floor(255 clamp(v) + 0.5)` as the portable `quantize_lane`: clamp by
/// max/min (NaN gives 0), `y = 255 v + 0.5`, then the truncating
/// conversion, which is `floor` for `y` in `[0.5, 255.5]`.
#[inline]
#[target_feature(enable = "avx2")]
fn quantize(v: __m256) -> __m256i {
    let v = _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
    let y = _mm256_add_ps(_mm256_mul_ps(v, _mm256_set1_ps(255.0)), _mm256_set1_ps(0.5));
    _mm256_cvttps_epi32(y)
}
