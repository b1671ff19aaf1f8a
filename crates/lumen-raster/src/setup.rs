//! Triangle setup: validation, trivial reject, facing and culling, homogeneous
//! clipping, projection, 1/256-pixel snapping, bounding boxes, integer edge
//! functions and the interpolation planes.

use crate::clip::{MESA_MAX_POLY, MesaVert, clip_mask, clip_plane, window_unfused};
use crate::depth::{llvmpipe_plane, window_position};
use crate::fragment::Vertex;
use crate::state::CullMode;
use glam::Vec4;

mod cover;
mod group;
mod planes;
#[cfg(test)]
mod tests;
mod viewport;

use cover::*;
pub(crate) use group::{GROUP, culled_group};
use planes::*;
pub(crate) use viewport::*;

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
    /// Front-facing: counter-clockwise in GL window coordinates, or
    /// clockwise under [`FrontFace::Cw`](crate::FrontFace::Cw).
    pub front: bool,
    /// For a small triangle (bounding box of at most [`SMALL_AREA`] pixels,
    /// at most 8 a side) the pixels it covers: bit `8 dy + dx` is pixel
    /// `(x0 + dx, y0 + dy)`; never 0 (such triangles are not emitted). 0 for
    /// the others, which are traversed in blocks.
    pub mask: u64,
    /// 0 for a triangle the clipper did not cut; for a piece of the
    /// clipper's polygon `a_0 .. a_n-1`, its `k` (the piece is the fan
    /// triangle `a_0, a_k, a_k+1`), with which [`crate::clip::mesa_piece`]
    /// rebuilds its vertices (see `crate::interp`).
    pub piece: u8,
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
    #[inline(always)]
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
    /// Whether the vertex is outside a plane of the view volume (Mesa's
    /// clip test: `x > w`, `x < -w`, likewise `y` and `z`).
    #[inline(always)]
    pub fn outside_view(&self) -> bool {
        self.code & OUT_VIEW != 0
    }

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
        piece: 0,
    }
}

/// Checks one piece (three clip positions with `w > 0` and their snapped
/// positions `s`): its facing is the sign of its snapped area, as
/// llvmpipe's triangle setup decides it (`triangle_both`, `triangle_cw`,
/// `triangle_ccw` in `lp_setup_tri.c`: the fixed-point area alone, so a
/// sliver that snapping turned over is drawn as the other face, not
/// dropped); `cull` culls by that facing, and a piece of a clipped
/// triangle (`piece > 0`) also by the draw module's float determinant.
/// Then computes its bounding box
/// and planes and calls `emit`. Returns [`Outcome::Drawn`] when emitted
/// (or covering no pixel), [`Outcome::Culled`] or [`Outcome::Empty`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn emit_piece(
    vp: &Viewport,
    planes: &mut LazyPlanes,
    prim: u32,
    vidx: [u32; 3],
    cull: CullMode,
    cw: bool,
    clip: [[f32; 4]; 3],
    bary: [[f64; 3]; 3],
    s: [[i32; 2]; 3],
    win: [[f32; 3]; 3],
    piece: u8,
    pipeline: bool,
    emit: &mut impl FnMut(&Setup, &Piece),
) -> Outcome {
    let area = (s[1][0] as i64 - s[0][0] as i64) * (s[2][1] as i64 - s[0][1] as i64)
        - (s[1][1] as i64 - s[0][1] as i64) * (s[2][0] as i64 - s[0][0] as i64);
    if area == 0 {
        return Outcome::Empty;
    }
    // Front faces are CCW in GL window coordinates: negative area in PNG ones.
    let front = area < 0;
    let culls = |front: bool| match cull {
        CullMode::Back => !front,
        CullMode::Front => front,
        CullMode::None => false,
    };
    if culls(front) {
        return Outcome::Culled;
    }
    if (piece != 0 || pipeline) && cull != CullMode::None {
        // A piece of a clipped triangle, and any triangle of a draw segment
        // with a clipped vertex (`pipeline`, see `crate::segments`), passes
        // the draw module's cull stage first (`draw_pipe_cull.c`, after the
        // clipper when culling is on): the f32 `det = e_x f_y - e_y f_x` of
        // its window positions,
        // `e = v0 - v2`, `f = v1 - v2`, negative for a front face; a zero
        // determinant drops it.
        let (ex, ey) = (win[0][0] - win[2][0], win[0][1] - win[2][1]);
        let (fx, fy) = (win[1][0] - win[2][0], win[1][1] - win[2][1]);
        let det = ex * fy - ey * fx;
        if det == 0.0 || det.is_nan() {
            return Outcome::Empty;
        }
        if culls(det < 0.0) {
            return Outcome::Culled;
        }
    }
    let (v, bbox, mask, order) = match piece_cover::<false>(vp, area, s) {
        Cover::Empty => return Outcome::Empty,
        Cover::Nothing => return Outcome::Drawn,
        Cover::Pixels {
            v,
            bbox,
            mask,
            order,
        } => (v, bbox, mask, order),
    };
    let Some(p) = planes.get(vp) else {
        return Outcome::Empty;
    };
    let mut setup = record(p, prim, vidx, front != cw, v, bbox, mask);
    setup.z = llvmpipe_plane(win, area);
    setup.piece = piece;
    let piece = Piece {
        clip: [clip[order[0]], clip[order[1]], clip[order[2]]],
        bary: [bary[order[0]], bary[order[1]], bary[order[2]]],
    };
    emit(&setup, &piece);
    Outcome::Drawn
}

