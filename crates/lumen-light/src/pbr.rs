//! glTF 2.0's metallic-roughness BRDF (the specification's Appendix B, as
//! the Khronos glTF Sample Viewer evaluates it), with `KHR_materials_ior`
//! and `KHR_materials_specular`, and the shading of one point under
//! lumen's lights with it.
//!
//! ```text
//! alpha = roughness^2
//! D = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)                      (Trowbridge-Reitz / GGX)
//! V = 0.5 / (n.l sqrt((n.v)^2 (1 - alpha^2) + alpha^2)
//!          + n.v sqrt((n.l)^2 (1 - alpha^2) + alpha^2))                  (height-correlated Smith)
//! F(f0, f90) = f0 + (f90 - f0) (1 - |v.h|)^5                           (Schlick)
//! dielectric f0 = min(((ior - 1) / (ior + 1))^2 specularColor, 1) specularFactor,  f90 = specularFactor
//! dielectric = (1 - F_d) baseColor / pi + F_d V D
//! metal      = F(baseColor, 1) V D
//! f          = (1 - metallic) dielectric + metallic metal
//! ```
//!
//! With `ior = 1.5` and the specular extension's defaults this is exactly
//! Appendix B's `mix(dielectric_brdf, metal_brdf, metallic)` with
//! `dielectric_brdf = mix(diffuse, specular, 0.04 + 0.96 (1 - |v.h|)^5)`.
//! This is the single-scattering model: rough metals lose the energy of
//! light that would scatter more than once between microfacets (at most
//! about 60 % for `roughness = 1` at grazing angles), as in the glTF
//! reference renderers.

use core::f32::consts::PI;

use alloc::vec::Vec;
use glam::Vec3;
use lumen_math::Color;
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

use crate::{Brdf, Light, Material, PreparedLight};

/// The parameters of glTF's metallic-roughness material at one surface
/// point (after textures), with glTF's defaults in
/// [`MetallicRoughness::default`] (white, fully metallic and rough, ior
/// 1.5, the specular extension's factors 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetallicRoughness {
    /// The base colour, linear RGB (`baseColorFactor` times the texture).
    pub base_color: Color,
    /// `metallic` in `[0, 1]`.
    pub metallic: f32,
    /// Perceptual `roughness` in `[0, 1]`; `alpha = roughness^2`.
    pub roughness: f32,
    /// `KHR_materials_ior.ior` (default 1.5).
    pub ior: f32,
    /// `KHR_materials_specular.specularFactor` (default 1).
    pub specular_factor: f32,
    /// `KHR_materials_specular.specularColorFactor`, linear (default white).
    pub specular_color: Color,
}

impl Default for MetallicRoughness {
    fn default() -> Self {
        Self {
            base_color: Color::WHITE,
            metallic: 1.0,
            roughness: 1.0,
            ior: 1.5,
            specular_factor: 1.0,
            specular_color: Color::WHITE,
        }
    }
}

/// Trowbridge-Reitz (GGX) normal distribution
/// `D = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)` for `n.h > 0`, else 0.
///
/// A perfect mirror (`roughness = 0`, `alpha = 0`) is a delta lobe: `D`
/// is 0 everywhere but at `n.h = 1`, where the formula is `0 / 0`. There,
/// and wherever the denominator rounds to 0 in `f32` (`alpha^2` below
/// about `6e-8`, a lobe narrower than `f32` can resolve), `D` is 0: a
/// point or distant light reflected by a mirror reaches the eye along a
/// single direction, which a pixel centre meets with probability 0. This
/// is what the Khronos glTF Sample Viewer computes (`alphaRoughness =
/// perceptualRoughness^2`, no lower bound), so a mirror shows no highlight
/// of a punctual light, only its environment term (lumen's uniform
/// ambient). (three.js instead clamps the roughness to at least 0.0525 and
/// widens it by the normal's screen-space variation, a visible highlight.)
#[must_use]
#[inline]
pub fn d_ggx(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let f = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    if f > 0.0 { a2 / (PI * f * f) } else { 0.0 }
}

