//! The fast traversal: one setup record walked over its bounding box (clipped
//! to a tile) in 8x8 blocks with whole-block reject and accept; per block row
//! of 8 pixels the edge functions (i32), the depth (early depth test) and the
//! perspective weights and varyings are evaluated as structure-of-arrays
//! lanes, gathered into a [`FragmentBlock`], shaded with
//! [`FragmentShader::shade_block`], quantised and written.
//!
//! The lane loops index fixed-size `[_; 8]` arrays on purpose: that is the
//! form LLVM vectorises (and the AVX2 build of the band, see the renderer,
//! vectorises 8 wide).
#![allow(clippy::needless_range_loop)]

use crate::depth::{depth_at, quantize_depth};
use crate::fragment::{BlockColor, BlockOutput, Fragment, FragmentBlock, FragmentShader, Vertex};
use crate::interp::ColorPlanes;
use crate::setup::{Edge, Setup};
use crate::state::{BlendMode, DepthFunc, RasterState};
use lumen_math::quantize;

mod block;
pub(crate) mod deferred;
mod lanes;
mod small;
pub(crate) use lanes::Lanes;
#[cfg(test)]
mod tests;

/// Side of the square pixel blocks of the traversal.
pub(crate) const BLOCK: u32 = 8;

/// The most fragments handed to [`FragmentShader::shade_block`] at once (one
/// 8x8 block of one triangle).
pub const BATCH: usize = (BLOCK * BLOCK) as usize;

/// Perspective-correct barycentrics from the plane values `f_i = b_i / w`:
/// `b_i = f_i / (f_0 + f_1 + f_2)` (one reciprocal). Where the sum is not
/// usable (zero or not finite, only possible in degenerate numeric cases)
/// the weights are `1/3` each.
#[inline]
pub(crate) fn perspective_weights(f0: f32, f1: f32, f2: f32) -> [f32; 3] {
    let inv = 1.0 / (f0 + f1 + f2);
    if inv.is_finite() {
        [f0 * inv, f1 * inv, f2 * inv]
    } else {
        [1.0 / 3.0; 3]
    }
}

/// Writes a shaded fragment's colour (quantised, or blended) and depth.
#[inline]
pub(crate) fn write_pixel(
    state: &RasterState,
    color: &mut [u8; 4],
    depth: &mut f32,
    frag_depth: f32,
    rgba: [f32; 4],
) {
    match state.blend {
        BlendMode::Replace => *color = rgba.map(quantize),
        BlendMode::SrcAlphaOver => {
            let a = lumen_math::clamp01(rgba[3]);
            let dst = *color;
            *color = std::array::from_fn(|k| {
                let s = lumen_math::clamp01(rgba[k]);
                quantize(s * a + dst[k] as f32 * (1.0 / 255.0) * (1.0 - a))
            });
        }
    }
    if state.depth_write {
        *depth = frag_depth;
    }
}

/// Lanes of one block row.
const L: usize = BLOCK as usize;

/// `v` clamped to `[0, 1]` exactly as `f32::clamp(v, 0.0, 1.0)` (NaN stays
/// NaN), written as two selects so that it vectorises, then quantised to
/// the 24-bit depth buffer ([`quantize_depth`]).
#[inline(always)]
fn clamp_depth(v: f32) -> f32 {
    let v = if v < 0.0 { 0.0 } else { v };
    quantize_depth(if v > 1.0 { 1.0 } else { v })
}

