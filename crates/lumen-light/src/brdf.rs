//! Reflectance as BRDFs: Lambert, Phong and Blinn-Phong, plain and
//! energy-normalised, and the conversion between Phong's and Blinn's
//! exponents.

use core::f32::consts::PI;

use glam::Vec3;
use lumen_math::{Color, halfway, reflect};
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

/// A bidirectional reflectance distribution function.
///
/// The lecture's BRDF is a function of five variables: the frequency of the
/// light (here: the colour channel, so `eval` returns one value per
/// channel) and two angles each for the incoming and outgoing directions
/// (here: the unit vectors `l`, towards the light, and `v`, towards the
/// viewer, relative to the unit normal `n`).
///
/// Reflected radiance is `L_o = integral f(l, v, n) L_i (n . l) dl`; for
/// one light of intensity `L` that is `f L max(n . l, 0)`. Every BRDF here is
/// 0 unless both `l` and `v` are above the surface (`n . l > 0`, `n . v > 0`).
///
/// Note the lighting equation of [`shade`](crate::shade) is not written as
/// `f (n . l)`: its specular term `k_s L_s (n . h)^beta` has no cosine
/// factor, and its diffuse `k_d` is `pi` times [`Lambert`]'s BRDF (OpenGL's
/// light intensities are in units of `pi` times radiance).
pub trait Brdf {
    /// The BRDF `f(l, v, n)` per colour channel.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color;
}

/// True when both directions are strictly above the surface.
#[inline]
fn above(l: Vec3, v: Vec3, n: Vec3) -> bool {
    n.dot(l) > 0.0 && n.dot(v) > 0.0
}

/// `max(c, 0)^e` with `0^0 = 1`.
#[inline]
fn lobe(c: f32, e: f32) -> f32 {
    c.max(0.0).powf(e.max(0.0))
}

/// Lambert's perfectly diffuse reflector: `f = k_d / pi`, the same from
/// every direction. Its directional albedo is exactly `k_d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lambert {
    /// Diffuse reflectance (albedo) `k_d`.
    pub diffuse: Color,
}

impl Brdf for Lambert {
    /// `f = k_d / pi` above the surface.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        if above(l, v, n) {
            self.diffuse * (1.0 / PI)
        } else {
            Color::BLACK
        }
    }
}

/// Phong's specular lobe as a BRDF: `f = k_s max(r . v, 0)^alpha` with
/// `r = 2 (n . l) n - l`. Reciprocal (`r . v = 2 (n . l)(n . v) - l . v` is
/// symmetric in `l` and `v`), not energy-conserving.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    /// Specular reflectance `k_s`.
    pub specular: Color,
    /// Shininess `alpha` (negative taken as 0).
    pub shininess: f32,
}

impl Brdf for Phong {
    /// `f = k_s max(r . v, 0)^alpha` above the surface.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        if above(l, v, n) {
            self.specular * lobe(reflect(l, n).dot(v), self.shininess)
        } else {
            Color::BLACK
        }
    }
}

/// Blinn's modified Phong lobe as a BRDF: `f = k_s max(n . h, 0)^beta`
/// with the halfway vector `h = (l + v) / |l + v|`. Reciprocal, not
/// energy-conserving.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlinnPhong {
    /// Specular reflectance `k_s`.
    pub specular: Color,
    /// Shininess `beta` (negative taken as 0).
    pub shininess: f32,
}

impl Brdf for BlinnPhong {
    /// `f = k_s max(n . h, 0)^beta` above the surface.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        if above(l, v, n) {
            self.specular * lobe(n.dot(halfway(l, v)), self.shininess)
        } else {
            Color::BLACK
        }
    }
}

/// Energy-normalised Phong: `f = k_s (alpha + 2) / (2 pi) max(r . v, 0)^alpha`.
///
/// The factor makes the directional albedo exactly `k_s` at normal
/// incidence and less elsewhere (the lobe is cut off by the horizon), so
/// with `k_s <= 1` it never reflects more than it receives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalizedPhong {
    /// Specular reflectance `k_s`.
    pub specular: Color,
    /// Shininess `alpha` (negative taken as 0).
    pub shininess: f32,
}

impl NormalizedPhong {
    /// The normalisation factor `(alpha + 2) / (2 pi)`.
    #[must_use]
    pub fn factor(shininess: f32) -> f32 {
        (shininess.max(0.0) + 2.0) / (2.0 * PI)
    }
}

