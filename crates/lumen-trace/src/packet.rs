//! Packets of 8 coherent rays through the wide BVH with AVX2 (one ray per
//! lane): each node and each triangle is loaded once for 8 rays.
//!
//! A packet runs here when its 8 rays are valid and share the direction's
//! octant and the watertight test's axis permutation (neighbouring pixels
//! nearly always do); otherwise, and on CPUs without AVX2, the 8 rays are
//! traced one by one.
//!
//! **Nodes: one conservative test for the whole packet** (the packet's
//! frustum, as Embree's coherent packets do). Per axis `a`, with the
//! lanes' origins in `[o_lo, o_hi]` and inverse directions in
//! `[inv_lo, inv_hi]` (one sign, the octant's), a node's 8 children are
//! tested at once against the interval of the lanes' slab distances:
//!
//! ```text
//! near plane N: tn_a = min((N - o_n) inv_lo, (N - o_n) inv_hi),  o_n = o_hi if inv > 0 else o_lo
//! far plane F:  tf_a = max((F - o_f) inv_lo, (F - o_f) inv_hi),  o_f = o_lo if inv > 0 else o_hi
//! tn = max(tn_x, tn_y, tn_z, min of the lanes' box_min)
//! tf = min(min(tf_x, tf_y, tf_z) * (1 + 2 gamma_3), max of the lanes' box t_max)
//! entered = tn <= tf
//! ```
//!
//! Every operation is the single ray's (`(plane - o) inv`, rounded the
//! same way), and rounding is monotone, so `tn` is at most and `tf` at
//! least what any lane computes for itself: a child that one lane enters
//! is entered by the packet. The packet visits a superset of each lane's
//! own nodes, and `tn` is a lower bound of every lane's entry (the key of
//! the nearest-first order, and of skipping a popped child entered beyond
//! every lane's nearest hit).
//!
//! **Triangles: exact per lane.** Every lane's triangle test is the single
//! ray's, operation for operation (no fused multiply-add, the division
//! exact), and the lanes' hits are merged with the single ray's rule
//! (nearest `t`, ties to the smallest index). So the answers are each
//! ray's [`Bvh::closest_hit`] and [`Bvh::any_hit`], bit for bit.
//!
//! The `#[inline(always)]` helpers hold intrinsics in `unsafe` blocks: they
//! are called only from this module's `#[target_feature(enable = "avx2")]`
//! functions (reached only when AVX2 was detected), into which they are
//! inlined, so every intrinsic runs on a CPU that has it.
#![allow(unsafe_code)]
#![allow(clippy::undocumented_unsafe_blocks)]

use std::arch::x86_64::*;

mod any;
mod lanes;
mod one;

pub(crate) use any::any8;
use lanes::{Frustum, Lanes, Packet, bcast_max, mask_of, setup, widen_hi};

use crate::Ray;
use crate::traverse::{Hit, ROBUST};
use crate::wide::{BLOCK, Bvh, LEAF, WIDTH, leaf_blocks};
use glam::Vec3;

/// Whether these rays go as one packet.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn is_packet(rays: &[Ray; 8], bounds: Option<(Vec3, Vec3)>) -> bool {
    setup(rays, bounds).is_some()
}

