//! Triangle setup: validation, trivial reject, facing and culling, homogeneous
//! clipping, projection, 1/256-pixel snapping, bounding boxes, integer edge
//! functions and the interpolation planes.

use crate::clip::{MESA_MAX_POLY, MesaVert, clip_mask, clip_plane, window_unfused};
use crate::depth::{llvmpipe_plane, window_position};
use crate::fragment::Vertex;
use crate::state::CullMode;
use glam::Vec4;

/// Sub-pixel bits of the snapped vertex positions: positions are multiples of
/// `1 / 2^SUBPIXEL_BITS = 1/256` pixel.
pub const SUBPIXEL_BITS: u32 = 8;

/// One pixel in fixed-point units.
const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Half a pixel in fixed-point units (pixel centres are at +0.5).
const HALF: i64 = ONE / 2;

/// The bound of window coordinates: after clipping they lie in
/// `[-GUARD_BAND, GUARD_BAND]` pixels. (Triangles are clipped at the sides
/// of the view volume, as llvmpipe clips them, see the `clip` module; the
/// bound matters only for targets of more than `2^20` pixels a side, which
/// [`Target`](crate::Target) refuses.)
///
/// With 8 sub-pixel bits a coordinate is at most `2^28` fixed-point units, an
/// edge vector component at most `2^29`, and a product of two at most `2^58`,
/// so every edge function and area fits in an `i64` with room to spare.
pub const GUARD_BAND: f32 = (1u32 << 20) as f32;

/// Largest fixed-point coordinate magnitude (`GUARD_BAND * 256`).
const FIXED_LIMIT: i32 = 1 << 28;

/// Clipping keeps `w >= W_EPSILON`, so no division by a `w <= 0` happens.
const W_EPSILON: f64 = 1e-30;

/// The viewport: maps clip space to PNG window coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Viewport {
    pub width: u32,
    pub height: u32,
    half_w: f32,
    half_h: f32,
    /// Guard band in NDC: `|x / w| <= gx` keeps `x_w` in the guard band.
    gx: f32,
    gy: f32,
    /// Bound `D` on the snapping error of a near vertex, and the margin `M`
    /// of the facing fast path (see [`facing_from_area`]); `D = 0` disables
    /// the fast path.
    snap_err: i64,
    det_margin: i64,
}

impl Viewport {
    pub fn new(width: u32, height: u32) -> Self {
        let g = 2.0 * GUARD_BAND as f64;
        let (hw, hh) = (width as f64 * 0.5, height as f64 * 0.5);
        // See `facing_from_area` for both bounds (slightly enlarged
        // constants cover the f64 rounding of these expressions).
        let s = hw.max(hh);
        let (snap_err, det_margin) = if s <= 65536.0 {
            let d = 0.5 + 256.0 * 13.02 * s * 2f64.powi(-24);
            let m = 65536.0 * hw * hh * 384.02 * 2f64.powi(-53);
            (d.ceil() as i64, (m.ceil() as i64).max(1))
        } else {
            (0, 0)
        };
        Self {
            width,
            height,
            half_w: width as f32 * 0.5,
            half_h: height as f32 * 0.5,
            // No guard band, as llvmpipe: a triangle crossing a side of
            // the view volume is clipped (see the `clip` module). `g`
            // still bounds what the fixed-point arithmetic can take.
            gx: (g / width as f64 - 1.0).min(1.0) as f32,
            gy: (g / height as f64 - 1.0).min(1.0) as f32,
            snap_err,
            det_margin,
        }
    }

    /// The unsnapped PNG window position (y down) of a clip-space point,
    /// in f64: `((x/w + 1) W/2, (1 - y/w) H/2)`.
    pub fn window_png(&self, c: [f32; 4]) -> [f64; 2] {
        let (x, y, w) = (c[0] as f64, c[1] as f64, c[3] as f64);
        [
            (x / w + 1.0) * self.half_w as f64,
            (1.0 - y / w) * self.half_h as f64,
        ]
    }

    /// The snapped fixed-point PNG position of a clip-space point with
    /// `w > 0`: `round(256 x_w)` and `round(256 (H - y_w))`, rounding to
    /// nearest with ties to even, clamped to the guard band.
    ///
    /// The window coordinates are evaluated in f32 exactly as llvmpipe's
    /// draw module does for a top-down framebuffer: `a = x * (1/w)`, then
    /// `x_w = fma(a, W/2, W/2)` and `H - y_w = fma(y * (1/w), -H/2, H/2)`,
    /// one rounding each (`lp_build_fmuladd`, fused on an FMA CPU; rounding
    /// the product first moved a vertex to another 1/256 pixel in glref's
    /// fill8 scene). (Computing `y_w` first and subtracting it from `H`
    /// rounds differently too.)
    #[inline]
    fn snap(&self, c: [f32; 4]) -> [i32; 2] {
        self.snap_with::<false>(c)
    }

    /// [`Viewport::snap`]; with `FMA` the fused multiply-add and the rounding
    /// are the hardware instructions (`f32::mul_add`, `round_ties_even`; for
    /// code compiled with the `fma` target feature), which give the same
    /// bits as [`fused_viewport`] and [`round_even`].
    #[inline(always)]
    fn snap_with<const FMA: bool>(&self, c: [f32; 4]) -> [i32; 2] {
        let iw = 1.0 / c[3];
        let (x, y) = if FMA {
            (
                (c[0] * iw).mul_add(self.half_w, self.half_w),
                (c[1] * iw).mul_add(-self.half_h, self.half_h),
            )
        } else {
            (
                fused_viewport(c[0] * iw, self.half_w),
                fused_viewport(c[1] * iw, -self.half_h),
            )
        };
        let round = |v: f32| {
            if FMA {
                v.round_ties_even()
            } else {
                round_even(v)
            }
        };
        let fx = (round(x * ONE as f32) as i32).clamp(-FIXED_LIMIT, FIXED_LIMIT);
        let fy = (round(y * ONE as f32) as i32).clamp(-FIXED_LIMIT, FIXED_LIMIT);
        [fx, fy]
    }
}

/// `fma(a, s, |s|)`, `a s + |s|` rounded once to f32, without a libm call
/// (`f32::mul_add` is a call to `fmaf` on x86-64's baseline).
///
/// `a s` is exact in f64 (24 + 15 significant bits, `|s| = W/2 <= 8192`
/// being a multiple of 1/2); the sum `a s + |s|` is rounded to odd in f64
/// (rounded to nearest, its error recovered exactly with Knuth's TwoSum,
/// and an inexact result replaced by its odd neighbour on the side of the
/// exact value), and rounding that to f32 gives the correctly rounded sum,
/// because 53 >= 24 + 2 (Boldo and Melquiond, "Emulation of FMA and
/// correctly rounded sums: proved algorithms using rounding to odd").
/// Non-finite input gives a non-finite result.
#[inline]
fn fused_viewport(a: f32, s: f32) -> f32 {
    let p = f64::from(a) * f64::from(s);
    let h = f64::from(s.abs());
    let sum = p + h;
    if !sum.is_finite() {
        return sum as f32;
    }
    let bp = sum - h;
    let err = (p - bp) + (h - (sum - bp));
    let bits = sum.to_bits();
    let odd = if err != 0.0 && bits & 1 == 0 {
        // Step one f64 towards the exact value (magnitude up when the
        // error has the sum's sign).
        f64::from_bits(if (err > 0.0) == (sum > 0.0) {
            bits + 1
        } else {
            bits - 1
        })
    } else {
        sum
    };
    odd as f32
}

/// `v.round_ties_even()` without a libm call (x86-64's baseline has no
/// rounding instruction): below `2^23` in magnitude, adding and subtracting
/// `2^23` rounds to an integer with ties to even; above, every f32 is an
/// integer already. NaN stays NaN (and the cast then gives 0).
#[inline]
fn round_even(v: f32) -> f32 {
    const BIG: f32 = 8_388_608.0; // 2^23
    if v.abs() < BIG {
        let m = BIG.copysign(v);
        (v + m) - m
    } else {
        v
    }
}

/// One triangle (or one piece of a clipped triangle) ready for traversal: the
/// compact record stored in the tile bins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Setup {
    /// Snapped PNG fixed-point vertices, ordered so that the signed area
    /// `(v1 - v0) x (v2 - v0)` is positive (interior on the positive side of
    /// every edge function).
    pub v: [[i32; 2]; 3],
    /// Inclusive pixel bounding box `[x0, y0, x1, y1]` of the pixel centres
    /// that can be covered, clamped to the target.
    pub bbox: [u16; 4],
    /// Interpolation planes `f_i = c + dx * (x - x0) + dy * (y - y0)` (pixel
    /// offsets from the bounding box origin) for the three vertices of the
    /// submitted triangle: `f_i = b_i / w` (perspective-correct barycentric
    /// over the pixel's clip w), so `sum f_i = 1/w`.
    pub f: [[f32; 3]; 3],
    /// Window depth plane `[a0, dz/dx, dz/dy]` as llvmpipe sets it up
    /// ([`llvmpipe_plane`]), evaluated at pixel `(x, y)` (absolute pixel
    /// indices) by [`depth_at`](crate::depth::depth_at):
    /// `z_w = fma(dz/dy, y, fma(dz/dx, x, a0))`.
    pub z: [f32; 3],
    /// Indices of the submitted triangle's vertices (in index order).
    pub vidx: [u32; 3],
    /// The triangle's index in the draw call.
    pub prim: u32,
    /// Front-facing (counter-clockwise in GL window coordinates).
    pub front: bool,
    /// For a small triangle (bounding box of at most [`SMALL_AREA`] pixels,
    /// at most 8 a side) the pixels it covers: bit `8 dy + dx` is pixel
    /// `(x0 + dx, y0 + dy)`; never 0 (such triangles are not emitted). 0 for
    /// the others, which are traversed in blocks.
    pub mask: u64,
}

