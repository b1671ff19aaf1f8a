//! The lanes the SIMD kernels of [`super`] compute on: the [`Lanes`]
//! trait, its portable implementation [`F8`] (the AVX2 one is
//! `super::avx2`), pairs of lane sets ([`X2`]) and points ([`V8`]).

// The lane loops index several arrays at the same `i`.
#![allow(clippy::needless_range_loop)]

use glam::Vec3;
use lumen_math::clamp01;
// Without std the float functions are libm's.
#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

/// Points per SIMD group of [`PreparedLights::shade_soa`](crate::PreparedLights::shade_soa).
pub const LANES: usize = 8;

/// Eight `f32` lanes and the operations the kernels use on them. Each
/// operation computes per lane exactly what the scalar code computes (the
/// same IEEE operation on the same operands), so every implementation gives
/// the scalar code's bits.
pub(crate) trait Lanes:
    Copy
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Div<Output = Self>
{
    /// The lane conditions.
    type Mask: Copy;
    /// The number of lanes (at most [`MAX_WIDTH`]).
    const WIDTH: usize;
    /// `x` on every lane.
    fn splat(x: f32) -> Self;
    /// Entries `start .. start + WIDTH` of `s`.
    fn load(s: &[f32], start: usize) -> Self;
    /// Writes the lanes to `out[..WIDTH]`.
    fn write(self, out: &mut [f32]);
    /// `-x` (the sign bit flipped).
    fn neg(self) -> Self;
    /// `sqrt(x)`.
    fn sqrt(self) -> Self;
    /// `f32::max(x, 0.0)`: `x` where `x > 0`, else `+0` (NaN and `-0`
    /// included).
    fn max0(self) -> Self;
    /// [`clamp01`]: `min(max(x, 0), 1)`, NaN becomes 0.
    fn clamp01(self) -> Self;
    /// `x > t` (false for NaN).
    fn gt(self, t: f32) -> Self::Mask;
    /// `lo <= x <= hi` (false for NaN).
    fn within(self, lo: f32, hi: f32) -> Self::Mask;
    /// `x > 0 && x` finite (false for NaN).
    fn positive_finite(self) -> Self::Mask;
    /// `if m { a } else { b }` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// True when some lane of `m` is true.
    fn any(m: Self::Mask) -> bool;
    /// True when every lane of `m` is true.
    fn all(m: Self::Mask) -> bool;
    /// True when some lane is not `+-0` (NaN counts as not 0).
    fn any_nonzero(self) -> bool;
    /// True when every lane is `<= t` (false for NaN).
    fn all_le(self, t: f32) -> bool;
    /// [`pow`](crate::pow)`(x, y)` per lane.
    fn pow(self, y: f32) -> Self;
    /// [`pow`](crate::pow)`(x, y)` on the lanes where `x >= 0` (not NaN);
    /// the other lanes are unspecified (callers select them away). Saves
    /// the negative-or-NaN select.
    #[inline(always)]
    fn pow_nonneg(self, y: f32) -> Self {
        self.pow(y)
    }
    /// [`pow_llvmpipe`](crate::pow_llvmpipe)`(x, y)` on the lanes where
    /// `x >= 0` (not NaN); the other lanes are unspecified.
    fn pow_llvmpipe_nonneg(self, y: f32) -> Self;
}

/// The most lanes a [`Lanes`] type has.
pub(crate) const MAX_WIDTH: usize = 2 * LANES;

/// The portable lanes: every operation is one short loop over the lanes
/// with no branch inside, which LLVM vectorises.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F8(pub(crate) [f32; LANES]);

