//! Closest-hit and any-hit traversal of the [`Bvh`].

use glam::Vec3;

use crate::bvh::{Node, STACK};
use crate::triangle::ShearedRay;
use crate::{BinaryBvh, Ray};

/// A ray's nearest intersection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter of the hit (in units of the ray direction's length).
    pub t: f32,
    /// The index of the triangle hit, in the slice the BVH was built from.
    pub prim: u32,
    /// Barycentric weight of the triangle's second vertex.
    pub b1: f32,
    /// Barycentric weight of the third vertex (the first has `1 - b1 - b2`).
    pub b2: f32,
}

/// `1 + 2 gamma(3)`: widens a box's exit distance so rounding in the slab
/// test never loses a hit (Ize, "Robust BVH Ray Traversal", JCGT 2013).
pub(crate) const ROBUST: f32 =
    1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Relative widening of the box tests' range (see [`Widen`]).
const WIDEN_REL: f32 = 1.0 / 1024.0;

/// How far the box tests widen a ray's range `[t_min, t_max]` beyond the
/// triangle test's: the `t` of a hit and the entry distance of the box
/// around its triangle are rounded differently, so a box whose computed
/// entry lies a few ulps beyond the nearest hit so far may still hold a
/// triangle hit at exactly that `t` (a tie, which goes to the smaller
/// index). Boxes are tested on
///
/// ```text
/// [t_min - |t_min| / 1024 - e, t_max + |t_max| / 1024 + e],
/// e = 16 eps s / |d_kz|
/// ```
///
/// with `s` the largest coordinate magnitude of the scene's bounds and the
/// origin and `d_kz` the direction's largest component (`eps s` bounds the
/// rounding of a coordinate, `1 / |d_kz|` turns it into `t`). Only boxes
/// are widened; hits stay on the exact range.
#[derive(Clone, Copy)]
pub(crate) struct Widen {
    abs: f32,
}

impl Widen {
    pub fn new(ray: &Ray, bounds: Option<(Vec3, Vec3)>) -> Self {
        let (lo, hi) = bounds.unwrap_or((Vec3::ZERO, Vec3::ZERO));
        let s = lo.abs().max(hi.abs()).max(ray.origin.abs()).max_element();
        let d = ray.direction.abs().max_element();
        let abs = 16.0 * f32::EPSILON * s / d;
        Self {
            abs: if abs.is_nan() { f32::INFINITY } else { abs },
        }
    }
    #[inline(always)]
    pub fn lo(self, t: f32) -> f32 {
        t - t.abs() * WIDEN_REL - self.abs
    }
    #[inline(always)]
    pub fn hi(self, t: f32) -> f32 {
        t + t.abs() * WIDEN_REL + self.abs
    }
}

/// The slab test's per-ray data: origin and the inverse direction, whose
/// zero components are replaced by `±1 / f32::MIN_POSITIVE` so no NaN
/// (0 times infinity) can appear.
#[derive(Clone, Copy)]
struct Slabs {
    o: Vec3,
    inv: Vec3,
    neg: [bool; 3],
}

impl Slabs {
    fn new(ray: &Ray) -> Self {
        let safe = |d: f32| {
            if d.abs() < f32::MIN_POSITIVE {
                f32::MIN_POSITIVE.copysign(d)
            } else {
                d
            }
        };
        let d = ray.direction;
        let inv = Vec3::new(1.0 / safe(d.x), 1.0 / safe(d.y), 1.0 / safe(d.z));
        Self {
            o: ray.origin,
            inv,
            neg: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0],
        }
    }

    /// The entry distance into `node`'s box on `[t_min, t_max]`, if any.
    #[inline(always)]
    fn enter(&self, node: &Node, t_min: f32, t_max: f32) -> Option<f32> {
        let t0 = (node.lo - self.o) * self.inv;
        let t1 = (node.hi - self.o) * self.inv;
        let tn = t0.min(t1).max_element().max(t_min);
        let tf = (t0.max(t1).min_element() * ROBUST).min(t_max);
        (tn <= tf).then_some(tn)
    }
}

