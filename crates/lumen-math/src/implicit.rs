//! Normals of implicit surfaces `f(p) = 0`: the normalised gradient.
//!
//! The lecture: for an implicit surface `f(x, y, z) = 0` the normal is given
//! by the gradient `n = [df/dx, df/dy, df/dz]^T`; for the unit sphere
//! `f(p) = p.p - 1` this is `2p`, so `n = p` after normalisation.

use glam::Vec3;

/// The default step `h` for [`gradient`] and [`gradient_normal`]: `1/256`.
///
/// Central differences have truncation error `O(h^2)` and rounding error
/// about `eps |f| / h` (`eps = 2^-23` in `f32`); for `f` and `p` of order 1
/// the sum is smallest near `h = eps^(1/3) ≈ 5e-3`. A power of two keeps
/// `p ± h` exact for many `p`. Scale `h` with the size of the shape.
pub const DEFAULT_STEP: f32 = 1.0 / 256.0;

/// The analytic normal of the unit sphere `f(p) = p.p - 1` at `p`.
///
/// The gradient is `grad f = [df/dx, df/dy, df/dz]^T = 2p`, so the unit
/// normal is `n = p / |p|` (the lecture writes `n = p`, exact on the surface
/// where `|p| = 1`; it is normalised here so that it is unit length off the
/// surface too). Points outward. At the origin (where the gradient vanishes)
/// and for non-finite `p` the normal is undefined and this returns the zero
/// vector; never NaN.
#[must_use]
#[inline]
pub fn sphere_normal(p: Vec3) -> Vec3 {
    crate::try_normalize(p).unwrap_or(Vec3::ZERO)
}

/// The gradient of `f` at `p` by central differences:
/// `df/dx ≈ (f(p + h e_x) - f(p - h e_x)) / 2h`, and likewise for `y` and `z`.
///
/// Error `O(h^2)` for smooth `f`. A step `h` that is not finite and positive
/// is replaced by [`DEFAULT_STEP`]. `f` is evaluated six times.
#[must_use]
pub fn gradient(f: impl Fn(Vec3) -> f32, p: Vec3, h: f32) -> Vec3 {
    let h = if h.is_finite() && h > 0.0 {
        h
    } else {
        DEFAULT_STEP
    };
    let d = |e: Vec3| (f(p + e * h) - f(p - e * h)) / (2.0 * h);
    Vec3::new(d(Vec3::X), d(Vec3::Y), d(Vec3::Z))
}

/// The unit normal of the implicit surface `f(p) = 0` at `p`: the normalised
/// gradient `n = grad f / |grad f|`, with the gradient estimated by central
/// differences of step `h` (see [`gradient`]).
///
/// Points towards increasing `f` (outward for the usual convention that `f`
/// is negative inside). Returns the zero vector where the estimated gradient
/// vanishes or is not finite (a critical point of `f`, or NaN from `f`);
/// never NaN.
#[must_use]
pub fn gradient_normal(f: impl Fn(Vec3) -> f32, p: Vec3, h: f32) -> Vec3 {
    crate::try_normalize(gradient(f, p, h)).unwrap_or(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_sphere(p: Vec3) -> f32 {
        p.dot(p) - 1.0
    }

    #[test]
    fn sphere_normal_is_p_on_the_surface() {
        let p = Vec3::new(1.0, 2.0, -2.0) / 3.0;
        assert!((sphere_normal(p) - p).length() < 1e-6);
        assert!((sphere_normal(p * 5.0) - p).length() < 1e-6);
        assert_eq!(sphere_normal(Vec3::ZERO), Vec3::ZERO);
        assert_eq!(sphere_normal(Vec3::splat(f32::NAN)), Vec3::ZERO);
    }

    #[test]
    fn central_differences_match_the_sphere_gradient() {
        let p = Vec3::new(0.3, -0.8, 0.52);
        let g = gradient(unit_sphere, p, DEFAULT_STEP);
        assert!((g - 2.0 * p).length() < 1e-4, "{g}");
        let n = gradient_normal(unit_sphere, p, DEFAULT_STEP);
        assert!((n - sphere_normal(p)).length() < 1e-5);
    }

    #[test]
    fn bad_step_falls_back_to_the_default() {
        let p = Vec3::new(0.6, 0.0, 0.8);
        for h in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let n = gradient_normal(unit_sphere, p, h);
            assert!((n - p).length() < 1e-5, "h = {h}: {n}");
        }
    }

    #[test]
    fn critical_points_and_nan_give_zero() {
        assert_eq!(gradient_normal(unit_sphere, Vec3::ZERO, 0.01), Vec3::ZERO);
        assert_eq!(gradient_normal(|_| f32::NAN, Vec3::X, 0.01), Vec3::ZERO);
        assert_eq!(gradient_normal(|_| 1.0, Vec3::X, 0.01), Vec3::ZERO);
    }
}