/// The facing of a triangle from its snapped area, when that decides it.
///
/// For three vertices needing no clipping and near the screen (no
/// [`NOT_NEAR`]: `0 < w <= 2^64`, `|x|, |y| <= 4 w`), with snapped positions
/// `S_i` and (twice the) snapped PNG area `A = (S_1 - S_0) x (S_2 - S_0)`,
/// returns `Some(A < 0)` (front) exactly when `|A| > E + M`; then the f64
/// `det[x y w]` has the same nonzero sign, so the triangle's planes exist
/// and [`setup_triangle`] (whose facing is the snapped area's) decides the
/// same. `None`: use [`setup_triangle`].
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
/// [`Fast::General`]. `cull` is the culling by winding
/// (`RasterState::winding_cull`) and `cw` whether clockwise triangles face
/// front (the record's `front`). `clip` gives the clip positions, only
/// read when the triangle covers a pixel (for its planes). `SIMD`: for the
/// AVX2 build only (the same results).
#[inline(always)]
pub(crate) fn setup_fast<const SIMD: bool>(
    vp: &Viewport,
    cull: CullMode,
    cw: bool,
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
            // Written out rather than `clip.map(..)`: `array::map` is not
            // inlined into the AVX2 + FMA build, and compiled without FMA its
            // `mul_add`s are calls to the software `fmaf` (the same bits,
            // several times the instructions).
            let wp = |c: Vec4| window_position(c.to_array(), vp.half_w, vp.half_h, true);
            let win = [wp(clip[0]), wp(clip[1]), wp(clip[2])];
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
                        front: front != cw,
                        mask,
                        piece: 0,
                    }),
                };
            }
            match Planes::new(vp, &clip) {
                None => Fast::Done(Outcome::Empty),
                Some(p) => {
                    let mut s = record(&p, prim, vidx, front != cw, v, bbox, mask);
                    s.z = llvmpipe_plane(win, area);
                    Fast::Record(s)
                }
            }
        }
    }
}

