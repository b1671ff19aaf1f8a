//! Surface materials (OpenGL's front and back materials) and the choice of
//! material and normal for two-sided lighting.

use glam::Vec3;
use lumen_math::Color;

use crate::LightModel;

/// The reflective properties of a surface: the lecture's reflection
/// coefficients `k_a`, `k_d`, `k_s` per colour channel, the shininess
/// exponent `alpha`, and OpenGL's emission.
///
/// [`Material::default`] is OpenGL's initial material.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient reflectance `k_a` (GL default 0.2).
    pub ambient: Color,
    /// Diffuse reflectance `k_d` (GL default 0.8).
    pub diffuse: Color,
    /// Specular reflectance `k_s` (GL default 0).
    pub specular: Color,
    /// Emitted colour `e_cm`, added unlit (GL default 0).
    pub emission: Color,
    /// Shininess, the specular exponent (`alpha` for Phong, `beta` for
    /// Blinn-Phong), `[0, 128]` in OpenGL (default 0). Negative or NaN
    /// values are taken as 0.
    pub shininess: f32,
    /// Alpha of the shaded colour; OpenGL takes it from the diffuse
    /// material's alpha (default 1).
    pub alpha: f32,
    /// Mirror reflectance `k_r` per channel, the weight of the mirror ray
    /// `r = 2 (n . v) n - v` in the traced renderer (default 0: no mirror).
    /// The rasterizer ignores it.
    pub mirror: Color,
    /// Transmission weight in `[0, 1]`: the share of the surface that is a
    /// smooth dielectric (glass, water), split by the Fresnel equations into
    /// a reflected and a refracted ray in the traced renderer (default 0).
    /// The rasterizer ignores it.
    pub transmission: f32,
    /// Index of refraction `n` of the material's inside (default 1.5, glTF's
    /// default; the outside is taken as vacuum, `n = 1`).
    pub ior: f32,
    /// Beer-Lambert absorption: the transmittance per channel after
    /// `absorption_distance` inside the material (default white: none).
    pub absorption: Color,
    /// The distance at which the transmittance is `absorption` (default
    /// infinity: no absorption).
    pub absorption_distance: f32,
}

impl Material {
    /// OpenGL's initial material: ambient 0.2, diffuse 0.8, specular 0,
    /// emission 0, shininess 0, alpha 1; and for the traced renderer no
    /// mirror, no transmission, index of refraction 1.5, no absorption.
    pub const GL_DEFAULT: Self = Self {
        ambient: Color::splat(0.2),
        diffuse: Color::splat(0.8),
        specular: Color::BLACK,
        emission: Color::BLACK,
        shininess: 0.0,
        alpha: 1.0,
        mirror: Color::BLACK,
        transmission: 0.0,
        ior: 1.5,
        absorption: Color::WHITE,
        absorption_distance: f32::INFINITY,
    };

    /// A dull material: ambient and diffuse reflectance `color`, no
    /// specular.
    #[must_use]
    pub fn matte(color: Color) -> Self {
        Self {
            ambient: color,
            diffuse: color,
            ..Self::GL_DEFAULT
        }
    }

    /// A shiny material: ambient and diffuse `color`, specular reflectance
    /// `specular` with exponent `shininess`.
    #[must_use]
    pub fn shiny(color: Color, specular: Color, shininess: f32) -> Self {
        Self {
            ambient: color,
            diffuse: color,
            specular,
            shininess,
            ..Self::GL_DEFAULT
        }
    }
}

impl Material {
    /// True when the traced renderer casts a mirror ray from this surface.
    #[must_use]
    pub fn is_mirror(&self) -> bool {
        self.mirror.r > 0.0 || self.mirror.g > 0.0 || self.mirror.b > 0.0
    }

    /// True when the traced renderer refracts through this surface.
    #[must_use]
    pub fn is_transmissive(&self) -> bool {
        self.transmission > 0.0
    }
}

impl Default for Material {
    /// [`Material::GL_DEFAULT`].
    fn default() -> Self {
        Self::GL_DEFAULT
    }
}

/// Which side of a polygon is seen.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Facing {
    /// The front face (counter-clockwise on screen by default).
    #[default]
    Front,
    /// The back face.
    Back,
}

impl Facing {
    /// `Front` when `front` is true, else `Back`.
    #[must_use]
    pub fn from_front(front: bool) -> Self {
        if front { Self::Front } else { Self::Back }
    }
}

/// OpenGL's pair of materials, for front and back faces.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Materials {
    /// Material of front faces (and of back faces without two-sided
    /// lighting).
    pub front: Material,
    /// Material of back faces under two-sided lighting.
    pub back: Material,
}

impl Materials {
    /// The same material on both sides (`GL_FRONT_AND_BACK`).
    #[must_use]
    pub const fn same(m: Material) -> Self {
        Self { front: m, back: m }
    }

    /// The material and normal to light a point of a polygon with, as
    /// OpenGL's two-sided lighting: when `model.two_sided` and the polygon is
    /// back-facing, the back material and the flipped normal `-n`; otherwise
    /// the front material and `n` unchanged (without two-sided lighting a
    /// back face is lit like the front, with its front normal).
    #[must_use]
    pub fn for_facing(&self, model: &LightModel, facing: Facing, n: Vec3) -> (&Material, Vec3) {
        if model.two_sided && facing == Facing::Back {
            (&self.back, -n)
        } else {
            (&self.front, n)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gl_default_material() {
        let m = Material::default();
        assert_eq!(m.ambient, Color::splat(0.2));
        assert_eq!(m.diffuse, Color::splat(0.8));
        assert_eq!(m.specular, Color::BLACK);
        assert_eq!(m.emission, Color::BLACK);
        assert_eq!(m.shininess, 0.0);
        assert_eq!(m.alpha, 1.0);
    }

    #[test]
    fn two_sided_flips_back_faces_only() {
        let mut ms = Materials::same(Material::default());
        ms.back.diffuse = Color::new(1.0, 0.0, 0.0);
        let mut model = LightModel::OPENGL;
        let (m, n) = ms.for_facing(&model, Facing::Back, Vec3::Z);
        assert_eq!((m.diffuse, n), (Color::splat(0.8), Vec3::Z));
        model.two_sided = true;
        let (m, n) = ms.for_facing(&model, Facing::Back, Vec3::Z);
        assert_eq!((m.diffuse, n), (Color::new(1.0, 0.0, 0.0), -Vec3::Z));
        let (m, n) = ms.for_facing(&model, Facing::Front, Vec3::Z);
        assert_eq!((m.diffuse, n), (Color::splat(0.8), Vec3::Z));
    }
}
