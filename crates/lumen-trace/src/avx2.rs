//! The AVX2 kernel of the wide traversal: a node's 8 boxes in one pass of
//! 256-bit lanes, a block's 4 triangles in 128-bit lanes.
//!
//! Every value is the portable kernel's, operation for operation (separate
//! multiplies and adds, never fused; the division `1 / det` exact), so the
//! hits are the same bits. Lanes whose `U`, `V` or `W` is exactly 0 (where
//! the watertight test recomputes in `f64`) are redone by the scalar test.
//!
//! The methods are `#[inline(always)]` and called only from the
//! `#[target_feature(enable = "avx2,fma")]` traversal functions of
//! `wide_traverse.rs`, which the BVH runs only when
//! `is_x86_feature_detected!("avx2")` said yes; inlined there, each
//! intrinsic is one instruction.
#![allow(unsafe_code)]

use std::arch::x86_64::*;

use crate::traverse::ROBUST;
use crate::wide::{BLOCK, TriBlock, WIDTH, WideNode};
use crate::wide_traverse::{BlockHits, Kernel, RayPre};

/// The AVX2 kernel (see the module doc).
pub(crate) struct Avx2;

impl Kernel for Avx2 {
    #[inline(always)]
    fn node(n: &WideNode, r: &RayPre, t_max: f32, tn: &mut [f32; WIDTH]) -> u32 {
        // SAFETY: only reached inside the AVX2 target-feature functions
        // (module doc); the rows are 32-byte aligned (`WideNode` is
        // `align(32)` and each row 32 bytes), `tn` is 8 floats.
        unsafe {
            let slab = |row: usize, a: usize| {
                _mm256_mul_ps(
                    _mm256_sub_ps(_mm256_load_ps(n.b[row].as_ptr()), _mm256_set1_ps(r.o[a])),
                    _mm256_set1_ps(r.inv[a]),
                )
            };
            let t_near = _mm256_max_ps(
                _mm256_max_ps(
                    _mm256_max_ps(slab(r.near[0], 0), slab(r.near[1], 1)),
                    slab(r.near[2], 2),
                ),
                _mm256_set1_ps(r.box_min),
            );
            let t_far = _mm256_min_ps(
                _mm256_mul_ps(
                    _mm256_min_ps(
                        _mm256_min_ps(slab(r.far[0], 0), slab(r.far[1], 1)),
                        slab(r.far[2], 2),
                    ),
                    _mm256_set1_ps(ROBUST),
                ),
                _mm256_set1_ps(t_max),
            );
            _mm256_storeu_ps(tn.as_mut_ptr(), t_near);
            _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t_near, t_far)) as u32
        }
    }

    #[inline(always)]
    fn block(b: &TriBlock, r: &RayPre, t_max: f32, out: &mut BlockHits) -> u32 {
        let sr = &r.sr;
        let (kx, ky, kz) = (sr.kx, sr.ky, sr.kz);
        // SAFETY: as in `node`; the vertex rows are 16-byte aligned
        // (`TriBlock` is `align(16)` and each row 16 bytes), the outputs 4
        // floats each.
        let (mask, zero) = unsafe {
            let (sx, sy, sz) = (_mm_set1_ps(sr.sx), _mm_set1_ps(sr.sy), _mm_set1_ps(sr.sz));
            let (ox, oy, oz) = (
                _mm_set1_ps(r.o[kx]),
                _mm_set1_ps(r.o[ky]),
                _mm_set1_ps(r.o[kz]),
            );
            // Vertex i in the ray's sheared frame: (x', y', S_z A_kz).
            let sheared = |i: usize| {
                let ax = _mm_sub_ps(_mm_load_ps(b.v[i][kx].as_ptr()), ox);
                let ay = _mm_sub_ps(_mm_load_ps(b.v[i][ky].as_ptr()), oy);
                let az = _mm_sub_ps(_mm_load_ps(b.v[i][kz].as_ptr()), oz);
                (
                    _mm_sub_ps(ax, _mm_mul_ps(sx, az)),
                    _mm_sub_ps(ay, _mm_mul_ps(sy, az)),
                    _mm_mul_ps(sz, az),
                )
            };
            let (ax, ay, az) = sheared(0);
            let (bx, by, bz) = sheared(1);
            let (cx, cy, cz) = sheared(2);
            let u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
            let v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
            let w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
            let z = _mm_setzero_ps();
            let zero = _mm_or_ps(
                _mm_or_ps(
                    _mm_cmp_ps::<_CMP_EQ_OQ>(u, z),
                    _mm_cmp_ps::<_CMP_EQ_OQ>(v, z),
                ),
                _mm_cmp_ps::<_CMP_EQ_OQ>(w, z),
            );
            let neg = _mm_or_ps(
                _mm_or_ps(
                    _mm_cmp_ps::<_CMP_LT_OQ>(u, z),
                    _mm_cmp_ps::<_CMP_LT_OQ>(v, z),
                ),
                _mm_cmp_ps::<_CMP_LT_OQ>(w, z),
            );
            let pos = _mm_or_ps(
                _mm_or_ps(
                    _mm_cmp_ps::<_CMP_GT_OQ>(u, z),
                    _mm_cmp_ps::<_CMP_GT_OQ>(v, z),
                ),
                _mm_cmp_ps::<_CMP_GT_OQ>(w, z),
            );
            let det = _mm_add_ps(_mm_add_ps(u, v), w);
            let bad = _mm_or_ps(
                _mm_and_ps(neg, pos),
                _mm_or_ps(
                    _mm_cmp_ps::<_CMP_EQ_OQ>(det, z),
                    _mm_cmp_ps::<_CMP_UNORD_Q>(det, det),
                ),
            );
            let tt = _mm_add_ps(
                _mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)),
                _mm_mul_ps(w, cz),
            );
            let inv = _mm_div_ps(_mm_set1_ps(1.0), det);
            let t = _mm_mul_ps(tt, inv);
            let inside = _mm_and_ps(
                _mm_cmp_ps::<_CMP_GE_OQ>(t, _mm_set1_ps(r.t_min)),
                _mm_cmp_ps::<_CMP_LE_OQ>(t, _mm_set1_ps(t_max)),
            );
            let ok = _mm_andnot_ps(bad, inside);
            _mm_storeu_ps(out.t.as_mut_ptr(), t);
            _mm_storeu_ps(out.b1.as_mut_ptr(), _mm_mul_ps(v, inv));
            _mm_storeu_ps(out.b2.as_mut_ptr(), _mm_mul_ps(w, inv));
            (_mm_movemask_ps(ok) as u32, _mm_movemask_ps(zero) as u32)
        };
        if zero == 0 {
            return mask & !zero;
        }
        // Rare: an exact 0 among U, V, W; the scalar test decides in f64.
        let mut mask = mask & !zero;
        let mut z = zero;
        while z != 0 {
            let k = z.trailing_zeros() as usize;
            z &= z - 1;
            let [v0, v1, v2] = b.tri(k);
            if let Some((t, b1, b2)) = sr.intersect(v0, v1, v2, r.t_min, t_max) {
                out.t[k] = t;
                out.b1[k] = b1;
                out.b2[k] = b2;
                mask |= 1 << k;
            }
        }
        debug_assert!(mask < 1 << BLOCK);
        mask
    }
}