/// Sets up submitted triangle `prim` with vertex indices `vidx` and clip
/// positions `c`, calling `emit` for each piece to rasterize (one, or a fan
/// of several when clipping was needed). Returns the outcome and whether the
/// clipper ran.
///
/// Order: non-finite positions are invalid; a triangle with all three
/// vertices outside one view-volume plane is outside. Triangles with a
/// vertex beyond the near plane (`z < -w`), the far plane (`z > w`), at
/// `w <= 1e-30`, or beyond the guard band are clipped in homogeneous space
/// against those planes (never dividing by `w <= 0`) and the polygon is cut
/// into a fan. Each piece is snapped; its winding is the sign of its
/// snapped area (negative in PNG coordinates = CCW in GL window
/// coordinates), by which `cull` (the culling by winding,
/// `RasterState::winding_cull`) culls it; it faces front when it is CCW
/// and `cw` is false or CW and `cw` is true. A piece of zero snapped area is
/// empty. With `pipeline` (the triangle's draw segment has a clipped vertex,
/// see `crate::segments`) an unclipped triangle is culled by the draw
/// module's `f32` determinant first, as every piece of a clipped one is. The outcome is drawn if a piece was, else culled if a piece was,
/// else empty.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn setup_triangle(
    vp: &Viewport,
    cull: CullMode,
    cw: bool,
    prim: u32,
    vidx: [u32; 3],
    c: [Vec4; 3],
    pre: [PreVertex; 3],
    pipeline: bool,
    emit: &mut impl FnMut(&Setup, &Piece),
) -> (Outcome, bool) {
    let (o0, o1, o2) = (pre[0].code, pre[1].code, pre[2].code);
    if (o0 | o1 | o2) & NON_FINITE != 0 {
        return (Outcome::Invalid, false);
    }
    if o0 & o1 & o2 & OUT_VIEW != 0 {
        return (Outcome::Outside, false);
    }
    // The facing is each piece's snapped area's (`emit_piece`): a
    // triangle is culled or drawn as llvmpipe's setup sees it.
    let mut planes = LazyPlanes {
        clip: c,
        planes: None,
    };
    let any = o0 | o1 | o2;
    const ID: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if any & NEEDS_CLIP == 0 {
        let clip = c.map(|v| v.to_array());
        let snapped = [pre[0].fixed, pre[1].fixed, pre[2].fixed];
        // Written out, not `clip.map(..)` (see `setup_fast`).
        let wp = |p: [f32; 4]| window_position(p, vp.half_w, vp.half_h, true);
        let win = [wp(clip[0]), wp(clip[1]), wp(clip[2])];
        let outcome = emit_piece(
            vp,
            &mut planes,
            prim,
            vidx,
            cull,
            cw,
            clip,
            ID,
            snapped,
            win,
            0,
            pipeline,
            emit,
        );
        return (outcome, false);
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
            c: [0.0; 3],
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
    let (mut drawn, mut culled) = (false, false);
    for k in 1..n - 1 {
        let clip = [to_clip(&a[0]), to_clip(&a[k]), to_clip(&a[k + 1])];
        let bary = [a[0].b, a[k].b, a[k + 1].b];
        let snapped = [snap_of(&a[0]), snap_of(&a[k]), snap_of(&a[k + 1])];
        // The draw module emits the piece as (a_k, a_k+1, a_0) (the last
        // vertex provoking); its own vertices have the LLVM (fused) window
        // positions, the clipper's new ones the C (unfused) ones.
        let win_of = |v: &MesaVert| window_position(v.p, vp.half_w, vp.half_h, v.fixed.is_some());
        let win = [win_of(&a[k]), win_of(&a[k + 1]), win_of(&a[0])];
        match emit_piece(
            vp,
            &mut planes,
            prim,
            vidx,
            cull,
            cw,
            clip,
            bary,
            snapped,
            win,
            k as u8,
            pipeline,
            emit,
        ) {
            Outcome::Drawn => drawn = true,
            Outcome::Culled => culled = true,
            _ => {}
        }
    }
    let outcome = if drawn {
        Outcome::Drawn
    } else if culled {
        Outcome::Culled
    } else {
        Outcome::Empty
    };
    (outcome, true)
}
