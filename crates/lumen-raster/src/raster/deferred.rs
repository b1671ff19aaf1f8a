//! Deferred shading: each pixel of a tile shaded once, by the fragment that
//! is the last to pass its depth test, instead of every fragment that passes.
//!
//! A band whose shader batches ([`FragmentShader::batches_triangles`]: it
//! keeps every fragment, reads no triangle index, and each fragment's colour
//! is a function of that fragment alone) and that replaces colours (no
//! blending) defers its shading when the renderer asks for it
//! ([`Band::defer_shading`]). Then the traversal of a tile does the depth
//! test only: a fragment that passes writes its depth (when depth writes are
//! on) and the id of its record into the tile's visibility buffer
//! ([`Band::vis`]), and is counted in [`DrawStats::pixels_shaded`](crate::DrawStats)
//! as before. At the end of the tile (and before a triangle whose colour the
//! rasterizer writes itself, which must not be overwritten later), every
//! pixel with an id is re-interpolated from its record exactly as the
//! traversal interpolates it (the same operations on the same offsets from
//! the record's bounding box corner: depth, perspective weights, varyings)
//! and the fragments are shaded in blocks of up to [`BATCH`], front faces
//! first, then back faces.
//!
//! The colour a pixel ends with is that of the last fragment to pass its
//! depth test (colours are replaced and nothing is discarded), and that
//! fragment is the one its id names, with the same values, so the pixels are
//! the same bits as shading every fragment; only the work differs: a pixel
//! covered `k` times (overdraw) is shaded once instead of up to `k` times.
//! The cost is one u32 per pixel of a tile (16 KiB, in the band's scratch)
//! and the second interpolation of the visible fragments.

