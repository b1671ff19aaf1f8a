//! Small triangles of a band: the pixels of their coverage masks, gathered
//! into the shader's blocks or written directly.

use super::*;

impl<'a, const N: usize, S: FragmentShader<N>> Band<'a, N, S> {
    /// A small triangle: the pixels `m` of its coverage mask
    /// ([`Setup::mask`], clipped by [`clip_mask`]), one at a time, with the
    /// values of [`Band::block`] (the same operations on the same offsets
    /// from the bounding box corner). Gathered with the fragments of earlier
    /// small triangles when the band batches ([`Band::batch`]), else shaded
    /// at once.
    #[inline(always)]
    pub(super) fn small(&mut self, s: &Setup, lanes: &Lanes<N>, mut m: u64) {
        if self.deferring() {
            return self.small_deferred(s, lanes, m);
        }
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
            if lanes.needs_weights() {
                for i in 0..L {
                    let w = perspective_weights(f[0][i], f[1][i], f[2][i]);
                    (b[0][i], b[1][i], b[2][i]) = (w[0], w[1], w[2]);
                }
            }
            // llvmpipe's planes (`Lanes::at`) at the pixels' own indices.
            let (xf, yf): ([f32; L], [f32; L]) = (
                std::array::from_fn(|i| (bx + (bits[i] & 7)) as f32),
                std::array::from_fn(|i| (by + (bits[i] >> 3)) as f32),
            );
            // Plain loops, no closures: an outlined closure would not be
            // compiled for the AVX2+FMA traversal, and its `mul_add`s would
            // call the software `fmaf`.
            let mut inv = [0.0f32; L];
            if lanes.planes != 0 {
                for i in 0..L {
                    inv[i] = lanes.inv_w(xf[i], yf[i]);
                }
            }
            let mut v = [[0.0f32; L]; N];
            for (k, vk) in v.iter_mut().enumerate() {
                if lanes.is_plane(k) {
                    for i in 0..L {
                        vk[i] = lanes.plane_at(k, xf[i], yf[i]) * inv[i];
                    }
                } else {
                    for i in 0..L {
                        vk[i] = lanes.lane_by_weights(k, b[1][i], b[2][i]);
                    }
                }
            }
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
    pub(super) fn small_direct(&mut self, s: &Setup, lanes: &Lanes<N>, mut m: u64, direct: Direct) {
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
                Direct::Planes(p) => planes_packed(
                    &p,
                    s.bbox[0] as u32 + (bit & 7),
                    s.bbox[1] as u32 + (bit >> 3),
                ),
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
}
