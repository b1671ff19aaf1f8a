//! Packets of 8 coherent rays through the wide BVH with AVX2 (one ray per
//! lane): each box and each triangle is loaded once for 8 rays.
//!
//! A packet runs here when its 8 rays are valid and share the direction's
//! octant and the watertight test's axis permutation (neighbouring pixels
//! nearly always do); otherwise, and on CPUs without AVX2, the 8 rays are
//! traced one by one. Every lane's triangle test is the single ray's,
//! operation for operation (no fused multiply-add, the division exact),
//! and the lanes' hits are merged with the single ray's rule (nearest `t`,
//! ties to the smallest index). A packet visits every box that one of its
//! rays enters, a superset of each ray's own visit, so its answers are
//! each ray's [`Bvh::closest_hit`] and [`Bvh::any_hit`], bit for bit.
//!
//! The `#[inline(always)]` helpers hold intrinsics in `unsafe` blocks: they
//! are called only from this module's `#[target_feature(enable = "avx2")]`
//! functions (reached only when AVX2 was detected), into which they are
//! inlined, so every intrinsic runs on a CPU that has it.
#![allow(unsafe_code)]
#![allow(clippy::undocumented_unsafe_blocks)]

use std::arch::x86_64::*;

use crate::Ray;
use crate::traverse::{Hit, ROBUST};
use crate::wide::{BLOCK, Bvh, EMPTY, LEAF, WIDTH, leaf_blocks};
use glam::Vec3;

/// Per-lane ray data as vectors.
struct Lanes {
    o: [__m256; 3],
    inv: [__m256; 3],
    box_min: __m256,
    t_min: __m256,
    widen_abs: __m256,
    // Sheared frame: origin along kx, ky, kz, and S.
    okx: __m256,
    oky: __m256,
    okz: __m256,
    sx: __m256,
    sy: __m256,
    sz: __m256,
}

/// The packet's shared traversal order and permutation.
struct Packet {
    l: Lanes,
    near: [usize; 3],
    far: [usize; 3],
    k: (usize, usize, usize),
}

/// The 8 rays' data as lanes, when they share the octant and the
/// watertight permutation (else `None`: trace them one by one). The rays
/// are valid. Each lane's values are those of `RayPre::new` (the same
/// operations: `1 / safe(d)`, `S = (d_kx / d_kz, d_ky / d_kz, 1 / d_kz)`).
#[target_feature(enable = "avx2,fma")]
fn setup(rays: &[Ray; 8], bounds: Option<(Vec3, Vec3)>) -> Option<Packet> {
    // Transpose: row r = field r of the 8 rays.
    let mut a = [[0.0f32; 8]; 8];
    for (k, r) in rays.iter().enumerate() {
        let f = [
            r.origin.x,
            r.origin.y,
            r.origin.z,
            r.direction.x,
            r.direction.y,
            r.direction.z,
            r.t_min,
            r.t_max,
        ];
        for (row, x) in f.into_iter().enumerate() {
            a[row][k] = x;
        }
    }
    let v = |r: usize| unsafe_load(&a[r]);
    let o = [v(0), v(1), v(2)];
    let d = [v(3), v(4), v(5)];
    let sign = _mm256_set1_ps(-0.0);
    let minpos = _mm256_set1_ps(f32::MIN_POSITIVE);
    let abs = d.map(|x| _mm256_andnot_ps(sign, x));
    let inv = [0, 1, 2].map(|i| {
        let small = _mm256_cmp_ps::<_CMP_LT_OQ>(abs[i], minpos);
        let repl = _mm256_or_ps(minpos, _mm256_and_ps(d[i], sign));
        _mm256_div_ps(_mm256_set1_ps(1.0), _mm256_blendv_ps(d[i], repl, small))
    });
    let mut near = [0; 3];
    let mut far = [0; 3];
    for i in 0..3 {
        let neg = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(inv[i], _mm256_setzero_ps()));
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
    let e = _mm256_blendv_ps(
        e,
        _mm256_set1_ps(f32::INFINITY),
        _mm256_cmp_ps::<_CMP_UNORD_Q>(e, e),
    );
    let t_min = v(6);
    let box_min = _mm256_sub_ps(
        _mm256_sub_ps(
            t_min,
            _mm256_mul_ps(_mm256_andnot_ps(sign, t_min), _mm256_set1_ps(1.0 / 1024.0)),
        ),
        e,
    );
    let dkz_inv = _mm256_div_ps(_mm256_set1_ps(1.0), d[kz]);
    Some(Packet {
        l: Lanes {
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
        },
        near,
        far,
        k: (kx, ky, kz),
    })
}

