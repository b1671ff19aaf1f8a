//! Closest-hit and any-hit traversal of the 8-wide [`Bvh`], written once
//! over a [`Kernel`] (the 8-box and 4-triangle tests) and compiled for the
//! portable kernel and, inside an AVX2 `#[target_feature]` function, for
//! the AVX2 one (`avx2.rs`).
#![allow(unsafe_code)]

use core::mem::MaybeUninit;

use crate::Ray;
use crate::simd::Simd;
use crate::traverse::{Hit, ROBUST, Widen};
use crate::triangle::ShearedRay;
use crate::wide::{BLOCK, Bvh, LEAF, TriBlock, WIDTH, WideNode, leaf_blocks};

/// A ray prepared for the wide tests: the slab test's origin and inverse
/// direction (zero components replaced by `±1 / f32::MIN_POSITIVE`), the
/// rows of a node holding each axis's near and far planes (by the sign of
/// the direction), and the watertight test's sheared ray.
#[derive(Clone, Copy)]
pub(crate) struct RayPre {
    pub o: [f32; 3],
    pub inv: [f32; 3],
    pub near: [usize; 3],
    pub far: [usize; 3],
    /// The triangle test's `t_min`.
    pub t_min: f32,
    /// The box tests' `t_min` ([`Widen::lo`]).
    pub box_min: f32,
    pub sr: ShearedRay,
    pub widen: Widen,
}

impl RayPre {
    #[inline(always)]
    pub fn new(ray: &Ray, bounds: Option<(glam::Vec3, glam::Vec3)>) -> Self {
        let safe = |d: f32| {
            if d.abs() < f32::MIN_POSITIVE {
                f32::MIN_POSITIVE.copysign(d)
            } else {
                d
            }
        };
        let d = ray.direction;
        let inv = [1.0 / safe(d.x), 1.0 / safe(d.y), 1.0 / safe(d.z)];
        let near = [0, 1, 2].map(|a| 2 * a + usize::from(inv[a] < 0.0));
        let far = [0, 1, 2].map(|a| 2 * a + usize::from(inv[a] >= 0.0));
        let widen = Widen::new(ray, bounds);
        Self {
            o: ray.origin.to_array(),
            inv,
            near,
            far,
            t_min: ray.t_min,
            box_min: widen.lo(ray.t_min),
            sr: ShearedRay::new(ray),
            widen,
        }
    }
}

/// The hits of one block's lanes (valid where the mask says).
#[derive(Clone, Copy, Default)]
pub(crate) struct BlockHits {
    pub t: [f32; BLOCK],
    pub b1: [f32; BLOCK],
    pub b2: [f32; BLOCK],
}

/// The two tests the traversal is made of.
pub(crate) trait Kernel {
    /// The 8 children of `n` against the ray on `[box_min, t_max]` (the
    /// widened range, [`Widen`]): the mask
    /// of the children entered (bit `i` = slot `i`) and, in `tn`, each
    /// one's entry distance. Per slot, with `N` and `F` the near and far
    /// planes of each axis:
    ///
    /// ```text
    /// tn = max((N_x - o_x) inv_x, (N_y - o_y) inv_y, (N_z - o_z) inv_z, box_min)
    /// tf = min(min((F_x - o_x) inv_x, ...) * (1 + 2 gamma_3), t_max)
    /// entered = tn <= tf
    /// ```
    fn node(n: &WideNode, r: &RayPre, t_max: f32, tn: &mut [f32; WIDTH]) -> u32;

    /// The 4 triangles of `b` on `[t_min, t_max]`: the mask of the lanes
    /// hit, their `t` and barycentrics in `out`, exactly
    /// [`ShearedRay::intersect`]'s per lane.
    fn block(b: &TriBlock, r: &RayPre, t_max: f32, out: &mut BlockHits) -> u32;
}

/// The portable kernel: plain lane loops.
pub(crate) struct Portable;

impl Kernel for Portable {
    #[inline(always)]
    fn node(n: &WideNode, r: &RayPre, t_max: f32, tn: &mut [f32; WIDTH]) -> u32 {
        let mut mask = 0;
        #[allow(clippy::needless_range_loop)] // i indexes 6 rows and tn alike
        for i in 0..WIDTH {
            let s = |row: usize, a: usize| (n.b[row][i] - r.o[a]) * r.inv[a];
            let t_near = s(r.near[0], 0)
                .max(s(r.near[1], 1))
                .max(s(r.near[2], 2))
                .max(r.box_min);
            let t_far =
                (s(r.far[0], 0).min(s(r.far[1], 1)).min(s(r.far[2], 2)) * ROBUST).min(t_max);
            tn[i] = t_near;
            mask |= u32::from(t_near <= t_far) << i;
        }
        mask
    }

