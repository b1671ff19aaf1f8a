//! The build's references and boxes: 32-byte SSE vectors.

use glam::{Vec3, Vec4};

/// A triangle's box during the build, 32 bytes in two 4-float vectors
/// (SSE on x86-64: a box grows by one `min` and one `max`): `lo.w` holds
/// the caller's index as the bits `index + 2^23` (a normal float, never a
/// denormal that would slow the arithmetic on `w`), `hi.w` is 0. The centroid is the box
/// centre `lo / 2 + hi / 2` (halved first so huge coordinates never
/// overflow), computed where needed.
#[derive(Clone, Copy, Debug)]
pub(super) struct PrimRef {
    pub(super) lo: Vec4,
    pub(super) hi: Vec4,
}

impl PrimRef {
    #[inline(always)]
    pub(super) fn id(&self) -> u32 {
        self.lo.w.to_bits() - ID_BIAS
    }
    /// The centroid (its `w` is meaningless).
    #[inline(always)]
    pub(super) fn c(&self) -> Vec4 {
        self.lo * 0.5 + self.hi * 0.5
    }
    /// The centroid's coordinate along `A`.
    #[inline(always)]
    pub(super) fn c_along<const A: usize>(&self) -> f32 {
        let (lo, hi) = match A {
            0 => (self.lo.x, self.hi.x),
            1 => (self.lo.y, self.hi.y),
            _ => (self.lo.z, self.hi.z),
        };
        lo * 0.5 + hi * 0.5
    }
}

/// Added to an index before its bits go into `PrimRef::lo.w` (indices are
/// below `2^30`, so the float is normal and finite).
pub(super) const ID_BIAS: u32 = 1 << 23;

/// A box (or centroid bounds) in 4-float vectors; `w` is ignored (the
/// references' index bits flow through it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    pub(super) lo: Vec4,
    pub(super) hi: Vec4,
}

impl Aabb {
    pub(super) const EMPTY: Self = Self {
        lo: Vec4::splat(f32::INFINITY),
        hi: Vec4::splat(f32::NEG_INFINITY),
    };
    #[inline(always)]
    pub(super) fn grow(&mut self, lo: Vec4, hi: Vec4) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }
    #[inline(always)]
    pub(super) fn union(&self, o: &Self) -> Self {
        Self {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
    /// Half the surface area (enough for cost ratios); 0 when empty.
    #[inline(always)]
    pub(super) fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec4::ZERO);
        let a = d.x * d.y + d.y * d.z + d.z * d.x;
        if a.is_finite() { a } else { f32::MAX }
    }
    /// The box moved outward ([`super::widened`]; `w` 0).
    pub(super) fn widened(&self) -> Self {
        let (lo, hi) = super::widened(self.lo3(), self.hi3());
        Self {
            lo: lo.extend(0.0),
            hi: hi.extend(0.0),
        }
    }
    pub(super) fn lo3(&self) -> Vec3 {
        self.lo.truncate()
    }
    pub(super) fn hi3(&self) -> Vec3 {
        self.hi.truncate()
    }
}
