//! The 8x8 blocks of a band's larger triangles: coverage, depth, weights
//! and varyings per row, the direct-colour kernels, and the wide-edge
//! fallback.

use super::*;

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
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
    pub(super) fn block(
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
            if direct.is_none() && self.deferring() {
                self.defer_row(s, lanes, row, r[0], y, m, &z);
                continue;
            }
            let f0r = s.f[0][0] + s.f[0][2] * fy;
            let f1r = s.f[1][0] + s.f[1][2] * fy;
            let f2r = s.f[2][0] + s.f[2][2] * fy;
            if let Some(direct) = direct {
                let packed = match direct {
                    Direct::Constant(c) => [c; L],
                    Direct::Planes(p) => std::array::from_fn(|i| planes_packed(&p, xs[i], y)),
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
            if lanes.needs_weights() {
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
            // llvmpipe's planes (`Lanes::at`), lane by lane over the row.
            let yf = y as f32;
            let xf: [f32; L] = std::array::from_fn(|i| xs[i] as f32);
            // Plain loops (see `Band::small`: no outlined closure, no
            // software `fmaf`).
            let mut inv = [0.0f32; L];
            if lanes.planes != 0 {
                for i in 0..L {
                    inv[i] = lanes.inv_w(xf[i], yf);
                }
            }
            for k in 0..N {
                let mut lane = [0.0f32; L];
                if lanes.is_plane(k) {
                    for i in 0..L {
                        lane[i] = lanes.plane_at(k, xf[i], yf) * inv[i];
                    }
                } else {
                    for i in 0..L {
                        lane[i] = lanes.lane_by_weights(k, b[1][i], b[2][i]);
                    }
                }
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
    pub(super) fn triangle_direct(
        &mut self,
        s: &Setup,
        lanes: &Lanes<N>,
        r: [u32; 4],
        d: Direct,
    ) -> bool {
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
    pub(super) fn write_row(
        &mut self,
        row: usize,
        m: u32,
        packed: &[u32; L],
        z: &[f32; L],
        contiguous: bool,
    ) {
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
    pub(super) fn block_wide(&mut self, s: &Setup, e: &[Edge; 3], lanes: &Lanes<N>, r: [u32; 4]) {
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
                if self.deferring() {
                    self.shaded += 1;
                    if self.state.depth_write {
                        self.depth[row + x as usize] = z;
                    }
                    self.defer_pixel(x, y, s, lanes);
                    continue;
                }
                let b = if lanes.needs_weights() {
                    perspective_weights(
                        f0r + s.f[0][1] * fx,
                        f1r + s.f[1][1] * fx,
                        f2r + s.f[2][1] * fx,
                    )
                } else {
                    [0.0; 3]
                };
                let blk = &mut *self.block;
                let i = blk.len;
                blk.x[i] = x;
                blk.y[i] = y;
                blk.depth[i] = z;
                let v = lanes.at(x as f32, y as f32, b[1], b[2]);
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
