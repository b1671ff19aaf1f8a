//! The packet's lanes: the 8 rays transposed into AVX2 lanes, checked
//! and prepared (`setup`), the frustum of the lanes still tracing
//! (`frustum`), and the lane reductions both are made of. Every value is
//! the single ray's, operation for operation (the parent module's doc).
//!
//! The `#[inline(always)]` helpers hold intrinsics in `unsafe` blocks: they
//! are called only from the parent's `#[target_feature(enable = "avx2")]`
//! functions, into which they are inlined.
#![allow(unsafe_code)]
#![allow(clippy::undocumented_unsafe_blocks)]

use std::arch::x86_64::*;

use crate::Ray;
use glam::Vec3;

/// Per-lane data: the origin, inverse direction and box `t_min` the
/// frustum is made of ([`frustum`]), and the triangle test's sheared frame
/// (origin along kx, ky, kz, and S) and `t_min`.
pub(super) struct Lanes {
    pub(super) o: [__m256; 3],
    pub(super) inv: [__m256; 3],
    pub(super) box_min: __m256,
    pub(super) t_min: __m256,
    pub(super) widen_abs: __m256,
    pub(super) okx: __m256,
    pub(super) oky: __m256,
    pub(super) okz: __m256,
    pub(super) sx: __m256,
    pub(super) sy: __m256,
    pub(super) sz: __m256,
}

/// The packet's node test (module doc), every value broadcast: per axis
/// the origin bound for the near and far planes and the inverse
/// direction's bounds; the rows of the near and far planes; the lowest
/// `box_min`.
pub(super) struct Frustum {
    pub(super) o_near: [__m256; 3],
    pub(super) o_far: [__m256; 3],
    pub(super) inv_lo: [__m256; 3],
    pub(super) inv_hi: [__m256; 3],
    pub(super) near: [usize; 3],
    pub(super) far: [usize; 3],
    pub(super) box_min: __m256,
}

/// The packet's shared data.
pub(super) struct Packet {
    pub(super) l: Lanes,
    pub(super) f: Frustum,
    pub(super) k: (usize, usize, usize),
}

/// Every lane set to the smallest lane of `v`.
#[inline(always)]
pub(super) fn bcast_min(v: __m256) -> __m256 {
    unsafe {
        let v = _mm256_min_ps(v, _mm256_permute2f128_ps::<0x01>(v, v));
        let v = _mm256_min_ps(v, _mm256_shuffle_ps::<0x4e>(v, v));
        _mm256_min_ps(v, _mm256_shuffle_ps::<0xb1>(v, v))
    }
}

/// Every lane set to the smallest lane of `v` outside `off`.
#[inline(always)]
pub(super) fn masked_min(v: __m256, off: __m256) -> __m256 {
    unsafe { bcast_min(_mm256_blendv_ps(v, _mm256_set1_ps(f32::INFINITY), off)) }
}

/// Every lane set to the largest lane of `v` outside `off`.
#[inline(always)]
pub(super) fn masked_max(v: __m256, off: __m256) -> __m256 {
    unsafe { bcast_max(_mm256_blendv_ps(v, _mm256_set1_ps(f32::NEG_INFINITY), off)) }
}

/// Every lane set to the largest lane of `v`.
#[inline(always)]
pub(super) fn bcast_max(v: __m256) -> __m256 {
    unsafe {
        let v = _mm256_max_ps(v, _mm256_permute2f128_ps::<0x01>(v, v));
        let v = _mm256_max_ps(v, _mm256_shuffle_ps::<0x4e>(v, v));
        _mm256_max_ps(v, _mm256_shuffle_ps::<0xb1>(v, v))
    }
}

