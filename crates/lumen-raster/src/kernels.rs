//! Hand-written SIMD kernels for the direct-colour triangles (Gouraud's
//! interpolated colour, flat shading's constant colour; see
//! [`BlockColor`](crate::BlockColor)), written once over the lane width
//! ([`Wide`]) and compiled for AVX2 (8 lanes) and AVX-512 (16 lanes).
//!
//! LLVM vectorises most of the portable lane loops of `raster/`, but not
//! the coverage and depth-test masks (bits gathered one lane at a time), the
//! masked writes or the float-to-int quantisation; here each of those is one
//! or two instructions.
//!
//! - [`triangle_avx2`] / [`triangle_avx512`], the row walker: per row of
//!   the triangle's rectangle it steps chunks from the left edge to the
//!   first covered chunk, then walks chunks that start at the first covered
//!   pixel until the span ends (a triangle covers one span per row, the
//!   intersection of three half-planes). Fewer lanes are evaluated than
//!   with aligned 8x8 blocks.
//! - [`block_avx2`]: one 8x8 block, for triangles whose edge functions over
//!   the whole rectangle do not fit i32 lanes (the traversal's blocks do).
//!
//! Per chunk: the three edge functions (exact i32), the window depth, the
//! depth test, the perspective weights, the colour, quantisation and masked
//! stores, all in registers. Every value is the portable code's, operation
//! for operation (no fused multiply-add): each pixel's edge functions are
//! exact integers and its depth and weights are the same plane evaluations
//! at the same offsets, so the pixels are the same bits (tested against the
//! portable build at both widths).
//!
//! The entry points are `#[target_feature]` functions the rasterizer calls
//! only after `is_x86_feature_detected!` found the feature. The [`Wide`]
//! implementations execute that width's instructions and are private to
//! this module, so they only ever run inside those functions.
#![allow(unsafe_code)]

use std::arch::x86_64::*;

use crate::interp::ColorPlanes;
use crate::state::DepthFunc;

/// The colour of a direct triangle: packed RGBA8, the three colour
/// lanes' varying setup `a = base + b1 d1 + b2 d2`, or llvmpipe's colour
/// planes (alpha 255).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Color {
    Constant(u32),
    Varyings {
        base: [f32; 3],
        d1: [f32; 3],
        d2: [f32; 3],
    },
    /// llvmpipe's colour planes, evaluated at each pixel ([`ColorPlanes::at`]).
    Planes(ColorPlanes),
}

/// One 8x8 block of a direct-colour triangle: what `Band::block` computes
/// per row, 8 lanes at a time.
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
    /// The block's first pixel (absolute pixel indices), where the depth
    /// plane (`depth::llvmpipe_plane`) is evaluated.
    pub px0: f32,
    pub py0: f32,
    pub func: DepthFunc,
    pub depth_write: bool,
    pub colour: Color,
}