/// Height-correlated Smith visibility for GGX, the masking-shadowing term
/// divided by `4 (n.l)(n.v)`:
/// `V = 0.5 / (n.l sqrt((n.v)^2 (1 - alpha^2) + alpha^2) + n.v sqrt((n.l)^2 (1 - alpha^2) + alpha^2))`,
/// 0 when the denominator is not positive (glTF Appendix B).
#[must_use]
#[inline]
pub fn v_smith_ggx_correlated(n_dot_l: f32, n_dot_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let gl = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    let s = gv + gl;
    if s > 0.0 { 0.5 / s } else { 0.0 }
}

/// Schlick's Fresnel approximation `F = f0 + (f90 - f0) (1 - |v.h|)^5` per
/// channel (evaluated as `f0 (1 - w) + f90 w`, `w = (1 - |v.h|)^5`).
#[must_use]
#[inline]
pub fn fresnel_schlick(f0: Color, f90: Color, v_dot_h: f32) -> Color {
    let x = (1.0 - v_dot_h.abs()).clamp(0.0, 1.0);
    let x2 = x * x;
    let w = x2 * x2 * x;
    f0 * (1.0 - w) + f90 * w
}

/// `1 - c` per channel.
#[inline]
fn one_minus(c: Color) -> Color {
    c.map(|x| 1.0 - x)
}

fn finite_or(v: f32, d: f32) -> f32 {
    if v.is_finite() { v } else { d }
}

impl MetallicRoughness {
    /// The same parameters with every factor finite and in its glTF range
    /// (colours and factors in `[0, 1]`, `ior >= 1`, NaN replaced by the
    /// default), so every result below is finite.
    #[must_use]
    pub fn sanitized(&self) -> Self {
        let unit = |v: f32, d: f32| finite_or(v, d).clamp(0.0, 1.0);
        let col = |c: Color| c.map(|x| unit(x, 1.0));
        Self {
            base_color: col(self.base_color),
            metallic: unit(self.metallic, 1.0),
            roughness: unit(self.roughness, 1.0),
            ior: {
                let i = finite_or(self.ior, 1.5);
                if i >= 1.0 { i } else { 1.5 }
            },
            specular_factor: unit(self.specular_factor, 1.0),
            specular_color: self.specular_color.map(|x| finite_or(x, 1.0).max(0.0)),
        }
    }

    /// `alpha = roughness^2` (glTF's, with no lower bound: see [`d_ggx`]
    /// for `alpha = 0`).
    #[must_use]
    pub fn alpha(&self) -> f32 {
        self.roughness * self.roughness
    }

    /// The dielectric reflectance at normal incidence
    /// `f0 = min(((ior - 1) / (ior + 1))^2 specularColor, 1) specularFactor`
    /// (`KHR_materials_specular`; 0.04 with the defaults) and at grazing
    /// incidence `f90 = specularFactor`.
    #[must_use]
    pub fn dielectric_f0_f90(&self) -> (Color, Color) {
        let r = (self.ior - 1.0) / (self.ior + 1.0);
        let f0 = (self.specular_color * (r * r)).map(|c| c.min(1.0)) * self.specular_factor;
        (f0, Color::splat(self.specular_factor))
    }

    /// The BRDF split into its diffuse and specular parts, for unit `l`,
    /// `v`, `n` (assumed sanitized; see the module docs for the formulas):
    /// `(diffuse, specular)` with
    /// `diffuse = (1 - metallic) (1 - F_d) baseColor / pi` and
    /// `specular = ((1 - metallic) F_d + metallic F(baseColor, 1)) V D`.
    /// Both are 0 unless `n.l > 0` and `n.v > 0`.
    #[must_use]
    #[inline]
    pub fn eval_parts(&self, l: Vec3, v: Vec3, n: Vec3) -> (Color, Color) {
        let nl = n.dot(l);
        let nv = n.dot(v);
        if !(nl > 0.0 && nv > 0.0) {
            return (Color::BLACK, Color::BLACK);
        }
        let h = (l + v).normalize_or_zero();
        let nh = n.dot(h).clamp(0.0, 1.0);
        let vh = v.dot(h).clamp(0.0, 1.0);
        let alpha = self.alpha();
        let vd = v_smith_ggx_correlated(nl.min(1.0), nv.min(1.0), alpha) * d_ggx(nh, alpha);
        let (f0, f90) = self.dielectric_f0_f90();
        let fd = fresnel_schlick(f0, f90, vh);
        let fm = fresnel_schlick(self.base_color, Color::WHITE, vh);
        let m = self.metallic;
        let diffuse = one_minus(fd) * self.base_color * ((1.0 - m) / PI);
        let specular = (fd * (1.0 - m) + fm * m) * vd;
        (diffuse, specular)
    }