/// The depth test of 8 lanes as a bit mask (bit `i` = lane `i` passes).
#[inline(always)]
fn depth_mask(func: DepthFunc, z: &[f32; L], d: &[f32; L]) -> u32 {
    #[inline(always)]
    fn bits(f: impl Fn(f32, f32) -> bool, z: &[f32; L], d: &[f32; L]) -> u32 {
        let mut m = 0;
        for i in 0..L {
            m |= (f(z[i], d[i]) as u32) << i;
        }
        m
    }
    match func {
        DepthFunc::Never => 0,
        DepthFunc::Less => bits(|a, b| a < b, z, d),
        DepthFunc::Equal => bits(|a, b| a == b, z, d),
        DepthFunc::LessEqual => bits(|a, b| a <= b, z, d),
        DepthFunc::Greater => bits(|a, b| a > b, z, d),
        DepthFunc::NotEqual => bits(|a, b| a != b, z, d),
        DepthFunc::GreaterEqual => bits(|a, b| a >= b, z, d),
        DepthFunc::Always => (1 << L) - 1,
    }
}

/// [`quantize`] in a form that vectorises: `clamp` as two selects (NaN
/// gives 0, as [`lumen_math::clamp01`]), then `y = 255 v` in `[0, 255]`;
/// `t = y + 2^23` holds `y` rounded to an integer, ties to even, in its
/// low mantissa bits (no saturating float-to-int conversion, which does not
/// vectorise).
#[inline(always)]
fn quantize_lane(v: f32) -> u32 {
    const BIG: f32 = 8_388_608.0; // 2^23
    let v = if v > 0.0 { v } else { 0.0 };
    let v = if v < 1.0 { v } else { 1.0 };
    let t = v * 255.0 + BIG;
    t.to_bits() - BIG.to_bits()
}

/// 8 lanes of `a` starting at entry `a0` (`a0 <= BATCH - 8`).
#[inline(always)]
fn chunk_at<T>(a: &[T; BATCH], a0: usize) -> &[T; L] {
    a[a0..a0 + L].try_into().expect("a0 <= BATCH - L")
}

/// 8 lanes of `a` starting at entry `8 c` (`c < 8`).
#[inline(always)]
fn chunk<T>(a: &[T; BATCH], c: usize) -> &[T; L] {
    a[c * L..c * L + L].try_into().expect("c < BATCH / L")
}

/// A triangle whose colour the rasterizer writes itself ([`BlockColor`]
/// other than [`BlockColor::Shader`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Direct {
    /// Colour = varyings `k, k + 1, k + 2`, alpha 1.
    Varyings(usize),
    /// One packed RGBA8 colour.
    Constant(u32),
    /// Colour = varyings `k, k + 1, k + 2` interpolated as llvmpipe does
    /// ([`ColorPlanes`]; set by [`Band::raster`] for Gouraud triangles the
    /// clipper did not cut), alpha 1.
    Planes(ColorPlanes),
}

impl Direct {
    /// The band's form of `c` for `N` lanes and blend mode `blend`; `None`
    /// for the shader.
    #[inline]
    fn new<const N: usize>(c: BlockColor, blend: BlendMode) -> Option<Self> {
        match (c, blend) {
            (_, BlendMode::SrcAlphaOver) | (BlockColor::Shader, _) => None,
            (BlockColor::Varyings(k), _) => (k + 3 <= N).then_some(Self::Varyings(k)),
            (BlockColor::Constant(c), _) => {
                Some(Self::Constant(u32::from_le_bytes(c.map(quantize))))
            }
        }
    }

    /// The SIMD kernels' form: the constant, or the three colour lanes'
    /// setup from the triangle's `lanes`.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn kernel_colour<const N: usize>(self, lanes: &Lanes<N>) -> crate::kernels::Color {
        match self {
            Direct::Constant(c) => crate::kernels::Color::Constant(c),
            Direct::Planes(p) => crate::kernels::Color::Planes(p),
            Direct::Varyings(k) => crate::kernels::Color::Varyings {
                base: std::array::from_fn(|j| lanes.base[k + j]),
                d1: std::array::from_fn(|j| lanes.d1[k + j]),
                d2: std::array::from_fn(|j| lanes.d2[k + j]),
            },
        }
    }
}

