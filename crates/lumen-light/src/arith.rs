//! Pieces of arithmetic every shading path shares, in the order Mesa
//! computes them: [`dp3`], [`normalize_dp3`] and [`pow_by`].

use glam::Vec3;
// Without std the float functions are libm's (see `simd.rs`).
#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

use crate::{pow, pow_llvmpipe};

/// The dot product `a . b` summed as Mesa's fixed-function `DP3` sums it on
/// llvmpipe, `a.x b.x + (a.y b.y + a.z b.z)` (glam's `dot` sums left to
/// right). The order decides the sign of an `n . l` whose terms cancel, as
/// on the terminator of a symmetric mesh, and with it OpenGL's `f` (the
/// whole specular term at shininess 0) and a spot's strict cutoff test;
/// measured against glref (`tests/gl_conformance.rs`).
#[inline(always)]
pub(crate) fn dp3(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + (a.y * b.y + a.z * b.z)
}

/// `v / |v|` as Mesa normalises on llvmpipe: the fixed-function vertex
/// program's `emit_normalize_vec3` (`DP3`, `RSQ`, `MUL`) and GLSL's
/// `normalize` (`v * inversesqrt(dot(v, v))`, NIR's `fdot3` summed
/// `x + (y + z)`, `frsq` as `1 / sqrt`, `lp_build_rsqrt`), i.e.
///
/// ```text
/// v (1 / sqrt(v.x v.x + (v.y v.y + v.z v.z)))
/// ```
///
/// the zero vector when that reciprocal is not positive and finite (a zero,
/// huge or non-finite `v`), as [`lumen_math::halfway`] and
/// `Vec3::normalize_or_zero`, which sum `|v|^2` left to right.
///
/// ```
/// use lumen_light::normalize_dp3;
/// use lumen_math::Vec3;
///
/// let v = Vec3::new(3.0, 0.0, 4.0);
/// assert_eq!(normalize_dp3(v), Vec3::new(0.6, 0.0, 0.8));
/// assert_eq!(normalize_dp3(Vec3::ZERO), Vec3::ZERO);
/// ```
#[must_use]
#[inline(always)]
pub fn normalize_dp3(v: Vec3) -> Vec3 {
    let r = 1.0 / dp3(v, v).sqrt();
    if r > 0.0 && r.is_finite() {
        v * r
    } else {
        Vec3::ZERO
    }
}

/// An interpolated normal made unit as GLSL's `normalize` makes it
/// ([`normalize_dp3`]), `+z` where that fails (a zero, huge or non-finite
/// normal): the per-pixel normal of the OpenGL preset's Phong shading.
///
/// ```
/// use lumen_light::unit_normal_dp3;
/// use lumen_math::Vec3;
///
/// assert_eq!(unit_normal_dp3(Vec3::new(0.0, 0.0, -2.0)), Vec3::NEG_Z);
/// assert_eq!(unit_normal_dp3(Vec3::ZERO), Vec3::Z);
/// ```
#[must_use]
#[inline(always)]
pub fn unit_normal_dp3(n: Vec3) -> Vec3 {
    let u = normalize_dp3(n);
    if u == Vec3::ZERO { Vec3::Z } else { u }
}

/// `x^y` by llvmpipe's `pow` ([`pow_llvmpipe`]) when `llvmpipe` is set
/// ([`LightModel::llvmpipe_arithmetic`](crate::LightModel::llvmpipe_arithmetic)), else lumen's [`pow`].
#[inline(always)]
pub(crate) fn pow_by(llvmpipe: bool, x: f32, y: f32) -> f32 {
    if llvmpipe {
        pow_llvmpipe(x, y)
    } else {
        pow(x, y)
    }
}
