//! Deferred shading: each pixel of a tile shaded once, by the fragment that
//! is the last to pass its depth test, instead of every fragment that passes.
//!
//! A band whose shader batches ([`FragmentShader::batches_triangles`]: it
//! keeps every fragment, reads no triangle index, and each fragment's colour
//! is a function of that fragment alone) and that replaces colours (no
//! blending) defers its shading when the renderer asks for it
//! ([`Band::defer_shading`]). Then the traversal of a tile does the depth
//! test only: a fragment that passes writes its depth (when depth writes are
//! on) and the index of its triangle's [`Entry`] (made at the triangle's
//! first such fragment in the tile: its planes and varying setup) into the
//! tile's visibility buffer ([`Band::vis`]), and is counted in
//! [`DrawStats::pixels_shaded`](crate::DrawStats) as before. At the end of
//! the tile (before a triangle whose colour the rasterizer writes itself,
//! which must not be overwritten later; and when the [`ENTRIES`] entries are
//! used up), every pixel with an entry is interpolated again exactly as the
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
//! The cost is one u32 per pixel of a tile (16 KiB) and the entries (in the
//! band's scratch), and the second interpolation of the visible fragments.

use super::*;

/// Entries of one tile's deferred triangles at most; when they are used up
/// the tile's deferred pixels so far are shaded (the result is the same).
pub(crate) const ENTRIES: usize = 1024;

/// The empty [`Band::vis_rect`].
pub(crate) const EMPTY_RECT: [u32; 4] = [u32::MAX, u32::MAX, 0, 0];