/// Whether these (valid) rays go as one packet.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn is_packet(rays: &[Ray; 8], bounds: Option<(Vec3, Vec3)>) -> bool {
    setup(rays, bounds).is_some()
}

/// `Widen::hi` per lane: `t + |t| / 1024 + e`.
#[inline(always)]
fn widen_hi(l: &Lanes, t: __m256) -> __m256 {
    unsafe {
        let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), t);
        _mm256_add_ps(
            _mm256_add_ps(t, _mm256_mul_ps(abs, _mm256_set1_ps(1.0 / 1024.0))),
            l.widen_abs,
        )
    }
}

/// The largest lane of `v` among `mask`'s lanes (`-inf` when none).
#[inline(always)]
fn hmax(v: __m256, mask: u32) -> f32 {
    let mut a = [0.0f32; 8];
    // SAFETY: 8 floats.
    unsafe { _mm256_storeu_ps(a.as_mut_ptr(), v) };
    let mut m = f32::NEG_INFINITY;
    for (k, x) in a.iter().enumerate() {
        if mask & (1 << k) != 0 {
            m = m.max(*x);
        }
    }
    m
}

/// The smallest lane of `v` (masked lanes hold `+inf`).
#[inline(always)]
fn hmin(v: __m256) -> f32 {
    unsafe {
        let a = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let b = _mm_min_ps(a, _mm_movehl_ps(a, a));
        let c = _mm_min_ss(b, _mm_shuffle_ps::<1>(b, b));
        _mm_cvtss_f32(c)
    }
}

/// `(plane - o) inv` per lane.
#[inline(always)]
fn slab(plane: f32, o: __m256, inv: __m256) -> __m256 {
    unsafe { _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(plane), o), inv) }
}

/// One child box against the 8 lanes: `(mask of lanes entering, their
/// entry distances)`.
#[inline(always)]
fn child_box(
    n: &crate::wide::WideNode,
    i: usize,
    l: &Lanes,
    near: &[usize; 3],
    far: &[usize; 3],
    b_max: __m256,
) -> (u32, __m256) {
    unsafe {
        let t_near = _mm256_max_ps(
            _mm256_max_ps(
                _mm256_max_ps(
                    slab(n.b[near[0]][i], l.o[0], l.inv[0]),
                    slab(n.b[near[1]][i], l.o[1], l.inv[1]),
                ),
                slab(n.b[near[2]][i], l.o[2], l.inv[2]),
            ),
            l.box_min,
        );
        let t_far = _mm256_min_ps(
            _mm256_mul_ps(
                _mm256_min_ps(
                    _mm256_min_ps(
                        slab(n.b[far[0]][i], l.o[0], l.inv[0]),
                        slab(n.b[far[1]][i], l.o[1], l.inv[1]),
                    ),
                    slab(n.b[far[2]][i], l.o[2], l.inv[2]),
                ),
                _mm256_set1_ps(ROBUST),
            ),
            b_max,
        );
        let m = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t_near, t_far)) as u32;
        (m, t_near)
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