/// Rasterizes `b` and returns the number of fragments written, or `None`
/// (before writing anything) when `b.color` or `b.depth` holds fewer than
/// `(b.rows - 1) * b.width + 8` entries or `rows` is not in `1..=8`.
///
/// Callers outside AVX2 code must ensure that the CPU supports AVX2.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn block_avx2(b: DirectBlock<'_>) -> Option<u32> {
    type W = Avx2;
    let rows = b.rows as usize;
    let need = (rows.max(1) - 1) * b.width + 8;
    if b.color.len() < need || b.depth.len() < need || rows == 0 || rows > 8 {
        return None;
    }
    let inside = if b.last_col >= 7 {
        0xFF
    } else {
        (1u32 << (b.last_col + 1)) - 1
    };
    let idx = W::index();
    let mut e = [
        W::add_i(
            W::splat_i(b.start[0]),
            W::mul_i(W::splat_i(b.step_x[0]), idx),
        ),
        W::add_i(
            W::splat_i(b.start[1]),
            W::mul_i(W::splat_i(b.step_x[1]), idx),
        ),
        W::add_i(
            W::splat_i(b.start[2]),
            W::mul_i(W::splat_i(b.step_x[2]), idx),
        ),
    ];
    let sy = [
        W::splat_i(b.step_y[0]),
        W::splat_i(b.step_y[1]),
        W::splat_i(b.step_y[2]),
    ];
    // fx per lane: (r[0] - ox + i) as f32, exact (small integers).
    let fx = W::add(W::splat(b.fx0), W::index_f());
    // llvmpipe's depth: fma(dz/dy, y, fma(dz/dx, x, a0)) at the pixel.
    let px = W::add(W::splat(b.px0), W::index_f());
    let zx = W::fma(W::splat(b.z[1]), px, W::splat(b.z[0]));
    let fdx = [
        W::mul(W::splat(b.f[0][1]), fx),
        W::mul(W::splat(b.f[1][1]), fx),
        W::mul(W::splat(b.f[2][1]), fx),
    ];
    let mut written = 0u32;
    for y in 0..rows {
        let bits = W::covered(&e) & inside;
        for k in 0..3 {
            e[k] = W::add_i(e[k], sy[k]);
        }
        if bits == 0 {
            continue;
        }
        let fy = b.fy0 + y as f32;
        let z = W::clamp_depth(W::fma(W::splat(b.z[2]), W::splat(b.py0 + y as f32), zx));
        let span = y * b.width..y * b.width + 8;
        let pass = bits & W::depth_pass(b.func, z, W::load(&b.depth[span.clone()]));
        if pass == 0 {
            continue;
        }
        written += pass.count_ones();
        let packed = match b.colour {
            Color::Constant(c) => W::splat_i(c as i32),
            Color::Planes(p) => planes_colour::<W>(&p, px, W::splat(b.py0 + y as f32)),
            Color::Varyings { base, d1, d2 } => {
                let f = [
                    W::add(W::splat(b.f[0][0] + b.f[0][2] * fy), fdx[0]),
                    W::add(W::splat(b.f[1][0] + b.f[1][2] * fy), fdx[1]),
                    W::add(W::splat(b.f[2][0] + b.f[2][2] * fy), fdx[2]),
                ];
                varyings::<W>(f, base, d1, d2)
            }
        };
        let depth = b.depth_write.then(|| &mut b.depth[span.clone()]);
        W::store(&mut b.color[span], depth, pass, packed, z);
    }
    Some(written)
}

/// The coverage of the rows of one 8x8 block, for the shaded (not direct)
/// triangles of [`Band::block`](crate::raster): bit `i` of byte `y` is set
/// when lane `i` of row `y` has `w_0 | w_1 | w_2 >= 0` and `i <= last_col`,
/// with `w_k = start[k] + i step_x[k] + y step_y[k]` (wrapping i32), the
/// portable loop's values: three adds, an or and a compare per row instead
/// of 8 lanes one at a time (which LLVM does not vectorise: the bits are
/// gathered lane by lane). Rows `rows..8` are 0.
///
/// Callers outside AVX2 code must ensure that the CPU supports AVX2.
#[target_feature(enable = "avx2")]
pub(crate) fn block_cover_avx2(
    start: [i32; 3],
    step_x: [i32; 3],
    step_y: [i32; 3],
    last_col: u32,
    rows: u32,
) -> u64 {
    type W = Avx2;
    let idx = W::index();
    let mut e: [__m256i; 3] = std::array::from_fn(|k| {
        W::add_i(W::splat_i(start[k]), W::mul_i(W::splat_i(step_x[k]), idx))
    });
    let sy: [__m256i; 3] = std::array::from_fn(|k| W::splat_i(step_y[k]));
    let inside = if last_col >= 7 {
        0xFF
    } else {
        (1u64 << (last_col + 1)) - 1
    };
    let mut cover = 0u64;
    for y in 0..rows.min(8) {
        cover |= (u64::from(W::covered(&e)) & inside) << (8 * y);
        for k in 0..3 {
            e[k] = W::add_i(e[k], sy[k]);
        }
    }
    cover
}