impl Brdf for NormalizedPhong {
    /// `f = k_s (alpha + 2) / (2 pi) max(r . v, 0)^alpha` above the surface.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        if above(l, v, n) {
            let s = Self::factor(self.shininess) * lobe(reflect(l, n).dot(v), self.shininess);
            self.specular * s
        } else {
            Color::BLACK
        }
    }
}

/// Energy-normalised Blinn-Phong with the usual approximate factor:
/// `f = k_s (beta + 8) / (8 pi) max(n . h, 0)^beta`.
///
/// `(beta + 8) / (8 pi)` is a popular approximation of the exact factor of
/// [`ExactNormalizedBlinnPhong`] and is slightly too large: measured by
/// numeric integration, the directional albedo at normal incidence reaches
/// `1.075 k_s` (at `beta` about 8 to 10), falling to `1.0145 k_s` at
/// `beta = 128` and to exactly `k_s` at `beta = 0`. Use the exact variant
/// when energy conservation must hold strictly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalizedBlinnPhong {
    /// Specular reflectance `k_s`.
    pub specular: Color,
    /// Shininess `beta` (negative taken as 0).
    pub shininess: f32,
}

impl NormalizedBlinnPhong {
    /// The approximate normalisation factor `(beta + 8) / (8 pi)`.
    #[must_use]
    pub fn factor(shininess: f32) -> f32 {
        (shininess.max(0.0) + 8.0) / (8.0 * PI)
    }
}

impl Brdf for NormalizedBlinnPhong {
    /// `f = k_s (beta + 8) / (8 pi) max(n . h, 0)^beta` above the surface.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        if above(l, v, n) {
            let s = Self::factor(self.shininess) * lobe(n.dot(halfway(l, v)), self.shininess);
            self.specular * s
        } else {
            Color::BLACK
        }
    }
}

/// Energy-normalised Blinn-Phong with the exact factor
/// `(beta + 2)(beta + 4) / (8 pi (2^(-beta/2) + beta))`, for which the
/// directional albedo (with the cosine) is exactly `k_s` at normal incidence
/// and at most `k_s` elsewhere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactNormalizedBlinnPhong {
    /// Specular reflectance `k_s`.
    pub specular: Color,
    /// Shininess `beta` (negative taken as 0).
    pub shininess: f32,
}

impl ExactNormalizedBlinnPhong {
    /// The exact normalisation factor
    /// `(beta + 2)(beta + 4) / (8 pi (2^(-beta/2) + beta))`.
    #[must_use]
    pub fn factor(shininess: f32) -> f32 {
        let b = shininess.max(0.0);
        (b + 2.0) * (b + 4.0) / (8.0 * PI * ((-b / 2.0).exp2() + b))
    }
}

impl Brdf for ExactNormalizedBlinnPhong {
    /// `f = k_s factor(beta) max(n . h, 0)^beta` above the surface.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        if above(l, v, n) {
            let s = Self::factor(self.shininess) * lobe(n.dot(halfway(l, v)), self.shininess);
            self.specular * s
        } else {
            Color::BLACK
        }
    }
}

/// The sum of two BRDFs, e.g. `(Lambert { .. }, NormalizedBlinnPhong { .. })`
/// for a diffuse plus specular surface.
impl<A: Brdf, B: Brdf> Brdf for (A, B) {
    /// `f = f_A + f_B`.
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        self.0.eval(l, v, n) + self.1.eval(l, v, n)
    }
}

/// The Blinn-Phong exponent `beta` that best matches the Phong exponent
/// `alpha`: `beta = 4 alpha`.
///
/// When `l`, `v` and `n` are coplanar the halfway angle `psi` is half the
/// angle `phi` between `r` and `v` (the lecture's `2 psi = phi`). Near the
/// highlight `cos^alpha(phi) ~ exp(-alpha phi^2 / 2)` and
/// `cos^beta(phi / 2) ~ exp(-beta phi^2 / 8)`, which agree for
/// `beta = 4 alpha`. The match is exact to second order in `phi` for
/// coplanar vectors and approximate otherwise (the Blinn-Phong highlight is
/// rounder and, at grazing angles, elongated). Negative or NaN input gives 0.
#[must_use]
pub fn phong_to_blinn_exponent(alpha: f32) -> f32 {
    4.0 * alpha.max(0.0)
}

