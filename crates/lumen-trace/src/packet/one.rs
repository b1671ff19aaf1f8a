//! One lane's ray against a whole leaf, 8 triangles at a time (two blocks
//! in the two halves of 256-bit registers), for the any-hit packet's
//! leaves that few lanes enter: there a lane-by-lane test costs fewer
//! operations than one 8-lane test per triangle ([`any8`](super::any8)).
//!
//! The test is the single ray's block test (`Avx2::block`, the watertight
//! test of `ShearedRay::intersect`) on 8 triangles instead of 4, operation
//! for operation, with the lane's own sheared frame (the packet's lanes
//! hold `RayPre`'s values, bit for bit): the answer is the lane's own.
//!
//! The `#[inline(always)]` functions hold intrinsics in `unsafe` blocks:
//! they are called only from the parent's `#[target_feature(enable =
//! "avx2")]` functions, into which they are inlined.
#![allow(unsafe_code)]
#![allow(clippy::undocumented_unsafe_blocks)]

use std::arch::x86_64::*;

use glam::Vec3;

use super::lanes::Lanes;
use super::{distance, mixed_signs};
use crate::triangle::ShearedRay;
use crate::wide::{BLOCK, TriBlock};

/// The lanes' rays as plain floats (lane `k` at index `k`): origin, the
/// shear `S = (sx, sy, sz)` and `[t_min, t_max]`, for [`leaf_hit`].
pub(super) struct LaneRays {
    o: [[f32; 8]; 3],
    s: [[f32; 8]; 3],
    t_min: [f32; 8],
    t_max: [f32; 8],
}

impl LaneRays {
    /// The lanes of `l` with their `t_max`.
    #[inline(always)]
    pub(super) fn new(l: &Lanes, t_max: __m256) -> Self {
        let put = |v: __m256| {
            let mut a = [0.0f32; 8];
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), v) };
            a
        };
        Self {
            o: [put(l.o[0]), put(l.o[1]), put(l.o[2])],
            s: [put(l.sx), put(l.sy), put(l.sz)],
            t_min: put(l.t_min),
            t_max: put(t_max),
        }
    }
}

/// True when lane `lane`'s ray hits one of the triangles of `blocks` on
/// its `[t_min, t_max]`; `k` is the packet's axis permutation. Blocks go
/// two at a time (an odd last block twice: the same triangles, the same
/// answer). Per triangle, in the lane's sheared frame (`A = v0 - o`, ...):
///
/// ```text
/// A_x' = A_kx - S_x A_kz,  A_y' = A_ky - S_y A_kz   (same for B, C)
/// U = C_x' B_y' - C_y' B_x',  V = A_x' C_y' - A_y' C_x',  W = B_x' A_y' - B_y' A_x'
/// miss when U, V, W have mixed signs, or det = U + V + W is 0 or NaN
/// t = (U S_z A_kz + V S_z B_kz + W S_z C_kz) / det,  hit when t_min <= t <= t_max
/// ```
///
/// A triangle with an exact 0 among `U, V, W` is decided by the scalar
/// test (which recomputes them in `f64`). A pair of blocks whose 8
/// triangles all have mixed signs is rejected before the rest: a
/// strictly negative (positive) `f32` `U` means the exact `C_x' B_y' -
/// C_y' B_x'` is negative (positive), since rounding is monotone, so the
/// `f64` recomputation has the same signs. So is a triangle whose `A_x'`
/// is NaN (the NaN vertices of unused slots): `V`, `W` and `det` are NaN
/// then, in `f32` and in `f64`.
#[inline(always)]
pub(super) fn leaf_hit(
    blocks: &[TriBlock],
    r: &LaneRays,
    lane: usize,
    k: (usize, usize, usize),
) -> bool {
    let (kx, ky, kz) = k;
    unsafe {
        let (ox, oy, oz) = (
            _mm256_set1_ps(r.o[kx][lane]),
            _mm256_set1_ps(r.o[ky][lane]),
            _mm256_set1_ps(r.o[kz][lane]),
        );
        let (sx, sy, sz) = (
            _mm256_set1_ps(r.s[0][lane]),
            _mm256_set1_ps(r.s[1][lane]),
            _mm256_set1_ps(r.s[2][lane]),
        );
        let (t_min, t_max) = (_mm256_set1_ps(r.t_min[lane]), _mm256_set1_ps(r.t_max[lane]));
        let z = _mm256_setzero_ps();
        for pair in blocks.chunks(2) {
            let (b0, b1) = (&pair[0], pair.get(1).unwrap_or(&pair[0]));
            let (ax, ay, az) = sheared(b0, b1, 0, k, (ox, oy, oz), (sx, sy, sz));
            let (bx, by, bz) = sheared(b0, b1, 1, k, (ox, oy, oz), (sx, sy, sz));
            let (cx, cy, cz) = sheared(b0, b1, 2, k, (ox, oy, oz), (sx, sy, sz));
            let u = _mm256_sub_ps(_mm256_mul_ps(cx, by), _mm256_mul_ps(cy, bx));
            let v = _mm256_sub_ps(_mm256_mul_ps(ax, cy), _mm256_mul_ps(ay, cx));
            let w = _mm256_sub_ps(_mm256_mul_ps(bx, ay), _mm256_mul_ps(by, ax));
            // Mixed signs, or a NaN vertex (an unused slot: no hit either way).
            let mixed = _mm256_or_ps(mixed_signs(u, v, w), _mm256_cmp_ps::<_CMP_UNORD_Q>(ax, ax));
            if _mm256_movemask_ps(mixed) == 0xff {
                continue;
            }
            let zero = _mm256_movemask_ps(_mm256_or_ps(
                _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_EQ_OQ>(u, z),
                    _mm256_cmp_ps::<_CMP_EQ_OQ>(v, z),
                ),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(w, z),
            )) as u32;
            let (bad, t, _) = distance(u, v, w, [az, bz, cz], mixed);
            let inside = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GE_OQ>(t, t_min),
                _mm256_cmp_ps::<_CMP_LE_OQ>(t, t_max),
            );
            let ok = _mm256_movemask_ps(_mm256_andnot_ps(bad, inside)) as u32;
            if ok & !zero != 0 {
                return true;
            }
            if zero != 0 && zeros_hit(pair, zero, r, lane, k) {
                return true;
            }
        }
    }
    false
}