    #[inline(always)]
    fn block(b: &TriBlock, r: &RayPre, t_max: f32, out: &mut BlockHits) -> u32 {
        let mut mask = 0;
        for k in 0..BLOCK {
            let [v0, v1, v2] = b.tri(k);
            if let Some((t, b1, b2)) = r.sr.intersect(v0, v1, v2, r.t_min, t_max) {
                out.t[k] = t;
                out.b1[k] = b1;
                out.b2[k] = b2;
                mask |= 1 << k;
            }
        }
        mask
    }
}

/// Deep enough for any tree: the binary tree is at most 96 levels deep
/// (64 of SAH, then halving), a wide node at least one binary level, and
/// each wide node pushes at most 7 children.
const STACK: usize = 7 * 96 + WIDTH;

/// A traversal stack of `(child code, entry distance)`, never read before
/// written.
struct Stack {
    e: [MaybeUninit<(u32, f32)>; STACK],
    sp: usize,
}

impl Stack {
    #[inline(always)]
    fn new() -> Self {
        Self {
            e: [const { MaybeUninit::uninit() }; STACK],
            sp: 0,
        }
    }
    #[inline(always)]
    fn push(&mut self, code: u32, t: f32) {
        // The bound above keeps sp < STACK; indexing checks it anyway.
        self.e[self.sp] = MaybeUninit::new((code, t));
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

/// The nearest hit; `ray` is valid and the tree not empty. Ties in `t` go
/// to the smallest triangle index, so the order of the visit does not
/// matter to the answer: children are visited nearest entry first, and a
/// popped child entered beyond the nearest hit so far is skipped.
#[inline(always)]
pub(crate) fn closest<K: Kernel>(bvh: &Bvh, ray: &Ray) -> Option<Hit> {
    let r = RayPre::new(ray, bvh.bounds());
    let mut t_max = ray.t_max;
    let mut b_max = r.widen.hi(t_max);
    let mut best: Option<Hit> = None;
    let mut stack = Stack::new();
    let mut tn = [0.0f32; WIDTH];
    let mut hits = BlockHits::default();
    let mut code = 0u32;
    loop {
        if code & LEAF == 0 {
            let n = &bvh.nodes[code as usize];
            let mut mask = K::node(n, &r, b_max, &mut tn);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    code = n.child[first];
                    continue;
                }
                // Two or more: sort by entry distance (insertion, at most
                // 8), push all but the nearest, farthest first.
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
                for &(cc, t) in &c[..len - 1] {
                    stack.push(cc, t);
                }
                code = c[len - 1].0;
                continue;
            }
        } else {
            let (first, count) = leaf_blocks(code);
            for b in &bvh.blocks[first..first + count] {
                let mut mask = K::block(b, &r, t_max, &mut hits);
                while mask != 0 {
                    let k = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let (t, id) = (hits.t[k], b.id[k]);
                    if t < t_max || (t == t_max && best.is_none_or(|h| id < h.prim)) {
                        t_max = t;
                        b_max = r.widen.hi(t);
                        best = Some(Hit {
                            t,
                            prim: id,
                            b1: hits.b1[k],
                            b2: hits.b2[k],
                        });
                    }
                }
            }
        }
        loop {
            match stack.pop() {
                None => return best,
                Some((c, t)) if t <= b_max => {
                    code = c;
                    break;
                }
                Some(_) => {}
            }
        }
    }
}