/// The packed colour at the plane values `f` of a chunk: the
/// perspective-correct weights, the colour lanes `base + b1 d1 + b2 d2` (as
/// `Lanes::eval`), quantised, alpha 255.
///
/// No closures here or in [`walk`]: a closure is not inlined by force, and
/// outside a `#[target_feature]` function its intrinsics would be calls.
#[inline(always)]
fn varyings<W: Wide>(f: [W::F; 3], base: [f32; 3], d1: [f32; 3], d2: [f32; 3]) -> W::I {
    let [b1, b2] = W::weights(f);
    W::pack(
        channel::<W>(b1, b2, base[0], d1[0], d2[0]),
        channel::<W>(b1, b2, base[1], d1[1], d2[1]),
        channel::<W>(b1, b2, base[2], d1[2], d2[2]),
    )
}

/// The packed colour of llvmpipe's planes `p` at the lanes' pixels
/// `(px, py)`: [`ColorPlanes::at`], operation for operation, quantised,
/// alpha 255.
#[inline(always)]
fn planes_colour<W: Wide>(p: &ColorPlanes, px: W::F, py: W::F) -> W::I {
    let inv = W::div(W::splat(1.0), plane::<W>(&p.w, px, py));
    W::pack(
        W::quantize(W::mul(plane::<W>(&p.c[0], px, py), inv)),
        W::quantize(W::mul(plane::<W>(&p.c[1], px, py), inv)),
        W::quantize(W::mul(plane::<W>(&p.c[2], px, py), inv)),
    )
}

/// The plane `a` at `(px, py)`: `fma(a_2, py, fma(a_1, px, a_0))`, as
/// `depth::depth_at`.
#[inline(always)]
fn plane<W: Wide>(a: &[f32; 3], px: W::F, py: W::F) -> W::F {
    W::fma(
        W::splat(a[2]),
        py,
        W::fma(W::splat(a[1]), px, W::splat(a[0])),
    )
}

/// One quantised colour channel `base + b1 d1 + b2 d2`.
#[inline(always)]
fn channel<W: Wide>(b1: W::F, b2: W::F, base: f32, d1: f32, d2: f32) -> W::I {
    let a = W::add(W::splat(base), W::mul(b1, W::splat(d1)));
    W::quantize(W::add(a, W::mul(b2, W::splat(d2))))
}

/// The edge values of the lanes of a chunk starting at column `x`:
/// `row_start + a (x - x0) + a i` (wrapping i32, exact where it matters).
#[inline(always)]
fn edges_at<W: Wide>(
    row_start: &[i32; 3],
    a: &[i32; 3],
    lane_a: &[W::I; 3],
    x0: u32,
    x: u32,
) -> [W::I; 3] {
    let dx = (x as i32).wrapping_sub(x0 as i32);
    let base = |k: usize| row_start[k].wrapping_add(a[k].wrapping_mul(dx));
    [
        W::add_i(W::splat_i(base(0)), lane_a[0]),
        W::add_i(W::splat_i(base(1)), lane_a[1]),
        W::add_i(W::splat_i(base(2)), lane_a[2]),
    ]
}

/// A whole direct-colour triangle inside one tile.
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

/// Rasterizes `t` 8 lanes at a time and returns the number of fragments
/// written, or `None` (before writing anything) when the buffers are
/// shorter than the rectangle's rows or a row is narrower than 8 pixels.
///
/// Callers outside AVX2 code must ensure that the CPU supports AVX2.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn triangle_avx2(t: DirectTri<'_>) -> Option<u32> {
    walk::<Avx2>(t)
}

/// [`triangle_avx2`] 16 lanes at a time (rows narrower than 16 pixels give
/// `None`).
///
/// Callers outside AVX-512 code must ensure that the CPU supports
/// AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) fn triangle_avx512(t: DirectTri<'_>) -> Option<u32> {
    walk::<Avx512>(t)
}