/// The 8 rays as 8 rows of lanes: origin x, y, z, direction x, y, z,
/// `t_min`, `t_max` (an 8 x 8 transpose; [`Ray`] is `repr(C)`, 8 floats).
#[inline(always)]
pub(super) fn transpose(rays: &[Ray; 8]) -> [__m256; 8] {
    const _: () = assert!(size_of::<Ray>() == 32);
    unsafe {
        let p = rays.as_ptr().cast::<f32>();
        let r = [
            _mm256_loadu_ps(p),
            _mm256_loadu_ps(p.add(8)),
            _mm256_loadu_ps(p.add(16)),
            _mm256_loadu_ps(p.add(24)),
            _mm256_loadu_ps(p.add(32)),
            _mm256_loadu_ps(p.add(40)),
            _mm256_loadu_ps(p.add(48)),
            _mm256_loadu_ps(p.add(56)),
        ];
        let t0 = _mm256_unpacklo_ps(r[0], r[1]);
        let t1 = _mm256_unpackhi_ps(r[0], r[1]);
        let t2 = _mm256_unpacklo_ps(r[2], r[3]);
        let t3 = _mm256_unpackhi_ps(r[2], r[3]);
        let t4 = _mm256_unpacklo_ps(r[4], r[5]);
        let t5 = _mm256_unpackhi_ps(r[4], r[5]);
        let t6 = _mm256_unpacklo_ps(r[6], r[7]);
        let t7 = _mm256_unpackhi_ps(r[6], r[7]);
        let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
        let s1 = _mm256_shuffle_ps::<0xee>(t0, t2);
        let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
        let s3 = _mm256_shuffle_ps::<0xee>(t1, t3);
        let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
        let s5 = _mm256_shuffle_ps::<0xee>(t4, t6);
        let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
        let s7 = _mm256_shuffle_ps::<0xee>(t5, t7);
        [
            _mm256_permute2f128_ps::<0x20>(s0, s4),
            _mm256_permute2f128_ps::<0x20>(s1, s5),
            _mm256_permute2f128_ps::<0x20>(s2, s6),
            _mm256_permute2f128_ps::<0x20>(s3, s7),
            _mm256_permute2f128_ps::<0x31>(s0, s4),
            _mm256_permute2f128_ps::<0x31>(s1, s5),
            _mm256_permute2f128_ps::<0x31>(s2, s6),
            _mm256_permute2f128_ps::<0x31>(s3, s7),
        ]
    }
}

/// The 8 rays' data as lanes, when they are all valid ([`Ray::is_valid`])
/// and share the octant and the watertight permutation (else `None`: trace
/// them one by one), with their `t_max`. Each lane's values are those of
/// `RayPre::new` (the same operations: `1 / safe(d)`,
/// `S = (d_kx / d_kz, d_ky / d_kz, 1 / d_kz)`). Inlined into the AVX2
/// functions (module doc).
#[inline(always)]
pub(super) fn setup(rays: &[Ray; 8], bounds: Option<(Vec3, Vec3)>) -> Option<(Packet, __m256)> {
    // SAFETY: only called from the AVX2 functions (module doc).
    unsafe {
        let [ox, oy, oz, dx, dy, dz, t_min, t_max] = transpose(rays);
        let o = [ox, oy, oz];
        let d = [dx, dy, dz];
        let sign = _mm256_set1_ps(-0.0);
        let zero = _mm256_setzero_ps();
        let inf = _mm256_set1_ps(f32::INFINITY);
        // Ray::is_valid per lane: finite origin and direction, a non-zero
        // direction, t_min <= t_max (neither NaN).
        let valid = _mm256_and_ps(
            _mm256_and_ps(
                _mm256_and_ps(finite_lanes(ox), finite_lanes(oy)),
                _mm256_and_ps(finite_lanes(oz), finite_lanes(dx)),
            ),
            _mm256_and_ps(
                _mm256_and_ps(finite_lanes(dy), finite_lanes(dz)),
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LE_OQ>(t_min, t_max),
                    _mm256_or_ps(
                        _mm256_or_ps(
                            _mm256_cmp_ps::<_CMP_NEQ_OQ>(dx, zero),
                            _mm256_cmp_ps::<_CMP_NEQ_OQ>(dy, zero),
                        ),
                        _mm256_cmp_ps::<_CMP_NEQ_OQ>(dz, zero),
                    ),
                ),
            ),
        );
        if _mm256_movemask_ps(valid) != 0xff {
            return None;
        }
        let abs = [
            _mm256_andnot_ps(sign, dx),
            _mm256_andnot_ps(sign, dy),
            _mm256_andnot_ps(sign, dz),
        ];
        let inv = [safe_inv(dx), safe_inv(dy), safe_inv(dz)];
        let mut near = [0; 3];
        let mut far = [0; 3];
        for i in 0..3 {
            let neg = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(inv[i], zero));
            match neg {
                0 => (near[i], far[i]) = (2 * i, 2 * i + 1),
                0xff => (near[i], far[i]) = (2 * i + 1, 2 * i),
                _ => return None,
            }
        }
        // kz: the axis of the largest |d| (x on ties with y and z, then y).
        let x_max = _mm256_movemask_ps(_mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(abs[0], abs[1]),
            _mm256_cmp_ps::<_CMP_GE_OQ>(abs[0], abs[2]),
        ));
        let y_max = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(abs[1], abs[2]));
        let kz = match (x_max, y_max) {
            (0xff, _) => 0,
            (0, 0xff) => 1,
            (0, 0) => 2,
            _ => return None,
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // d_kz is never 0 (the largest component of a valid direction), so
        // its sign is that of inv_kz, the same in every lane.
        if near[kz] == 2 * kz + 1 {
            core::mem::swap(&mut kx, &mut ky);
        }
        let (lo, hi) = bounds.unwrap_or((Vec3::ZERO, Vec3::ZERO));
        let s = lo.abs().max(hi.abs()).max_element();
        let s = _mm256_max_ps(
            _mm256_set1_ps(s),
            _mm256_max_ps(
                _mm256_max_ps(_mm256_andnot_ps(sign, o[0]), _mm256_andnot_ps(sign, o[1])),
                _mm256_andnot_ps(sign, o[2]),
            ),
        );
        let dmax = _mm256_max_ps(_mm256_max_ps(abs[0], abs[1]), abs[2]);
        let e = _mm256_div_ps(_mm256_mul_ps(_mm256_set1_ps(16.0 * f32::EPSILON), s), dmax);
        let e = _mm256_blendv_ps(e, inf, _mm256_cmp_ps::<_CMP_UNORD_Q>(e, e));
        let box_min = _mm256_sub_ps(
            _mm256_sub_ps(
                t_min,
                _mm256_mul_ps(_mm256_andnot_ps(sign, t_min), _mm256_set1_ps(1.0 / 1024.0)),
            ),
            e,
        );
        let dkz_inv = _mm256_div_ps(_mm256_set1_ps(1.0), d[kz]);
        let l = Lanes {
            o,
            inv,
            box_min,
            t_min,
            widen_abs: e,
            okx: o[kx],
            oky: o[ky],
            okz: o[kz],
            sx: _mm256_div_ps(d[kx], d[kz]),
            sy: _mm256_div_ps(d[ky], d[kz]),
            sz: dkz_inv,
        };
        let f = frustum(&l, near, far, 0xff);
        Some((
            Packet {
                l,
                f,
                k: (kx, ky, kz),
            },
            t_max,
        ))
    }
}