/// Bounding boxes of at most this many pixels (and at most 8 a side) get
/// their coverage computed at setup ([`Setup::mask`]).
pub(crate) const SMALL_AREA: i64 = 16;

/// An integer edge function over pixel indices: pixel `(x, y)` (PNG row) is on
/// the inner side of the edge, with the fill rule applied, iff
/// `a x + b y + c > 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Edge {
    pub a: i64,
    pub b: i64,
    pub c: i64,
}

impl Edge {
    /// The edge function of the directed edge `p -> q` of a positively
    /// oriented (PNG, y down) snapped triangle.
    ///
    /// `E(P) = dx (P_y - p_y) - dy (P_x - p_x)` with `(dx, dy) = q - p`, at the
    /// centre `P = 256 (x, y) + 128` of pixel `(x, y)`, is
    /// `256 (a x + b y) + K` with `a = -dy`, `b = dx`,
    /// `K = dx (128 - p_y) - dy (128 - p_x)`. The fill rule: a centre exactly
    /// on the edge (`E = 0`) is covered when the edge is a **left** edge
    /// (`a > 0`: the interior lies to its right) or a **bottom** edge in GL
    /// terms (`a = 0, b < 0`: horizontal, interior above it in the image);
    /// this is `E + 1 > 0` for owned edges and `E > 0` for the others. Since
    /// `256 S + C > 0  <=>  S > floor(-C / 256)` for integers, the test
    /// becomes `a x + b y + c > 0` with `c = -floor(-(K + owned) / 256)`.
    #[inline]
    pub fn new(p: [i32; 2], q: [i32; 2]) -> Self {
        let dx = q[0] as i64 - p[0] as i64;
        let dy = q[1] as i64 - p[1] as i64;
        let a = -dy;
        let b = dx;
        let k = dx * (HALF - p[1] as i64) - dy * (HALF - p[0] as i64);
        let owned = a > 0 || (a == 0 && b < 0);
        let c = -((-(k + owned as i64)) >> SUBPIXEL_BITS);
        Self { a, b, c }
    }

    /// `a x + b y + c`.
    #[inline]
    pub fn eval(&self, x: i64, y: i64) -> i64 {
        self.a * x + self.b * y + self.c
    }

    /// The three edges of a setup record.
    #[inline]
    pub fn triangle(v: &[[i32; 2]; 3]) -> [Edge; 3] {
        [
            Edge::new(v[0], v[1]),
            Edge::new(v[1], v[2]),
            Edge::new(v[2], v[0]),
        ]
    }
}

/// What setup decided for one submitted triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Outcome {
    Invalid,
    Outside,
    Culled,
    Empty,
    Drawn,
}

/// The per-vertex data of one emitted piece, for the scanline reference:
/// clip positions of the piece's vertices (in the order of `Setup::v`) and
/// their clip-space (perspective-correct) barycentrics in the submitted
/// triangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    pub clip: [[f32; 4]; 3],
    pub bary: [[f64; 3]; 3],
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Outcode bits: outside one of the six view-volume planes (bits 0-2:
/// `x, y, z < -w`; bits 4-6: `x, y, z > w`, as `Vec4` comparisons give
/// them)...
const OUT_VIEW: u32 = 0b111_0111;
/// ...and the conditions that need the clipper: z outside `[-w, w]`,
/// `w <= 0`, or x/y beyond the guard band.
const NEAR: u32 = 1 << 2;
const FAR: u32 = 1 << 6;
const W_LOW: u32 = 1 << 8;
const GUARD_X_LO: u32 = 1 << 9;
const GUARD_Y_LO: u32 = 1 << 10;
const GUARD_X_HI: u32 = 1 << 12;
const GUARD_Y_HI: u32 = 1 << 13;
const NEEDS_CLIP: u32 = NEAR | FAR | W_LOW | GUARD_X_LO | GUARD_X_HI | GUARD_Y_LO | GUARD_Y_HI;
/// A non-finite clip coordinate.
const NON_FINITE: u32 = 1 << 15;

/// A finite vertex that is not near the screen: `|x| > 4 w`, `|y| > 4 w` or
/// `w > 2^64` (needs no clipping, but is left to the exact facing test; see
/// [`facing_from_area`]).
const NOT_NEAR: u32 = 1 << 14;

/// What setup needs of one vertex, computed once per vertex per draw (a
/// post-transform cache): its outcode and, when it needs no clipping, its
/// snapped fixed-point PNG position.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct PreVertex {
    code: u32,
    fixed: [i32; 2],
}

impl PreVertex {
    #[inline]
    pub fn new(vp: &Viewport, c: Vec4) -> Self {
        Self::with::<false>(vp, c)
    }

    /// [`PreVertex::new`]; `FMA` as in [`Viewport::snap_with`].
    #[inline(always)]
    fn with<const FMA: bool>(vp: &Viewport, c: Vec4) -> Self {
        if !c.is_finite() {
            return Self {
                code: NON_FINITE,
                fixed: [0; 2],
            };
        }
        let code = outcode(vp, c);
        let fixed = if code & NEEDS_CLIP == 0 {
            vp.snap_with::<FMA>(c.to_array())
        } else {
            [0; 2]
        };
        Self { code, fixed }
    }
}

/// `pre[i] = PreVertex::new(vp, clip[i])` for every vertex of `vs` (`pre`
/// and `vs` of the same length; extra entries of either are left alone),
/// with the AVX2 + FMA build when `simd` is set and the CPU has FMA (the
/// same bits).
pub(crate) fn prepare_vertices<const N: usize>(
    vp: &Viewport,
    pre: &mut [PreVertex],
    vs: &[Vertex<N>],
    simd: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if simd && fma_detected() {
        #[allow(unsafe_code)]
        // SAFETY: `simd` is only set when AVX2 was detected and
        // `fma_detected` checked FMA, so the CPU has every instruction of
        // the build.
        unsafe {
            prepare_vertices_fma(vp, pre, vs)
        };
        return;
    }
    let _ = simd;
    for (p, v) in pre.iter_mut().zip(vs) {
        *p = PreVertex::with::<false>(vp, v.clip);
    }
}

/// [`prepare_vertices`] compiled with AVX2 and FMA, prefetching the vertex
/// stream `AHEAD` vertices ahead (the pass is otherwise bound by the
/// vertices' arrival from memory; a prefetch never faults).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn prepare_vertices_fma<const N: usize>(vp: &Viewport, pre: &mut [PreVertex], vs: &[Vertex<N>]) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    const AHEAD: usize = 1024;
    for (i, (p, v)) in pre.iter_mut().zip(vs).enumerate() {
        // SAFETY: a prefetch never faults, whatever the address. The block
        // is for the MSRV: `_mm_prefetch` is an `unsafe fn` up to Rust 1.91
        // at least (safe in 1.95), so 1.89 needs it and 1.95 calls it unused.
        #[allow(unsafe_code, unused_unsafe)]
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(vs.as_ptr().wrapping_add(i + AHEAD) as *const i8)
        };
        *p = PreVertex::with::<true>(vp, v.clip);
    }
}

/// Whether the CPU has FMA (the AVX2 build of setup also needs it).
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) fn fma_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The outcode of a finite clip position: the view-volume tests
/// `x, y, z < -w` and `> w`, `w <= 1e-30`, the guard-band tests
/// `x < -g_x w`, `x > g_x w` (and for y), each as four lanes at once, and
/// [`NOT_NEAR`].
#[inline(always)]
fn outcode(vp: &Viewport, c: Vec4) -> u32 {
    let w = Vec4::splat(c.w);
    let view = c.cmplt(-w).bitmask() & 0b111 | (c.cmpgt(w).bitmask() & 0b111) << 4;
    let g = Vec4::new(vp.gx, vp.gy, 0.0, 0.0) * w;
    let guard = (c.cmplt(-g).bitmask() & 0b11) << 9 | (c.cmpgt(g).bitmask() & 0b11) << 12;
    let w_low = ((c.w as f64 <= W_EPSILON) as u32) << 8;
    let far = c.abs().cmpgt(w * 4.0).bitmask() & 0b11 != 0 || c.w > NEAR_W_MAX;
    view | guard | w_low | (far as u32) << 14
}

