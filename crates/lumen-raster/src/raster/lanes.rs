//! The per-triangle varying setup ([`Lanes`]): lumen's barycentric form, or
//! llvmpipe's attribute planes ([`Lanes::set_llvmpipe_planes`]) for a
//! shader that asks for them ([`FragmentShader::llvmpipe_varyings`]).
//! Moved from `raster.rs` (over 700 lines) when the planes were added.
//!
//! [`FragmentShader::llvmpipe_varyings`]: crate::FragmentShader::llvmpipe_varyings

use crate::depth::depth_at;
use crate::fragment::Vertex;
use crate::interp::perspective_setup;

/// The per-triangle varying setup: `a = base + b1 d1 + b2 d2` per lane, with
/// `base = a_0`, `d1 = a_1 - a_0`, `d2 = a_2 - a_0`, which is
/// `b0 a0 + b1 a1 + b2 a2` for `b0 + b1 + b2 = 1` and reproduces a constant
/// lane exactly. Flat lanes get `base` = the provoking vertex's value and
/// `d1 = d2 = 0`.
///
/// A lane whose bit is set in `planes` is instead llvmpipe's plane of
/// `a / w` ([`Lanes::set_llvmpipe_planes`]): `base`, `d1`, `d2` hold
/// `[a0, da/dx, da/dy]` relative to pixel `(0, 0)`, and the value at pixel
/// `(x, y)` is
///
/// ```text
/// a = fma(da/dy, y, fma(da/dx, x, a0)) * (1 / fma(dw/dy, y, fma(dw/dx, x, w0)))
/// ```
///
/// with `w` the plane of `1/w` ([`Lanes::at`]).
#[derive(Clone, Copy)]
pub(crate) struct Lanes<const N: usize> {
    pub(crate) base: [f32; N],
    pub(crate) d1: [f32; N],
    pub(crate) d2: [f32; N],
    /// The plane of `1/w` (used when `planes != 0`).
    w: [f32; 3],
    /// Bit `k`: lane `k` is a plane (see the type's doc).
    pub(crate) planes: u64,
    /// Every lane is a plane or flat: the varyings need no barycentric
    /// weights ([`Lanes::needs_weights`]).
    all_planes: bool,
}

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Self {
            base: [0.0; N],
            d1: [0.0; N],
            d2: [0.0; N],
            w: [0.0; 3],
            planes: 0,
            all_planes: false,
        }
    }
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
        Self {
            base,
            d1,
            d2,
            w: [0.0; 3],
            planes: 0,
            all_planes: false,
        }
    }

    /// lumen's form at the barycentrics `(b0, b1, b2)` (planes ignored).
    #[inline]
    pub fn eval(&self, b1: f32, b2: f32) -> [f32; N] {
        std::array::from_fn(|k| self.base[k] + b1 * self.d1[k] + b2 * self.d2[k])
    }

    /// Whether some lane needs the perspective-correct weights: false when
    /// every lane is one of llvmpipe's planes or flat, whose values
    /// [`Lanes::at`] then computes without them (the traversal skips the
    /// weights, and [`Fragment::barycentric`](crate::Fragment::barycentric)
    /// is not filled: see
    /// [`FragmentShader::llvmpipe_varyings`](crate::FragmentShader::llvmpipe_varyings)).
    #[inline(always)]
    pub fn needs_weights(&self) -> bool {
        !self.all_planes
    }

    /// Lane `k` where it is not a plane: lumen's form at the weights
    /// `(_, b1, b2)`, or, when no lane needs weights, the flat value.
    #[inline(always)]
    pub fn lane_by_weights(&self, k: usize, b1: f32, b2: f32) -> f32 {
        if self.all_planes {
            self.base[k]
        } else {
            self.base[k] + b1 * self.d1[k] + b2 * self.d2[k]
        }
    }

    /// Whether lane `k` is one of llvmpipe's planes.
    #[inline(always)]
    pub fn is_plane(&self, k: usize) -> bool {
        k < 64 && self.planes >> k & 1 == 1
    }

    /// `1 / w` interpolated at pixel `(x, y)`, inverted: the factor
    /// [`Lanes::plane_at`] is multiplied by.
    #[inline(always)]
    pub fn inv_w(&self, x: f32, y: f32) -> f32 {
        1.0 / depth_at(&self.w, x, y)
    }

    /// Plane `k` (`a / w`) at pixel `(x, y)`, before the product by
    /// [`Lanes::inv_w`].
    #[inline(always)]
    pub fn plane_at(&self, k: usize, x: f32, y: f32) -> f32 {
        depth_at(&[self.base[k], self.d1[k], self.d2[k]], x, y)
    }

    /// The varyings at pixel `(x, y)` whose perspective-correct weights are
    /// `(_, b1, b2)` (ignored unless [`Lanes::needs_weights`]): planes
    /// evaluated at the pixel, the other lanes by [`Lanes::lane_by_weights`].
    #[inline(always)]
    pub fn at(&self, x: f32, y: f32, b1: f32, b2: f32) -> [f32; N] {
        if self.planes == 0 {
            return self.eval(b1, b2);
        }
        let inv = self.inv_w(x, y);
        // A plain loop: inlined into the AVX2+FMA traversal (an outlined
        // closure would call the software `fmaf`).
        let mut v = [0.0f32; N];
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = if self.is_plane(k) {
                self.plane_at(k, x, y) * inv
            } else {
                self.lane_by_weights(k, b1, b2)
            };
        }
        v
    }

    /// Turns the interpolated (not flat) lanes below 64 into llvmpipe's
    /// planes for the triangle `v` (submitted order), in a viewport of half
    /// sides `half`; `swap` as [`PlaneSetup::new`](crate::interp::PlaneSetup::new), `piece` as
    /// [`Setup::piece`](crate::setup::Setup): a piece of a clipped triangle
    /// gets the planes of the clipper's vertices, their varyings
    /// interpolated as the draw module does (`c_out + t (c_in - c_out)`,
    /// [`crate::clip::mesa_piece`], three lanes at a time). Per vertex
    /// (llvmpipe's `apply_perspective_corr`): `oow_i = 1 / w_i`, each lane
    /// premultiplied `a_i oow_i`, then [`PlaneSetup::plane`](crate::interp::PlaneSetup::plane). Unchanged (lumen's
    /// weights) when a piece cannot be rebuilt.
    // Inlined into the AVX2+FMA traversal, where `mul_add` is one
    // instruction (an out-of-line copy would call the software `fmaf`).
    #[inline(always)]
    pub fn set_llvmpipe_planes(
        &mut self,
        v: [&Vertex<N>; 3],
        flat_mask: u64,
        half: [f32; 2],
        swap: bool,
        piece: u8,
    ) {
        let lanes = N.min(64);
        let interp = !flat_mask
            & if lanes == 64 {
                u64::MAX
            } else {
                (1u64 << lanes) - 1
            };
        if interp == 0 {
            return;
        }
        let submitted = clip_of(v);
        let mut clip = submitted;
        let mut fused = [true; 3];
        let mut vals: [[f32; N]; 3] = [v[0].varyings, v[1].varyings, v[2].varyings];
        if piece != 0 {
            let mut k0 = 0;
            while k0 < lanes {
                let abc = |i: usize| -> [f32; 3] {
                    std::array::from_fn(|j| vals_lane(&v[i].varyings, k0 + j))
                };
                let Some(p) = crate::clip::mesa_piece(submitted, [abc(0), abc(1), abc(2)], piece)
                else {
                    return;
                };
                for (i, pv) in p.iter().enumerate() {
                    for j in 0..3 {
                        if k0 + j < N {
                            vals[i][k0 + j] = pv.1[j];
                        }
                    }
                    clip[i] = pv.0;
                    fused[i] = pv.2;
                }
                k0 += 3;
            }
        }
        let (setup, oow) = perspective_setup(clip, fused, half, swap);
        self.w = setup.plane(oow);
        for k in 0..lanes {
            if interp >> k & 1 == 1 {
                let [a0, dx, dy] = setup.plane([
                    vals[0][k] * oow[0],
                    vals[1][k] * oow[1],
                    vals[2][k] * oow[2],
                ]);
                (self.base[k], self.d1[k], self.d2[k]) = (a0, dx, dy);
            }
        }
        self.planes = interp;
        // Lanes from 64 up are never planes (nor flat).
        self.all_planes = N <= 64;
    }
}

/// Lane `k` of `v`, 0 past its end (a group of three lanes at the end).
#[inline(always)]
fn vals_lane<const N: usize>(v: &[f32; N], k: usize) -> f32 {
    if k < N { v[k] } else { 0.0 }
}

/// The clip positions of `v`.
#[inline(always)]
fn clip_of<const N: usize>(v: [&Vertex<N>; 3]) -> [[f32; 4]; 3] {
    v.map(|v| v.clip.to_array())
}