/// A node's 8 children against the packet's frustum (module doc), on
/// `[box_min, b_max]` (`b_max` the largest lane's, broadcast): the mask of
/// the children entered and their entry bounds `tn`. `P`: the lanes'
/// inverse directions are equal (`inv_lo = inv_hi` on every axis, as for
/// shadow rays towards a distant light), so `min((N - o) inv_lo, (N - o)
/// inv_hi)` is the one product `(N - o) inv_lo`, the same bits.
#[inline(always)]
fn node_box<const P: bool>(
    n: &crate::wide::WideNode,
    f: &Frustum,
    b_max: __m256,
    tn: &mut [f32; WIDTH],
) -> u32 {
    // SAFETY: the rows are 32-byte aligned (`WideNode` is `align(32)` and
    // each row 32 bytes), `tn` is 8 floats.
    unsafe {
        let t_near = _mm256_max_ps(
            _mm256_max_ps(
                _mm256_max_ps(plane_lo::<P>(n, f, 0), plane_lo::<P>(n, f, 1)),
                plane_lo::<P>(n, f, 2),
            ),
            f.box_min,
        );
        let t_far = _mm256_min_ps(
            _mm256_mul_ps(
                _mm256_min_ps(
                    _mm256_min_ps(plane_hi::<P>(n, f, 0), plane_hi::<P>(n, f, 1)),
                    plane_hi::<P>(n, f, 2),
                ),
                _mm256_set1_ps(ROBUST),
            ),
            b_max,
        );
        _mm256_storeu_ps(tn.as_mut_ptr(), t_near);
        _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t_near, t_far)) as u32
    }
}

/// The lower bound of the lanes' distances to the near plane of axis `a`
/// of the 8 children (module doc; `P` as in [`node_box`]).
#[inline(always)]
fn plane_lo<const P: bool>(n: &crate::wide::WideNode, f: &Frustum, a: usize) -> __m256 {
    // SAFETY: as in `node_box`.
    unsafe {
        let d = _mm256_sub_ps(_mm256_load_ps(n.b[f.near[a]].as_ptr()), f.o_near[a]);
        if P {
            _mm256_mul_ps(d, f.inv_lo[a])
        } else {
            _mm256_min_ps(_mm256_mul_ps(d, f.inv_lo[a]), _mm256_mul_ps(d, f.inv_hi[a]))
        }
    }
}

/// The upper bound of the lanes' distances to the far plane of axis `a`.
#[inline(always)]
fn plane_hi<const P: bool>(n: &crate::wide::WideNode, f: &Frustum, a: usize) -> __m256 {
    // SAFETY: as in `node_box`.
    unsafe {
        let d = _mm256_sub_ps(_mm256_load_ps(n.b[f.far[a]].as_ptr()), f.o_far[a]);
        if P {
            _mm256_mul_ps(d, f.inv_lo[a])
        } else {
            _mm256_max_ps(_mm256_mul_ps(d, f.inv_lo[a]), _mm256_mul_ps(d, f.inv_hi[a]))
        }
    }
}

/// A vertex in each lane's sheared frame: `(x', y', S_z A_kz)`.
#[inline(always)]
fn sheared(
    p: &[[f32; BLOCK]; 3],
    lane: usize,
    l: &Lanes,
    k: (usize, usize, usize),
) -> (__m256, __m256, __m256) {
    unsafe {
        let ax = _mm256_sub_ps(_mm256_set1_ps(p[k.0][lane]), l.okx);
        let ay = _mm256_sub_ps(_mm256_set1_ps(p[k.1][lane]), l.oky);
        let az = _mm256_sub_ps(_mm256_set1_ps(p[k.2][lane]), l.okz);
        (
            _mm256_sub_ps(ax, _mm256_mul_ps(l.sx, az)),
            _mm256_sub_ps(ay, _mm256_mul_ps(l.sy, az)),
            _mm256_mul_ps(l.sz, az),
        )
    }
}

/// `U = C_x' B_y' - C_y' B_x'`, `V`, `W` in `f64`, rounded to `f32`: the
/// scalar test's recomputation, 4 lanes at a time.
#[inline(always)]
fn edges_f64(
    ax: __m256,
    ay: __m256,
    bx: __m256,
    by: __m256,
    cx: __m256,
    cy: __m256,
) -> (__m256, __m256, __m256) {
    (
        cross_f64(cx, by, cy, bx),
        cross_f64(ax, cy, ay, cx),
        cross_f64(bx, ay, by, ax),
    )
}