    /// An approximation of the directional albedo of the specular lobe
    /// under uniform light (Karis' analytic fit of the split-sum
    /// environment BRDF, "Physically Based Shading on Mobile", 2014):
    /// with `c0 = (-1, -0.0275, -0.572, 0.022)`, `c1 = (1, 0.0425, 1.04, -0.04)`,
    /// `r = roughness c0 + c1`, `a = min(r.x^2, 2^(-9.28 n.v)) r.x + r.y`,
    /// `(A, B) = (-1.04, 1.04) a + (r.z, r.w)`, the albedo is
    /// `f0 A + f90 B`. Used for the light model's global ambient, which
    /// stands for a uniform environment (lumen has no image-based
    /// lighting).
    #[must_use]
    pub fn ambient_albedo(&self, n_dot_v: f32) -> Color {
        let nv = n_dot_v.clamp(0.0, 1.0);
        let r = self.roughness;
        let rx = -r + 1.0;
        let ry = -0.0275 * r + 0.0425;
        let rz = -0.572 * r + 1.04;
        let rw = 0.022 * r - 0.04;
        let a = (rx * rx).min((-9.28 * nv).exp2()) * rx + ry;
        let (sa, sb) = (-1.04 * a + rz, 1.04 * a + rw);
        let env = |f0: Color, f90: Color| (f0 * sa + f90 * sb).map(|c| c.max(0.0));
        let (f0, f90) = self.dielectric_f0_f90();
        let m = self.metallic;
        let spec_d = env(f0, f90);
        let spec_m = env(self.base_color, Color::WHITE);
        let diffuse = one_minus(spec_d).map(|c| c.max(0.0)) * self.base_color * (1.0 - m);
        diffuse + spec_d * (1.0 - m) + spec_m * m
    }
}

impl Brdf for MetallicRoughness {
    /// `f = diffuse + specular` of [`MetallicRoughness::eval_parts`] (the
    /// parameters sanitized first).
    fn eval(&self, l: Vec3, v: Vec3, n: Vec3) -> Color {
        let (d, s) = self.sanitized().eval_parts(l, v, n);
        d + s
    }
}

/// The lights of a scene prepared for metallic-roughness shading: the
/// direction, distance attenuation (inverse square and glTF's range window)
/// and spot cone of each light, with its diffuse colour as its intensity.
#[derive(Clone, Debug)]
pub struct PbrLights {
    pub(crate) lights: Vec<PreparedLight>,
}

impl PbrLights {
    /// Prepares `lights` (already in the shading space).
    #[must_use]
    pub fn new(lights: &[Light]) -> Self {
        let white = Material::matte(Color::WHITE);
        Self {
            lights: lights
                .iter()
                .map(|l| PreparedLight::new(l, &white))
                .collect(),
        }
    }