/// The portable lane conditions.
#[derive(Clone, Copy, Debug)]
pub(crate) struct M8(pub(crate) [bool; LANES]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl core::ops::$tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                let mut r = [0.0; LANES];
                for i in 0..LANES {
                    r[i] = self.0[i] $op o.0[i];
                }
                F8(r)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl F8 {
    #[inline(always)]
    pub(crate) fn map(self, f: impl Fn(f32) -> f32) -> Self {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = f(self.0[i]);
        }
        Self(r)
    }
    #[inline(always)]
    pub(crate) fn test(self, f: impl Fn(f32) -> bool) -> M8 {
        let mut r = [false; LANES];
        for i in 0..LANES {
            r[i] = f(self.0[i]);
        }
        M8(r)
    }
}

impl Lanes for F8 {
    type Mask = M8;
    const WIDTH: usize = LANES;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Self([x; LANES])
    }
    #[inline(always)]
    fn load(s: &[f32], start: usize) -> Self {
        let mut o = [0.0; LANES];
        o.copy_from_slice(&s[start..start + LANES]);
        Self(o)
    }
    #[inline(always)]
    fn write(self, out: &mut [f32]) {
        out[..LANES].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.map(|v| v.max(0.0))
    }
    #[inline(always)]
    fn clamp01(self) -> Self {
        self.map(clamp01)
    }
    #[inline(always)]
    fn gt(self, t: f32) -> M8 {
        self.test(|x| x > t)
    }
    #[inline(always)]
    fn within(self, lo: f32, hi: f32) -> M8 {
        self.test(|x| (lo..=hi).contains(&x))
    }
    #[inline(always)]
    fn positive_finite(self) -> M8 {
        self.test(|r| r.is_finite() && r > 0.0)
    }
    #[inline(always)]
    fn select(m: M8, a: Self, b: Self) -> Self {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = if m.0[i] { a.0[i] } else { b.0[i] };
        }
        Self(r)
    }
    #[inline(always)]
    fn any(m: M8) -> bool {
        m.0.contains(&true)
    }
    #[inline(always)]
    fn all(m: M8) -> bool {
        !m.0.contains(&false)
    }
    #[inline(always)]
    fn any_nonzero(self) -> bool {
        self.0.iter().any(|&a| a != 0.0)
    }
    #[inline(always)]
    fn all_le(self, t: f32) -> bool {
        self.0.iter().all(|&x| x <= t)
    }
    #[inline(always)]
    fn pow(self, y: f32) -> Self {
        // Branch-free, so it vectorises.
        self.map(|v| crate::pow(v, y))
    }
    #[inline(always)]
    fn pow_llvmpipe_nonneg(self, y: f32) -> Self {
        self.map(|v| crate::pow_llvmpipe(v, y))
    }
}

/// Two sets of lanes side by side: every operation on both (the lanes
/// `0 .. S::WIDTH` in the first, the next `S::WIDTH` in the second).
#[derive(Clone, Copy, Debug)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) struct X2<S>(pub(crate) S, pub(crate) S);

macro_rules! pairwise {
    ($tr:ident, $f:ident) => {
        impl<S: Lanes> core::ops::$tr for X2<S> {
            type Output = X2<S>;
            #[inline(always)]
            fn $f(self, o: X2<S>) -> X2<S> {
                X2(
                    core::ops::$tr::$f(self.0, o.0),
                    core::ops::$tr::$f(self.1, o.1),
                )
            }
        }
    };
}
pairwise!(Add, add);
pairwise!(Sub, sub);
pairwise!(Mul, mul);
pairwise!(Div, div);