/// The packed colour of [`ColorPlanes`] at pixel `(x, y)`, alpha 255.
#[inline(always)]
fn planes_packed(p: &ColorPlanes, x: u32, y: u32) -> u32 {
    let [r, g, b] = p.at(x as f32, y as f32);
    quantize_lane(r) | quantize_lane(g) << 8 | quantize_lane(b) << 16 | 0xFF00_0000
}

/// A small triangle's coverage mask ([`Setup::mask`]) restricted to the
/// inclusive pixel rectangle `r` (inside its bounding box): columns
/// `r[0]..=r[2]`, rows `r[1]..=r[3]`.
#[inline(always)]
fn clip_mask(s: &Setup, r: [u32; 4]) -> u64 {
    let (ox, oy) = (s.bbox[0] as u32, s.bbox[1] as u32);
    if r == [ox, oy, s.bbox[2] as u32, s.bbox[3] as u32] {
        return s.mask;
    }
    let cols = ((1u64 << (r[2] - r[0] + 1)) - 1) << (r[0] - ox);
    let row_mask = cols * 0x0101_0101_0101_0101;
    let rows_lo = 8 * (r[1] - oy);
    let rows_n = 8 * (r[3] - r[1] + 1);
    let rows = if rows_n >= 64 {
        u64::MAX
    } else {
        ((1u64 << rows_n) - 1) << rows_lo
    };
    s.mask & row_mask & rows
}

/// Packs quantised red, green and blue lanes with alpha 255.
#[inline(always)]
fn pack_rgb(r: &[f32; L], g: &[f32; L], b: &[f32; L]) -> [u32; L] {
    std::array::from_fn(|i| {
        quantize_lane(r[i]) | quantize_lane(g[i]) << 8 | quantize_lane(b[i]) << 16 | 0xFF00_0000
    })
}

/// The coverage of the rows of one block of [`Band::block`]: bit `i` of
/// byte `y` is lane `i` of row `y` (`y < rows <= 8`), set where
/// `w_0 | w_1 | w_2 >= 0` with `w_k = start[k] + i step_x[k] + y step_y[k]`
/// (wrapping i32: lanes past the rectangle may wrap, so lanes past
/// `last_col` are masked), i.e. every `E_k >= 1`. The portable form of
/// `kernels::block_cover_avx2` (same bits, tested).
#[inline(always)]
pub(crate) fn block_cover(
    start: [i32; 3],
    step_x: [i32; 3],
    step_y: [i32; 3],
    last_col: i64,
    rows: u32,
) -> u64 {
    let mut w: [[i32; L]; 3] = std::array::from_fn(|k| {
        std::array::from_fn(|i| start[k].wrapping_add(step_x[k].wrapping_mul(i as i32)))
    });
    let col: [i32; L] = std::array::from_fn(|i| if i as i64 <= last_col { 0 } else { -1 });
    let mut covers = 0u64;
    for y in 0..rows.min(8) {
        let mut cover = 0u64;
        for i in 0..L {
            let v = w[0][i] | w[1][i] | w[2][i] | col[i];
            cover |= u64::from(v >= 0) << i;
        }
        covers |= cover << (8 * y);
        for k in 0..3 {
            for wi in w[k].iter_mut() {
                *wi = wi.wrapping_add(step_y[k]);
            }
        }
    }
    covers
}

/// One pixel of a small triangle's coverage mask ([`Setup::mask`], bit
/// `8 dy + dx`): its position, buffer index within the band and clamped
/// window depth, evaluated at the offsets `(dx, dy)` from the bounding box
/// corner as [`Band::block`] evaluates them.
struct SmallPixel {
    p: usize,
    fx: f32,
    fy: f32,
    z: f32,
}