/// One SIMD width: `N` f32 lanes (`F`) and i32 lanes (`I`); sets of lanes
/// are bit masks (bit `i` = lane `i`).
trait Wide {
    const N: u32;
    type F: Copy;
    type I: Copy;
    /// Lane `i` holds `i`.
    fn index() -> Self::I;
    /// Lane `i` holds `i as f32`.
    fn index_f() -> Self::F;
    fn splat(v: f32) -> Self::F;
    fn splat_i(v: i32) -> Self::I;
    fn add(a: Self::F, b: Self::F) -> Self::F;
    fn mul(a: Self::F, b: Self::F) -> Self::F;
    /// `a b + c` rounded once (the fused multiply-add).
    fn fma(a: Self::F, b: Self::F, c: Self::F) -> Self::F;
    /// `a / b`, correctly rounded.
    fn div(a: Self::F, b: Self::F) -> Self::F;
    fn add_i(a: Self::I, b: Self::I) -> Self::I;
    fn mul_i(a: Self::I, b: Self::I) -> Self::I;
    /// The lanes where `e_0 | e_1 | e_2 >= 0`: every `E_k >= 1`, covered.
    fn covered(e: &[Self::I; 3]) -> u32;
    /// `clamp_depth`: `(v < 0 ? 0 : v)`, then `(v > 1 ? 1 : v)` (NaN and
    /// `-0` kept, as the portable selects), then quantised to the 24-bit
    /// depth buffer (`depth::quantize_depth`).
    fn clamp_depth(z: Self::F) -> Self::F;
    /// The lanes where `incoming OP stored` (false for NaN except `!=`, as
    /// [`DepthFunc::test`]).
    fn depth_pass(func: DepthFunc, z: Self::F, d: Self::F) -> u32;
    /// Perspective-correct weights `b_1, b_2` from the plane values
    /// `f_0, f_1, f_2`: `b_i = f_i / sum f` with `1 / sum f` once, `1/3`
    /// where that reciprocal is not finite.
    fn weights(f: [Self::F; 3]) -> [Self::F; 2];
    /// `floor(255 clamp(v) + 0.5)`: clamp by max/min (NaN gives 0), then the
    /// truncating conversion, which is `floor` on `[0.5, 255.5]`.
    fn quantize(v: Self::F) -> Self::I;
    /// `r | g << 8 | b << 16 | 255 << 24`.
    fn pack(r: Self::I, g: Self::I, b: Self::I) -> Self::I;
    /// The first `N` values of `d` (which holds at least `N`).
    fn load(d: &[f32]) -> Self::F;
    /// Writes lanes `bits` of `packed` to `color[..N]` and, when `depth`
    /// is given, of `z` to `depth[..N]` (both hold at least `N`).
    fn store(
        color: &mut [[u8; 4]],
        depth: Option<&mut [f32]>,
        bits: u32,
        packed: Self::I,
        z: Self::F,
    );
}

