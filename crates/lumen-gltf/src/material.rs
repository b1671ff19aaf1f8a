//! glTF's metallic-roughness materials mapped to lumen's Phong materials,
//! and base colour textures.

use lumen_light::{Material, Materials};
use lumen_math::{Color, Mat3, Vec2};
use lumen_render::shade::{AlphaMode, Filter, Sampler, Wrap};

/// The parameters of a glTF material that lumen uses (the core
/// metallic-roughness model plus `KHR_materials_specular`,
/// `KHR_materials_ior` and `KHR_materials_emissive_strength`), with glTF's
/// defaults in [`PbrMaterial::default`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrMaterial {
    /// `baseColorFactor`, linear RGBA (default white, alpha 1).
    pub base_color: [f32; 4],
    /// `metallicFactor` (default 1).
    pub metallic: f32,
    /// `roughnessFactor` (default 1).
    pub roughness: f32,
    /// `emissiveFactor`, linear RGB (default black).
    pub emissive: [f32; 3],
    /// `KHR_materials_emissive_strength.emissiveStrength` (default 1).
    pub emissive_strength: f32,
    /// `KHR_materials_specular.specularFactor` (default 1).
    pub specular_factor: f32,
    /// `KHR_materials_specular.specularColorFactor` (default white).
    pub specular_color: [f32; 3],
    /// `KHR_materials_ior.ior` (default 1.5).
    pub ior: f32,
}

impl Default for PbrMaterial {
    fn default() -> Self {
        Self {
            base_color: [1.0; 4],
            metallic: 1.0,
            roughness: 1.0,
            emissive: [0.0; 3],
            emissive_strength: 1.0,
            specular_factor: 1.0,
            specular_color: [1.0; 3],
            ior: 1.5,
        }
    }
}

/// The shininess bounds of [`PbrMaterial::shininess`]: OpenGL's range of
/// specular exponents is `[0, 128]`, and an exponent below 1 gives a
/// highlight wider than the Lambert lobe.
pub const SHININESS_RANGE: (f32, f32) = (1.0, 128.0);

fn finite_or(v: f32, default: f32) -> f32 {
    if v.is_finite() { v } else { default }
}