/// Vertex `i` of the 8 triangles of `b0` (low half) and `b1` (high half)
/// in the lane's sheared frame: `(A_x', A_y', S_z A_kz)`.
#[inline(always)]
fn sheared(
    b0: &TriBlock,
    b1: &TriBlock,
    i: usize,
    (kx, ky, kz): (usize, usize, usize),
    (ox, oy, oz): (__m256, __m256, __m256),
    (sx, sy, sz): (__m256, __m256, __m256),
) -> (__m256, __m256, __m256) {
    unsafe {
        let ax = _mm256_sub_ps(
            _mm256_loadu2_m128(b1.v[i][kx].as_ptr(), b0.v[i][kx].as_ptr()),
            ox,
        );
        let ay = _mm256_sub_ps(
            _mm256_loadu2_m128(b1.v[i][ky].as_ptr(), b0.v[i][ky].as_ptr()),
            oy,
        );
        let az = _mm256_sub_ps(
            _mm256_loadu2_m128(b1.v[i][kz].as_ptr(), b0.v[i][kz].as_ptr()),
            oz,
        );
        (
            _mm256_sub_ps(ax, _mm256_mul_ps(sx, az)),
            _mm256_sub_ps(ay, _mm256_mul_ps(sy, az)),
            _mm256_mul_ps(sz, az),
        )
    }
}

/// The triangles of `pair` in `zero` (bit `j`: block `j / 4`, lane
/// `j % 4`), decided by the scalar watertight test of lane `lane`'s ray.
#[cold]
#[inline(never)]
fn zeros_hit(
    pair: &[TriBlock],
    mut zero: u32,
    r: &LaneRays,
    lane: usize,
    (kx, ky, kz): (usize, usize, usize),
) -> bool {
    let sr = ShearedRay {
        origin: Vec3::new(r.o[0][lane], r.o[1][lane], r.o[2][lane]),
        kx,
        ky,
        kz,
        sx: r.s[0][lane],
        sy: r.s[1][lane],
        sz: r.s[2][lane],
    };
    while zero != 0 {
        let j = zero.trailing_zeros() as usize;
        zero &= zero - 1;
        let b = pair.get(j / BLOCK).unwrap_or(&pair[0]);
        let [v0, v1, v2] = b.tri(j % BLOCK);
        if sr
            .intersect(v0, v1, v2, r.t_min[lane], r.t_max[lane])
            .is_some()
        {
            return true;
        }
    }
    false
}