/// Largest `w` of a near vertex (its `1 / w` is a normal f32).
const NEAR_W_MAX: f32 = 18_446_744_073_709_551_616.0; // 2^64

/// What a piece with a nonzero snapped area covers.
enum Cover {
    /// No pixel centre in its bounding box (or the box is off the target).
    Empty,
    /// A small piece covering no pixel centre (drawn, nothing emitted).
    Nothing,
    /// The record without its planes: vertices in positive order, the
    /// bounding box and the small-triangle mask, and the vertex order.
    Pixels {
        v: [[i32; 2]; 3],
        bbox: [i64; 4],
        mask: u64,
        order: [usize; 3],
    },
}

/// The bounding box and, for a small piece, the coverage of the snapped
/// piece `s` with signed area `area != 0` (`(s1 - s0) x (s2 - s0)`).
#[inline(always)]
fn piece_cover<const SIMD: bool>(vp: &Viewport, area: i64, s: [[i32; 2]; 3]) -> Cover {
    let order = if area > 0 { [0, 1, 2] } else { [0, 2, 1] };
    let v = [s[order[0]], s[order[1]], s[order[2]]];
    let xmin = v[0][0].min(v[1][0]).min(v[2][0]) as i64;
    let xmax = v[0][0].max(v[1][0]).max(v[2][0]) as i64;
    let ymin = v[0][1].min(v[1][1]).min(v[2][1]) as i64;
    let ymax = v[0][1].max(v[1][1]).max(v[2][1]) as i64;
    // Pixel x's centre 256 x + 128 lies in [min, max]:
    // x >= ceil((min - 128) / 256), x <= floor((max - 128) / 256).
    let x0 = ((xmin - HALF + ONE - 1) >> SUBPIXEL_BITS).max(0);
    let x1 = ((xmax - HALF) >> SUBPIXEL_BITS).min(vp.width as i64 - 1);
    let y0 = ((ymin - HALF + ONE - 1) >> SUBPIXEL_BITS).max(0);
    let y1 = ((ymax - HALF) >> SUBPIXEL_BITS).min(vp.height as i64 - 1);
    if x0 > x1 || y0 > y1 {
        return Cover::Empty;
    }
    // Small triangles: coverage now, and no planes when nothing is covered
    // (still counted as drawn: handed to the rasterizer, covering nothing).
    let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
    let mask = if w <= 8 && h <= 8 && w * h <= SMALL_AREA {
        let m = small_mask::<SIMD>(&v, x0, y0, w, h);
        if m == 0 {
            return Cover::Nothing;
        }
        m
    } else {
        0
    };
    Cover::Pixels {
        v,
        bbox: [x0, y0, x1, y1],
        mask,
        order,
    }
}

/// The coverage mask (bit `8 dy + dx`) of the `w x h` pixels from `(x0, y0)`
/// (`w, h <= 8`) of the positively ordered snapped triangle `v`: pixel
/// `(x, y)` is covered iff every edge function `a x + b y + c` of
/// [`Edge::triangle`] is positive.
///
/// When the vertices span less than `2^13` fixed-point units (32 pixels)
/// each way, every value involved fits in an i32: `|a|, |b| < 2^13`, and at
/// a pixel centre inside the vertices' bounding box (the pixel box lies in
/// it) `|a x + b y + c| <= 2 * 2^13 * 2^13 / 256 + 1 = 2^19 + 1`. Then one
/// row of 8 pixels is evaluated lane-parallel: pixel `dx` is covered iff
/// `(e_0 - 1) | (e_1 - 1) | (e_2 - 1) >= 0` (all `e_k > 0`), its sign bit
/// giving the bit (which the AVX2 build computes 8 lanes at a time).
/// Larger vertex spans use the i64 edge functions pixel by pixel.
#[inline(always)]
fn small_mask<const SIMD: bool>(v: &[[i32; 2]; 3], x0: i64, y0: i64, w: i64, h: i64) -> u64 {
    let e = Edge::triangle(v);
    let span = |k: usize| {
        let lo = v[0][k].min(v[1][k]).min(v[2][k]) as i64;
        let hi = v[0][k].max(v[1][k]).max(v[2][k]) as i64;
        hi - lo
    };
    let mut m = 0u64;
    if span(0) < 1 << 13 && span(1) < 1 << 13 {
        let a = e.map(|e| e.a as i32);
        let b = e.map(|e| e.b as i32);
        let row = e.map(|e| (e.eval(x0, y0) - 1) as i32);
        #[cfg(target_arch = "x86_64")]
        if SIMD {
            #[allow(unsafe_code)]
            // SAFETY: `SIMD` is only set in the AVX2 build of setup, which
            // runs only when AVX2 was detected.
            return unsafe { small_rows_avx2(a, b, row, w, h) };
        }
        let mut row = row;
        let keep = (1u64 << w) - 1;
        for dy in 0..h {
            let mut out = 0u32;
            for l in 0..8i32 {
                let s = (row[0] + a[0] * l) | (row[1] + a[1] * l) | (row[2] + a[2] * l);
                out |= ((s as u32) >> 31) << l;
            }
            m |= (!out as u64 & keep) << (8 * dy);
            row = [row[0] + b[0], row[1] + b[1], row[2] + b[2]];
        }
        return m;
    }
    let mut row = [e[0].eval(x0, y0), e[1].eval(x0, y0), e[2].eval(x0, y0)];
    for dy in 0..h {
        let mut c = row;
        for dx in 0..w {
            let inside = c[0] > 0 && c[1] > 0 && c[2] > 0;
            m |= (inside as u64) << (8 * dy + dx);
            c = [c[0] + e[0].a, c[1] + e[1].a, c[2] + e[2].a];
        }
        row = [row[0] + e[0].b, row[1] + e[1].b, row[2] + e[2].b];
    }
    m
}

/// The i32 rows of [`small_mask`] with AVX2: the 8 lanes of a row at once
/// (`row` holds `e_k(x0, y0) - 1`; the same bits as the portable loop).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn small_rows_avx2(a: [i32; 3], b: [i32; 3], row: [i32; 3], w: i64, h: i64) -> u64 {
    use std::arch::x86_64::*;
    let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let start = |k: usize| {
        _mm256_add_epi32(
            _mm256_set1_epi32(row[k]),
            _mm256_mullo_epi32(_mm256_set1_epi32(a[k]), lanes),
        )
    };
    let (mut e0, mut e1, mut e2) = (start(0), start(1), start(2));
    let (b0, b1, b2) = (
        _mm256_set1_epi32(b[0]),
        _mm256_set1_epi32(b[1]),
        _mm256_set1_epi32(b[2]),
    );
    let keep = (1u64 << w) - 1;
    let mut m = 0u64;
    for dy in 0..h {
        let s = _mm256_or_si256(_mm256_or_si256(e0, e1), e2);
        let out = _mm256_movemask_ps(_mm256_castsi256_ps(s)) as u32;
        m |= (!out as u64 & keep) << (8 * dy);
        e0 = _mm256_add_epi32(e0, b0);
        e1 = _mm256_add_epi32(e1, b1);
        e2 = _mm256_add_epi32(e2, b2);
    }
    m
}

/// The record of a piece covering pixels, with the planes of its triangle.
#[inline(always)]
fn record(
    p: &Planes,
    prim: u32,
    vidx: [u32; 3],
    front: bool,
    v: [[i32; 2]; 3],
    bbox: [i64; 4],
    mask: u64,
) -> Setup {
    let (f, z) = p.at(bbox[0] as f64 + 0.5, bbox[1] as f64 + 0.5);
    Setup {
        v,
        bbox: bbox.map(|b| b as u16),
        f,
        z,
        vidx,
        prim,
        front,
        mask,
    }
}

/// Checks one piece (three clip positions with `w > 0` and their snapped
/// positions `s`): its snapped
/// area against the facing, computes its bounding box and planes, and calls
/// `emit`. Returns whether it was emitted.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn emit_piece(
    vp: &Viewport,
    planes: &mut LazyPlanes,
    prim: u32,
    vidx: [u32; 3],
    front: bool,
    clip: [[f32; 4]; 3],
    bary: [[f64; 3]; 3],
    s: [[i32; 2]; 3],
    win: [[f32; 3]; 3],
    emit: &mut impl FnMut(&Setup, &Piece),
) -> bool {
    let area = (s[1][0] as i64 - s[0][0] as i64) * (s[2][1] as i64 - s[0][1] as i64)
        - (s[1][1] as i64 - s[0][1] as i64) * (s[2][0] as i64 - s[0][0] as i64);
    // Front faces are CCW in GL window coordinates: negative area in PNG ones.
    if area == 0 || (area < 0) != front {
        return false;
    }
    let (v, bbox, mask, order) = match piece_cover::<false>(vp, area, s) {
        Cover::Empty => return false,
        Cover::Nothing => return true,
        Cover::Pixels {
            v,
            bbox,
            mask,
            order,
        } => (v, bbox, mask, order),
    };
    let Some(p) = planes.get(vp) else {
        return false;
    };
    let mut setup = record(p, prim, vidx, front, v, bbox, mask);
    setup.z = llvmpipe_plane(win, area);
    let piece = Piece {
        clip: [clip[order[0]], clip[order[1]], clip[order[2]]],
        bary: [bary[order[0]], bary[order[1]], bary[order[2]]],
    };
    emit(&setup, &piece);
    true
}