fn unit(v: f32, default: f32) -> f32 {
    finite_or(v, default).clamp(0.0, 1.0)
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

impl PbrMaterial {
    /// The Blinn-Phong shininess equivalent to the roughness:
    /// `shininess = 2 / alpha^2 - 2` with `alpha = roughness^2`, clamped to
    /// [`SHININESS_RANGE`].
    ///
    /// Why: with glTF's `alpha = roughness^2` (the GGX width), the
    /// Blinn-Phong distribution `(s + 2) / (2 pi) (n . h)^s` has the same
    /// peak and about the same width as the Beckmann/GGX distribution when
    /// `s = 2 / alpha^2 - 2` (Walter et al. 2007). A rough surface
    /// (`roughness = 1`) gets 1, a mirror (`roughness = 0`) 128. NaN
    /// roughness counts as 1.
    #[must_use]
    pub fn shininess(&self) -> f32 {
        let r = unit(self.roughness, 1.0);
        let a = r * r;
        let s = if a > 0.0 {
            2.0 / (a * a) - 2.0
        } else {
            f32::INFINITY
        };
        s.clamp(SHININESS_RANGE.0, SHININESS_RANGE.1)
    }

    /// The reflectance at normal incidence of the dielectric part,
    /// `F0 = min(((ior - 1) / (ior + 1))^2 * specularColor, 1) * specularFactor`
    /// (`KHR_materials_specular`; 0.04 by default). A non-finite or
    /// non-positive `ior` counts as 1.5.
    #[must_use]
    pub fn dielectric_f0(&self) -> Color {
        let ior = if self.ior.is_finite() && self.ior > 0.0 {
            self.ior
        } else {
            1.5
        };
        let f = ((ior - 1.0) / (ior + 1.0)).powi(2);
        let k = unit(self.specular_factor, 1.0);
        let c = self
            .specular_color
            .map(|c| (f * finite_or(c, 1.0).max(0.0)).min(1.0) * k);
        Color::from_array(c)
    }

    /// The lumen material:
    ///
    /// - `diffuse k_d = baseColor * (1 - metallic)`: metals have no diffuse
    ///   reflection (their base colour tints the specular instead);
    /// - `ambient k_a = baseColor`: OpenGL's ambient term stands in for the
    ///   light a surface gets from its surroundings, which a metal reflects
    ///   too (specularly), so the ambient reflectance keeps the full base
    ///   colour and the global ambient of the light model scales it;
    /// - `specular k_s = lerp(F0, baseColor, metallic)`, the Fresnel
    ///   reflectance at normal incidence ([`dielectric_f0`](Self::dielectric_f0)
    ///   for the dielectric part), times `(shininess + 8) / 8` when
    ///   `normalize_specular`: the normalised Blinn-Phong BRDF is
    ///   `(s + 8) / (8 pi) k_s (n . h)^s` next to Lambert's `k_d / pi`, and
    ///   OpenGL's equation drops both `pi`s, so this keeps the highlight's
    ///   energy independent of the shininess (without it a rough dielectric
    ///   highlight of 0.04 is invisible);
    /// - `shininess` from [`shininess`](Self::shininess);
    /// - `emission = emissiveFactor * emissiveStrength` (added unlit);
    /// - `alpha = baseColor.a`.
    ///
    /// Factors are clamped to their glTF ranges (`[0, 1]`, emission `>= 0`)
    /// and non-finite ones replaced by their defaults, so the result is
    /// always finite.
    #[must_use]
    pub fn to_material(&self, normalize_specular: bool) -> Material {
        let d = Self::default();
        let base = [0, 1, 2].map(|i| unit(self.base_color[i], d.base_color[i]));
        let m = unit(self.metallic, 1.0);
        let s = self.shininess();
        let f0 = self.dielectric_f0().to_array();
        let norm = if normalize_specular {
            (s + 8.0) / 8.0
        } else {
            1.0
        };
        let strength = finite_or(self.emissive_strength, 1.0).max(0.0);
        Material {
            ambient: Color::from_array(base),
            diffuse: Color::from_array(base.map(|c| c * (1.0 - m))),
            specular: Color::from_array([0, 1, 2].map(|i| lerp(f0[i], base[i], m) * norm)),
            emission: Color::from_array(
                self.emissive
                    .map(|e| finite_or(e, 0.0).clamp(0.0, 1.0) * strength),
            ),
            shininess: s,
            alpha: unit(self.base_color[3], 1.0),
            ..Material::GL_DEFAULT
        }
    }
}

/// The material of a primitive without one. glTF's default material is a
/// white, fully rough *metal*, which without image-based lighting renders
/// black; lumen uses a matte light grey instead (OpenGL's default diffuse
/// 0.8, ambient 0.8, no specular).
#[must_use]
pub fn default_material() -> Materials {
    Materials::same(Material::matte(Color::splat(0.8)))
}

/// A glTF sampler's wrap mode (`33071` clamp, `33648` mirrored, else
/// repeat).
pub(crate) fn wrap(mode: u32) -> Wrap {
    match mode {
        33071 => Wrap::ClampToEdge,
        33648 => Wrap::MirroredRepeat,
        _ => Wrap::Repeat,
    }
}

/// A glTF sampler as lumen's: wrap modes per axis; the filter from
/// `magFilter` (`NEAREST` gives nearest, anything else bilinear; lumen has
/// no mipmaps, so `minFilter` is not used).
pub(crate) fn sampler(s: Option<&gltf::json::texture::Sampler>) -> Sampler {
    use gltf::json::texture::MagFilter;
    use gltf::json::validation::Checked;
    let Some(s) = s else {
        return Sampler::default();
    };
    let w = |m: &Checked<gltf::json::texture::WrappingMode>| match m {
        Checked::Valid(m) => wrap(m.as_gl_enum()),
        Checked::Invalid => Wrap::Repeat,
    };
    Sampler {
        wrap_u: w(&s.wrap_s),
        wrap_v: w(&s.wrap_t),
        filter: match s.mag_filter {
            Some(Checked::Valid(MagFilter::Nearest)) => Filter::Nearest,
            _ => Filter::Linear,
        },
    }
}

/// `KHR_texture_transform` as a matrix on homogeneous UVs:
/// `uv' = T(offset) R(rotation) S(scale) uv` with
/// `R = [cos r, sin r; -sin r, cos r]` (the extension's rotation, which
/// turns UVs clockwise in texture space).
#[must_use]
pub fn texture_transform(offset: Vec2, rotation: f32, scale: Vec2) -> Mat3 {
    let (s, c) = rotation.sin_cos();
    let t = Mat3::from_cols(
        lumen_math::Vec3::X,
        lumen_math::Vec3::Y,
        lumen_math::Vec3::new(offset.x, offset.y, 1.0),
    );
    let r = Mat3::from_cols(
        lumen_math::Vec3::new(c, -s, 0.0),
        lumen_math::Vec3::new(s, c, 0.0),
        lumen_math::Vec3::Z,
    );
    let sc = Mat3::from_diagonal(lumen_math::Vec3::new(scale.x, scale.y, 1.0));
    t * r * sc
}

/// The glTF alpha mode as lumen's: `MASK` with `alphaCutoff` (default 0.5),
/// `BLEND`, or opaque.
pub(crate) fn alpha_mode(m: &gltf::json::Material) -> AlphaMode {
    use gltf::json::material::AlphaMode as A;
    use gltf::json::validation::Checked;
    match m.alpha_mode {
        Checked::Valid(A::Mask) => {
            let c = m.alpha_cutoff.map_or(0.5, |c| c.0);
            AlphaMode::Mask(if c.is_finite() { c } else { 0.5 })
        }
        Checked::Valid(A::Blend) => AlphaMode::Blend,
        _ => AlphaMode::Opaque,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shininess_follows_roughness() {
        let m = |r| PbrMaterial {
            roughness: r,
            ..PbrMaterial::default()
        };
        assert_eq!(m(1.0).shininess(), 1.0);
        assert_eq!(m(0.0).shininess(), 128.0);
        assert_eq!(m(f32::NAN).shininess(), 1.0);
        // roughness 0.5: alpha 0.25, 2 / 0.0625 - 2 = 30.
        assert!((m(0.5).shininess() - 30.0).abs() < 1e-4);
    }

    #[test]
    fn dielectric_and_metal() {
        let dielectric = PbrMaterial {
            base_color: [0.5, 0.25, 1.0, 0.5],
            metallic: 0.0,
            roughness: 1.0,
            ..PbrMaterial::default()
        };
        let mat = dielectric.to_material(false);
        assert_eq!(mat.diffuse, Color::new(0.5, 0.25, 1.0));
        assert_eq!(mat.ambient, mat.diffuse);
        assert!((mat.specular.r - 0.04).abs() < 1e-6);
        assert_eq!(mat.alpha, 0.5);
        // Normalised: (1 + 8) / 8.
        let n = dielectric.to_material(true);
        assert!((n.specular.g - 0.04 * 9.0 / 8.0).abs() < 1e-6);
        let metal = PbrMaterial {
            metallic: 1.0,
            ..dielectric
        };
        let mat = metal.to_material(false);
        assert_eq!(mat.diffuse, Color::BLACK);
        assert_eq!(mat.specular, Color::new(0.5, 0.25, 1.0));
        assert_eq!(mat.ambient, Color::new(0.5, 0.25, 1.0));
    }

    #[test]
    fn specular_extension_and_emission() {
        let m = PbrMaterial {
            metallic: 0.0,
            specular_factor: 0.5,
            specular_color: [2.0, 0.0, 100.0],
            emissive: [1.0, 0.5, 0.0],
            emissive_strength: 4.0,
            ..PbrMaterial::default()
        };
        let f0 = m.dielectric_f0();
        assert!((f0.r - 0.04).abs() < 1e-6); // 0.04 * 2 * 0.5
        assert_eq!(f0.g, 0.0);
        assert_eq!(f0.b, 0.5); // min(4, 1) * 0.5
        let mat = m.to_material(false);
        assert_eq!(mat.emission, Color::new(4.0, 2.0, 0.0));
    }

    #[test]
    fn garbage_factors_give_finite_materials() {
        let m = PbrMaterial {
            base_color: [f32::NAN, -3.0, f32::INFINITY, f32::NAN],
            metallic: f32::NAN,
            roughness: -1.0,
            emissive: [f32::NAN; 3],
            emissive_strength: f32::NEG_INFINITY,
            specular_factor: f32::NAN,
            specular_color: [f32::NAN; 3],
            ior: 0.0,
        }
        .to_material(true);
        for c in [m.ambient, m.diffuse, m.specular, m.emission] {
            assert!(c.is_finite(), "{c:?}");
        }
        assert!(m.shininess.is_finite() && m.alpha == 1.0);
    }

    #[test]
    fn texture_transform_offsets_rotates_and_scales() {
        let t = texture_transform(Vec2::new(0.5, 0.0), 0.0, Vec2::new(2.0, 3.0));
        let uv = t.transform_point2(Vec2::new(1.0, 1.0));
        assert!((uv - Vec2::new(2.5, 3.0)).length() < 1e-6);
        let r = texture_transform(Vec2::ZERO, std::f32::consts::FRAC_PI_2, Vec2::ONE);
        let uv = r.transform_point2(Vec2::new(1.0, 0.0));
        assert!((uv - Vec2::new(0.0, -1.0)).length() < 1e-6, "{uv}");
    }
}