impl SmallPixel {
    #[inline(always)]
    fn new(s: &Setup, bit: u32, band_y0: u32, width: usize) -> Self {
        let (dx, dy) = (bit & 7, bit >> 3);
        let (x, y) = (s.bbox[0] as u32 + dx, s.bbox[1] as u32 + dy);
        let (fx, fy) = (dx as f32, dy as f32);
        Self {
            p: (y - band_y0) as usize * width + x as usize,
            fx,
            fy,
            z: clamp_depth(depth_at(&s.z, x as f32, y as f32)),
        }
    }

    /// The perspective-correct barycentrics here.
    #[inline(always)]
    fn weights(&self, s: &Setup) -> [f32; 3] {
        let (fx, fy) = (self.fx, self.fy);
        perspective_weights(
            (s.f[0][0] + s.f[0][2] * fy) + s.f[0][1] * fx,
            (s.f[1][0] + s.f[1][2] * fy) + s.f[1][1] * fx,
            (s.f[2][0] + s.f[2][2] * fy) + s.f[2][1] * fx,
        )
    }
}

/// A horizontal band of the target owned by one task: rows
/// `y0 .. y0 + color.len() / width`.
pub(crate) struct Band<'a, const N: usize, S> {
    pub state: &'a RasterState,
    pub vertices: &'a [Vertex<N>],
    pub shader: &'a S,
    pub width: usize,
    pub y0: u32,
    pub color: &'a mut [[u8; 4]],
    pub depth: &'a mut [f32],
    pub shaded: u64,
    /// The fragment buffers, lent by this thread's pool
    /// ([`crate::scratch`]).
    block: &'a mut FragmentBlock<N>,
    out: &'a mut BlockOutput,
    /// `pos[i]`: the buffer index (within the band) of block entry `i`.
    pos: &'a mut [u32; BATCH],
    /// Block entries that start a full row: 8 entries of 8 adjacent pixels
    /// (`runs[..nruns]`), written 8 lanes at a time; `in_run` has their bits.
    runs: [u8; L],
    nruns: usize,
    in_run: u64,
    /// Small triangles' fragments are gathered across triangles
    /// ([`FragmentShader::batches_triangles`]).
    batch: bool,
    /// The gathered fragments' depths are written already (gathered across
    /// triangles: written at the depth test).
    depth_written: bool,
    /// Use the AVX2 kernels (only set when the CPU has AVX2).
    pub simd: bool,
    /// Use the AVX-512 kernels (only set when the CPU has AVX-512F).
    pub avx512: bool,
    /// The colour and depth [`Band::clear_columns`] writes, if any.
    pub clear: Option<([u8; 4], f32)>,
    /// Half the target's width and height, for llvmpipe's window positions
    /// of Gouraud colours ([`ColorPlanes`]); `None` keeps lumen's weights.
    pub half: Option<[f32; 2]>,
    /// Interpolate the shader's varyings as llvmpipe does
    /// ([`FragmentShader::llvmpipe_varyings`]; only with [`Band::half`]).
    llvmpipe_varyings: bool,
    /// Tiles may defer their shading ([`Band::defer_shading`] on a batching
    /// band; see the `deferred` module).
    defer_allowed: bool,
    /// The current tile's shading is deferred to its end
    /// ([`Band::begin_tile`]).
    defer: bool,
    /// The current tile's inclusive pixel rectangle ([`Band::begin_tile`]).
    tile: [u32; 4],
    /// The visibility buffer of the current tile: entry
    /// `(y - tile_y0) * VIS_SIDE + (x - tile_x0)` holds `1 +` the index in
    /// [`Band::entries`] of the triangle whose fragment is the pixel's last
    /// to pass the depth test, 0 for none.
    vis: &'a mut [u32; VIS_LEN],
    /// What the deferred pass needs of each triangle with pixels in
    /// [`Band::vis`]: `entries[..nentries]`.
    entries: &'a mut [deferred::Entry<N>; deferred::ENTRIES],
    nentries: usize,
    /// `1 +` the entry of the triangle being rasterized, 0 before its first
    /// deferred pixel.
    entry: u32,
    /// The rectangle `[x0, y0, x1, y1]` holding the deferred pixels (empty:
    /// `x0 > x1`).
    vis_rect: [u32; 4],
    /// The fragments being flushed were counted at the depth test already
    /// (deferred shading): [`Band::flush`] does not count them again.
    resolving: bool,
}