impl<S: Lanes> Lanes for X2<S> {
    type Mask = (S::Mask, S::Mask);
    const WIDTH: usize = 2 * S::WIDTH;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        X2(S::splat(x), S::splat(x))
    }
    #[inline(always)]
    fn load(s: &[f32], start: usize) -> Self {
        X2(S::load(s, start), S::load(s, start + S::WIDTH))
    }
    #[inline(always)]
    fn write(self, out: &mut [f32]) {
        self.0.write(out);
        self.1.write(&mut out[S::WIDTH..]);
    }
    #[inline(always)]
    fn neg(self) -> Self {
        X2(self.0.neg(), self.1.neg())
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        X2(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn max0(self) -> Self {
        X2(self.0.max0(), self.1.max0())
    }
    #[inline(always)]
    fn clamp01(self) -> Self {
        X2(self.0.clamp01(), self.1.clamp01())
    }
    #[inline(always)]
    fn gt(self, t: f32) -> Self::Mask {
        (self.0.gt(t), self.1.gt(t))
    }
    #[inline(always)]
    fn within(self, lo: f32, hi: f32) -> Self::Mask {
        (self.0.within(lo, hi), self.1.within(lo, hi))
    }
    #[inline(always)]
    fn positive_finite(self) -> Self::Mask {
        (self.0.positive_finite(), self.1.positive_finite())
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        X2(S::select(m.0, a.0, b.0), S::select(m.1, a.1, b.1))
    }
    #[inline(always)]
    fn any(m: Self::Mask) -> bool {
        S::any(m.0) | S::any(m.1)
    }
    #[inline(always)]
    fn all(m: Self::Mask) -> bool {
        S::all(m.0) & S::all(m.1)
    }
    #[inline(always)]
    fn any_nonzero(self) -> bool {
        self.0.any_nonzero() | self.1.any_nonzero()
    }
    #[inline(always)]
    fn all_le(self, t: f32) -> bool {
        self.0.all_le(t) & self.1.all_le(t)
    }
    #[inline(always)]
    fn pow(self, y: f32) -> Self {
        X2(self.0.pow(y), self.1.pow(y))
    }
    #[inline(always)]
    fn pow_nonneg(self, y: f32) -> Self {
        X2(self.0.pow_nonneg(y), self.1.pow_nonneg(y))
    }
    #[inline(always)]
    fn pow_llvmpipe_nonneg(self, y: f32) -> Self {
        X2(self.0.pow_llvmpipe_nonneg(y), self.1.pow_llvmpipe_nonneg(y))
    }
}

/// Three coordinates of one set of lanes of points.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V8<S> {
    pub(crate) x: S,
    pub(crate) y: S,
    pub(crate) z: S,
}

impl<S: Lanes> V8<S> {
    #[inline(always)]
    pub(crate) fn splat(v: Vec3) -> Self {
        Self {
            x: S::splat(v.x),
            y: S::splat(v.y),
            z: S::splat(v.z),
        }
    }
    #[inline(always)]
    pub(crate) fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline(always)]
    pub(crate) fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    pub(crate) fn scale(self, s: S) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    #[inline(always)]
    pub(crate) fn div(self, s: S) -> Self {
        Self {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
    #[inline(always)]
    pub(crate) fn neg(self) -> Self {
        Self {
            x: self.x.neg(),
            y: self.y.neg(),
            z: self.z.neg(),
        }
    }
    #[inline(always)]
    pub(crate) fn select(m: S::Mask, a: Self, b: Self) -> Self {
        Self {
            x: S::select(m, a.x, b.x),
            y: S::select(m, a.y, b.y),
            z: S::select(m, a.z, b.z),
        }
    }
    /// Mesa's `DP3` order, `x + (y + z)` (as the scalar `dp3`).
    #[inline(always)]
    pub(crate) fn dp3(self, o: Self) -> S {
        self.x * o.x + (self.y * o.y + self.z * o.z)
    }
    /// glam's order, `(x + y) + z` (as `Vec3::dot`).
    #[inline(always)]
    pub(crate) fn dot(self, o: Self) -> S {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// The points, in the first `S::WIDTH` entries.
    pub(crate) fn lanes(&self) -> [Vec3; MAX_WIDTH] {
        let (mut x, mut y, mut z) = ([0.0; MAX_WIDTH], [0.0; MAX_WIDTH], [0.0; MAX_WIDTH]);
        self.x.write(&mut x);
        self.y.write(&mut y);
        self.z.write(&mut z);
        core::array::from_fn(|i| Vec3::new(x[i], y[i], z[i]))
    }
}