/// True when anything is hit; `ray` is valid and the tree not empty.
#[inline(always)]
pub(crate) fn any<K: Kernel>(bvh: &Bvh, ray: &Ray) -> bool {
    let r = RayPre::new(ray, bvh.bounds());
    let t_max = ray.t_max;
    let b_max = r.widen.hi(t_max);
    let mut stack = Stack::new();
    let mut tn = [0.0f32; WIDTH];
    let mut hits = BlockHits::default();
    let mut code = 0u32;
    loop {
        if code & LEAF == 0 {
            let n = &bvh.nodes[code as usize];
            let mut mask = K::node(n, &r, b_max, &mut tn);
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                stack.push(n.child[i], 0.0);
            }
        } else {
            let (first, count) = leaf_blocks(code);
            for b in &bvh.blocks[first..first + count] {
                if K::block(b, &r, t_max, &mut hits) != 0 {
                    return true;
                }
            }
        }
        match stack.pop() {
            Some((c, _)) => code = c,
            None => return false,
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn closest_avx2(bvh: &Bvh, ray: &Ray) -> Option<Hit> {
    closest::<crate::avx2::Avx2>(bvh, ray)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn any_avx2(bvh: &Bvh, ray: &Ray) -> bool {
    any::<crate::avx2::Avx2>(bvh, ray)
}

impl Bvh {
    /// The nearest triangle hit by `ray` on `[t_min, t_max]` (either facing),
    /// or `None`. Ties in `t` go to the smallest triangle index, so the
    /// answer is exactly that of testing every triangle
    /// ([`crate::closest_hit_brute_force`]) and of [`crate::BinaryBvh`], at
    /// every [`Simd`] level. Invalid rays ([`Ray::is_valid`]: NaN or
    /// infinite components, a zero direction, an empty range) hit nothing.
    #[must_use]
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        if !ray.is_valid() || self.nodes.is_empty() {
            return None;
        }
        match self.simd {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `simd` is Avx2 only when `Simd::detect` found AVX2
            // (`Bvh::with_simd` clamps to it).
            Simd::Avx2 => unsafe { closest_avx2(self, ray) },
            _ => closest::<Portable>(self, ray),
        }
    }

    /// True when `ray` hits any triangle on `[t_min, t_max]` (for shadow
    /// rays): the traversal stops at the first hit. Invalid rays hit
    /// nothing. Equal to `closest_hit(ray).is_some()`.
    #[must_use]
    pub fn any_hit(&self, ray: &Ray) -> bool {
        if !ray.is_valid() || self.nodes.is_empty() {
            return false;
        }
        match self.simd {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `closest_hit`.
            Simd::Avx2 => unsafe { any_avx2(self, ray) },
            _ => any::<Portable>(self, ray),
        }
    }
}

impl Bvh {
    /// [`Bvh::closest_hit`] of 8 rays at once: with AVX2, a packet of 8
    /// coherent rays (the same octant and dominant axis, as neighbouring
    /// pixels nearly always are) walks the tree together, each box and
    /// triangle loaded once for all 8; other packets, and the portable
    /// level, trace the rays one by one. The answers are each ray's own,
    /// bit for bit.
    #[must_use]
    pub fn closest_hit8(&self, rays: &[Ray; 8]) -> [Option<Hit>; 8] {
        #[cfg(target_arch = "x86_64")]
        if self.simd == Simd::Avx2 && !self.nodes.is_empty() {
            // SAFETY: `simd` is Avx2 only when AVX2 was detected. The
            // packet checks that every ray is valid (else `None`).
            if let Some(hits) = unsafe { crate::packet::closest8(self, rays) } {
                return hits;
            }
        }
        core::array::from_fn(|k| self.closest_hit(&rays[k]))
    }

    /// Whether [`Bvh::closest_hit8`] and [`Bvh::any_hit8`] trace `rays` as
    /// one packet (AVX2, valid rays of one octant and dominant axis) rather
    /// than one by one; for tests and benchmarks.
    #[must_use]
    pub fn traces_as_packet(&self, rays: &[Ray; 8]) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.simd == Simd::Avx2 && !self.nodes.is_empty() {
            // SAFETY: as in `closest_hit8`.
            return unsafe { crate::packet::is_packet(rays, self.bounds()) };
        }
        false
    }

    /// [`Bvh::any_hit`] of 8 rays at once (bit `k` for ray `k`), as a
    /// packet like [`Bvh::closest_hit8`]; a lane stops at its first hit and
    /// the packet when every lane has one.
    #[must_use]
    pub fn any_hit8(&self, rays: &[Ray; 8]) -> u8 {
        #[cfg(target_arch = "x86_64")]
        if self.simd == Simd::Avx2 && !self.nodes.is_empty() {
            // SAFETY: `simd` is Avx2 only when AVX2 was detected.
            if let Some(mask) = unsafe { crate::packet::any8(self, rays) } {
                return mask as u8;
            }
        }
        (0..8).fold(0, |m, k| m | (u8::from(self.any_hit(&rays[k])) << k))
    }
}