impl BinaryBvh {
    /// The nearest triangle hit by `ray` on `[t_min, t_max]` (either facing),
    /// or `None`. Ties in `t` go to the smallest triangle index, so the
    /// answer is exactly that of testing every triangle
    /// ([`closest_hit_brute_force`]). Invalid rays ([`Ray::is_valid`]:
    /// NaN or infinite components, a zero direction, an empty range) hit
    /// nothing.
    ///
    /// Traversal: depth first, nearer child first (by the direction's sign
    /// on the node's split axis), skipping boxes entered beyond the nearest
    /// hit so far.
    #[must_use]
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        if !ray.is_valid() || self.nodes.is_empty() {
            return None;
        }
        let sr = ShearedRay::new(ray);
        let slabs = Slabs::new(ray);
        let widen = Widen::new(ray, self.bounds());
        let b_min = widen.lo(ray.t_min);
        let mut best: Option<Hit> = None;
        let mut t_max = ray.t_max;
        let mut b_max = widen.hi(t_max);
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut idx = 0u32;
        slabs.enter(&self.nodes[0], b_min, b_max)?;
        loop {
            let node = &self.nodes[idx as usize];
            let count = node.count();
            if count > 0 {
                let first = node.a as usize;
                for k in first..first + count as usize {
                    let [v0, v1, v2] = self.tris[k];
                    if let Some((t, b1, b2)) = sr.intersect(v0, v1, v2, ray.t_min, t_max) {
                        let id = self.ids[k];
                        if t < t_max || best.is_none_or(|h| id < h.prim) {
                            t_max = t;
                            b_max = widen.hi(t);
                            best = Some(Hit {
                                t,
                                prim: id,
                                b1,
                                b2,
                            });
                        }
                    }
                }
            } else {
                let (mut near, mut far) = (idx + 1, node.a);
                if slabs.neg[node.axis()] {
                    core::mem::swap(&mut near, &mut far);
                }
                let tn = slabs.enter(&self.nodes[near as usize], b_min, b_max);
                let tf = slabs.enter(&self.nodes[far as usize], b_min, b_max);
                match (tn, tf) {
                    (Some(_), Some(_)) => {
                        stack[sp] = far;
                        sp += 1;
                        idx = near;
                        continue;
                    }
                    (Some(_), None) => {
                        idx = near;
                        continue;
                    }
                    (None, Some(_)) => {
                        idx = far;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next box still in front of the nearest hit.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                idx = stack[sp];
                if slabs
                    .enter(&self.nodes[idx as usize], b_min, b_max)
                    .is_some()
                {
                    break;
                }
            }
        }
    }

    /// True when `ray` hits any triangle on `[t_min, t_max]` (for shadow
    /// rays). Invalid rays hit nothing. Equal to `closest_hit(ray).is_some()`.
    #[must_use]
    pub fn any_hit(&self, ray: &Ray) -> bool {
        if !ray.is_valid() || self.nodes.is_empty() {
            return false;
        }
        let sr = ShearedRay::new(ray);
        let slabs = Slabs::new(ray);
        let (t_min, t_max) = (ray.t_min, ray.t_max);
        let widen = Widen::new(ray, self.bounds());
        let (b_min, b_max) = (widen.lo(t_min), widen.hi(t_max));
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        if slabs.enter(&self.nodes[0], b_min, b_max).is_none() {
            return false;
        }
        stack[0] = 0;
        sp += 1;
        while sp > 0 {
            sp -= 1;
            let node = &self.nodes[stack[sp] as usize];
            let count = node.count();
            if count > 0 {
                let first = node.a as usize;
                for k in first..first + count as usize {
                    let [v0, v1, v2] = self.tris[k];
                    if sr.intersect(v0, v1, v2, t_min, t_max).is_some() {
                        return true;
                    }
                }
            } else {
                let idx = stack[sp];
                let (mut near, mut far) = (idx + 1, node.a);
                if slabs.neg[node.axis()] {
                    core::mem::swap(&mut near, &mut far);
                }
                if slabs
                    .enter(&self.nodes[far as usize], b_min, b_max)
                    .is_some()
                {
                    stack[sp] = far;
                    sp += 1;
                }
                if slabs
                    .enter(&self.nodes[near as usize], b_min, b_max)
                    .is_some()
                {
                    stack[sp] = near;
                    sp += 1;
                }
            }
        }
        false
    }
}

/// The reference answer of [`crate::Bvh::closest_hit`] over the same `triangles`:
/// every triangle with finite vertices tested in index order with the same
/// watertight test, the nearest kept (ties to the smallest index).
#[must_use]
pub fn closest_hit_brute_force(triangles: &[[Vec3; 3]], ray: &Ray) -> Option<Hit> {
    if !ray.is_valid() {
        return None;
    }
    let sr = ShearedRay::new(ray);
    let mut best: Option<Hit> = None;
    for (i, t) in triangles.iter().enumerate() {
        if !(t[0].is_finite() && t[1].is_finite() && t[2].is_finite()) {
            continue;
        }
        let t_max = best.map_or(ray.t_max, |h| h.t);
        if let Some((t, b1, b2)) = sr.intersect(t[0], t[1], t[2], ray.t_min, t_max)
            && best.is_none_or(|h| t < h.t)
        {
            best = Some(Hit {
                t,
                prim: i as u32,
                b1,
                b2,
            });
        }
    }
    best
}