/// `p q - r s` per lane in `f64`, rounded to `f32`.
#[inline(always)]
fn cross_f64(p: __m256, q: __m256, r: __m256, s: __m256) -> __m256 {
    unsafe {
        let (p0, p1) = (
            _mm256_cvtps_pd(_mm256_castps256_ps128(p)),
            _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(p)),
        );
        let (q0, q1) = (
            _mm256_cvtps_pd(_mm256_castps256_ps128(q)),
            _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(q)),
        );
        let (r0, r1) = (
            _mm256_cvtps_pd(_mm256_castps256_ps128(r)),
            _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(r)),
        );
        let (s0, s1) = (
            _mm256_cvtps_pd(_mm256_castps256_ps128(s)),
            _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(s)),
        );
        let l = _mm256_sub_pd(_mm256_mul_pd(p0, q0), _mm256_mul_pd(r0, s0));
        let h = _mm256_sub_pd(_mm256_mul_pd(p1, q1), _mm256_mul_pd(r1, s1));
        _mm256_set_m128(_mm256_cvtpd_ps(h), _mm256_cvtpd_ps(l))
    }
}

/// Per lane: all ones when `U, V, W` have mixed signs (one negative and
/// one positive; zeros and NaN count as neither).
#[inline(always)]
pub(super) fn mixed_signs(u: __m256, v: __m256, w: __m256) -> __m256 {
    unsafe {
        let z = _mm256_setzero_ps();
        let neg = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_LT_OQ>(u, z),
                _mm256_cmp_ps::<_CMP_LT_OQ>(v, z),
            ),
            _mm256_cmp_ps::<_CMP_LT_OQ>(w, z),
        );
        let pos = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(u, z),
                _mm256_cmp_ps::<_CMP_GT_OQ>(v, z),
            ),
            _mm256_cmp_ps::<_CMP_GT_OQ>(w, z),
        );
        _mm256_and_ps(neg, pos)
    }
}

/// Per lane, from the edge functions `U, V, W`, the sheared `z` of the
/// three vertices and the lanes of `mixed` signs: the lanes that cannot
/// hit (mixed signs, `det = U + V + W` zero or NaN), the distance
/// `t = (U a_z + V b_z + W c_z) (1 / det)` and `1 / det`.
#[inline(always)]
pub(super) fn distance(
    u: __m256,
    v: __m256,
    w: __m256,
    [az, bz, cz]: [__m256; 3],
    mixed: __m256,
) -> (__m256, __m256, __m256) {
    unsafe {
        let z = _mm256_setzero_ps();
        let det = _mm256_add_ps(_mm256_add_ps(u, v), w);
        let bad = _mm256_or_ps(
            mixed,
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(det, z),
                _mm256_cmp_ps::<_CMP_UNORD_Q>(det, det),
            ),
        );
        let tt = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(u, az), _mm256_mul_ps(v, bz)),
            _mm256_mul_ps(w, cz),
        );
        let inv = _mm256_div_ps(_mm256_set1_ps(1.0), det);
        (bad, _mm256_mul_ps(tt, inv), inv)
    }
}

/// One triangle's hit in the 8 lanes: the mask of the lanes hit, and per
/// lane `t`, `V`, `W` and `1 / det` (so `b1 = V / det`, `b2 = W / det`).
struct TriHit {
    mask: u32,
    t: __m256,
    v: __m256,
    w: __m256,
    inv: __m256,
}

