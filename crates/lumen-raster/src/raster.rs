//! The fast traversal: one setup record walked over its bounding box (clipped
//! to a tile) in 8x8 blocks with whole-block reject and accept, early depth
//! test, batched shading and the colour/depth write.

use crate::fragment::{BlockOutput, Fragment, FragmentBlock, FragmentShader, Vertex};
use crate::setup::{Edge, Setup};
use crate::state::{BlendMode, RasterState};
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
    block: Box<FragmentBlock<N>>,
    out: Box<BlockOutput>,
}

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    pub fn new(
        state: &'a RasterState,
        vertices: &'a [Vertex<N>],
        shader: &'a S,
        width: usize,
        y0: u32,
        color: &'a mut [[u8; 4]],
        depth: &'a mut [f32],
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
            block: Box::default(),
            out: Box::default(),
        }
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

    /// Shades the gathered fragments and writes them.
    #[inline]
    fn flush(&mut self) {
        let n = self.block.len;
        if n == 0 {
            return;
        }
        self.shaded += n as u64;
        self.shader.shade_block(&self.block, &mut self.out);
        let (b, o) = (&*self.block, &*self.out);
        for i in 0..n {
            if o.keep[i] {
                let idx = (b.y[i] - self.y0) as usize * self.width + b.x[i] as usize;
                let rgba = [o.rgba[0][i], o.rgba[1][i], o.rgba[2][i], o.rgba[3][i]];
                write_pixel(
                    self.state,
                    &mut self.color[idx],
                    &mut self.depth[idx],
                    b.depth[i],
                    rgba,
                );
            }
        }
        self.block.len = 0;
    }

    /// Rasterizes `s` within the inclusive pixel rectangle `clip`
    /// (`[x0, y0, x1, y1]`, inside this band).
    pub fn raster(&mut self, s: &Setup, clip: [u32; 4]) {
        let x0 = (s.bbox[0] as u32).max(clip[0]);
        let y0 = (s.bbox[1] as u32).max(clip[1]);
        let x1 = (s.bbox[2] as u32).min(clip[2]);
        let y1 = (s.bbox[3] as u32).min(clip[3]);
        if x0 > x1 || y0 > y1 {
            return;
        }
        let e = Edge::triangle(&s.v);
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
        if x1 - x0 < BLOCK && y1 - y0 < BLOCK {
            // Small: the whole rectangle is one block (one shading batch).
            self.block(s, &e, &lanes, [x0, y0, x1, y1]);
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
                self.block(s, &e, &lanes, [rx0, ry0, rx1, ry1]);
                bx += BLOCK;
            }
            by += BLOCK;
        }
    }

    /// One block: whole-block reject and accept from the edge functions'
    /// extremes over the block corners, then the pixels.
    #[inline]
    fn block(&mut self, s: &Setup, e: &[Edge; 3], lanes: &Lanes<N>, r: [u32; 4]) {
        let (bx, by) = (r[0] as i64, r[1] as i64);
        let (sx, sy) = ((r[2] - r[0]) as i64, (r[3] - r[1]) as i64);
        let mut start = [0i64; 3];
        let mut all_in = true;
        for k in 0..3 {
            let v = e[k].eval(bx, by);
            let max = v + e[k].a.max(0) * sx + e[k].b.max(0) * sy;
            if max <= 0 {
                return;
            }
            let min = v + e[k].a.min(0) * sx + e[k].b.min(0) * sy;
            all_in &= min > 0;
            start[k] = v;
        }
        let func = self.state.depth_func;
        self.block.front_facing = s.front;
        self.block.primitive = s.prim;
        let (ox, oy) = (s.bbox[0] as u32, s.bbox[1] as u32);
        for y in r[1]..=r[3] {
            let row = (y - self.y0) as usize * self.width;
            let fy = (y - oy) as f32;
            let zr = s.z[0] + s.z[2] * fy;
            let f0r = s.f[0][0] + s.f[0][2] * fy;
            let f1r = s.f[1][0] + s.f[1][2] * fy;
            let f2r = s.f[2][0] + s.f[2][2] * fy;
            let mut w = start;
            for x in r[0]..=r[2] {
                let inside = all_in || (w[0] > 0 && w[1] > 0 && w[2] > 0);
                w[0] += e[0].a;
                w[1] += e[1].a;
                w[2] += e[2].a;
                if !inside {
                    continue;
                }
                let fx = (x - ox) as f32;
                let z = (zr + s.z[1] * fx).clamp(0.0, 1.0);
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
                blk.len = i + 1;
            }
            for k in 0..3 {
                start[k] += e[k].b;
            }
        }
        self.flush();
    }
}
