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
                let fv: [__m256; 3] =
                    std::array::from_fn(|k| _mm256_add_ps(_mm256_set1_ps(fr[k]), fdx[k]));
                varyings_rgba(fv, base, d1, d2)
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

/// A whole direct-colour triangle inside one tile, walked row by row: per
/// row, 8-lane chunks from the rectangle's left edge until the first
/// covered chunk, then chunks starting at the first covered pixel until
/// the span ends (a triangle covers one span per row). Fewer lanes are
/// evaluated than with aligned 8x8 blocks, and the values are the same:
/// each pixel's edge functions are exact integers and its depth and
/// weights are the same plane evaluations at the same offsets.
pub(crate) struct DirectTri<'a> {
    /// The band's colour and depth buffers (`width` pixels a row).
    pub color: &'a mut [[u8; 4]],
    pub depth: &'a mut [f32],
    pub width: usize,
    /// The band's first row.
    pub band_y0: u32,
    /// Inclusive pixel rectangle `[x0, y0, x1, y1]` (inside the band).
    pub rect: [u32; 4],
    /// Per edge `a x + b y + c`: `a`, `b` and `E - 1` at `(x0, y0)`; every
    /// `E - 1` over the rectangle fits an i32 (the caller checks).
    pub a: [i32; 3],
    pub b: [i32; 3],
    pub start: [i32; 3],
    /// The triangle's bounding-box corner (plane offsets are from it).
    pub origin: [u32; 2],
    pub z: [f32; 3],
    pub f: [[f32; 3]; 3],
    pub func: DepthFunc,
    pub depth_write: bool,
    pub colour: Color,
}