/// The facing of a triangle from its snapped area, when that decides it.
///
/// For three vertices needing no clipping and near the screen (no
/// [`NOT_NEAR`]: `0 < w <= 2^64`, `|x|, |y| <= 4 w`), with snapped positions
/// `S_i` and (twice the) snapped PNG area `A = (S_1 - S_0) x (S_2 - S_0)`,
/// returns `Some(A < 0)` (front) exactly when `|A| > E + M`; then the exact
/// test of [`setup_triangle`] (the f64 `det[x y w]`) has the same nonzero
/// sign, so its facing, culling, zero-area and sliver decisions are the
/// same. `None`: use the exact test.
///
/// *Snapping error* `D`. With `s = W/2` (or `H/2`), `a = x / w` and
/// `u = 2^-24`, snapping computes `fl(fma(fl(x fl(1/w)), s, s))` (each
/// rounding a relative error `<= u`; `1/w` is normal for `w <= 2^64`, and
/// underflow elsewhere adds at most `2^-149 s`), then rounds `256` times it
/// to an integer. Against the exact `P = 256 (a + 1) s` that is off by at
/// most `0.5 + 256 (4 s (3u + 3u^2 + u^3) + s u) <= 0.5 + 256 * 13.01 s u`
/// fixed-point units per coordinate (`|a| <= 4`); `D` is the ceiling of
/// that for the larger half side, computed in [`Viewport::new`] (for half
/// sides up to 65536; the coordinates then never reach the clamp at
/// `2^28`).
///
/// *Area error* `E`. With `u = S_1 - S_0`, `v = S_2 - S_0` and the exact
/// positions off by `du`, `dv` (each component `<= 2D`), the exact area is
/// `(u + du) x (v + dv)`, which differs from `A` by at most
/// `E = 2D (|u_x| + |u_y| + |v_x| + |v_y|) + 8 D^2`. So `|A| > E + M`
/// gives the exact projected area `A_P` the sign of `A` and
/// `|A_P| > M`.
///
/// *Determinant*. With `w_i > 0`, `det[x y w] = w_0 w_1 w_2 det[a b 1]`
/// (NDC `a = x / w`, `b = y / w`) and `A_P = -256^2 s_x s_y det[a b 1]`
/// (the PNG y axis points down): the signs are opposite, as front faces
/// have negative PNG area. Its f64 evaluation (exact products of two
/// f32, then 4 roundings) is off by at most `4.0001 * 2^-53 T`, `T` the sum
/// of the six `|x_i y_j w_k|`, `T <= 96 w_0 w_1 w_2` near the screen. So it
/// has the exact sign (and is not 0) when
/// `|A_P| > 256^2 s_x s_y 384.01 * 2^-53`, and `M >= 1` is the ceiling of
/// that ([`Viewport::new`]).
#[inline(always)]
fn facing_from_area(vp: &Viewport, s: &[[i32; 2]; 3]) -> Option<(bool, i64)> {
    let ux = s[1][0] as i64 - s[0][0] as i64;
    let uy = s[1][1] as i64 - s[0][1] as i64;
    let vx = s[2][0] as i64 - s[0][0] as i64;
    let vy = s[2][1] as i64 - s[0][1] as i64;
    let area = ux * vy - uy * vx;
    let d = vp.snap_err;
    let e = 2 * d * (ux.abs() + uy.abs() + vx.abs() + vy.abs()) + 8 * d * d + vp.det_margin;
    (d > 0 && area.abs() > e).then_some((area < 0, area))
}

/// What [`setup_fast`] decided.
pub(crate) enum Fast {
    /// The triangle's outcome; nothing to rasterize.
    Done(Outcome),
    /// Drawn: one record to rasterize.
    Record(Setup),
    /// Not decided here: use [`setup_triangle`].
    General,
}

/// [`setup_triangle`] for the common case, with the same results: three
/// vertices needing no clipping, near the screen, whose facing the snapped
/// area decides ([`facing_from_area`]); anything else is
/// [`Fast::General`]. `clip` gives the clip positions, only read when the
/// triangle covers a pixel (for its planes). `SIMD`: for the AVX2 build
/// only (the same results).
#[inline(always)]
pub(crate) fn setup_fast<const SIMD: bool>(
    vp: &Viewport,
    cull: CullMode,
    prim: u32,
    vidx: [u32; 3],
    clip: impl FnOnce() -> [Vec4; 3],
    pre: [PreVertex; 3],
) -> Fast {
    let (o0, o1, o2) = (pre[0].code, pre[1].code, pre[2].code);
    if (o0 | o1 | o2) & (NON_FINITE | NEEDS_CLIP | NOT_NEAR) != 0 {
        return Fast::General;
    }
    if o0 & o1 & o2 & OUT_VIEW != 0 {
        return Fast::Done(Outcome::Outside);
    }
    let s = [pre[0].fixed, pre[1].fixed, pre[2].fixed];
    let Some((front, area)) = facing_from_area(vp, &s) else {
        return Fast::General;
    };
    match cull {
        CullMode::Back if !front => return Fast::Done(Outcome::Culled),
        CullMode::Front if front => return Fast::Done(Outcome::Culled),
        _ => {}
    }
    match piece_cover::<SIMD>(vp, area, s) {
        Cover::Empty => Fast::Done(Outcome::Empty),
        Cover::Nothing => Fast::Done(Outcome::Drawn),
        Cover::Pixels { v, bbox, mask, .. } => {
            let clip = clip();
            let win = clip.map(|c| window_position(c.to_array(), vp.half_w, vp.half_h, true));
            #[cfg(target_arch = "x86_64")]
            if SIMD {
                let (x, y) = (bbox[0] as f64 + 0.5, bbox[1] as f64 + 0.5);
                #[allow(unsafe_code)]
                // SAFETY: `SIMD` is only set in the AVX2 build of setup,
                // which runs only when AVX2 was detected.
                return match unsafe { planes_at_avx2(vp, clip, x, y) } {
                    None => Fast::Done(Outcome::Empty),
                    Some((f, _)) => Fast::Record(Setup {
                        v,
                        bbox: bbox.map(|b| b as u16),
                        f,
                        z: llvmpipe_plane(win, area),
                        vidx,
                        prim,
                        front,
                        mask,
                    }),
                };
            }
            match Planes::new(vp, &clip) {
                None => Fast::Done(Outcome::Empty),
                Some(p) => {
                    let mut s = record(&p, prim, vidx, front, v, bbox, mask);
                    s.z = llvmpipe_plane(win, area);
                    Fast::Record(s)
                }
            }
        }
    }
}

/// The planes of a triangle, computed when its first piece turns out to cover
/// a pixel centre's bounding box (most tiny triangles never need them).
struct LazyPlanes {
    clip: [Vec4; 3],
    planes: Option<Option<Planes>>,
}

impl LazyPlanes {
    #[inline]
    fn get(&mut self, vp: &Viewport) -> Option<&Planes> {
        self.planes
            .get_or_insert_with(|| Planes::new(vp, &self.clip))
            .as_ref()
    }
}

/// The interpolation planes of a submitted triangle in PNG window coordinates.
///
/// With the homogeneous window positions `c_i = (X_i, Y_i, w_i)`,
/// `X_i = (x_i + w_i) W/2`, `Y_i = (w_i - y_i) H/2` (so the pixel position is
/// `(X_i / w_i, Y_i / w_i)`), the matrix `M = [c_0 c_1 c_2]` maps the
/// perspective-correct barycentrics `b` scaled by `1/w` to the pixel:
/// `M (b / w) = (x, y, 1)`. So `f_i(x, y) = b_i / w` is the `i`-th row of
/// `M^-1 = [c_1 x c_2; c_2 x c_0; c_0 x c_1] / det M` applied to `(x, y, 1)`:
/// linear in the pixel position, set up once per triangle, valid for vertices
/// behind the eye, and unchanged by clipping. Then `1/w = sum f_i`,
/// `b_i = f_i / sum f`, and the window depth `z_w = (1 + sum f_i z_i) / 2`
/// is linear in window space.
struct Planes {
    rows: [[f64; 3]; 3],
    z: [f64; 3],
}

