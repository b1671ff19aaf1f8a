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
use crate::setup::{Edge, Setup};
use crate::state::{BlendMode, DepthFunc, RasterState};
use lumen_math::quantize;

/// Side of the square pixel blocks of the traversal.
pub(crate) const BLOCK: u32 = 8;

/// The most fragments handed to [`FragmentShader::shade_block`] at once (one
/// 8x8 block of one triangle).
pub const BATCH: usize = (BLOCK * BLOCK) as usize;

/// The per-triangle varying setup: `a = base + b1 d1 + b2 d2` per lane, with
/// `base = a_0`, `d1 = a_1 - a_0`, `d2 = a_2 - a_0`, which is
/// `b0 a0 + b1 a1 + b2 a2` for `b0 + b1 + b2 = 1` and reproduces a constant
/// lane exactly. Flat lanes get `base` = the provoking vertex's value and
/// `d1 = d2 = 0`.
#[derive(Clone, Copy)]
pub(crate) struct Lanes<const N: usize> {
    base: [f32; N],
    d1: [f32; N],
    d2: [f32; N],
}

impl<const N: usize> Lanes<N> {
    #[inline]
    pub fn new(v: [&[f32; N]; 3], flat_mask: u64, provoking: usize) -> Self {
        let mut base = *v[0];
        let mut d1 = [0.0; N];
        let mut d2 = [0.0; N];
        for k in 0..N {
            if k < 64 && flat_mask >> k & 1 == 1 {
                base[k] = v[provoking][k];
            } else {
                d1[k] = v[1][k] - v[0][k];
                d2[k] = v[2][k] - v[0][k];
            }
        }
        Self { base, d1, d2 }
    }

    #[inline]
    pub fn eval(&self, b1: f32, b2: f32) -> [f32; N] {
        std::array::from_fn(|k| self.base[k] + b1 * self.d1[k] + b2 * self.d2[k])
    }
}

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