/// One triangle against the 8 lanes, the watertight test of
/// `ShearedRay::intersect` per lane (with its `f64` recomputation when
/// one of `U, V, W` is exactly 0). Lanes in `skip` need no answer: when
/// the signs of `U, V, W` reject every other lane, the division is not
/// done and the mask is 0.
#[inline(always)]
fn triangle(
    b: &crate::wide::TriBlock,
    lane: usize,
    l: &Lanes,
    k: (usize, usize, usize),
    t_max: __m256,
    skip: u32,
) -> TriHit {
    unsafe {
        let (ax, ay, az) = sheared(&b.v[0], lane, l, k);
        let (bx, by, bz) = sheared(&b.v[1], lane, l, k);
        let (cx, cy, cz) = sheared(&b.v[2], lane, l, k);
        let u = _mm256_sub_ps(_mm256_mul_ps(cx, by), _mm256_mul_ps(cy, bx));
        let vv = _mm256_sub_ps(_mm256_mul_ps(ax, cy), _mm256_mul_ps(ay, cx));
        let w = _mm256_sub_ps(_mm256_mul_ps(bx, ay), _mm256_mul_ps(by, ax));
        let z = _mm256_setzero_ps();
        // Lanes whose f32 U, V, W have mixed signs miss: a strictly
        // negative (positive) f32 U means the exact `C_x' B_y' - C_y' B_x'`
        // is negative (positive), rounding being monotone, so the f64
        // recomputation below keeps those signs. When they are all the
        // lanes asked about, the rest is not done.
        let mixed = mixed_signs(u, vv, w);
        if (_mm256_movemask_ps(mixed) as u32 | skip) == 0xff {
            return TriHit {
                mask: 0,
                t: z,
                v: z,
                w: z,
                inv: z,
            };
        }
        let zero = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(u, z),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(vv, z),
            ),
            _mm256_cmp_ps::<_CMP_EQ_OQ>(w, z),
        );
        // An exact 0: recompute U, V, W of those lanes in f64 (the
        // products of two f32 are exact there), as the scalar test does.
        let (u, vv, w, mixed) = if _mm256_movemask_ps(zero) != 0 {
            let (u2, v2, w2) = edges_f64(ax, ay, bx, by, cx, cy);
            let (u, vv, w) = (
                _mm256_blendv_ps(u, u2, zero),
                _mm256_blendv_ps(vv, v2, zero),
                _mm256_blendv_ps(w, w2, zero),
            );
            (u, vv, w, mixed_signs(u, vv, w))
        } else {
            (u, vv, w, mixed)
        };
        let (bad, t, inv) = distance(u, vv, w, [az, bz, cz], mixed);
        let inside = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(t, l.t_min),
            _mm256_cmp_ps::<_CMP_LE_OQ>(t, t_max),
        );
        let ok = _mm256_andnot_ps(bad, inside);
        TriHit {
            mask: _mm256_movemask_ps(ok) as u32 & !skip,
            t,
            v: vv,
            w,
            inv,
        }
    }
}

/// Deep enough for any tree (see `wide_traverse.rs`).
const STACK: usize = 7 * 96 + WIDTH;

/// Sorts the entered children of `n` (`mask`, entry bounds `tn`) nearest
/// first, pushes all but the nearest (farthest first) and returns the
/// nearest.
#[inline(always)]
fn descend(n: &crate::wide::WideNode, mut mask: u32, tn: &[f32; WIDTH], stack: &mut Stack) -> u32 {
    let first = mask.trailing_zeros() as usize;
    mask &= mask - 1;
    if mask == 0 {
        return n.child[first];
    }
    let mut c = [(0u32, 0.0f32); WIDTH];
    c[0] = (n.child[first], tn[first]);
    let mut len = 1;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let e = (n.child[i], tn[i]);
        let mut j = len;
        while j > 0 && c[j - 1].1 < e.1 {
            c[j] = c[j - 1];
            j -= 1;
        }
        c[j] = e;
        len += 1;
    }
    for &e in &c[..len - 1] {
        stack.push(e);
    }
    c[len - 1].0
}