use super::*;

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    /// Defers the shading of this band (when it batches: see the module
    /// doc) to the end of each tile; `records(id - 1)` is the record of id
    /// [`Band::record_id`] (`id >= 1`) that [`Band::raster`] was given.
    pub fn defer_shading(&mut self, records: &'a dyn Fn(u32) -> Option<&'a Setup>) {
        self.defer = self.batch;
        self.records = Some(records);
    }

    /// Starts the tile whose inclusive pixel rectangle is `rect` (at most
    /// [`VIS_SIDE`] a side, inside the band); every [`Band::raster`] until
    /// [`Band::end_tile`] is clipped to it.
    #[inline(always)]
    pub fn begin_tile(&mut self, rect: [u32; 4]) {
        debug_assert!(rect[2] - rect[0] < VIS_SIDE && rect[3] - rect[1] < VIS_SIDE);
        self.tile = rect;
    }

    /// Ends the current tile: shades its deferred pixels.
    #[inline(always)]
    pub fn end_tile(&mut self) {
        if self.vis_facing != 0 {
            self.resolve();
        }
    }

    /// Whether the fragments of shader triangles are deferred.
    #[inline(always)]
    pub(super) fn deferring(&self) -> bool {
        self.defer
    }

    /// A fragment of the current record at pixel `(x, y)` (inside the tile)
    /// passed the depth test: the pixel's id is the record's now.
    #[inline(always)]
    pub(super) fn defer_pixel(&mut self, x: u32, y: u32, front: bool) {
        let i = ((y - self.tile[1]) * VIS_SIDE + (x - self.tile[0])) as usize;
        self.vis[i] = self.record_id;
        self.vis_facing |= if front { 1 } else { 2 };
    }

    /// The deferred pass: every pixel of the tile with an id shaded with
    /// its fragment (see the module doc), front faces then back faces; the
    /// visibility buffer is left all zero.
    #[inline(never)]
    pub(super) fn resolve(&mut self) {
        let Some(records) = self.records else {
            return;
        };
        let facings = self.vis_facing;
        self.vis_facing = 0;
        // Blocks gathered before (none while deferring) go first.
        self.flush();
        let t = self.tile;
        let (vs, flat, provoking) = (
            self.vertices,
            self.state.flat_mask,
            self.state.provoking_vertex.index(),
        );
        for (bit, front) in [(1u8, true), (2u8, false)] {
            if facings & bit == 0 {
                continue;
            }
            self.block.front_facing = front;
            // The record of the previous pixel and its varyings' setup.
            let mut cur: Option<(u32, &Setup)> = None;
            let mut lanes = Lanes {
                base: [0.0; N],
                d1: [0.0; N],
                d2: [0.0; N],
            };
            for y in t[1]..=t[3] {
                let vrow = ((y - t[1]) * VIS_SIDE) as usize;
                let row = (y - self.y0) as usize * self.width;
                for x in t[0]..=t[2] {
                    let vi = vrow + (x - t[0]) as usize;
                    let id = self.vis[vi];
                    if id == 0 {
                        continue;
                    }
                    let s = match cur {
                        Some((cid, s)) if cid == id => s,
                        _ => {
                            let Some(s) = records(id - 1) else {
                                self.vis[vi] = 0;
                                continue;
                            };
                            lanes = Lanes::new(
                                [
                                    &vs[s.vidx[0] as usize].varyings,
                                    &vs[s.vidx[1] as usize].varyings,
                                    &vs[s.vidx[2] as usize].varyings,
                                ],
                                flat,
                                provoking,
                            );
                            cur = Some((id, s));
                            s
                        }
                    };
                    // (Both facings present: this sweep takes one, the
                    // next the other.)
                    if s.front != front {
                        continue;
                    }
                    self.vis[vi] = 0;
                    if self.block.len == BATCH {
                        self.resolving = true;
                        self.depth_written = true;
                        self.flush();
                        self.block.front_facing = front;
                    }
                    // The values of `Band::block` and `Band::small`.
                    let (fx, fy) = ((x - s.bbox[0] as u32) as f32, (y - s.bbox[1] as u32) as f32);
                    let b = perspective_weights(
                        (s.f[0][0] + s.f[0][2] * fy) + s.f[0][1] * fx,
                        (s.f[1][0] + s.f[1][2] * fy) + s.f[1][1] * fx,
                        (s.f[2][0] + s.f[2][2] * fy) + s.f[2][1] * fx,
                    );
                    let v = lanes.eval(b[1], b[2]);
                    let blk = &mut *self.block;
                    let n = blk.len;
                    blk.x[n] = x;
                    blk.y[n] = y;
                    blk.depth[n] = clamp_depth(depth_at(&s.z, x as f32, y as f32));
                    for k in 0..N {
                        blk.varyings[k][n] = v[k];
                    }
                    for j in 0..3 {
                        blk.barycentric[j][n] = b[j];
                    }
                    blk.primitive = s.prim;
                    self.pos[n] = (row + x as usize) as u32;
                    blk.len = n + 1;
                }
            }
            self.resolving = true;
            self.depth_written = true;
            self.flush();
            self.resolving = false;
        }
    }
}

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    /// [`Band::small`] while deferring: the depth test of each pixel of the
    /// mask `m` with the depth of [`Band::small`], the passing ones' depths
    /// written (with depth writes on) and their ids set.
    #[inline(always)]
    pub(super) fn small_deferred(&mut self, s: &Setup, mut m: u64) {
        let func = self.state.depth_func;
        let dw = self.state.depth_write;
        while m != 0 {
            let bit = m.trailing_zeros();
            m &= m - 1;
            let px = SmallPixel::new(s, bit, self.y0, self.width);
            if !func.test(px.z, self.depth[px.p]) {
                continue;
            }
            self.shaded += 1;
            if dw {
                self.depth[px.p] = px.z;
            }
            let (x, y) = (s.bbox[0] as u32 + (bit & 7), s.bbox[1] as u32 + (bit >> 3));
            self.defer_pixel(x, y, s.front);
        }
    }

    /// One row of [`Band::block`] while deferring: the lanes `m` of the row
    /// `y` from column `x0` (buffer index `row`), which passed the depth test
    /// with depths `z`, have their depths written (with depth writes on) and
    /// their ids set.
    #[inline(always)]
    pub(super) fn defer_row(
        &mut self,
        row: usize,
        x0: u32,
        y: u32,
        m: u32,
        z: &[f32; L],
        front: bool,
    ) {
        self.shaded += u64::from(m.count_ones());
        let dw = self.state.depth_write;
        let mut bits = m;
        while bits != 0 {
            let i = bits.trailing_zeros();
            bits &= bits - 1;
            if dw {
                self.depth[row + i as usize] = z[i as usize];
            }
            self.defer_pixel(x0 + i, y, front);
        }
    }
}