/// The walker (see the module doc), inlined into each width's entry point.
#[inline(always)]
fn walk<W: Wide>(t: DirectTri<'_>) -> Option<u32> {
    let n = W::N;
    let [x0, y0, x1, y1] = t.rect;
    let w = t.width;
    let last_row = (y1.checked_sub(t.band_y0)?) as usize;
    if w < n as usize
        || x1 as usize >= w
        || x0 > x1
        || y0 > y1
        || y0 < t.band_y0
        || t.color.len() < (last_row + 1) * w
        || t.depth.len() < (last_row + 1) * w
    {
        return None;
    }
    let idx = W::index();
    let lane_a = [
        W::mul_i(W::splat_i(t.a[0]), idx),
        W::mul_i(W::splat_i(t.a[1]), idx),
        W::mul_i(W::splat_i(t.a[2]), idx),
    ];
    let step = [
        W::splat_i(t.a[0].wrapping_mul(n as i32)),
        W::splat_i(t.a[1].wrapping_mul(n as i32)),
        W::splat_i(t.a[2].wrapping_mul(n as i32)),
    ];
    let [ox, oy] = t.origin;
    let all = (1u32 << n) - 1;
    // Lanes of a chunk starting at x whose column lies in [lo, x1]
    // (x <= x1; lanes below x when lo < x).
    let range = |x: u32, lo: u32| -> u32 {
        let from = lo.saturating_sub(x).min(n);
        let to = x1 - x;
        let upto = if to + 1 >= n {
            all
        } else {
            (1u32 << (to + 1)) - 1
        };
        upto & !((1u32 << from) - 1) & all
    };
    let mut written = 0u32;
    for y in y0..=y1 {
        let dy = (y - y0) as i32;
        let row_start: [i32; 3] =
            std::array::from_fn(|k| t.start[k].wrapping_add(t.b[k].wrapping_mul(dy)));
        // The first covered pixel of the row.
        let mut x = x0;
        let mut e = edges_at::<W>(&row_start, &t.a, &lane_a, x0, x);
        let first = loop {
            let bits = W::covered(&e) & range(x, x0);
            if bits != 0 {
                break Some(x + bits.trailing_zeros());
            }
            if x + n > x1 {
                break None;
            }
            x += n;
            for k in 0..3 {
                e[k] = W::add_i(e[k], step[k]);
            }
        };
        let Some(first) = first else {
            continue;
        };
        let fy = (y - oy) as f32;
        let py = W::splat(y as f32);
        let fr: [f32; 3] = std::array::from_fn(|k| t.f[k][0] + t.f[k][2] * fy);
        let row = (y - t.band_y0) as usize * w;
        let mut lo = first;
        loop {
            // A chunk may not run past the row: shift it left and keep the
            // lanes from `lo` on.
            let cx = lo.min(w as u32 - n);
            let bits =
                W::covered(&edges_at::<W>(&row_start, &t.a, &lane_a, x0, cx)) & range(cx, lo);
            if bits == 0 {
                break;
            }
            // Offsets from the box corner, exact small integers (a chunk
            // shifted left of the corner has negative ones, in lanes
            // outside the range).
            let fx = W::add(W::splat((cx as i32 - ox as i32) as f32), W::index_f());
            let px = W::add(W::splat(cx as f32), W::index_f());
            let zx = W::fma(W::splat(t.z[1]), px, W::splat(t.z[0]));
            let z = W::clamp_depth(W::fma(W::splat(t.z[2]), py, zx));
            let at = row + cx as usize;
            let span = at..at + n as usize;
            let pass = bits & W::depth_pass(t.func, z, W::load(&t.depth[span.clone()]));
            if pass != 0 {
                written += pass.count_ones();
                let packed = match t.colour {
                    Color::Constant(c) => W::splat_i(c as i32),
                    Color::Planes(p) => planes_colour::<W>(&p, px, py),
                    Color::Varyings { base, d1, d2 } => {
                        let f = [
                            W::add(W::splat(fr[0]), W::mul(W::splat(t.f[0][1]), fx)),
                            W::add(W::splat(fr[1]), W::mul(W::splat(t.f[1][1]), fx)),
                            W::add(W::splat(fr[2]), W::mul(W::splat(t.f[2][1]), fx)),
                        ];
                        varyings::<W>(f, base, d1, d2)
                    }
                };
                let depth = t.depth_write.then(|| &mut t.depth[span.clone()]);
                W::store(&mut t.color[span], depth, pass, packed, z);
            }
            // The span ends inside this chunk, or at the rectangle.
            if bits >> (n - 1) == 0 || cx + n > x1 {
                break;
            }
            lo = cx + n;
        }
    }
    Some(written)
}

/// 8 lanes in 256-bit registers.
struct Avx2;

// SAFETY (every `unsafe` block of this impl): the intrinsics need AVX2,
// and `Avx2` is only used by `walk` inside `triangle_avx2`, which runs
// only where the CPU has AVX2; loads and stores go through slices of at
// least 8 elements (bounds-checked slicing by the caller, asserted here).
impl Wide for Avx2 {
    const N: u32 = 8;
    type F = __m256;
    type I = __m256i;