/// `floor(255 clamp(v) + 0.5)` ([`quantize`]) in a form that vectorises:
/// `clamp` as two selects (NaN gives 0, as [`lumen_math::clamp01`]), then
/// `y = 255 v + 0.5` in `[0.5, 255.5]`; `t = y + 2^23` holds `round(y)`
/// (ties to even) in its low mantissa bits, and subtracting 1 where
/// `round(y) > y` gives `floor(y)`: exactly the truncating cast of
/// [`quantize`], without the saturating float-to-int conversion that does
/// not vectorise.
#[inline(always)]
fn quantize_lane(v: f32) -> u32 {
    const BIG: f32 = 8_388_608.0; // 2^23
    let v = if v > 0.0 { v } else { 0.0 };
    let v = if v < 1.0 { v } else { 1.0 };
    let y = v * 255.0 + 0.5;
    let t = y + BIG;
    let rounded = t - BIG;
    (t.to_bits() - BIG.to_bits()) - (rounded > y) as u32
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
            Direct::Varyings(k) => crate::kernels::Color::Varyings {
                base: std::array::from_fn(|j| lanes.base[k + j]),
                d1: std::array::from_fn(|j| lanes.d1[k + j]),
                d2: std::array::from_fn(|j| lanes.d2[k + j]),
            },
        }
    }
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
}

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
        self.shaded += n as u64;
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
        let lanes = Lanes::new(
            [
                &vs[s.vidx[0] as usize].varyings,
                &vs[s.vidx[1] as usize].varyings,
                &vs[s.vidx[2] as usize].varyings,
            ],
            self.state.flat_mask,
            self.state.provoking_vertex.index(),
        );
        let direct = Direct::new::<N>(self.shader.block_color(s.front, s.prim), self.state.blend);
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

    /// A small triangle: the pixels `m` of its coverage mask
    /// ([`Setup::mask`], clipped by [`clip_mask`]), one at a time, with the
    /// values of [`Band::block`] (the same operations on the same offsets
    /// from the bounding box corner). Gathered with the fragments of earlier
    /// small triangles when the band batches ([`Band::batch`]), else shaded
    /// at once.
    #[inline(always)]
    fn small(&mut self, s: &Setup, lanes: &Lanes<N>, mut m: u64) {
        if self.batch
            && self.block.len > 0
            && (self.block.front_facing != s.front
                || self.block.len + m.count_ones() as usize > BATCH)
        {
            self.flush();
        }
        self.block.front_facing = s.front;
        self.block.primitive = s.prim;
        // Gathering across triangles: the depth is written at the test, so
        // that the next triangle's test sees it.
        let early = self.batch && self.state.depth_write;
        let func = self.state.depth_func;
        let blk = &mut *self.block;
        let mut n = blk.len;
        let (bx, by) = (s.bbox[0] as u32, s.bbox[1] as u32);
        // Eight pixels of the mask at a time, in bit order: their depths,
        // weights and varyings in lane loops (vectorised in the AVX2 build
        // of the traversal), the same operations on the same offsets as
        // `SmallPixel` and `Band::block`, so the same bits; then the
        // passing ones appended to the block. The pixels of one triangle
        // are distinct, so testing a group before writing its depths is
        // the same as one at a time.
        while m != 0 {
            let mut bits = [0u32; L];
            let mut count = 0;
            while m != 0 && count < L {
                bits[count] = m.trailing_zeros();
                m &= m - 1;
                count += 1;
            }
            // Lanes past `count` repeat the first pixel (inside the band),
            // so every lane's position is a valid one; they are never kept.
            let first = bits[0];
            bits[count..].fill(first);
            let fx: [f32; L] = std::array::from_fn(|i| (bits[i] & 7) as f32);
            let fy: [f32; L] = std::array::from_fn(|i| (bits[i] >> 3) as f32);
            // llvmpipe's depth plane at the pixel, as `SmallPixel::new`.
            let z: [f32; L] = std::array::from_fn(|i| {
                let (x, y) = (bx + (bits[i] & 7), by + (bits[i] >> 3));
                clamp_depth(depth_at(&s.z, x as f32, y as f32))
            });
            let p: [usize; L] = std::array::from_fn(|i| {
                (by + (bits[i] >> 3) - self.y0) as usize * self.width
                    + (bx + (bits[i] & 7)) as usize
            });
            let mut pass = 0u32;
            for i in 0..count {
                pass |= u32::from(func.test(z[i], self.depth[p[i]])) << i;
            }
            if pass == 0 {
                continue;
            }
            let f: [[f32; L]; 3] = std::array::from_fn(|j| {
                std::array::from_fn(|i| (s.f[j][0] + s.f[j][2] * fy[i]) + s.f[j][1] * fx[i])
            });
            let mut b = [[0.0f32; L]; 3];
            for i in 0..L {
                let w = perspective_weights(f[0][i], f[1][i], f[2][i]);
                (b[0][i], b[1][i], b[2][i]) = (w[0], w[1], w[2]);
            }
            let v: [[f32; L]; N] = std::array::from_fn(|k| {
                std::array::from_fn(|i| {
                    lanes.base[k] + b[1][i] * lanes.d1[k] + b[2][i] * lanes.d2[k]
                })
            });
            while pass != 0 {
                let i = pass.trailing_zeros() as usize;
                pass &= pass - 1;
                if early {
                    self.depth[p[i]] = z[i];
                }
                blk.x[n] = bx + (bits[i] & 7);
                blk.y[n] = by + (bits[i] >> 3);
                blk.depth[n] = z[i];
                for k in 0..N {
                    blk.varyings[k][n] = v[k][i];
                }
                for j in 0..3 {
                    blk.barycentric[j][n] = b[j][i];
                }
                self.pos[n] = p[i] as u32;
                n += 1;
            }
        }
        blk.len = n;
        // (Only with gathered fragments: the flush resets it.)
        self.depth_written |= early && n > 0;
        if !self.batch {
            self.flush();
        }
    }

    /// [`Band::small`] with the colour written directly ([`Direct`]): the
    /// same depth, weights and varyings, no block.
    #[inline(always)]
    fn small_direct(&mut self, s: &Setup, lanes: &Lanes<N>, mut m: u64, direct: Direct) {
        let func = self.state.depth_func;
        let dw = self.state.depth_write;
        while m != 0 {
            let bit = m.trailing_zeros();
            m &= m - 1;
            let px = SmallPixel::new(s, bit, self.y0, self.width);
            let (p, z) = (px.p, px.z);
            if !func.test(z, self.depth[p]) {
                continue;
            }
            self.shaded += 1;
            let c = match direct {
                Direct::Constant(c) => c,
                Direct::Varyings(k) => {
                    let b = px.weights(s);
                    let v = |j: usize| {
                        quantize_lane(
                            lanes.base[k + j] + b[1] * lanes.d1[k + j] + b[2] * lanes.d2[k + j],
                        )
                    };
                    v(0) | v(1) << 8 | v(2) << 16 | 0xFF00_0000
                }
            };
            self.color[p] = c.to_le_bytes();
            if dw {
                self.depth[p] = z;
            }
        }
    }

    /// One block, the inclusive rectangle `r` of at most 8x8 pixels:
    /// whole-block reject from the edge functions' extremes over its corners,
    /// edges wholly inside dropped (whole-block accept), then the rows.
    ///
    /// An edge that crosses the block takes values in `[min, max]` of its
    /// corners there, so `E - 1` fits an i32 whenever those do (always but
    /// for triangles hundreds of thousands of pixels across, which take
    /// [`Band::block_wide`]). Pixel `i` of a row is covered iff
    /// `(E_0 - 1) | (E_1 - 1) | (E_2 - 1) >= 0`, i.e. every `E_k >= 1`.
    #[inline(always)]
    fn block(
        &mut self,
        s: &Setup,
        e: &[Edge; 3],
        lanes: &Lanes<N>,
        r: [u32; 4],
        direct: Option<Direct>,
    ) {
        let (bx, by) = (r[0] as i64, r[1] as i64);
        let (sx, sy) = ((r[2] - r[0]) as i64, (r[3] - r[1]) as i64);
        let mut start = [0i32; 3];
        let mut step_x = [0i32; 3];
        let mut step_y = [0i32; 3];
        for k in 0..3 {
            let v = e[k].eval(bx, by);
            let max = v + e[k].a.max(0) * sx + e[k].b.max(0) * sy;
            if max <= 0 {
                return;
            }
            let min = v + e[k].a.min(0) * sx + e[k].b.min(0) * sy;
            if min > 0 {
                continue;
            }
            if min <= i32::MIN as i64 || max > i32::MAX as i64 {
                return self.block_wide(s, e, lanes, r);
            }
            start[k] = (v - 1) as i32;
            // |a|, |b| <= 2^29 (edge vectors within the guard band).
            step_x[k] = e[k].a as i32;
            step_y[k] = e[k].b as i32;
        }
        let contiguous = r[0] as usize + L <= self.width;
        #[cfg(target_arch = "x86_64")]
        if let Some(d) = direct
            && self.simd
            && contiguous
        {
            let colour = d.kernel_colour(lanes);
            let (ox, oy) = (s.bbox[0] as u32, s.bbox[1] as u32);
            let at = (r[1] - self.y0) as usize * self.width + r[0] as usize;
            let blk = crate::kernels::DirectBlock {
                color: &mut self.color[at..],
                depth: &mut self.depth[at..],
                width: self.width,
                rows: r[3] - r[1] + 1,
                start,
                step_x,
                step_y,
                last_col: sx as u32,
                z: s.z,
                f: s.f,
                fx0: (r[0] - ox) as f32,
                fy0: (r[1] - oy) as f32,
                px0: r[0] as f32,
                py0: r[1] as f32,
                func: self.state.depth_func,
                depth_write: self.state.depth_write,
                colour,
            };
            // SAFETY: `simd` is only set when the CPU has AVX2 (see
            // `Renderer::with_simd`).
            #[allow(unsafe_code)]
            if let Some(n) = unsafe { crate::kernels::block_avx2(blk) } {
                self.shaded += u64::from(n);
                return;
            }
        }
        // The coverage of every row (byte y - r[1]), 8 lanes at a time in
        // the AVX2 build.
        let rows = r[3] - r[1] + 1;
        #[cfg(target_arch = "x86_64")]
        let covers = if self.simd {
            // SAFETY: `simd` is only set when the CPU has AVX2 (see
            // `Renderer::with_simd`).
            #[allow(unsafe_code)]
            unsafe {
                crate::kernels::block_cover_avx2(start, step_x, step_y, sx as u32, rows)
            }
        } else {
            block_cover(start, step_x, step_y, sx, rows)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let covers = block_cover(start, step_x, step_y, sx, rows);
        let func = self.state.depth_func;
        let (ox, oy) = (s.bbox[0] as u32, s.bbox[1] as u32);
        let fx: [f32; L] = std::array::from_fn(|i| (r[0] - ox + i as u32) as f32);
        let xs: [u32; L] = std::array::from_fn(|i| r[0] + i as u32);
        for y in r[1]..=r[3] {
            let cover = (covers >> (8 * (y - r[1]))) as u32 & 0xFF;
            if cover == 0 {
                continue;
            }
            let row = (y - self.y0) as usize * self.width + r[0] as usize;
            let fy = (y - oy) as f32;
            let z: [f32; L] =
                std::array::from_fn(|i| clamp_depth(depth_at(&s.z, xs[i] as f32, y as f32)));
            let mut d = [0.0f32; L];
            if contiguous {
                d.copy_from_slice(&self.depth[row..row + L]);
            } else {
                for (i, di) in d.iter_mut().enumerate().take(sx as usize + 1) {
                    *di = self.depth[row + i];
                }
            }
            let m = cover & depth_mask(func, &z, &d);
            if m == 0 {
                continue;
            }
            let f0r = s.f[0][0] + s.f[0][2] * fy;
            let f1r = s.f[1][0] + s.f[1][2] * fy;
            let f2r = s.f[2][0] + s.f[2][2] * fy;
            if let Some(direct) = direct {
                let packed = match direct {
                    Direct::Constant(c) => [c; L],
                    Direct::Varyings(k) => {
                        let mut b1 = [0.0f32; L];
                        let mut b2 = [0.0f32; L];
                        for i in 0..L {
                            let w = perspective_weights(
                                f0r + s.f[0][1] * fx[i],
                                f1r + s.f[1][1] * fx[i],
                                f2r + s.f[2][1] * fx[i],
                            );
                            b1[i] = w[1];
                            b2[i] = w[2];
                        }
                        let ch = |j: usize| -> [f32; L] {
                            let (a, d1, d2) = (lanes.base[k + j], lanes.d1[k + j], lanes.d2[k + j]);
                            std::array::from_fn(|i| a + b1[i] * d1 + b2[i] * d2)
                        };
                        pack_rgb(&ch(0), &ch(1), &ch(2))
                    }
                };
                self.shaded += m.count_ones() as u64;
                self.write_row(row, m, &packed, &z, contiguous);
                continue;
            }
            let mut b = [[0.0f32; L]; 3];
            for i in 0..L {
                let w = perspective_weights(
                    f0r + s.f[0][1] * fx[i],
                    f1r + s.f[1][1] * fx[i],
                    f2r + s.f[2][1] * fx[i],
                );
                b[0][i] = w[0];
                b[1][i] = w[1];
                b[2][i] = w[2];
            }
            let blk = &mut *self.block;
            let at = blk.len;
            // All 8 lanes are written, then the covered ones moved down.
            let dst = at..at + L;
            blk.x[dst.clone()].copy_from_slice(&xs);
            blk.y[dst.clone()].fill(y);
            blk.depth[dst.clone()].copy_from_slice(&z);
            for j in 0..3 {
                blk.barycentric[j][dst.clone()].copy_from_slice(&b[j]);
            }
            for k in 0..N {
                let lane: [f32; L] = std::array::from_fn(|i| {
                    lanes.base[k] + b[1][i] * lanes.d1[k] + b[2][i] * lanes.d2[k]
                });
                blk.varyings[k][dst.clone()].copy_from_slice(&lane);
            }
            let pos: [u32; L] = std::array::from_fn(|i| (row + i) as u32);
            self.pos[dst].copy_from_slice(&pos);
            if m == (1 << L) - 1 {
                blk.len = at + L;
                self.runs[self.nruns] = at as u8;
                self.nruns += 1;
                self.in_run |= 0xFF << at;
            } else {
                let mut n = at;
                let mut bits = m;
                while bits != 0 {
                    let i = at + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    blk.x[n] = blk.x[i];
                    blk.depth[n] = blk.depth[i];
                    for j in 0..3 {
                        blk.barycentric[j][n] = blk.barycentric[j][i];
                    }
                    for k in 0..N {
                        blk.varyings[k][n] = blk.varyings[k][i];
                    }
                    self.pos[n] = self.pos[i];
                    n += 1;
                }
                blk.len = n;
            }
        }
        if direct.is_none() {
            self.flush();
        }
    }

    /// A direct-colour triangle within the rectangle `r` by the AVX2 row
    /// walker ([`crate::kernels::triangle_avx2`]); `false` (nothing done) where its
    /// edge functions over `r` do not fit i32 lanes or the band is too
    /// narrow, for [`Band::block`] to take over.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn triangle_direct(&mut self, s: &Setup, lanes: &Lanes<N>, r: [u32; 4], d: Direct) -> bool {
        let e = Edge::triangle(&s.v);
        let (sx, sy) = ((r[2] - r[0]) as i64, (r[3] - r[1]) as i64);
        let mut start = [0i32; 3];
        for k in 0..3 {
            let v = e[k].eval(r[0] as i64, r[1] as i64);
            let max = v + e[k].a.max(0) * sx + e[k].b.max(0) * sy;
            if max <= 0 {
                return true; // the rectangle is outside this edge
            }
            let min = v + e[k].a.min(0) * sx + e[k].b.min(0) * sy;
            if min <= i32::MIN as i64 || max > i32::MAX as i64 {
                return false;
            }
            start[k] = (v - 1) as i32;
        }
        let colour = d.kernel_colour(lanes);
        let t = crate::kernels::DirectTri {
            color: &mut *self.color,
            depth: &mut *self.depth,
            width: self.width,
            band_y0: self.y0,
            rect: r,
            // |a|, |b| <= 2^29 (edge vectors within the guard band).
            a: std::array::from_fn(|k| e[k].a as i32),
            b: std::array::from_fn(|k| e[k].b as i32),
            start,
            origin: [s.bbox[0] as u32, s.bbox[1] as u32],
            z: s.z,
            f: s.f,
            func: self.state.depth_func,
            depth_write: self.state.depth_write,
            colour,
        };
        // SAFETY: `simd` is only set when the CPU has AVX2 and `avx512`
        // only when it has AVX-512F (see `Renderer::with_simd` and
        // `Renderer::with_avx512`).
        #[allow(unsafe_code)]
        let done = if self.avx512 {
            unsafe { crate::kernels::triangle_avx512(t) }
        } else {
            unsafe { crate::kernels::triangle_avx2(t) }
        };
        match done {
            Some(n) => {
                self.shaded += u64::from(n);
                true
            }
            None => false,
        }
    }

    /// Writes the packed colours and depths of the lanes `m` of a block row
    /// starting at buffer index `row` (the direct colour paths);
    /// `contiguous`: all 8 lanes lie inside the row.
    #[inline(always)]
    fn write_row(&mut self, row: usize, m: u32, packed: &[u32; L], z: &[f32; L], contiguous: bool) {
        let dw = self.state.depth_write;
        if contiguous {
            // All-ones where written: bitwise selects vectorise.
            let k: [u32; L] = std::array::from_fn(|i| 0u32.wrapping_sub(m >> i & 1));
            let c: &mut [[u8; 4]; L] = (&mut self.color[row..row + L])
                .try_into()
                .expect("a contiguous row has 8 pixels");
            for i in 0..L {
                let old = u32::from_le_bytes(c[i]);
                c[i] = ((packed[i] & k[i]) | (old & !k[i])).to_le_bytes();
            }
            if dw {
                let d: &mut [f32; L] = (&mut self.depth[row..row + L])
                    .try_into()
                    .expect("a contiguous row has 8 pixels");
                let old: [f32; L] = *d;
                *d = std::array::from_fn(|i| {
                    f32::from_bits((z[i].to_bits() & k[i]) | (old[i].to_bits() & !k[i]))
                });
            }
        } else {
            let mut bits = m;
            while bits != 0 {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                self.color[row + i] = packed[i].to_le_bytes();
                if dw {
                    self.depth[row + i] = z[i];
                }
            }
        }
    }

    /// [`Band::block`] for edges too long for i32 lanes: i64 edge functions,
    /// one pixel at a time (same values).
    #[inline(never)]
    fn block_wide(&mut self, s: &Setup, e: &[Edge; 3], lanes: &Lanes<N>, r: [u32; 4]) {
        // Always through the shader (a direct colour skipped this setup).
        if self.block.len > 0 {
            self.flush();
        }
        self.block.front_facing = s.front;
        self.block.primitive = s.prim;
        let func = self.state.depth_func;
        let (ox, oy) = (s.bbox[0] as u32, s.bbox[1] as u32);
        let mut start: [i64; 3] = std::array::from_fn(|k| e[k].eval(r[0] as i64, r[1] as i64));
        for y in r[1]..=r[3] {
            let row = (y - self.y0) as usize * self.width;
            let fy = (y - oy) as f32;
            let f0r = s.f[0][0] + s.f[0][2] * fy;
            let f1r = s.f[1][0] + s.f[1][2] * fy;
            let f2r = s.f[2][0] + s.f[2][2] * fy;
            let mut w = start;
            for x in r[0]..=r[2] {
                let inside = w[0] > 0 && w[1] > 0 && w[2] > 0;
                for k in 0..3 {
                    w[k] += e[k].a;
                }
                if !inside {
                    continue;
                }
                let fx = (x - ox) as f32;
                let z = clamp_depth(depth_at(&s.z, x as f32, y as f32));
                if !func.test(z, self.depth[row + x as usize]) {
                    continue;
                }
                let b = perspective_weights(
                    f0r + s.f[0][1] * fx,
                    f1r + s.f[1][1] * fx,
                    f2r + s.f[2][1] * fx,
                );
                let blk = &mut *self.block;
                let i = blk.len;
                blk.x[i] = x;
                blk.y[i] = y;
                blk.depth[i] = z;
                let v = lanes.eval(b[1], b[2]);
                for (lane, v) in blk.varyings.iter_mut().zip(v) {
                    lane[i] = v;
                }
                for (lane, b) in blk.barycentric.iter_mut().zip(b) {
                    lane[i] = b;
                }
                self.pos[i] = (row + x as usize) as u32;
                blk.len = i + 1;
            }
            for k in 0..3 {
                start[k] += e[k].b;
            }
        }
        self.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vectorisable quantiser equals `quantize` on the edge cases and on
    /// a sweep of bit patterns across all of f32 (every sign, NaNs,
    /// infinities, denormals, and dense in [0, 1]).
    #[test]
    fn quantize_lane_is_quantize() {
        let edges = [
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            0.0,
            1.0,
            -1.0,
            0.5 / 255.0,
            1.5 / 255.0,
            254.5 / 255.0,
            f32::MIN_POSITIVE,
            f32::MAX,
        ];
        for v in edges {
            assert_eq!(quantize_lane(v), quantize(v) as u32, "{v}");
        }
        for bits in (0..=u32::MAX).step_by(997) {
            let v = f32::from_bits(bits);
            assert_eq!(quantize_lane(v), quantize(v) as u32, "{bits:#x}");
        }
        for k in 0..=2_000_000u32 {
            let v = k as f32 / 2_000_000.0;
            assert_eq!(quantize_lane(v), quantize(v) as u32, "{v}");
            // Values within an ulp of the rounding points.
            let t = (k % 256) as f32 + 0.5;
            for u in [t / 255.0, f32::from_bits((t / 255.0).to_bits() + 1)] {
                assert_eq!(quantize_lane(u), quantize(u) as u32, "{u}");
            }
        }
    }

    #[test]
    fn clamp_depth_is_f32_clamp() {
        for v in [
            -1.0f32,
            -0.0,
            0.0,
            0.25,
            1.0,
            2.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ] {
            let c = v.clamp(0.0, 1.0);
            assert_eq!(clamp_depth(v).to_bits(), quantize_depth(c).to_bits());
            // 0, -0 and 1 are 24-bit depths already.
            if c == 0.0 || c == 1.0 {
                assert_eq!(clamp_depth(v).to_bits(), c.to_bits());
            }
        }
        assert!(clamp_depth(f32::NAN).is_nan());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2048))]

        /// The AVX2 row coverage of a block is the portable one's, bit for
        /// bit, for any edge values and steps (wrapping included), column
        /// count and row count.
        #[test]
        fn block_cover_avx2_is_block_cover(
            start in proptest::array::uniform3(proptest::prelude::any::<i32>()),
            step_x in proptest::array::uniform3(-(1i32 << 29)..(1i32 << 29)),
            step_y in proptest::array::uniform3(-(1i32 << 29)..(1i32 << 29)),
            last_col in 0u32..8,
            rows in 1u32..=8,
        ) {
            let portable = block_cover(start, step_x, step_y, i64::from(last_col), rows);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 was detected just above.
                #[allow(unsafe_code)]
                let simd = unsafe {
                    crate::kernels::block_cover_avx2(start, step_x, step_y, last_col, rows)
                };
                proptest::prop_assert_eq!(simd, portable);
            }
            // Rows past `rows` and lanes past `last_col` are never set.
            let lanes = (1u64 << (last_col + 1)) - 1;
            for y in 0..8 {
                let row = (portable >> (8 * y)) & 0xFF;
                proptest::prop_assert_eq!(row & !lanes, 0);
                if y >= rows {
                    proptest::prop_assert_eq!(row, 0);
                }
            }
        }
    }
}
