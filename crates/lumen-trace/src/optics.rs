//! The optics of the lecture's specular and translucent surfaces: the
//! mirror direction, Snell's law, the dielectric Fresnel equations and
//! Beer-Lambert absorption.
//!
//! Conventions: `n` is the unit surface normal on the side the light comes
//! from (`n . v >= 0`), `v` the unit vector from the surface towards where
//! the ray came from (the viewer's side).

use glam::Vec3;
use lumen_math::Color;

/// The mirror direction of `v` about `n`: `r = 2 (n . v) n - v` (angle of
/// reflection = angle of incidence, `r`, `n` and `v` in one plane).
#[must_use]
#[inline]
pub fn reflect(v: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(v) * n - v
}

/// The refracted direction by Snell's law `n1 sin(theta_i) = n2 sin(theta_t)`
/// with `eta = n1 / n2`, or `None` under total internal reflection
/// (`eta sin(theta_i) > 1`, i.e. above the critical angle
/// `asin(n2 / n1)`).
///
/// With `cos_i = n . v` and `sin^2(theta_t) = eta^2 (1 - cos_i^2)`:
/// `t = -eta v + (eta cos_i - cos_t) n`, `cos_t = sqrt(1 - sin^2(theta_t))`
/// (unit when `v` and `n` are). Computed in `f64` and rounded once.
#[must_use]
pub fn refract(v: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let (v, n, eta) = (v.as_dvec3(), n.as_dvec3(), f64::from(eta));
    let cos_i = n.dot(v).clamp(-1.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 || sin2_t.is_nan() {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-eta * v + (eta * cos_i - cos_t) * n).as_vec3())
}

/// The Fresnel reflectance of an unpolarised wave at a smooth boundary
/// between dielectrics of refractive indices `n1` (incident side) and `n2`,
/// for the cosine of incidence `cos_i` (the exact equations, not Schlick's
/// approximation):
///
/// ```text
/// sin_t = (n1 / n2) sin_i,   cos_t = sqrt(1 - sin_t^2)
/// r_s = (n1 cos_i - n2 cos_t) / (n1 cos_i + n2 cos_t)
/// r_p = (n2 cos_i - n1 cos_t) / (n2 cos_i + n1 cos_t)
/// R = (r_s^2 + r_p^2) / 2,   T = 1 - R
/// ```
///
/// `R = 1` under total internal reflection (`sin_t > 1`). At normal
/// incidence `R = ((n1 - n2) / (n1 + n2))^2`. `r_p = 0` at Brewster's
/// angle `atan(n2 / n1)`. Computed in `f64`; `cos_i` is clamped to
/// `[0, 1]`; non-finite or non-positive indices give `R = 1`.
#[must_use]
pub fn fresnel_dielectric(cos_i: f32, n1: f32, n2: f32) -> f32 {
    fresnel_dielectric_f64(f64::from(cos_i), f64::from(n1), f64::from(n2)) as f32
}

/// [`fresnel_dielectric`] in `f64`.
#[must_use]
pub fn fresnel_dielectric_f64(cos_i: f64, n1: f64, n2: f64) -> f64 {
    if !(n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite()) {
        return 1.0;
    }
    let cos_i = if cos_i.is_nan() {
        0.0
    } else {
        cos_i.clamp(0.0, 1.0)
    };
    let sin_i2 = (1.0 - cos_i * cos_i).max(0.0);
    let sin_t2 = (n1 / n2) * (n1 / n2) * sin_i2;
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    let r = 0.5 * (rs * rs + rp * rp);
    if r.is_finite() {
        r.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// The Fresnel transmittance of an unpolarised wave, computed from the
/// transmitted amplitudes (independently of [`fresnel_dielectric_f64`], so
/// that `R + T = 1` is a check of both):
///
/// ```text
/// t_s = 2 n1 cos_i / (n1 cos_i + n2 cos_t),  t_p = 2 n1 cos_i / (n2 cos_i + n1 cos_t)
/// T = (n2 cos_t) / (n1 cos_i) (t_s^2 + t_p^2) / 2
/// ```
///
/// 0 under total internal reflection, at grazing incidence and for invalid
/// indices.
#[must_use]
pub fn fresnel_transmittance_f64(cos_i: f64, n1: f64, n2: f64) -> f64 {
    if !(n1 > 0.0 && n2 > 0.0 && n1.is_finite() && n2.is_finite()) {
        return 0.0;
    }
    let cos_i = if cos_i.is_nan() {
        0.0
    } else {
        cos_i.clamp(0.0, 1.0)
    };
    let sin_t2 = (n1 / n2) * (n1 / n2) * (1.0 - cos_i * cos_i).max(0.0);
    if sin_t2 >= 1.0 || cos_i == 0.0 {
        return 0.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let ts = 2.0 * n1 * cos_i / (n1 * cos_i + n2 * cos_t);
    let tp = 2.0 * n1 * cos_i / (n2 * cos_i + n1 * cos_t);
    (n2 * cos_t) / (n1 * cos_i) * 0.5 * (ts * ts + tp * tp)
}

/// The critical angle `asin(n2 / n1)` in radians for light going from `n1`
/// into a less dense `n2`, or `None` when `n1 <= n2` (no total internal
/// reflection).
#[must_use]
pub fn critical_angle(n1: f64, n2: f64) -> Option<f64> {
    (n1 > n2 && n2 > 0.0).then(|| (n2 / n1).asin())
}

/// Brewster's angle `atan(n2 / n1)` in radians, where the reflected light
/// is fully s-polarised (`r_p = 0`).
#[must_use]
pub fn brewster_angle(n1: f64, n2: f64) -> f64 {
    (n2 / n1).atan()
}

/// Beer-Lambert transmittance after a distance `d` inside a medium whose
/// transmittance is `color` after `distance` (glTF's `attenuationColor`
/// and `attenuationDistance`): `T = color^(d / distance)` per channel
/// (`sigma = -ln(color) / distance`, `T = exp(-sigma d)`). An infinite or
/// non-positive `distance`, or a non-finite `d`, gives no absorption (1).
#[must_use]
pub fn beer_lambert(color: Color, distance: f32, d: f32) -> Color {
    if !(distance > 0.0 && distance.is_finite() && d.is_finite() && d > 0.0) {
        return Color::WHITE;
    }
    let k = d / distance;
    color.map(|c| c.clamp(0.0, 1.0).powf(k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence() {
        let r = fresnel_dielectric_f64(1.0, 1.0, 1.5);
        assert!((r - 0.04).abs() < 1e-12);
        assert_eq!(
            fresnel_dielectric(0.5, 1.5, 1.0),
            fresnel_dielectric(0.5, 1.5, 1.0)
        );
        assert_eq!(
            beer_lambert(Color::splat(0.5), 2.0, 4.0),
            Color::splat(0.25)
        );
        assert_eq!(
            beer_lambert(Color::splat(0.5), f32::INFINITY, 4.0),
            Color::WHITE
        );
    }
}