    #[inline(always)]
    fn index() -> __m256i {
        unsafe { _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7) }
    }
    #[inline(always)]
    fn index_f() -> __m256 {
        unsafe { _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0) }
    }
    #[inline(always)]
    fn splat(v: f32) -> __m256 {
        unsafe { _mm256_set1_ps(v) }
    }
    #[inline(always)]
    fn splat_i(v: i32) -> __m256i {
        unsafe { _mm256_set1_epi32(v) }
    }
    #[inline(always)]
    fn add(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_add_ps(a, b) }
    }
    #[inline(always)]
    fn fma(a: __m256, b: __m256, c: __m256) -> __m256 {
        unsafe { _mm256_fmadd_ps(a, b, c) }
    }
    #[inline(always)]
    fn div(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_div_ps(a, b) }
    }
    #[inline(always)]
    fn mul(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_mul_ps(a, b) }
    }
    #[inline(always)]
    fn add_i(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_add_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(a: __m256i, b: __m256i) -> __m256i {
        unsafe { _mm256_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn covered(e: &[__m256i; 3]) -> u32 {
        unsafe {
            let v = _mm256_or_si256(_mm256_or_si256(e[0], e[1]), e[2]);
            let c = _mm256_cmpgt_epi32(v, _mm256_set1_epi32(-1));
            _mm256_movemask_ps(_mm256_castsi256_ps(c)) as u32
        }
    }
    #[inline(always)]
    fn clamp_depth(z: __m256) -> __m256 {
        // maxps/minps return their second operand unless the first is
        // strictly greater/less: NaN and -0 stay, as the selects do.
        let z =
            unsafe { _mm256_min_ps(_mm256_set1_ps(1.0), _mm256_max_ps(_mm256_setzero_ps(), z)) };
        crate::depth::quantize_depth_avx2(z)
    }
    #[inline(always)]
    fn depth_pass(func: DepthFunc, z: __m256, d: __m256) -> u32 {
        unsafe {
            let m = match func {
                DepthFunc::Never => return 0,
                DepthFunc::Always => return 0xFF,
                DepthFunc::Less => _mm256_cmp_ps::<_CMP_LT_OQ>(z, d),
                DepthFunc::Equal => _mm256_cmp_ps::<_CMP_EQ_OQ>(z, d),
                DepthFunc::LessEqual => _mm256_cmp_ps::<_CMP_LE_OQ>(z, d),
                DepthFunc::Greater => _mm256_cmp_ps::<_CMP_GT_OQ>(z, d),
                DepthFunc::NotEqual => _mm256_cmp_ps::<_CMP_NEQ_UQ>(z, d),
                DepthFunc::GreaterEqual => _mm256_cmp_ps::<_CMP_GE_OQ>(z, d),
            };
            _mm256_movemask_ps(m) as u32
        }
    }
    #[inline(always)]
    fn weights(f: [__m256; 3]) -> [__m256; 2] {
        unsafe {
            let inv = _mm256_div_ps(
                _mm256_set1_ps(1.0),
                _mm256_add_ps(_mm256_add_ps(f[0], f[1]), f[2]),
            );
            // Finite: |inv| < inf (false for NaN).
            let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), inv);
            let finite = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY));
            let third = _mm256_set1_ps(1.0 / 3.0);
            [
                _mm256_blendv_ps(third, _mm256_mul_ps(f[1], inv), finite),
                _mm256_blendv_ps(third, _mm256_mul_ps(f[2], inv), finite),
            ]
        }
    }
    #[inline(always)]
    fn quantize(v: __m256) -> __m256i {
        unsafe {
            let v = _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
            // Rounded to nearest, ties to even (MXCSR's mode, which Rust
            // code never changes), as `lumen_math::quantize`.
            _mm256_cvtps_epi32(_mm256_mul_ps(v, _mm256_set1_ps(255.0)))
        }
    }
    #[inline(always)]
    fn pack(r: __m256i, g: __m256i, b: __m256i) -> __m256i {
        unsafe {
            _mm256_or_si256(
                _mm256_or_si256(r, _mm256_slli_epi32::<8>(g)),
                _mm256_or_si256(
                    _mm256_slli_epi32::<16>(b),
                    _mm256_set1_epi32(0xFF00_0000_u32 as i32),
                ),
            )
        }
    }
    #[inline(always)]
    fn load(d: &[f32]) -> __m256 {
        let d = &d[..8];
        unsafe { _mm256_loadu_ps(d.as_ptr()) }
    }
    #[inline(always)]
    fn store(
        color: &mut [[u8; 4]],
        depth: Option<&mut [f32]>,
        bits: u32,
        packed: __m256i,
        z: __m256,
    ) {
        // Not `vpmaskmovd`: its 256-bit store is microcoded on AMD's Zen
        // (about a fifth of the whole fill time of a full-screen Gouraud
        // frame, measured with perf on a Zen 3). A full chunk is a plain
        // store; a partial one loads the 8 pixels, blends and stores them
        // back, which is the same memory afterwards: the band's buffers
        // belong to this thread alone.
        let color = &mut color[..8];
        unsafe {
            let cp = color.as_mut_ptr().cast::<__m256i>();
            if bits & 0xFF == 0xFF {
                _mm256_storeu_si256(cp, packed);
                if let Some(depth) = depth {
                    let depth = &mut depth[..8];
                    _mm256_storeu_ps(depth.as_mut_ptr(), z);
                }
                return;
            }
            // The lane mask from the bits: lane i all-ones where bit i is set.
            let lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
            let sel = _mm256_and_si256(_mm256_set1_epi32(bits as i32), lane_bit);
            let m = _mm256_cmpeq_epi32(sel, lane_bit);
            let old = _mm256_loadu_si256(cp);
            _mm256_storeu_si256(cp, _mm256_blendv_epi8(old, packed, m));
            if let Some(depth) = depth {
                let depth = &mut depth[..8];
                let dp = depth.as_mut_ptr();
                let old = _mm256_loadu_ps(dp);
                _mm256_storeu_ps(dp, _mm256_blendv_ps(old, z, _mm256_castsi256_ps(m)));
            }
        }
    }
}