impl Planes {
    /// `None` when `det M` is zero or not finite (the triangle's plane passes
    /// through the eye, or the coordinates overflow f64).
    #[inline(always)]
    fn new(vp: &Viewport, c: &[Vec4; 3]) -> Option<Self> {
        let hw = vp.width as f64 * 0.5;
        let hh = vp.height as f64 * 0.5;
        let m: [[f64; 3]; 3] = std::array::from_fn(|i| {
            let (x, y, w) = (c[i].x as f64, c[i].y as f64, c[i].w as f64);
            [(x + w) * hw, (w - y) * hh, w]
        });
        let r0 = cross(m[1], m[2]);
        let r1 = cross(m[2], m[0]);
        let r2 = cross(m[0], m[1]);
        let det = dot(m[0], r0);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let rows = [r0, r1, r2].map(|r| r.map(|v| v * inv));
        if !rows.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        let zc = [c[0].z as f64, c[1].z as f64, c[2].z as f64];
        let z = std::array::from_fn(|k| {
            let s = 0.5 * (zc[0] * rows[0][k] + zc[1] * rows[1][k] + zc[2] * rows[2][k]);
            if k == 2 { s + 0.5 } else { s }
        });
        Some(Self { rows, z })
    }

    /// The planes relative to the pixel centre `(rx, ry)`, in f32.
    #[inline(always)]
    fn at(&self, rx: f64, ry: f64) -> ([[f32; 3]; 3], [f32; 3]) {
        let rel = |r: &[f64; 3]| {
            [
                (r[0] * rx + r[1] * ry + r[2]) as f32,
                r[0] as f32,
                r[1] as f32,
            ]
        };
        (
            [rel(&self.rows[0]), rel(&self.rows[1]), rel(&self.rows[2])],
            rel(&self.z),
        )
    }
}

/// `Planes::new(vp, c)?.at(rx, ry)` with AVX2, four f64 lanes at a time:
/// the same operations on the same values in the same order (products and
/// sums are commutative in IEEE arithmetic, and lanes that keep a value are
/// blended rather than given `+ 0`), so the same bits.
///
/// Lanes hold the components `(X, Y, w)` of `M`'s columns; the cofactor rows
/// are `c_a.yzx c_b.zxy - c_a.zxy c_b.yzx`, and the four planes (three
/// `f_i` and `z`) are transposed to lanes for the evaluation at `(rx, ry)`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn planes_at_avx2(
    vp: &Viewport,
    c: [Vec4; 3],
    rx: f64,
    ry: f64,
) -> Option<([[f32; 3]; 3], [f32; 3])> {
    use std::arch::x86_64::*;
    let hw = vp.width as f64 * 0.5;
    let hh = vp.height as f64 * 0.5;
    let scale = _mm256_setr_pd(hw, hh, 1.0, 1.0);
    let sign = _mm256_setr_pd(1.0, -1.0, 1.0, 1.0);
    // (x + w) hw, (w - y) hh, w (and w in the unused lane).
    let column = |v: Vec4| {
        let p = _mm256_cvtps_pd(_mm_setr_ps(v.x, v.y, v.w, v.w));
        let w = _mm256_set1_pd(v.w as f64);
        let sum = _mm256_add_pd(_mm256_mul_pd(p, sign), w);
        _mm256_mul_pd(_mm256_blend_pd::<0b1100>(sum, p), scale)
    };
    let m = [column(c[0]), column(c[1]), column(c[2])];
    let yzx = |a: __m256d| _mm256_permute4x64_pd::<0b11_00_10_01>(a);
    let zxy = |a: __m256d| _mm256_permute4x64_pd::<0b11_01_00_10>(a);
    let cross = |a: __m256d, b: __m256d| {
        _mm256_sub_pd(_mm256_mul_pd(yzx(a), zxy(b)), _mm256_mul_pd(zxy(a), yzx(b)))
    };
    let r = [cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])];
    let p = _mm256_mul_pd(m[0], r[0]);
    let det = lane(p, 0) + lane(p, 1) + lane(p, 2);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = _mm256_set1_pd(1.0 / det);
    let rows = [
        _mm256_mul_pd(r[0], inv),
        _mm256_mul_pd(r[1], inv),
        _mm256_mul_pd(r[2], inv),
    ];
    let inf = _mm256_set1_pd(f64::INFINITY);
    let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
    let mut finite = 0b111;
    for row in rows {
        let ok = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_and_pd(row, abs), inf);
        finite &= _mm256_movemask_pd(ok);
    }
    if finite != 0b111 {
        return None;
    }
    let zc = |i: usize| _mm256_set1_pd(c[i].z as f64);
    let zs = _mm256_mul_pd(
        _mm256_set1_pd(0.5),
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(zc(0), rows[0]), _mm256_mul_pd(zc(1), rows[1])),
            _mm256_mul_pd(zc(2), rows[2]),
        ),
    );
    let z = _mm256_blend_pd::<0b0100>(zs, _mm256_add_pd(zs, _mm256_set1_pd(0.5)));
    // Transpose rows (r0, r1, r2, z) x components into components x planes.
    let t0 = _mm256_unpacklo_pd(rows[0], rows[1]); // r0.0 r1.0 r0.2 r1.2
    let t1 = _mm256_unpackhi_pd(rows[0], rows[1]); // r0.1 r1.1 r0.3 r1.3
    let t2 = _mm256_unpacklo_pd(rows[2], z); // r2.0 z.0 r2.2 z.2
    let t3 = _mm256_unpackhi_pd(rows[2], z); // r2.1 z.1 ...
    let c0 = _mm256_permute2f128_pd::<0x20>(t0, t2);
    let c1 = _mm256_permute2f128_pd::<0x20>(t1, t3);
    let c2 = _mm256_permute2f128_pd::<0x31>(t0, t2);
    let at = _mm256_add_pd(
        _mm256_add_pd(
            _mm256_mul_pd(c0, _mm256_set1_pd(rx)),
            _mm256_mul_pd(c1, _mm256_set1_pd(ry)),
        ),
        c2,
    );
    let (a, dx, dy) = (
        to_array_f32(_mm256_cvtpd_ps(at)),
        to_array_f32(_mm256_cvtpd_ps(c0)),
        to_array_f32(_mm256_cvtpd_ps(c1)),
    );
    let plane = |i: usize| [a[i], dx[i], dy[i]];
    Some(([plane(0), plane(1), plane(2)], plane(3)))
}

/// Lane `i` of an f64 vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
fn lane(v: std::arch::x86_64::__m256d, i: usize) -> f64 {
    use std::arch::x86_64::*;
    let half = if i < 2 {
        _mm256_castpd256_pd128(v)
    } else {
        _mm256_extractf128_pd::<1>(v)
    };
    if i.is_multiple_of(2) {
        _mm_cvtsd_f64(half)
    } else {
        _mm_cvtsd_f64(_mm_unpackhi_pd(half, half))
    }
}

/// The four lanes of an f32 vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
fn to_array_f32(v: std::arch::x86_64::__m128) -> [f32; 4] {
    use std::arch::x86_64::*;
    [
        _mm_cvtss_f32(v),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(v, v)),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b10_10_10_10>(v, v)),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b11_11_11_11>(v, v)),
    ]
}