/// The nearest hits of 8 rays, or `None` when they do not go as one
/// packet ([`setup`]).
#[target_feature(enable = "avx2,fma")]
pub(crate) fn closest8(bvh: &Bvh, rays: &[Ray; 8]) -> Option<[Option<Hit>; 8]> {
    let (Packet { l, f, k }, t0) = setup(rays, bvh.bounds())?;
    // Per lane: nearest t so far, its triangle (i32::MAX = none) and
    // barycentrics.
    let mut t_max = t0;
    let mut prim = _mm256_set1_epi32(i32::MAX);
    let mut b1 = _mm256_setzero_ps();
    let mut b2 = _mm256_setzero_ps();
    let mut b_max = bcast_max(widen_hi(&l, t_max));
    let mut b_max_hi = _mm256_cvtss_f32(b_max);
    let mut stack = Stack::new();
    let mut tn = [0.0f32; WIDTH];
    let mut code = 0u32;
    loop {
        if code & LEAF == 0 {
            let n = &bvh.nodes[code as usize];
            let mask = node_box::<false>(n, &f, b_max, &mut tn);
            if mask != 0 {
                code = descend(n, mask, &tn, &mut stack);
                continue;
            }
        } else {
            let (first, count) = leaf_blocks(code);
            let mut accepted = false;
            for b in &bvh.blocks[first..first + count] {
                for lane in 0..BLOCK {
                    let id = b.id[lane];
                    if id == u32::MAX {
                        break;
                    }
                    let h = triangle(b, lane, &l, k, t_max, 0);
                    if h.mask != 0 {
                        let idv = _mm256_set1_epi32(id as i32);
                        let closer = _mm256_cmp_ps::<_CMP_LT_OQ>(h.t, t_max);
                        let tie = _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_EQ_OQ>(h.t, t_max),
                            _mm256_castsi256_ps(_mm256_cmpgt_epi32(prim, idv)),
                        );
                        let acc = _mm256_and_ps(_mm256_or_ps(closer, tie), mask_of(h.mask));
                        t_max = _mm256_blendv_ps(t_max, h.t, acc);
                        b1 = _mm256_blendv_ps(b1, _mm256_mul_ps(h.v, h.inv), acc);
                        b2 = _mm256_blendv_ps(b2, _mm256_mul_ps(h.w, h.inv), acc);
                        prim = _mm256_castps_si256(_mm256_blendv_ps(
                            _mm256_castsi256_ps(prim),
                            _mm256_castsi256_ps(idv),
                            acc,
                        ));
                        accepted = true;
                    }
                }
            }
            if accepted {
                b_max = bcast_max(widen_hi(&l, t_max));
                b_max_hi = _mm256_cvtss_f32(b_max);
            }
        }
        loop {
            match stack.pop() {
                None => return Some(finish(t_max, prim, b1, b2)),
                Some((c, t)) if t <= b_max_hi => {
                    code = c;
                    break;
                }
                Some(_) => {}
            }
        }
    }
}

/// A traversal stack of `(child code, entry key)`, never read before
/// written.
struct Stack {
    e: [core::mem::MaybeUninit<(u32, f32)>; STACK],
    sp: usize,
}

impl Stack {
    #[inline(always)]
    fn new() -> Self {
        Self {
            e: [const { core::mem::MaybeUninit::uninit() }; STACK],
            sp: 0,
        }
    }
    #[inline(always)]
    fn push(&mut self, e: (u32, f32)) {
        self.e[self.sp] = core::mem::MaybeUninit::new(e);
        self.sp += 1;
    }
    #[inline(always)]
    fn pop(&mut self) -> Option<(u32, f32)> {
        if self.sp == 0 {
            return None;
        }
        self.sp -= 1;
        // SAFETY: entries below `sp` were written by `push`.
        Some(unsafe { self.e[self.sp].assume_init() })
    }
}

#[target_feature(enable = "avx2,fma")]
fn finish(t: __m256, prim: __m256i, b1: __m256, b2: __m256) -> [Option<Hit>; 8] {
    let mut tm = [0.0f32; 8];
    let mut pr = [0i32; 8];
    let mut x1 = [0.0f32; 8];
    let mut x2 = [0.0f32; 8];
    // SAFETY: 8 lanes each.
    unsafe {
        _mm256_storeu_ps(tm.as_mut_ptr(), t);
        _mm256_storeu_si256(pr.as_mut_ptr().cast(), prim);
        _mm256_storeu_ps(x1.as_mut_ptr(), b1);
        _mm256_storeu_ps(x2.as_mut_ptr(), b2);
    }
    core::array::from_fn(|k| {
        (pr[k] != i32::MAX).then_some(Hit {
            t: tm[k],
            prim: pr[k] as u32,
            b1: x1[k],
            b2: x2[k],
        })
    })
}