/// 16 lanes in 512-bit registers, lane sets in mask registers.
struct Avx512;

// SAFETY (every `unsafe` block of this impl): the intrinsics need
// AVX-512F, and `Avx512` is only used by `walk` inside `triangle_avx512`,
// which runs only where the CPU has AVX-512F; loads and stores go through
// slices of at least 16 elements (bounds-checked here).
impl Wide for Avx512 {
    const N: u32 = 16;
    type F = __m512;
    type I = __m512i;

    #[inline(always)]
    fn index() -> __m512i {
        unsafe { _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15) }
    }
    #[inline(always)]
    fn index_f() -> __m512 {
        unsafe { _mm512_cvtepi32_ps(Self::index()) }
    }
    #[inline(always)]
    fn splat(v: f32) -> __m512 {
        unsafe { _mm512_set1_ps(v) }
    }
    #[inline(always)]
    fn splat_i(v: i32) -> __m512i {
        unsafe { _mm512_set1_epi32(v) }
    }
    #[inline(always)]
    fn add(a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_add_ps(a, b) }
    }
    #[inline(always)]
    fn fma(a: __m512, b: __m512, c: __m512) -> __m512 {
        unsafe { _mm512_fmadd_ps(a, b, c) }
    }
    #[inline(always)]
    fn div(a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_div_ps(a, b) }
    }
    #[inline(always)]
    fn mul(a: __m512, b: __m512) -> __m512 {
        unsafe { _mm512_mul_ps(a, b) }
    }
    #[inline(always)]
    fn add_i(a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_add_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(a: __m512i, b: __m512i) -> __m512i {
        unsafe { _mm512_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn covered(e: &[__m512i; 3]) -> u32 {
        unsafe {
            let v = _mm512_or_si512(_mm512_or_si512(e[0], e[1]), e[2]);
            u32::from(_mm512_cmpgt_epi32_mask(v, _mm512_set1_epi32(-1)))
        }
    }
    #[inline(always)]
    fn clamp_depth(z: __m512) -> __m512 {
        // As for AVX2: the operand order keeps NaN and -0.
        let z =
            unsafe { _mm512_min_ps(_mm512_set1_ps(1.0), _mm512_max_ps(_mm512_setzero_ps(), z)) };
        crate::depth::quantize_depth_avx512(z)
    }
    #[inline(always)]
    fn depth_pass(func: DepthFunc, z: __m512, d: __m512) -> u32 {
        unsafe {
            u32::from(match func {
                DepthFunc::Never => 0,
                DepthFunc::Always => 0xFFFF,
                DepthFunc::Less => _mm512_cmp_ps_mask::<_CMP_LT_OQ>(z, d),
                DepthFunc::Equal => _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(z, d),
                DepthFunc::LessEqual => _mm512_cmp_ps_mask::<_CMP_LE_OQ>(z, d),
                DepthFunc::Greater => _mm512_cmp_ps_mask::<_CMP_GT_OQ>(z, d),
                DepthFunc::NotEqual => _mm512_cmp_ps_mask::<_CMP_NEQ_UQ>(z, d),
                DepthFunc::GreaterEqual => _mm512_cmp_ps_mask::<_CMP_GE_OQ>(z, d),
            })
        }
    }
    #[inline(always)]
    fn weights(f: [__m512; 3]) -> [__m512; 2] {
        unsafe {
            let inv = _mm512_div_ps(
                _mm512_set1_ps(1.0),
                _mm512_add_ps(_mm512_add_ps(f[0], f[1]), f[2]),
            );
            // |inv| by clearing the sign bit (AVX-512F has no float andnot).
            let abs = _mm512_castsi512_ps(_mm512_and_si512(
                _mm512_castps_si512(inv),
                _mm512_set1_epi32(0x7FFF_FFFF),
            ));
            let finite = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs, _mm512_set1_ps(f32::INFINITY));
            let third = _mm512_set1_ps(1.0 / 3.0);
            [
                _mm512_mask_blend_ps(finite, third, _mm512_mul_ps(f[1], inv)),
                _mm512_mask_blend_ps(finite, third, _mm512_mul_ps(f[2], inv)),
            ]
        }
    }
    #[inline(always)]
    fn quantize(v: __m512) -> __m512i {
        unsafe {
            let v = _mm512_min_ps(_mm512_max_ps(v, _mm512_setzero_ps()), _mm512_set1_ps(1.0));
            // Rounded to nearest, ties to even, as `lumen_math::quantize`.
            _mm512_cvt_roundps_epi32::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(
                _mm512_mul_ps(v, _mm512_set1_ps(255.0)),
            )
        }
    }
    #[inline(always)]
    fn pack(r: __m512i, g: __m512i, b: __m512i) -> __m512i {
        unsafe {
            _mm512_or_si512(
                _mm512_or_si512(r, _mm512_slli_epi32::<8>(g)),
                _mm512_or_si512(
                    _mm512_slli_epi32::<16>(b),
                    _mm512_set1_epi32(0xFF00_0000_u32 as i32),
                ),
            )
        }
    }
    #[inline(always)]
    fn load(d: &[f32]) -> __m512 {
        let d = &d[..16];
        unsafe { _mm512_loadu_ps(d.as_ptr()) }
    }
    #[inline(always)]
    fn store(
        color: &mut [[u8; 4]],
        depth: Option<&mut [f32]>,
        bits: u32,
        packed: __m512i,
        z: __m512,
    ) {
        let color = &mut color[..16];
        let k = bits as u16;
        unsafe {
            _mm512_mask_storeu_epi32(color.as_mut_ptr().cast::<i32>(), k, packed);
            if let Some(depth) = depth {
                let depth = &mut depth[..16];
                _mm512_mask_storeu_ps(depth.as_mut_ptr(), k, z);
            }
        }
    }
}