/// The frustum (module doc) of the lanes in `active` (not 0): the bounds
/// of their origins, inverse directions and box `t_min`.
#[inline(always)]
pub(super) fn frustum(l: &Lanes, near: [usize; 3], far: [usize; 3], active: u32) -> Frustum {
    unsafe {
        let off = mask_of(!active & 0xff);
        let inf = _mm256_set1_ps(f32::INFINITY);
        let mut o_near = [inf; 3];
        let mut o_far = [inf; 3];
        let mut inv_lo = [inf; 3];
        let mut inv_hi = [inf; 3];
        for i in 0..3 {
            let (a, b) = (masked_min(l.o[i], off), masked_max(l.o[i], off));
            // inv > 0: the near plane's lowest distance is from the
            // highest origin, the far plane's highest from the lowest.
            (o_near[i], o_far[i]) = if near[i] == 2 * i { (b, a) } else { (a, b) };
            inv_lo[i] = masked_min(l.inv[i], off);
            inv_hi[i] = masked_max(l.inv[i], off);
        }
        Frustum {
            o_near,
            o_far,
            inv_lo,
            inv_hi,
            near,
            far,
            box_min: masked_min(l.box_min, off),
        }
    }
}

/// `Widen::hi` per lane: `t + |t| / 1024 + e`.
#[inline(always)]
pub(super) fn widen_hi(l: &Lanes, t: __m256) -> __m256 {
    unsafe {
        let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), t);
        _mm256_add_ps(
            _mm256_add_ps(t, _mm256_mul_ps(abs, _mm256_set1_ps(1.0 / 1024.0))),
            l.widen_abs,
        )
    }
}

/// Per lane: all ones when `x` is finite.
#[inline(always)]
pub(super) fn finite_lanes(x: __m256) -> __m256 {
    unsafe {
        _mm256_cmp_ps::<_CMP_LT_OQ>(
            _mm256_andnot_ps(_mm256_set1_ps(-0.0), x),
            _mm256_set1_ps(f32::INFINITY),
        )
    }
}

/// `1 / safe(d)` per lane: components below `f32::MIN_POSITIVE` in
/// magnitude replaced by `±f32::MIN_POSITIVE` (`RayPre::new`).
#[inline(always)]
pub(super) fn safe_inv(d: __m256) -> __m256 {
    unsafe {
        let sign = _mm256_set1_ps(-0.0);
        let minpos = _mm256_set1_ps(f32::MIN_POSITIVE);
        let small = _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_andnot_ps(sign, d), minpos);
        let repl = _mm256_or_ps(minpos, _mm256_and_ps(d, sign));
        _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_blendv_ps(d, repl, small))
    }
}

/// The lane mask `m` as a vector of all-ones / zero lanes.
#[inline(always)]
pub(super) fn mask_of(m: u32) -> __m256 {
    unsafe {
        let bits = _mm256_set_epi32(128, 64, 32, 16, 8, 4, 2, 1);
        let v = _mm256_and_si256(_mm256_set1_epi32(m as i32), bits);
        _mm256_castsi256_ps(_mm256_cmpeq_epi32(v, bits))
    }
}