    /// The reflected radiance at `p` with unit normal `n` and unit vector
    /// `v` towards the viewer, split into `(diffuse, specular)`:
    ///
    /// `L_o = sum over lights of pi f(l, v, n) L_d att spot max(n.l, 0)`
    ///
    /// where `L_d` is the light's diffuse colour, `att` its distance
    /// attenuation (`1 / d^2` and the range window for glTF lights) and
    /// `spot` its cone factor. The `pi` is OpenGL's unit of light
    /// intensity (see [`Brdf`]): lumen-gltf stores a light of `E` lux (or
    /// `I` candela at distance `d`, `E = I / d^2`) as `L_d = E / pi`, so
    /// this is the glTF Sample Viewer's `f E (n.l)`, and a white Lambert
    /// surface gives exactly OpenGL's diffuse term `L_d (n.l)`.
    #[must_use]
    pub fn shade(&self, mr: &MetallicRoughness, p: Vec3, n: Vec3, v: Vec3) -> (Color, Color) {
        let mut diffuse = Color::BLACK;
        let mut specular = Color::BLACK;
        for pl in &self.lights {
            let (l, att) = pl.direction_and_attenuation(p);
            let att = att * pl.spot.factor(l);
            let nl = n.dot(l);
            if !(att > 0.0 && nl > 0.0) {
                continue;
            }
            let (d, s) = mr.eval_parts(l, v, n);
            let e = pl.diffuse * (PI * att * nl);
            diffuse += d * e;
            specular += s * e;
        }
        (diffuse, specular)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_give_appendix_b() {
        let m = MetallicRoughness {
            metallic: 0.0,
            ..MetallicRoughness::default()
        };
        let (f0, f90) = m.dielectric_f0_f90();
        assert!((f0.r - 0.04).abs() < 1e-7 && f90.g == 1.0);
        // Normal incidence on a dielectric: (1 - 0.04) c / pi + 0.04 V D.
        let (d, s) = m.eval_parts(Vec3::Z, Vec3::Z, Vec3::Z);
        assert!((d.r - 0.96 / PI).abs() < 1e-6);
        // alpha = 1: D = 1 / pi, V = 0.5 / 2 = 0.25.
        assert!((s.r - 0.04 * 0.25 / PI).abs() < 1e-6, "{s:?}");
    }

    /// A mirror (roughness 0) has no specular term off the delta's support
    /// and none on it; lobes narrower than `f32` resolves stay finite, and
    /// the narrowest it resolves peak where they should.
    #[test]
    fn mirror_and_tiny_lobes_are_finite() {
        let m = |r: f32| MetallicRoughness {
            roughness: r,
            ..MetallicRoughness::default()
        };
        let l = Vec3::new(0.0, 0.6, 0.8);
        let mirror = Vec3::new(0.0, -0.6, 0.8);
        assert_eq!(m(0.0).eval_parts(l, mirror, Vec3::Z).1, Color::BLACK);
        assert_eq!(m(0.0).eval_parts(Vec3::Z, Vec3::Z, Vec3::Z).1, Color::BLACK);
        assert_eq!(m(0.0).eval_parts(l, Vec3::Z, Vec3::Z).1, Color::BLACK);
        for r in [1e-20f32, 1e-6, 1e-4, 0.01, 0.0156, 0.02, 0.05] {
            for v in [mirror, Vec3::Z, Vec3::new(0.01, -0.6, 0.8).normalize()] {
                let (d, s) = m(r).eval_parts(l, v, Vec3::Z);
                assert!(
                    d.r.is_finite() && s.r.is_finite() && s.r >= 0.0,
                    "{r} {s:?}"
                );
            }
        }
        // alpha = 4e-4: D = 1 / (pi alpha^2) at the peak, about 2e6.
        let peak = m(0.02).eval_parts(l, mirror, Vec3::Z).1.r;
        assert!(peak > 1e5 && peak.is_finite(), "{peak}");
    }

    #[test]
    fn ggx_integrates_to_one_over_projected_area() {
        // integral D (n.h) dh = 1 over the hemisphere.
        for alpha in [0.05f32, 0.3, 1.0] {
            let steps = 200_000;
            let mut sum = 0.0f64;
            for i in 0..steps {
                let u = (i as f64 + 0.5) / steps as f64; // cos theta_h
                sum += f64::from(d_ggx(u as f32, alpha)) * u;
            }
            let total = sum / steps as f64 * 2.0 * std::f64::consts::PI;
            assert!((total - 1.0).abs() < 2e-3, "{alpha} {total}");
        }
    }
}