/// The Phong exponent `alpha` that best matches the Blinn-Phong exponent
/// `beta`: `alpha = beta / 4`, the inverse of [`phong_to_blinn_exponent`].
/// Negative or NaN input gives 0.
#[must_use]
pub fn blinn_to_phong_exponent(beta: f32) -> f32 {
    beta.max(0.0) / 4.0
}

/// The directional albedo of `brdf` for light from unit direction `l`: the
/// fraction of light reflected into the whole hemisphere around the unit
/// normal `n`, `integral f(l, v, n) (n . v) dv`, by the midpoint rule on a
/// `steps` x `2 steps` grid in `(cos theta, phi)` (where
/// `dv = d(cos theta) d phi`). `steps` is at least 1.
///
/// Energy conservation means this is at most 1 per channel.
#[must_use]
pub fn directional_albedo(brdf: &impl Brdf, l: Vec3, n: Vec3, steps: usize) -> Color {
    let steps = steps.max(1);
    let n = n.normalize_or(Vec3::Z);
    let (t, b) = n.any_orthonormal_pair();
    let du = 1.0 / steps as f64;
    let dphi = core::f64::consts::PI / steps as f64;
    let mut sum = [0.0f64; 3];
    for i in 0..steps {
        let u = (i as f64 + 0.5) * du; // cos theta
        let s = (1.0 - u * u).max(0.0).sqrt();
        for j in 0..2 * steps {
            let phi = (j as f64 + 0.5) * dphi;
            let v = (t * (s * phi.cos()) as f32) + (b * (s * phi.sin()) as f32) + n * u as f32;
            let f = brdf.eval(l, v, n);
            sum[0] += f64::from(f.r) * u;
            sum[1] += f64::from(f.g) * u;
            sum[2] += f64::from(f.b) * u;
        }
    }
    let w = du * dphi;
    Color::new(
        (sum[0] * w) as f32,
        (sum[1] * w) as f32,
        (sum[2] * w) as f32,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_conversion_round_trips() {
        assert_eq!(phong_to_blinn_exponent(8.0), 32.0);
        assert_eq!(blinn_to_phong_exponent(32.0), 8.0);
        assert_eq!(phong_to_blinn_exponent(f32::NAN), 0.0);
        // Coplanar, small angle: the two lobes agree closely.
        let n = Vec3::Z;
        let l = Vec3::new(0.3, 0.0, 1.0).normalize();
        let v = Vec3::new(-0.35, 0.0, 1.0).normalize();
        let a = 20.0;
        let p = Phong {
            specular: Color::WHITE,
            shininess: a,
        }
        .eval(l, v, n);
        let bp = BlinnPhong {
            specular: Color::WHITE,
            shininess: phong_to_blinn_exponent(a),
        }
        .eval(l, v, n);
        assert!((p.r - bp.r).abs() < 0.01, "{} {}", p.r, bp.r);
    }

    #[test]
    fn lambert_albedo_is_its_reflectance() {
        let b = Lambert {
            diffuse: Color::new(0.5, 0.25, 1.0),
        };
        let a = directional_albedo(&b, Vec3::new(0.2, 0.1, 1.0).normalize(), Vec3::Z, 64);
        assert!((a.r - 0.5).abs() < 1e-4 && (a.g - 0.25).abs() < 1e-4 && (a.b - 1.0).abs() < 1e-4);
    }

    #[test]
    fn approximate_blinn_normalisation_overshoots_as_documented() {
        let b = NormalizedBlinnPhong {
            specular: Color::WHITE,
            shininess: 8.0,
        };
        let a = directional_albedo(&b, Vec3::Z, Vec3::Z, 400).r;
        assert!((a - 1.075).abs() < 2e-3, "{a}");
        let e = ExactNormalizedBlinnPhong {
            specular: Color::WHITE,
            shininess: 8.0,
        };
        let a = directional_albedo(&e, Vec3::Z, Vec3::Z, 400).r;
        assert!((a - 1.0).abs() < 2e-3, "{a}");
    }

    #[test]
    fn below_the_surface_is_black() {
        let b = NormalizedPhong {
            specular: Color::WHITE,
            shininess: 4.0,
        };
        assert_eq!(b.eval(-Vec3::Z, Vec3::Z, Vec3::Z), Color::BLACK);
        assert_eq!(b.eval(Vec3::Z, -Vec3::Z, Vec3::Z), Color::BLACK);
        assert!(b.eval(Vec3::Z, Vec3::Z, Vec3::Z).r > 0.9);
    }
}