/// Side of the visibility buffer of the deferred shading: one tile.
pub(crate) const VIS_SIDE: u32 = 64;

/// Entries of the visibility buffer.
pub(crate) const VIS_LEN: usize = (VIS_SIDE * VIS_SIDE) as usize;

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    // Eight borrowed pieces of one band: a struct of them would only
    // rename the arguments of this one internal constructor.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        state: &'a RasterState,
        vertices: &'a [Vertex<N>],
        shader: &'a S,
        width: usize,
        y0: u32,
        color: &'a mut [[u8; 4]],
        depth: &'a mut [f32],
        scratch: &'a mut crate::scratch::Scratch<N>,
    ) -> Self {
        Self {
            state,
            vertices,
            shader,
            width,
            y0,
            color,
            depth,
            shaded: 0,
            block: &mut scratch.block,
            out: &mut scratch.out,
            pos: &mut scratch.pos,
            runs: [0; L],
            nruns: 0,
            in_run: 0,
            batch: shader.batches_triangles() && state.blend == BlendMode::Replace,
            depth_written: false,
            simd: false,
            avx512: false,
            clear: None,
            half: None,
            llvmpipe_varyings: shader.llvmpipe_varyings(),
            defer_allowed: false,
            defer: false,
            tile: [0; 4],
            vis: &mut scratch.vis,
            entries: &mut scratch.entries,
            nentries: 0,
            entry: 0,
            vis_rect: deferred::EMPTY_RECT,
            resolving: false,
        }
    }

    /// Clears columns `x0..=x1` of every row of the band to
    /// [`Band::clear`], if set; called just before the tile of those
    /// columns is drawn, so that the tile's colour and depth (16 KiB each
    /// for a 64x64 tile) are in the first-level cache when its triangles
    /// write them. (Clearing the whole band first, 1 MiB at 1920 pixels a
    /// row, left the start of the band out of cache by the time it was
    /// drawn: the clear was a fifth of a full-screen Gouraud frame.)
    #[inline(always)]
    pub fn clear_columns(&mut self, x0: u32, x1: u32) {
        let Some((rgba, d)) = self.clear else {
            return;
        };
        let (x0, x1) = (x0 as usize, x1 as usize);
        if x0 > x1 || x1 >= self.width {
            return;
        }
        for (c, z) in self
            .color
            .chunks_exact_mut(self.width)
            .zip(self.depth.chunks_exact_mut(self.width))
        {
            c[x0..=x1].fill(rgba);
            z[x0..=x1].fill(d);
        }
    }

    /// Shades and writes the fragments still gathered; called once the
    /// band's last triangle is rasterized.
    #[inline(always)]
    pub fn finish(&mut self) {
        self.flush();
    }

    /// Depth test, shade and write one fragment (the scanline reference's
    /// per-pixel path).
    pub fn shade_one(&mut self, frag: &Fragment<N>) {
        let idx = (frag.y - self.y0) as usize * self.width + frag.x as usize;
        if !self.state.depth_func.test(frag.depth, self.depth[idx]) {
            return;
        }
        self.shaded += 1;
        if let Some(rgba) = self.shader.shade(frag) {
            write_pixel(
                self.state,
                &mut self.color[idx],
                &mut self.depth[idx],
                frag.depth,
                rgba,
            );
        }
    }

    /// Shades the gathered fragments and writes them: quantised colour
    /// (packed RGBA8) and depth for the kept ones, or the blend.
    #[inline(always)]
    fn flush(&mut self) {
        let n = self.block.len;
        if n == 0 {
            return;
        }
        if !self.resolving {
            self.shaded += n as u64;
        }
        self.shader.shade_block(self.block, self.out);
        let (b, o, pos) = (&*self.block, &*self.out, &*self.pos);
        match self.state.blend {
            BlendMode::Replace => {
                let mut packed = [0u32; BATCH];
                for c in 0..BATCH / L {
                    if c * L >= n {
                        break;
                    }
                    let (r, g) = (chunk(&o.rgba[0], c), chunk(&o.rgba[1], c));
                    let (bl, a) = (chunk(&o.rgba[2], c), chunk(&o.rgba[3], c));
                    let p: &mut [u32; L] = (&mut packed[c * L..c * L + L])
                        .try_into()
                        .expect("c < BATCH / L");
                    for i in 0..L {
                        p[i] = quantize_lane(r[i])
                            | quantize_lane(g[i]) << 8
                            | quantize_lane(bl[i]) << 16
                            | quantize_lane(a[i]) << 24;
                    }
                }
                let dw = self.state.depth_write && !self.depth_written;
                // Full rows: 8 lanes, a select against the old values.
                for &a in &self.runs[..self.nruns] {
                    let a = a as usize;
                    let p0 = pos[a] as usize;
                    let keep = chunk_at(&o.keep, a);
                    let new = chunk_at(&packed, a);
                    let c: &mut [[u8; 4]; L] = (&mut self.color[p0..p0 + L])
                        .try_into()
                        .expect("a full row has 8 pixels");
                    // All-ones where kept: bitwise selects vectorise.
                    let k: [u32; L] = std::array::from_fn(|i| (keep[i] as u32).wrapping_neg());
                    for i in 0..L {
                        let old = u32::from_le_bytes(c[i]);
                        c[i] = ((new[i] & k[i]) | (old & !k[i])).to_le_bytes();
                    }
                    if dw {
                        // Whole-array copies in and out: no aliasing question
                        // between the block and the buffer, so it vectorises.
                        let z: [f32; L] = *chunk_at(&b.depth, a);
                        let d: &mut [f32; L] = (&mut self.depth[p0..p0 + L])
                            .try_into()
                            .expect("a full row has 8 pixels");
                        let old: [f32; L] = *d;
                        *d = std::array::from_fn(|i| {
                            f32::from_bits((z[i].to_bits() & k[i]) | (old[i].to_bits() & !k[i]))
                        });
                    }
                }
                // The other entries one at a time.
                let all = if n >= BATCH {
                    u64::MAX
                } else {
                    (1u64 << n) - 1
                };
                let mut rest = all & !self.in_run;
                while rest != 0 {
                    let i = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    if o.keep[i] {
                        let p = pos[i] as usize;
                        self.color[p] = packed[i].to_le_bytes();
                        if dw {
                            self.depth[p] = b.depth[i];
                        }
                    }
                }
            }
            BlendMode::SrcAlphaOver => {
                for i in 0..n {
                    if o.keep[i] {
                        let p = pos[i] as usize;
                        let rgba = [o.rgba[0][i], o.rgba[1][i], o.rgba[2][i], o.rgba[3][i]];
                        write_pixel(
                            self.state,
                            &mut self.color[p],
                            &mut self.depth[p],
                            b.depth[i],
                            rgba,
                        );
                    }
                }
            }
        }
        self.block.len = 0;
        self.nruns = 0;
        self.in_run = 0;
        self.depth_written = false;
    }

    /// Rasterizes `s` within the inclusive pixel rectangle `clip`
    /// (`[x0, y0, x1, y1]`, inside this band).
    #[inline(always)]
    pub fn raster(&mut self, s: &Setup, clip: [u32; 4]) {
        let x0 = (s.bbox[0] as u32).max(clip[0]);
        let y0 = (s.bbox[1] as u32).max(clip[1]);
        let x1 = (s.bbox[2] as u32).min(clip[2]);
        let y1 = (s.bbox[3] as u32).min(clip[3]);
        if x0 > x1 || y0 > y1 {
            return;
        }
        let vs = self.vertices;
        let mut lanes = Lanes::new(
            [
                &vs[s.vidx[0] as usize].varyings,
                &vs[s.vidx[1] as usize].varyings,
                &vs[s.vidx[2] as usize].varyings,
            ],
            self.state.flat_mask,
            self.state.provoking_vertex.index(),
        );
        let mut direct =
            Direct::new::<N>(self.shader.block_color(s.front, s.prim), self.state.blend);
        if let (Some(Direct::Varyings(k)), Some(half)) = (direct, self.half)
            && (k >= 64 || self.state.flat_mask >> k & 0b111 == 0)
        {
            // Gouraud colour: interpolated as llvmpipe does (see
            // `crate::interp`), from the submitted vertices or, for a piece
            // of a clipped triangle, from the clipper's (`mesa_piece`).
            let v = s.vidx.map(|i| &vs[i as usize]);
            let clip = v.map(|v| v.clip.to_array());
            let rgb = v.map(|v| [v.varyings[k], v.varyings[k + 1], v.varyings[k + 2]]);
            // Emitted triangles have a negative snapped PNG area exactly
            // when they are counter-clockwise in GL (`setup::emit_piece`):
            // when they face front, or back under `FrontFace::Cw`.
            let swap = s.front == self.state.cw();
            if s.piece == 0 {
                direct = Some(Direct::Planes(ColorPlanes::new(clip, half, rgb, swap)));
            } else if let Some(p) = crate::clip::mesa_piece(clip, rgb, s.piece) {
                direct = Some(Direct::Planes(ColorPlanes::with_fused(
                    p.map(|v| v.0),
                    p.map(|v| v.2),
                    half,
                    p.map(|v| v.1),
                    swap,
                )));
            }
        }
        if let (None, true, Some(half)) = (direct, self.llvmpipe_varyings, self.half) {
            let v = s.vidx.map(|i| &vs[i as usize]);
            let swap = s.front == self.state.cw();
            lanes.set_llvmpipe_planes(v, self.state.flat_mask, half, swap, s.piece);
        }
        if direct.is_some() {
            // The deferred or gathered fragments are shaded and written
            // before a direct colour may write over their pixels.
            if self.nentries != 0 {
                self.resolve();
            } else if self.block.len > 0 {
                self.flush();
            }
        }
        // (A triangle's first deferred pixel makes its entry.)
        self.entry = 0;
        if s.mask != 0 {
            let m = clip_mask(s, [x0, y0, x1, y1]);
            match direct {
                None => self.small(s, &lanes, m),
                Some(d) => self.small_direct(s, &lanes, m, d),
            }
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(d) = direct
            && self.simd
            && self.triangle_direct(s, &lanes, [x0, y0, x1, y1], d)
        {
            return;
        }
        if direct.is_none() {
            if self.block.len > 0 {
                // Fragments gathered from small triangles go first.
                self.flush();
            }
            self.block.front_facing = s.front;
            self.block.primitive = s.prim;
        }
        let e = Edge::triangle(&s.v);
        if x1 - x0 < BLOCK && y1 - y0 < BLOCK {
            // Small: the whole rectangle is one block (one shading batch).
            self.block(s, &e, &lanes, [x0, y0, x1, y1], direct);
            return;
        }
        let mut by = y0 - y0 % BLOCK;
        while by <= y1 {
            let ry0 = by.max(y0);
            let ry1 = (by + BLOCK - 1).min(y1);
            let mut bx = x0 - x0 % BLOCK;
            while bx <= x1 {
                let rx0 = bx.max(x0);
                let rx1 = (bx + BLOCK - 1).min(x1);
                self.block(s, &e, &lanes, [rx0, ry0, rx1, ry1], direct);
                bx += BLOCK;
            }
            by += BLOCK;
        }
    }
}