/// One triangle against the 8 lanes, the watertight test of
/// `ShearedRay::intersect` per lane (with its `f64` recomputation when
/// one of `U, V, W` is exactly 0): `(mask hit, t, b1, b2)`.
#[inline(always)]
fn triangle(
    b: &crate::wide::TriBlock,
    lane: usize,
    l: &Lanes,
    k: (usize, usize, usize),
    t_max: __m256,
) -> (u32, __m256, __m256, __m256) {
    unsafe {
        let (ax, ay, az) = sheared(&b.v[0], lane, l, k);
        let (bx, by, bz) = sheared(&b.v[1], lane, l, k);
        let (cx, cy, cz) = sheared(&b.v[2], lane, l, k);
        let u = _mm256_sub_ps(_mm256_mul_ps(cx, by), _mm256_mul_ps(cy, bx));
        let vv = _mm256_sub_ps(_mm256_mul_ps(ax, cy), _mm256_mul_ps(ay, cx));
        let w = _mm256_sub_ps(_mm256_mul_ps(bx, ay), _mm256_mul_ps(by, ax));
        let z = _mm256_setzero_ps();
        let zero = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(u, z),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(vv, z),
            ),
            _mm256_cmp_ps::<_CMP_EQ_OQ>(w, z),
        );
        // An exact 0: recompute U, V, W of those lanes in f64 (the
        // products of two f32 are exact there), as the scalar test does.
        let (u, vv, w) = if _mm256_movemask_ps(zero) != 0 {
            let (u2, v2, w2) = edges_f64(ax, ay, bx, by, cx, cy);
            (
                _mm256_blendv_ps(u, u2, zero),
                _mm256_blendv_ps(vv, v2, zero),
                _mm256_blendv_ps(w, w2, zero),
            )
        } else {
            (u, vv, w)
        };
        let neg = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_LT_OQ>(u, z),
                _mm256_cmp_ps::<_CMP_LT_OQ>(vv, z),
            ),
            _mm256_cmp_ps::<_CMP_LT_OQ>(w, z),
        );
        let pos = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(u, z),
                _mm256_cmp_ps::<_CMP_GT_OQ>(vv, z),
            ),
            _mm256_cmp_ps::<_CMP_GT_OQ>(w, z),
        );
        let det = _mm256_add_ps(_mm256_add_ps(u, vv), w);
        let bad = _mm256_or_ps(
            _mm256_and_ps(neg, pos),
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(det, z),
                _mm256_cmp_ps::<_CMP_UNORD_Q>(det, det),
            ),
        );
        let tt = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(u, az), _mm256_mul_ps(vv, bz)),
            _mm256_mul_ps(w, cz),
        );
        let inv = _mm256_div_ps(_mm256_set1_ps(1.0), det);
        let t = _mm256_mul_ps(tt, inv);
        let inside = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(t, l.t_min),
            _mm256_cmp_ps::<_CMP_LE_OQ>(t, t_max),
        );
        let ok = _mm256_andnot_ps(bad, inside);
        (
            _mm256_movemask_ps(ok) as u32,
            t,
            _mm256_mul_ps(vv, inv),
            _mm256_mul_ps(w, inv),
        )
    }
}

/// Deep enough for any tree (see `wide_traverse.rs`).
const STACK: usize = 7 * 96 + WIDTH;