/// Rasterizes `t` and returns the number of fragments written, or `None`
/// (before writing anything) when the buffers are shorter than the
/// rectangle's rows or a row is narrower than 8 pixels.
///
/// Callers outside AVX2 code must ensure that the CPU supports AVX2.
#[target_feature(enable = "avx2")]
pub(crate) fn triangle(t: DirectTri<'_>) -> Option<u32> {
    let [x0, y0, x1, y1] = t.rect;
    let w = t.width;
    let last_row = (y1.checked_sub(t.band_y0)?) as usize;
    if w < 8
        || x1 as usize >= w
        || x0 > x1
        || y0 > y1
        || y0 < t.band_y0
        || t.color.len() < (last_row + 1) * w
        || t.depth.len() < (last_row + 1) * w
    {
        return None;
    }
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let lanef = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
    let zero = _mm256_setzero_ps();
    let one = _mm256_set1_ps(1.0);
    let minus_one = _mm256_set1_epi32(-1);
    let av: [__m256i; 3] = std::array::from_fn(|k| _mm256_set1_epi32(t.a[k]));
    let step8: [__m256i; 3] = std::array::from_fn(|k| _mm256_set1_epi32(t.a[k].wrapping_mul(8)));
    let lane_a: [__m256i; 3] = std::array::from_fn(|k| _mm256_mullo_epi32(av[k], lane));
    let [ox, oy] = t.origin;
    let mut written = 0u32;
    for y in y0..=y1 {
        let dy = (y - y0) as i32;
        let row_start: [i32; 3] =
            std::array::from_fn(|k| t.start[k].wrapping_add(t.b[k].wrapping_mul(dy)));
        // Edge values of the 8 lanes starting at column x.
        let edges_at = |x: u32| -> [__m256i; 3] {
            let dx = (x as i32).wrapping_sub(x0 as i32);
            std::array::from_fn(|k| {
                let base = row_start[k].wrapping_add(t.a[k].wrapping_mul(dx));
                _mm256_add_epi32(_mm256_set1_epi32(base), lane_a[k])
            })
        };
        // Lanes whose column lies in [lo, x1], for a chunk starting at x.
        let range = |x: u32, lo: u32| -> __m256i {
            let col = _mm256_add_epi32(_mm256_set1_epi32(x as i32), lane);
            let ge = _mm256_cmpgt_epi32(col, _mm256_set1_epi32(lo as i32 - 1));
            let le = _mm256_cmpgt_epi32(_mm256_set1_epi32(x1 as i32 + 1), col);
            _mm256_and_si256(ge, le)
        };
        let covered = |e: &[__m256i; 3]| -> __m256i {
            let v = _mm256_or_si256(_mm256_or_si256(e[0], e[1]), e[2]);
            _mm256_cmpgt_epi32(v, minus_one)
        };
        // The first covered pixel of the row.
        let mut x = x0;
        let mut e = edges_at(x);
        let first = loop {
            let c = _mm256_and_si256(covered(&e), range(x, x0));
            let bits = _mm256_movemask_ps(_mm256_castsi256_ps(c)) as u32;
            if bits != 0 {
                break Some(x + bits.trailing_zeros());
            }
            if x + 8 > x1 {
                break None;
            }
            x += 8;
            for k in 0..3 {
                e[k] = _mm256_add_epi32(e[k], step8[k]);
            }
        };
        let Some(first) = first else {
            continue;
        };
        let fy = (y - oy) as f32;
        let zr = t.z[0] + t.z[2] * fy;
        let fr: [f32; 3] = std::array::from_fn(|k| t.f[k][0] + t.f[k][2] * fy);
        let row = (y - t.band_y0) as usize * w;
        let mut lo = first;
        loop {
            // A chunk may not run past the row: shift it left and keep the
            // lanes from `lo` on.
            let cx = lo.min((w - 8) as u32);
            let e = edges_at(cx);
            let m = _mm256_and_si256(covered(&e), range(cx, lo));
            let bits = _mm256_movemask_ps(_mm256_castsi256_ps(m)) as u32;
            if bits == 0 {
                break;
            }
            // Offsets from the box corner, exact small integers (a chunk
            // shifted left of the corner has negative ones, in lanes
            // outside the range mask).
            let fx = _mm256_add_ps(_mm256_set1_ps((cx as i32 - ox as i32) as f32), lanef);
            let z = _mm256_add_ps(
                _mm256_set1_ps(zr),
                _mm256_mul_ps(_mm256_set1_ps(t.z[1]), fx),
            );
            let z = _mm256_min_ps(one, _mm256_max_ps(zero, z));
            let at = row + cx as usize;
            let dp = t.depth[at..at + 8].as_mut_ptr();
            // SAFETY: `dp` points at 8 f32 of `t.depth` (the slice above).
            let d = unsafe { _mm256_loadu_ps(dp) };
            let pass = _mm256_and_si256(m, _mm256_castps_si256(depth_test(t.func, z, d)));
            let pbits = _mm256_movemask_ps(_mm256_castsi256_ps(pass)) as u32;
            if pbits != 0 {
                written += pbits.count_ones();
                let packed = match t.colour {
                    Color::Constant(c) => _mm256_set1_epi32(c as i32),
                    Color::Varyings { base, d1, d2 } => {
                        let fv: [__m256; 3] = std::array::from_fn(|k| {
                            _mm256_add_ps(
                                _mm256_set1_ps(fr[k]),
                                _mm256_mul_ps(_mm256_set1_ps(t.f[k][1]), fx),
                            )
                        });
                        varyings_rgba(fv, base, d1, d2)
                    }
                };
                let cp = t.color[at..at + 8].as_mut_ptr().cast::<i32>();
                // SAFETY: `cp` points at 8 pixels of `t.color` (the slice
                // above); only the lanes of `pass` are written.
                unsafe { _mm256_maskstore_epi32(cp, pass, packed) };
                if t.depth_write {
                    // SAFETY: as the load above.
                    unsafe { _mm256_maskstore_ps(dp, pass, z) };
                }
            }
            // The span ends inside this chunk, or at the rectangle.
            if bits & 0x80 == 0 || cx + 8 > x1 {
                break;
            }
            lo = cx + 8;
        }
    }
    Some(written)
}

/// Perspective-correct weights from the plane values `f_0, f_1, f_2`
/// (`b_i = f_i / sum f`, `1/3` each where the reciprocal is not finite),
/// the colour lanes `base + b1 d1 + b2 d2`, quantised and packed with alpha
/// 255: the portable `perspective_weights`, `Lanes::eval` and
/// `quantize_lane`, operation for operation.
#[inline]
#[target_feature(enable = "avx2")]
fn varyings_rgba(f: [__m256; 3], base: [f32; 3], d1: [f32; 3], d2: [f32; 3]) -> __m256i {
    let one = _mm256_set1_ps(1.0);
    let inv = _mm256_div_ps(one, _mm256_add_ps(_mm256_add_ps(f[0], f[1]), f[2]));
    // Finite: |inv| < inf (false for NaN).
    let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), inv);
    let finite = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY));
    let third = _mm256_set1_ps(1.0 / 3.0);
    let b1 = _mm256_blendv_ps(third, _mm256_mul_ps(f[1], inv), finite);
    let b2 = _mm256_blendv_ps(third, _mm256_mul_ps(f[2], inv), finite);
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