/// What the deferred pass needs of a triangle: the values of its
/// [`Setup`] that interpolation reads, and its varyings' setup.
#[derive(Clone, Copy, Default)]
pub(crate) struct Entry<const N: usize> {
    lanes: Lanes<N>,
    /// [`Setup::f`].
    f: [[f32; 3]; 3],
    /// [`Setup::z`].
    z: [f32; 3],
    /// The bounding box corner (`Setup::bbox[0..2]`).
    origin: [u32; 2],
    prim: u32,
    front: bool,
}

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    /// Allows deferring the shading of this band's tiles when it batches
    /// (see the module doc); [`Band::begin_tile`] decides per tile.
    pub fn defer_shading(&mut self) {
        self.defer_allowed = self.batch;
    }

    /// Whether [`Band::begin_tile`] may defer a tile's shading.
    #[inline(always)]
    pub fn may_defer(&self) -> bool {
        self.defer_allowed
    }

    /// Starts the tile whose inclusive pixel rectangle is `rect` (at most
    /// [`VIS_SIDE`] a side, inside the band); every [`Band::raster`] until
    /// [`Band::end_tile`] is clipped to it. `defer`: defer its shading (if
    /// [`Band::may_defer`]).
    #[inline(always)]
    pub fn begin_tile(&mut self, rect: [u32; 4], defer: bool) {
        debug_assert!(rect[2] - rect[0] < VIS_SIDE && rect[3] - rect[1] < VIS_SIDE);
        self.tile = rect;
        self.defer = defer && self.defer_allowed;
    }

    /// Ends the current tile: shades its deferred pixels.
    #[inline(always)]
    pub fn end_tile(&mut self) {
        if self.nentries != 0 {
            self.resolve();
        }
    }

    /// Whether the fragments of shader triangles are deferred.
    #[inline(always)]
    pub(super) fn deferring(&self) -> bool {
        self.defer
    }

    /// A fragment of triangle `s` (varying setup `lanes`) at pixel `(x, y)`
    /// (inside the tile) passed the depth test: the pixel is the
    /// triangle's now.
    #[inline(always)]
    pub(super) fn defer_pixel(&mut self, x: u32, y: u32, s: &Setup, lanes: &Lanes<N>) {
        if self.entry == 0 {
            self.new_entry(s, lanes);
        }
        let i = ((y - self.tile[1]) * VIS_SIDE + (x - self.tile[0])) as usize;
        self.vis[i] = self.entry;
    }

    /// Makes the entry of triangle `s` (shading the deferred pixels first
    /// when the entries are used up) and widens [`Band::vis_rect`] by its
    /// bounding box within the tile.
    #[inline(always)]
    fn new_entry(&mut self, s: &Setup, lanes: &Lanes<N>) {
        if self.nentries == ENTRIES {
            self.resolve();
        }
        self.entries[self.nentries] = Entry {
            lanes: *lanes,
            f: s.f,
            z: s.z,
            origin: [s.bbox[0] as u32, s.bbox[1] as u32],
            prim: s.prim,
            front: s.front,
        };
        self.nentries += 1;
        self.entry = self.nentries as u32;
        let (t, r) = (self.tile, &mut self.vis_rect);
        r[0] = r[0].min((s.bbox[0] as u32).max(t[0]));
        r[1] = r[1].min((s.bbox[1] as u32).max(t[1]));
        r[2] = r[2].max((s.bbox[2] as u32).min(t[2]));
        r[3] = r[3].max((s.bbox[3] as u32).min(t[3]));
    }

    /// The deferred pass: every pixel of the tile with an entry shaded with
    /// its fragment (see the module doc), front faces then back faces; the
    /// visibility buffer is left all zero and the entries free.
    #[inline(always)]
    pub(super) fn resolve(&mut self) {
        // Blocks gathered before (none while deferring) go first.
        self.flush();
        let r = self.vis_rect;
        let facings = self.entries[..self.nentries]
            .iter()
            .fold(0u8, |f, e| f | if e.front { 1 } else { 2 });
        self.nentries = 0;
        self.entry = 0;
        self.vis_rect = EMPTY_RECT;
        if r[0] > r[2] || r[1] > r[3] {
            return;
        }
        let t = self.tile;
        let dw = self.state.depth_write;
        for (bit, front) in [(1u8, true), (2u8, false)] {
            if facings & bit == 0 {
                continue;
            }
            // Both facings present: this sweep takes one, the next the other.
            let both = facings == 3;
            self.block.front_facing = front;
            for y in r[1]..=r[3] {
                let vrow = ((y - t[1]) * VIS_SIDE) as usize;
                let row = (y - self.y0) as usize * self.width;
                for x in r[0]..=r[2] {
                    let vi = vrow + (x - t[0]) as usize;
                    let id = self.vis[vi];
                    if id == 0 {
                        continue;
                    }
                    let e = &self.entries[id as usize - 1];
                    if both && e.front != front {
                        continue;
                    }
                    self.vis[vi] = 0;
                    // The values of `Band::block` and `Band::small`.
                    let (fx, fy) = ((x - e.origin[0]) as f32, (y - e.origin[1]) as f32);
                    let f = &e.f;
                    let b = if e.lanes.needs_weights() {
                        perspective_weights(
                            (f[0][0] + f[0][2] * fy) + f[0][1] * fx,
                            (f[1][0] + f[1][2] * fy) + f[1][1] * fx,
                            (f[2][0] + f[2][2] * fy) + f[2][1] * fx,
                        )
                    } else {
                        [0.0; 3]
                    };
                    let v = e.lanes.at(x as f32, y as f32, b[1], b[2]);
                    // With depth writes the buffer holds the last passing
                    // fragment's depth, this one's.
                    let z = if dw {
                        self.depth[row + x as usize]
                    } else {
                        clamp_depth(depth_at(&e.z, x as f32, y as f32))
                    };
                    let prim = e.prim;
                    let blk = &mut *self.block;
                    let n = blk.len;
                    blk.x[n] = x;
                    blk.y[n] = y;
                    blk.depth[n] = z;
                    for k in 0..N {
                        blk.varyings[k][n] = v[k];
                    }
                    for j in 0..3 {
                        blk.barycentric[j][n] = b[j];
                    }
                    blk.primitive = prim;
                    self.pos[n] = (row + x as usize) as u32;
                    blk.len = n + 1;
                    if n + 1 == BATCH {
                        self.flush_resolved();
                        self.block.front_facing = front;
                    }
                }
            }
            self.flush_resolved();
        }
    }

    /// Shades and writes the deferred fragments gathered in the block: their
    /// depths are in the buffer already and they were counted at the depth
    /// test.
    #[inline(always)]
    fn flush_resolved(&mut self) {
        if self.block.len == 0 {
            return;
        }
        self.resolving = true;
        self.depth_written = true;
        self.flush();
        self.resolving = false;
        self.depth_written = false;
    }
}

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    /// [`Band::small`] while deferring: the depth test of each pixel of the
    /// mask `m` with the depth of [`Band::small`], the passing ones' depths
    /// written (with depth writes on) and their pixels made the triangle's.
    #[inline(always)]
    pub(super) fn small_deferred(&mut self, s: &Setup, lanes: &Lanes<N>, mut m: u64) {
        let func = self.state.depth_func;
        let dw = self.state.depth_write;
        let (bx, by) = (s.bbox[0] as u32, s.bbox[1] as u32);
        // Eight pixels of the mask at a time, their depths in lane loops
        // (vectorised in the AVX2 build), as in `Band::small`.
        while m != 0 {
            let mut bits = [0u32; L];
            let mut count = 0;
            while m != 0 && count < L {
                bits[count] = m.trailing_zeros();
                m &= m - 1;
                count += 1;
            }
            let first = bits[0];
            bits[count..].fill(first);
            let z: [f32; L] = std::array::from_fn(|i| {
                let (x, y) = (bx + (bits[i] & 7), by + (bits[i] >> 3));
                clamp_depth(depth_at(&s.z, x as f32, y as f32))
            });
            for i in 0..count {
                let (x, y) = (bx + (bits[i] & 7), by + (bits[i] >> 3));
                let p = (y - self.y0) as usize * self.width + x as usize;
                if !func.test(z[i], self.depth[p]) {
                    continue;
                }
                self.shaded += 1;
                if dw {
                    self.depth[p] = z[i];
                }
                self.defer_pixel(x, y, s, lanes);
            }
        }
    }

    /// One row of [`Band::block`] while deferring: the lanes `m` of the row
    /// `y` from column `x0` (buffer index `row`), which passed the depth test
    /// with depths `z`, have their depths written (with depth writes on) and
    /// their pixels made the triangle's.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn defer_row(
        &mut self,
        s: &Setup,
        lanes: &Lanes<N>,
        row: usize,
        x0: u32,
        y: u32,
        m: u32,
        z: &[f32; L],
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
            self.defer_pixel(x0 + i, y, s, lanes);
        }
    }
}