/// Sets up submitted triangle `prim` with vertex indices `vidx` and clip
/// positions `c`, calling `emit` for each piece to rasterize (one, or a fan
/// of several when clipping was needed). Returns the outcome and whether the
/// clipper ran.
///
/// Order: non-finite positions are invalid; a triangle with all three
/// vertices outside one view-volume plane is outside; the facing is the sign
/// of `det[x y w]` of the clip positions (positive = front = CCW in GL
/// window coordinates; correct also for `w < 0`) and culling uses it; a zero
/// determinant is empty. Triangles with a vertex beyond the near plane
/// (`z < -w`), the far plane (`z > w`), at `w <= 1e-30`, or beyond the guard
/// band are clipped in homogeneous space against those planes (never dividing
/// by `w <= 0`) and the polygon is cut into a fan. Each piece is snapped; a
/// piece whose snapped area is zero or has the opposite sign of the facing
/// (a sliver flipped by snapping) is dropped.
#[inline]
pub(crate) fn setup_triangle(
    vp: &Viewport,
    cull: CullMode,
    prim: u32,
    vidx: [u32; 3],
    c: [Vec4; 3],
    pre: [PreVertex; 3],
    emit: &mut impl FnMut(&Setup, &Piece),
) -> (Outcome, bool) {
    let (o0, o1, o2) = (pre[0].code, pre[1].code, pre[2].code);
    if (o0 | o1 | o2) & NON_FINITE != 0 {
        return (Outcome::Invalid, false);
    }
    if o0 & o1 & o2 & OUT_VIEW != 0 {
        return (Outcome::Outside, false);
    }
    // Facing: det[x y w] of the clip positions.
    let h = |v: Vec4| [v.x as f64, v.y as f64, v.w as f64];
    let det_clip = dot(h(c[0]), cross(h(c[1]), h(c[2])));
    if det_clip == 0.0 || !det_clip.is_finite() {
        return (Outcome::Empty, false);
    }
    let front = det_clip > 0.0;
    match cull {
        CullMode::Back if !front => return (Outcome::Culled, false),
        CullMode::Front if front => return (Outcome::Culled, false),
        _ => {}
    }
    let mut planes = LazyPlanes {
        clip: c,
        planes: None,
    };
    let any = o0 | o1 | o2;
    const ID: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if any & NEEDS_CLIP == 0 {
        let clip = c.map(|v| v.to_array());
        let snapped = [pre[0].fixed, pre[1].fixed, pre[2].fixed];
        let win = clip.map(|p| window_position(p, vp.half_w, vp.half_h, true));
        let drawn = emit_piece(
            vp,
            &mut planes,
            prim,
            vidx,
            front,
            clip,
            ID,
            snapped,
            win,
            emit,
        );
        return (
            if drawn {
                Outcome::Drawn
            } else {
                Outcome::Empty
            },
            false,
        );
    }

    // The clipper: Mesa's draw module (see the `clip` module), only the
    // planes some vertex is outside of.
    let mut a = [MesaVert::default(); MESA_MAX_POLY];
    let mut b = [MesaVert::default(); MESA_MAX_POLY];
    let c32 = c.map(|v| v.to_array());
    for i in 0..3 {
        a[i] = MesaVert {
            p: c32[i],
            b: ID[i],
            // An original vertex keeps the position the draw module gave
            // it (only vertices inside every plane survive clipping).
            fixed: Some(if pre[i].code & NEEDS_CLIP == 0 {
                pre[i].fixed
            } else {
                vp.snap(c32[i])
            }),
        };
    }
    let mut n = 3;
    let mut mask = clip_mask(&c32);
    while mask != 0 {
        let k = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        match clip_plane(&a[..n], &mut b, k) {
            Some(m) => n = m,
            None => return (Outcome::Invalid, true),
        }
        std::mem::swap(&mut a, &mut b);
        if n < 3 {
            return (Outcome::Empty, true);
        }
    }
    // Inside every plane `w >= |z| >= 0`; a polygon reaching `w = 0` (the
    // eye) has no area there and is left out rather than divided by 0.
    if a[..n].iter().any(|v| f64::from(v.p[3]) <= W_EPSILON) {
        return (Outcome::Empty, true);
    }
    let to_clip = |v: &MesaVert| -> [f32; 4] { v.p };
    let snap_of = |v: &MesaVert| -> [i32; 2] {
        v.fixed.unwrap_or_else(|| {
            let [x, y] = window_unfused(&v.p, vp.half_w, vp.half_h);
            let q = |t: f32| (round_even(t * ONE as f32) as i32).clamp(-FIXED_LIMIT, FIXED_LIMIT);
            [q(x), q(y)]
        })
    };
    let mut drawn = false;
    for k in 1..n - 1 {
        let clip = [to_clip(&a[0]), to_clip(&a[k]), to_clip(&a[k + 1])];
        let bary = [a[0].b, a[k].b, a[k + 1].b];
        let snapped = [snap_of(&a[0]), snap_of(&a[k]), snap_of(&a[k + 1])];
        // The draw module emits the piece as (a_k, a_k+1, a_0) (the last
        // vertex provoking); its own vertices have the LLVM (fused) window
        // positions, the clipper's new ones the C (unfused) ones.
        let win_of = |v: &MesaVert| window_position(v.p, vp.half_w, vp.half_h, v.fixed.is_some());
        let win = [win_of(&a[k]), win_of(&a[k + 1]), win_of(&a[0])];
        drawn |= emit_piece(
            vp,
            &mut planes,
            prim,
            vidx,
            front,
            clip,
            bary,
            snapped,
            win,
            emit,
        );
    }
    (
        if drawn {
            Outcome::Drawn
        } else {
            Outcome::Empty
        },
        true,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn covered(e: &[Edge; 3], x: i64, y: i64) -> bool {
        e.iter().all(|e| e.eval(x, y) > 0)
    }

    /// Fixed-point PNG position of a pixel-space point.
    fn fx(x: f64, y: f64) -> [i32; 2] {
        [(x * 256.0) as i32, (y * 256.0) as i32]
    }

    #[test]
    fn edge_function_matches_the_real_test() {
        // The integer form agrees with E(P) > 0 / E(P) >= 0 at every centre.
        let v = [fx(0.3, 0.7), fx(7.9, 2.25), fx(2.5, 6.5)];
        for (p, q) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
            let e = Edge::new(p, q);
            let (dx, dy) = ((q[0] - p[0]) as i64, (q[1] - p[1]) as i64);
            let owned = -dy > 0 || (dy == 0 && dx < 0);
            for y in -3..12 {
                for x in -3..12 {
                    let (px, py) = (256 * x + 128, 256 * y + 128);
                    let big = dx * (py - p[1] as i64) - dy * (px - p[0] as i64);
                    let want = if owned { big >= 0 } else { big > 0 };
                    assert_eq!(e.eval(x, y) > 0, want, "edge {p:?}->{q:?} at {x},{y}");
                }
            }
        }
    }

    #[test]
    fn left_and_bottom_edges_own_their_centres() {
        // Axis-aligned square from centre (1.5,1.5) to (4.5,4.5) in PNG
        // coordinates, as two triangles sharing the diagonal.
        let (a, b, c, d) = (fx(1.5, 1.5), fx(4.5, 1.5), fx(4.5, 4.5), fx(1.5, 4.5));
        let t1 = [a, b, c];
        let t2 = [a, c, d];
        for t in [t1, t2] {
            let area = (t[1][0] - t[0][0]) as i64 * (t[2][1] - t[0][1]) as i64
                - (t[1][1] - t[0][1]) as i64 * (t[2][0] - t[0][0]) as i64;
            assert!(area > 0);
        }
        let e1 = Edge::triangle(&t1);
        let e2 = Edge::triangle(&t2);
        let mut cols = vec![];
        let mut rows = vec![];
        for y in 0..7 {
            for x in 0..7 {
                let n = covered(&e1, x, y) as u32 + covered(&e2, x, y) as u32;
                assert!(n <= 1, "double hit at {x},{y}");
                if n == 1 {
                    cols.push(x);
                    rows.push(y);
                }
            }
        }
        // Left column x = 1 (centre on the left edge) is in, right column 4
        // out; the bottom row in the image (PNG y = 4, GL bottom edge) is in,
        // the top row (PNG y = 1) out.
        assert_eq!(*cols.iter().min().unwrap(), 1);
        assert_eq!(*cols.iter().max().unwrap(), 3);
        assert_eq!(*rows.iter().min().unwrap(), 2);
        assert_eq!(*rows.iter().max().unwrap(), 4);
        assert_eq!(cols.len(), 9);
    }

    proptest::proptest! {
        /// The viewport transform rounds once, as a fused multiply-add.
        #[test]
        fn fused_viewport_is_mul_add(
            bits in proptest::prelude::any::<u32>(),
            w in 1u32..=16384,
            neg in proptest::prelude::any::<bool>(),
            tiny in proptest::prelude::any::<bool>(),
        ) {
            // Half the cases near the viewport centre (|a| ~ 2^-24), where
            // an f64 sum without the rounding to odd rounds twice.
            let a = if tiny {
                (bits as i32 >> 8) as f32 * 2f32.powi(-24) * (1.0 + (bits & 0xff) as f32 * 2f32.powi(-23))
            } else {
                f32::from_bits(bits)
            };
            proptest::prop_assume!(a.is_finite());
            let s = if neg { -(w as f32) * 0.5 } else { w as f32 * 0.5 };
            proptest::prop_assert_eq!(fused_viewport(a, s).to_bits(), a.mul_add(s, s.abs()).to_bits());
        }
    }

    #[test]
    fn viewport_transform_is_fused() {
        // Vertex 4828 of glref's fill8 scene (1920x1080, uvsphere 100 101):
        // x / w = a. Rounding a * 960 first gives x_w = 1870.9551 and the
        // snap 478964; llvmpipe's fused multiply-add gives 1870.9552 and
        // 478965, which decides the owner of PNG pixel (1866, 242).
        let a = f32::from_bits(0x3f72_ebdf);
        let vp = Viewport::new(1920, 1080);
        assert_eq!(a * 960.0 + 960.0, 1870.9551);
        assert_eq!(fused_viewport(a, 960.0), a.mul_add(960.0, 960.0));
        assert_eq!(vp.snap([a, 0.0, 0.0, 1.0])[0], 478_965);
    }

    #[test]
    fn snapping_rounds_to_nearest_256th_ties_even() {
        let vp = Viewport::new(4, 4);
        // x_w = (x/w + 1) * 2: choose x so that x_w = 1 + 0.5/256 (a tie).
        let x = (1.0 + 0.5 / 256.0) / 2.0 - 1.0;
        let s = vp.snap([x, 0.0, 0.0, 1.0]);
        assert_eq!(s[0], 256); // 256.5 -> 256 (even)
        let s = vp.snap([(1.0 + 1.5 / 256.0) / 2.0 - 1.0, 0.0, 0.0, 1.0]);
        assert_eq!(s[0], 258); // 257.5 -> 258 (even)
        // y: NDC 0 is PNG row position 2; NDC 0.5 (up) is 1.
        assert_eq!(vp.snap([0.0, 0.0, 0.0, 1.0])[1], 512);
        assert_eq!(vp.snap([0.0, 0.5, 0.0, 1.0])[1], 256);
        // A y that rounds differently in PNG space than in GL space (from
        // the glref comparison): y_png = 508.6074... in f32 is a tie.
        let y = -0.9867477f32;
        let s = Viewport::new(512, 512).snap([0.0, y, 0.0, 1.0]);
        assert_eq!(s[1], 130204);
        // Huge values are clamped to the guard band.
        assert_eq!(vp.snap([1e30, 0.0, 0.0, 1.0])[0], FIXED_LIMIT);
    }

    #[test]
    fn planes_interpolate_one_over_w_and_barycentrics() {
        let vp = Viewport::new(100, 100);
        let c = [
            Vec4::new(-0.5, -0.5, 0.0, 1.0),
            Vec4::new(1.0, -1.0, 1.0, 2.0),
            Vec4::new(0.0, 2.0, 2.0, 4.0),
        ];
        let p = Planes::new(&vp, &c).unwrap();
        // At vertex i's pixel position f_j = delta_ij / w_i.
        for (i, v) in c.iter().enumerate() {
            let [x, y] = vp.window_png(v.to_array());
            let (f, z) = p.at(x, y);
            for (j, fj) in f.iter().enumerate() {
                let want = if i == j { 1.0 / v.w } else { 0.0 };
                assert!((fj[0] - want).abs() < 1e-6, "{i} {j} {}", fj[0]);
            }
            assert!((z[0] - (v.z / v.w + 1.0) / 2.0).abs() < 1e-6);
        }
    }

    /// A small deterministic generator (xorshift64*).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }
        /// Uniform in `[lo, hi)`.
        fn f(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * (self.next() >> 11) as f64 * 2f64.powi(-53)
        }
    }

    /// Whether the AVX2 + FMA builds can run here.
    fn avx2() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2") && fma_detected()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// A clip position at window position `(px, py)` (PNG pixels) of `vp`,
    /// depth `z` (NDC) and `w`.
    fn at_pixel(vp: &Viewport, px: f64, py: f64, z: f64, w: f64) -> Vec4 {
        let nx = px / vp.half_w as f64 - 1.0;
        let ny = 1.0 - py / vp.half_h as f64;
        Vec4::new((nx * w) as f32, (ny * w) as f32, (z * w) as f32, w as f32)
    }

    /// A triangle of one of several kinds: small on-screen ones, slivers
    /// (a vertex within a tiny distance of the opposite edge's line),
    /// large ones, and ones off screen, crossing the near plane or behind
    /// the eye.
    fn triangle(rng: &mut Rng, vp: &Viewport) -> [Vec4; 3] {
        let (wf, hf) = (vp.width as f64, vp.height as f64);
        let kind = rng.next() % 8;
        let size = match kind {
            0..=3 => rng.f(0.05, 4.0),
            4 => rng.f(4.0, 40.0),
            _ => rng.f(0.5, 3000.0),
        };
        let (cx, cy) = match kind {
            6 => (rng.f(-3.0 * wf, 4.0 * wf), rng.f(-3.0 * hf, 4.0 * hf)),
            _ => (rng.f(-0.1 * wf, 1.1 * wf), rng.f(-0.1 * hf, 1.1 * hf)),
        };
        let mut p: [[f64; 2]; 3] =
            std::array::from_fn(|_| [cx + rng.f(-size, size), cy + rng.f(-size, size)]);
        if kind == 3 || kind == 5 {
            // A sliver: the third vertex near the line through the others.
            let t = rng.f(-0.5, 1.5);
            let off = rng.f(-1.0, 1.0) * 2f64.powi(-((rng.next() % 30) as i32));
            let (dx, dy) = (p[1][0] - p[0][0], p[1][1] - p[0][1]);
            let len = (dx * dx + dy * dy).sqrt().max(1e-9);
            p[2] = [
                p[0][0] + t * dx - off * dy / len,
                p[0][1] + t * dy + off * dx / len,
            ];
        }
        std::array::from_fn(|i| {
            let w = if kind == 7 && i == 0 {
                rng.f(-2.0, 0.2)
            } else {
                rng.f(0.1, 20.0)
            };
            let z = rng.f(-1.2, 1.0);
            at_pixel(vp, p[i][0], p[i][1], z, w)
        })
    }

    /// What the exact setup gives: the outcome and the emitted records.
    fn exact(vp: &Viewport, cull: CullMode, c: [Vec4; 3]) -> (Outcome, Vec<Setup>) {
        let pre = c.map(|c| PreVertex::new(vp, c));
        let mut out = vec![];
        let (o, _) = setup_triangle(vp, cull, 7, [3, 4, 5], c, pre, &mut |s, _| out.push(*s));
        (o, out)
    }

    #[test]
    fn fast_path_agrees_with_the_exact_setup() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut fast = 0;
        let mut records = 0;
        for (w, h) in [(1920, 1080), (64, 48), (16384, 16384), (3, 1)] {
            let vp = Viewport::new(w, h);
            for n in 0..60_000 {
                let c = triangle(&mut rng, &vp);
                let cull = [CullMode::None, CullMode::Back, CullMode::Front][n % 3];
                let (o, want) = exact(&vp, cull, c);
                let pre = c.map(|c| PreVertex::new(&vp, c));
                for simd in [false, true] {
                    let got = if simd {
                        if !avx2() {
                            continue;
                        }
                        setup_fast::<true>(&vp, cull, 7, [3, 4, 5], || c, pre)
                    } else {
                        setup_fast::<false>(&vp, cull, 7, [3, 4, 5], || c, pre)
                    };
                    match got {
                        Fast::General => {}
                        Fast::Done(g) => {
                            fast += 1;
                            assert_eq!((g, 0), (o, want.len()), "{c:?}");
                        }
                        Fast::Record(s) => {
                            fast += 1;
                            records += 1;
                            assert_eq!(o, Outcome::Drawn, "{c:?}");
                            // Bit for bit (Debug tells -0.0 from 0.0).
                            assert_eq!(format!("{want:?}"), format!("{:?}", [s]), "{c:?}");
                        }
                    }
                }
            }
        }
        // Most triangles take the fast path, many of them with pixels (the
        // rest, many of this generator's, cross a side of the view volume
        // and are clipped).
        assert!(fast > 80_000 && records > 20_000, "{fast} {records}");
    }

    #[test]
    fn fast_path_falls_back_only_near_zero_area() {
        // Slivers whose snapped area is within the error bound go to the
        // exact test; a clear triangle never does.
        let vp = Viewport::new(1920, 1080);
        assert_eq!((vp.snap_err, vp.det_margin), (1, 1));
        let c = [
            at_pixel(&vp, 10.0, 10.0, 0.0, 1.0),
            at_pixel(&vp, 20.0, 10.0, 0.0, 2.0),
            at_pixel(&vp, 10.0, 20.0, 0.0, 3.0),
        ];
        let pre = c.map(|c| PreVertex::new(&vp, c));
        assert!(matches!(
            setup_fast::<false>(&vp, CullMode::None, 0, [0, 1, 2], || c, pre),
            Fast::Record(_)
        ));
        let sliver = [
            c[0],
            c[1],
            at_pixel(&vp, 30.0, 10.0 + 1.0 / 1024.0, 0.0, 1.0),
        ];
        let pre = sliver.map(|c| PreVertex::new(&vp, c));
        assert!(matches!(
            setup_fast::<false>(&vp, CullMode::None, 0, [0, 1, 2], || sliver, pre),
            Fast::General
        ));
        // Far from the screen (|x| > 4 w) is left to the exact test too.
        let far = [c[0], c[1], Vec4::new(4.5, 0.0, 0.0, 1.0)];
        let pre = far.map(|c| PreVertex::new(&vp, c));
        assert_ne!(pre[2].code & NOT_NEAR, 0);
        assert!(matches!(
            setup_fast::<false>(&vp, CullMode::None, 0, [0, 1, 2], || far, pre),
            Fast::General
        ));
    }

    /// Clip positions of every kind: random bits (NaN, infinities,
    /// subnormals), near the screen, on the guard band and the `w` limits.
    fn clip_positions() -> Vec<Vec4> {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let vp = Viewport::new(1920, 1080);
        let mut v = vec![];
        for _ in 0..100_000 {
            let b = |rng: &mut Rng| f32::from_bits(rng.next() as u32);
            v.push(Vec4::new(
                b(&mut rng),
                b(&mut rng),
                b(&mut rng),
                b(&mut rng),
            ));
            let w = rng.f(1e-3, 1e3);
            v.push(at_pixel(
                &vp,
                rng.f(-50.0, 2000.0),
                rng.f(-50.0, 1100.0),
                rng.f(-1.0, 1.0),
                w,
            ));
            // Exactly representable window positions: ties of the rounding.
            let t = (rng.next() % (1 << 20)) as f64 / 512.0;
            v.push(at_pixel(&vp, t, 1080.0 - t / 2.0, 0.0, 1.0));
        }
        let g = GUARD_BAND;
        for w in [
            1e-30f32,
            1.0000001e-30,
            1e-20,
            1.0,
            1e20,
            1.8446743e19,
            1.8446744e19,
            1.8446746e19,
            3e38,
            f32::MAX,
        ] {
            for x in [
                0.0, -0.0, 1.0, -1.0, 4.0, -4.0, 4.0000005, 546.0, 1092.0, g, -g, 1e-40, -1e-45,
            ] {
                v.push(Vec4::new(x * w, x * w * 0.5, 0.0, w));
                v.push(Vec4::new(x * w, -x * w, w, w));
            }
        }
        v
    }

    #[test]
    fn vertex_pass_builds_agree() {
        let clips = clip_positions();
        let verts: Vec<Vertex<0>> = clips.iter().map(|&c| Vertex::new(c, [])).collect();
        for (w, h) in [(1920, 1080), (1, 1), (16384, 9), (333, 16384)] {
            let vp = Viewport::new(w, h);
            let mut a = vec![PreVertex::default(); verts.len()];
            let mut b = a.clone();
            prepare_vertices(&vp, &mut a, &verts, false);
            prepare_vertices(&vp, &mut b, &verts, true);
            for (i, c) in clips.iter().enumerate() {
                assert_eq!(a[i], PreVertex::new(&vp, *c), "{c:?}");
                assert_eq!(a[i], b[i], "{c:?}");
            }
        }
    }

    #[test]
    fn snapping_error_is_within_the_fast_path_bound() {
        // Near vertices snap within 0.5 + 256 * 13.01 s 2^-24 units of the
        // exact position (the bound `D` of `facing_from_area` rounds it up).
        let mut rng = Rng(5);
        let mut clips = clip_positions();
        for _ in 0..200_000 {
            let w = 2f64.powf(rng.f(-60.0, 63.0));
            let (a, b) = (rng.f(-4.0, 4.0), rng.f(-4.0, 4.0));
            clips.push(Vec4::new((a * w) as f32, (b * w) as f32, 0.0, w as f32));
        }
        let mut near = 0;
        for (w, h) in [(1920, 1080), (16384, 16384), (1, 7)] {
            let vp = Viewport::new(w, h);
            for c in &clips {
                let pre = PreVertex::new(&vp, *c);
                if pre.code & (NON_FINITE | NEEDS_CLIP | NOT_NEAR) != 0 {
                    continue;
                }
                near += 1;
                let (x, y, cw) = (c.x as f64, c.y as f64, c.w as f64);
                let (hw, hh) = (vp.half_w as f64, vp.half_h as f64);
                let exact = [256.0 * (x / cw + 1.0) * hw, 256.0 * (1.0 - y / cw) * hh];
                for (k, s) in [hw, hh].into_iter().enumerate() {
                    let err = (pre.fixed[k] as f64 - exact[k]).abs();
                    let bound = 0.5 + 256.0 * 13.01 * s * 2f64.powi(-24);
                    assert!(
                        err <= bound && bound <= vp.snap_err as f64,
                        "{c:?} {k} {err}"
                    );
                }
            }
        }
        assert!(near > 300_000, "{near}");
    }

    #[cfg(target_arch = "x86_64")]
    /// `fma(a, s, |s|)` with the hardware instruction.
    #[target_feature(enable = "fma")]
    fn hardware_fma(a: f32, s: f32) -> f32 {
        a.mul_add(s, s.abs())
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn hardware_fma_is_the_emulation() {
        if !fma_detected() {
            return;
        }
        let mut rng = Rng(42);
        let edge = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            2f32.powi(-24),
            -2f32.powi(-24),
            2f32.powi(-149),
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1.0 - 2f32.powi(-24),
            0.99999994,
        ];
        let mut cases: Vec<f32> = edge.to_vec();
        for _ in 0..400_000 {
            let bits = rng.next();
            cases.push(f32::from_bits(bits as u32));
            // Near the viewport centre and near ties of the sum.
            cases.push(
                (bits as i32 >> 8) as f32
                    * 2f32.powi(-24)
                    * (1.0 + (bits >> 40 & 0xff) as f32 * 2f32.powi(-23)),
            );
            cases.push(f32::from_bits(
                0x3f00_0000 + (bits >> 40) as u32 % 0x0100_0000,
            ));
        }
        for s in [0.5f32, 960.0, -540.0, 8192.0, -8192.0, 0.5 * 16383.0, -1.5] {
            for &a in &cases {
                #[allow(unsafe_code)]
                // SAFETY: FMA was detected above.
                let hw = unsafe { hardware_fma(a, s) };
                let em = fused_viewport(a, s);
                assert!(
                    hw.to_bits() == em.to_bits() || (hw.is_nan() && em.is_nan()),
                    "{a:e} {s}"
                );
            }
        }
    }

    #[test]
    fn small_masks_agree_with_the_edge_functions() {
        let mut rng = Rng(7);
        let vp = Viewport::new(40, 30);
        let mut covered = 0;
        for _ in 0..200_000 {
            let big = rng.next().is_multiple_of(4);
            let r = if big { 40.0 * 256.0 } else { 6.0 * 256.0 };
            let (cx, cy) = (rng.f(-256.0, 41.0 * 256.0), rng.f(-256.0, 31.0 * 256.0));
            let s: [[i32; 2]; 3] =
                std::array::from_fn(|_| [(cx + rng.f(-r, r)) as i32, (cy + rng.f(-r, r)) as i32]);
            let area = (s[1][0] as i64 - s[0][0] as i64) * (s[2][1] as i64 - s[0][1] as i64)
                - (s[1][1] as i64 - s[0][1] as i64) * (s[2][0] as i64 - s[0][0] as i64);
            if area == 0 {
                continue;
            }
            let mask = |c: Cover| match c {
                Cover::Empty => None,
                Cover::Nothing => Some((0, [0; 4], [[0; 2]; 3])),
                Cover::Pixels { v, bbox, mask, .. } => Some((mask, bbox, v)),
            };
            let a = mask(piece_cover::<false>(&vp, area, s));
            if avx2() {
                assert_eq!(a, mask(piece_cover::<true>(&vp, area, s)), "{s:?}");
            }
            let Some((m, [x0, y0, x1, y1], v)) = a else {
                continue;
            };
            if m == 0 {
                continue;
            }
            covered += 1;
            let e = Edge::triangle(&v);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let bit = m >> (8 * (y - y0) + (x - x0)) & 1 == 1;
                    assert_eq!(bit, e.iter().all(|e| e.eval(x, y) > 0), "{s:?} {x} {y}");
                }
            }
            // No bits outside the box.
            assert_eq!(m.checked_shr(8 * (y1 - y0 + 1) as u32).unwrap_or(0), 0);
            for dy in 0..=y1 - y0 {
                assert_eq!((m >> (8 * dy) & 0xff) >> (x1 - x0 + 1), 0);
            }
        }
        assert!(covered > 20_000, "{covered}");
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_planes_are_the_scalar_planes() {
        if !avx2() {
            return;
        }
        let mut rng = Rng(99);
        let clips = clip_positions();
        let vp = Viewport::new(1920, 1080);
        let mut some = 0;
        for n in 0..300_000 {
            let c: [Vec4; 3] = if n % 2 == 0 {
                triangle(&mut rng, &vp)
            } else {
                std::array::from_fn(|_| clips[(rng.next() % clips.len() as u64) as usize])
            };
            let (x, y) = (
                rng.f(0.0, 1920.0).floor() + 0.5,
                rng.f(0.0, 1080.0).floor() + 0.5,
            );
            let want = Planes::new(&vp, &c).map(|p| p.at(x, y));
            #[allow(unsafe_code)]
            // SAFETY: AVX2 was detected above.
            let got = unsafe { planes_at_avx2(&vp, c, x, y) };
            some += want.is_some() as u32;
            let bits = |p: Option<([[f32; 3]; 3], [f32; 3])>| {
                p.map(|(f, z)| (f.map(|r| r.map(f32::to_bits)), z.map(f32::to_bits)))
            };
            assert_eq!(bits(got), bits(want), "{c:?}");
        }
        assert!(some > 100_000, "{some}");
    }

    #[test]
    fn clipping_never_divides_by_non_positive_w() {
        let vp = Viewport::new(64, 64);
        // One vertex behind the eye.
        let c = [
            Vec4::new(0.0, 0.0, 0.5, 1.0),
            Vec4::new(1.0, 0.0, 0.5, 1.0),
            Vec4::new(0.0, 1.0, -3.0, -2.0),
        ];
        let mut pieces = vec![];
        let pre = c.map(|c| PreVertex::new(&vp, c));
        let (o, clipped) =
            setup_triangle(&vp, CullMode::None, 0, [0, 1, 2], c, pre, &mut |s, p| {
                pieces.push((*s, *p))
            });
        assert!(clipped);
        assert_eq!(o, Outcome::Drawn);
        for (_, p) in &pieces {
            for v in p.clip {
                assert!(v[3] > 0.0 && v[2] >= -v[3] * 1.000001, "{v:?}");
            }
            for b in p.bary {
                assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
        }
    }
}