/// The nearest hits of 8 rays (valid, [`uniform`]).
#[target_feature(enable = "avx2,fma")]
pub(crate) fn closest8(bvh: &Bvh, rays: &[Ray; 8]) -> Option<[Option<Hit>; 8]> {
    let Packet { l, near, far, k } = setup(rays, bvh.bounds())?;
    let t0: [f32; 8] = core::array::from_fn(|i| rays[i].t_max);
    // Per lane: nearest t so far, its triangle (i32::MAX = none) and
    // barycentrics.
    let mut t_max = unsafe_load(&t0);
    let mut prim = _mm256_set1_epi32(i32::MAX);
    let mut b1 = _mm256_setzero_ps();
    let mut b2 = _mm256_setzero_ps();
    let mut b_max = widen_hi(&l, t_max);
    let mut b_max_hi = hmax(b_max, 0xff);
    let mut stack = Stack::new();
    let mut code = 0u32;
    loop {
        if code & LEAF == 0 {
            let n = &bvh.nodes[code as usize];
            let mut c = [(0u32, 0.0f32); WIDTH];
            let mut len = 0;
            for i in 0..WIDTH {
                if n.child[i] == EMPTY {
                    break;
                }
                let (m, tn) = child_box(n, i, &l, &near, &far, b_max);
                if m == 0 {
                    continue;
                }
                let key = hmin(_mm256_blendv_ps(
                    _mm256_set1_ps(f32::INFINITY),
                    tn,
                    mask_of(m),
                ));
                let e = (n.child[i], key);
                let mut j = len;
                while j > 0 && c[j - 1].1 < e.1 {
                    c[j] = c[j - 1];
                    j -= 1;
                }
                c[j] = e;
                len += 1;
            }
            if len > 0 {
                for &e in &c[..len - 1] {
                    stack.push(e);
                }
                code = c[len - 1].0;
                continue;
            }
        } else {
            let (first, count) = leaf_blocks(code);
            for b in &bvh.blocks[first..first + count] {
                for lane in 0..BLOCK {
                    let id = b.id[lane];
                    if id == u32::MAX {
                        break;
                    }
                    let (ok, t, nb1, nb2) = triangle(b, lane, &l, k, t_max);
                    let mut accept = 0;
                    if ok != 0 {
                        {
                            let idv = _mm256_set1_epi32(id as i32);
                            let closer = _mm256_cmp_ps::<_CMP_LT_OQ>(t, t_max);
                            let tie = _mm256_and_ps(
                                _mm256_cmp_ps::<_CMP_EQ_OQ>(t, t_max),
                                _mm256_castsi256_ps(_mm256_cmpgt_epi32(prim, idv)),
                            );
                            let acc = _mm256_and_ps(_mm256_or_ps(closer, tie), mask_of(ok));
                            accept = _mm256_movemask_ps(acc) as u32;
                            t_max = _mm256_blendv_ps(t_max, t, acc);
                            b1 = _mm256_blendv_ps(b1, nb1, acc);
                            b2 = _mm256_blendv_ps(b2, nb2, acc);
                            prim = _mm256_castps_si256(_mm256_blendv_ps(
                                _mm256_castsi256_ps(prim),
                                _mm256_castsi256_ps(idv),
                                acc,
                            ));
                        }
                    }
                    if accept != 0 {
                        b_max = widen_hi(&l, t_max);
                        b_max_hi = hmax(b_max, 0xff);
                    }
                }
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

/// True per lane when the ray hits anything (valid, [`uniform`] rays).
#[target_feature(enable = "avx2,fma")]
pub(crate) fn any8(bvh: &Bvh, rays: &[Ray; 8]) -> Option<u32> {
    let Packet { l, near, far, k } = setup(rays, bvh.bounds())?;
    let t0: [f32; 8] = core::array::from_fn(|i| rays[i].t_max);
    let t_max = unsafe_load(&t0);
    let b_max = widen_hi(&l, t_max);
    let mut done = 0u32;
    let mut stack = Stack::new();
    let mut code = 0u32;
    loop {
        if code & LEAF == 0 {
            let n = &bvh.nodes[code as usize];
            for i in 0..WIDTH {
                if n.child[i] == EMPTY {
                    break;
                }
                let (m, _) = child_box(n, i, &l, &near, &far, b_max);
                if m & !done != 0 {
                    stack.push((n.child[i], 0.0));
                }
            }
        } else {
            let (first, count) = leaf_blocks(code);
            'blocks: for b in &bvh.blocks[first..first + count] {
                for lane in 0..BLOCK {
                    if b.id[lane] == u32::MAX {
                        break;
                    }
                    let (ok, _, _, _) = triangle(b, lane, &l, k, t_max);
                    done |= ok;
                    if done == 0xff {
                        return Some(done);
                    }
                }
                if done == 0xff {
                    break 'blocks;
                }
            }
        }
        match stack.pop() {
            Some((c, _)) => code = c,
            None => return Some(done),
        }
    }
}

#[inline(always)]
fn unsafe_load(a: &[f32; 8]) -> __m256 {
    // SAFETY: 8 floats; only called inside the AVX2 functions.
    unsafe { _mm256_loadu_ps(a.as_ptr()) }
}

/// The lane mask `m` as a vector of all-ones / zero lanes.
#[inline(always)]
fn mask_of(m: u32) -> __m256 {
    unsafe {
        let bits = _mm256_set_epi32(128, 64, 32, 16, 8, 4, 2, 1);
        let v = _mm256_and_si256(_mm256_set1_epi32(m as i32), bits);
        _mm256_castsi256_ps(_mm256_cmpeq_epi32(v, bits))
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
