//! The light model (OpenGL's `glLightModel` state plus the choices that tell
//! the OpenGL equation from the lecture's) and the viewer.

use glam::Vec3;
use lumen_math::Color;

/// Which specular term is used.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SpecularModel {
    /// Phong's `max(r . v, 0)^alpha` with the reflection vector
    /// `r = 2 (n . l) n - l` (the lecture's Phong model).
    Phong,
    /// Blinn's `max(n . h, 0)^beta` with the halfway vector
    /// `h = (l + v) / |l + v|` (the lecture's modified Phong model, the
    /// OpenGL standard).
    BlinnPhong,
}

/// Global lighting state and the options of the illumination model.
///
/// [`LightModel::OPENGL`] is exactly the OpenGL 2.1 fixed-function equation
/// (GL 2.1 section 2.14.1, as Mesa evaluates it);
/// [`LightModel::TEXTBOOK`] is the lecture's combined formula
/// `I = sum_lights [k_a L_a + (k_d L_d max(l . n, 0) +
/// k_s L_s max(r . v, 0)^alpha) / (a + b d + c d^2)] + k_a I_a`.
/// Every difference between the two is one of the named fields below:
///
/// | field | `OPENGL` | `TEXTBOOK` |
/// |---|---|---|
/// | `specular` | `BlinnPhong` | `Phong` |
/// | `local_viewer` | false (`v = (0, 0, 1)` in eye space) | true (`v` towards the viewer) |
/// | `ambient_attenuated` | true | false |
/// | `specular_needs_lit` | true | false |
/// | `shininess_zero_is_one` | true | false |
/// | `llvmpipe_arithmetic` | true | false |
///
/// Both have global ambient 0.2, one-sided lighting and clamping.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct LightModel {
    /// Global ambient intensity `a_cs` (the lecture's `I_a`), reflected as
    /// `k_a I_a` regardless of any light (GL default 0.2).
    pub ambient: Color,
    /// Local viewer: the view vector is `v = normalize(viewer.position - p)`
    /// at every point. Otherwise the viewer is infinitely far away and
    /// `v = viewer.direction` everywhere (GL default false).
    pub local_viewer: bool,
    /// Two-sided lighting: back faces use the back material and the flipped
    /// normal (see [`Materials::for_facing`](crate::Materials::for_facing)).
    /// [`shade`](crate::shade) itself lights the material and normal it is
    /// given.
    pub two_sided: bool,
    /// The specular term: Phong `(r . v)^alpha` or Blinn-Phong
    /// `(n . h)^beta`.
    pub specular: SpecularModel,
    /// The per-light ambient `k_a L_a` is multiplied by the light's
    /// attenuation and spot factors (OpenGL), or added unscaled (the
    /// lecture's combined formula, where `1/(a + b d + c d^2)` multiplies the
    /// diffuse and specular terms only).
    pub ambient_attenuated: bool,
    /// Specular light only where the surface faces the light, `n . l > 0`
    /// (OpenGL's `f_i`). Without it a surface facing away from a light can
    /// still show a Phong highlight.
    pub specular_needs_lit: bool,
    /// With shininess 0 the specular factor is 1 in every direction, even
    /// where the cosine (`n . h` or `r . v`) is `<= 0` (OpenGL, and IEEE
    /// `pow(0, 0) = 1`). Otherwise the factor `max(cos, 0)^alpha` is taken
    /// as 0 wherever `cos <= 0`, for every exponent.
    pub shininess_zero_is_one: bool,
    /// Clamp the final colour to `[0, 1]` (NaN becomes 0). Unclamped, a NaN
    /// input propagates to the result.
    pub clamp: bool,
    /// Mesa's llvmpipe arithmetic, so that the OpenGL preset gives Mesa's
    /// bits: the specular and spot powers as llvmpipe computes them
    /// ([`pow_llvmpipe`](crate::pow_llvmpipe): its polynomial `log2` and
    /// `exp2` with fused multiply-adds, instead of lumen's
    /// [`pow`](crate::pow), faster for whole exponents; the two agree to
    /// `1e-5` relative), and, where the lights are prepared as Mesa's
    /// fixed-function vertex program
    /// ([`PreparedLights::with_vertex_program_lit`](crate::PreparedLights::with_vertex_program_lit)),
    /// that program's order of operations (see
    /// [`PreparedLight::vertex_program`](crate::PreparedLight::vertex_program)).
    #[cfg_attr(feature = "serde", serde(default = "default_llvmpipe_arithmetic"))]
    pub llvmpipe_arithmetic: bool,
}

/// `llvmpipe_arithmetic` of a serialised model that lacks the key: the default
/// model's (`OPENGL`).
#[cfg(feature = "serde")]
fn default_llvmpipe_arithmetic() -> bool {
    LightModel::OPENGL.llvmpipe_arithmetic
}

impl LightModel {
    /// Exactly the OpenGL 2.1 fixed-function lighting equation with the
    /// GL default light model: global ambient 0.2, infinite viewer,
    /// one-sided, Blinn-Phong, attenuated and spot-scaled per-light ambient,
    /// specular only where `n . l > 0`, shininess 0 gives 1, clamped.
    pub const OPENGL: Self = Self {
        ambient: Color::splat(0.2),
        local_viewer: false,
        two_sided: false,
        specular: SpecularModel::BlinnPhong,
        ambient_attenuated: true,
        specular_needs_lit: true,
        shininess_zero_is_one: true,
        clamp: true,
        llvmpipe_arithmetic: true,
    };

    /// The lecture's combined formula: Phong's `max(r . v, 0)^alpha` with a
    /// local viewer, the per-light ambient not attenuated, specular wherever
    /// `r . v > 0`, global ambient 0.2, clamped.
    pub const TEXTBOOK: Self = Self {
        ambient: Color::splat(0.2),
        local_viewer: true,
        two_sided: false,
        specular: SpecularModel::Phong,
        ambient_attenuated: false,
        specular_needs_lit: false,
        shininess_zero_is_one: false,
        clamp: true,
        llvmpipe_arithmetic: false,
    };

    /// The same model with global ambient `a_cs`.
    #[must_use]
    pub fn with_ambient(mut self, ambient: Color) -> Self {
        self.ambient = ambient;
        self
    }

    /// The same model with a local (`true`) or infinite viewer.
    #[must_use]
    pub fn with_local_viewer(mut self, local_viewer: bool) -> Self {
        self.local_viewer = local_viewer;
        self
    }

    /// The same model with two-sided lighting on or off.
    #[must_use]
    pub fn with_two_sided(mut self, two_sided: bool) -> Self {
        self.two_sided = two_sided;
        self
    }

    /// The same model with the given specular term.
    #[must_use]
    pub fn with_specular(mut self, specular: SpecularModel) -> Self {
        self.specular = specular;
        self
    }

    /// The same model with the lights' ambient terms attenuated (OpenGL)
    /// or not.
    #[must_use]
    pub fn with_ambient_attenuated(mut self, ambient_attenuated: bool) -> Self {
        self.ambient_attenuated = ambient_attenuated;
        self
    }

    /// The same model with the specular term dropped where `n.l <= 0`
    /// (OpenGL) or not.
    #[must_use]
    pub fn with_specular_needs_lit(mut self, specular_needs_lit: bool) -> Self {
        self.specular_needs_lit = specular_needs_lit;
        self
    }

    /// The same model with `0^0` taken as 1 (shininess 0) or not.
    #[must_use]
    pub fn with_shininess_zero_is_one(mut self, shininess_zero_is_one: bool) -> Self {
        self.shininess_zero_is_one = shininess_zero_is_one;
        self
    }

    /// The same model with the final colour clamped to `[0, 1]` or not.
    #[must_use]
    pub fn with_clamp(mut self, clamp: bool) -> Self {
        self.clamp = clamp;
        self
    }

    /// The same model with llvmpipe's arithmetic (`true`) or lumen's.
    #[must_use]
    pub fn with_llvmpipe_arithmetic(mut self, on: bool) -> Self {
        self.llvmpipe_arithmetic = on;
        self
    }
}

impl Default for LightModel {
    /// [`LightModel::OPENGL`].
    fn default() -> Self {
        Self::OPENGL
    }
}

/// Where the viewer is, in the space lighting is computed in.
///
/// Lighting may be done in eye space ([`Viewer::EYE`]: the camera at the
/// origin, looking down `-Z`, so the infinite viewer's direction is `+Z`) or
/// in world space ([`Viewer::new`] with the camera's position and its
/// backward direction). [`LightModel::local_viewer`] chooses which field
/// gives the view vector `v`: `normalize(position - p)`, or `direction`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewer {
    /// The centre of projection (COP), used by a local viewer.
    pub position: Vec3,
    /// The unit direction towards an infinitely distant viewer (the camera's
    /// backward axis), used when the viewer is not local. Must be unit
    /// length: it is used as given.
    pub direction: Vec3,
}

impl Viewer {
    /// OpenGL's eye space: the viewer at the origin, the infinite viewer
    /// along `(0, 0, 1)`.
    pub const EYE: Self = Self {
        position: Vec3::ZERO,
        direction: Vec3::Z,
    };

    /// A viewer at `position` whose infinite-viewer direction is `direction`
    /// (normalised here; a zero or non-finite direction becomes `+Z`).
    #[must_use]
    pub fn new(position: Vec3, direction: Vec3) -> Self {
        Self {
            position,
            direction: lumen_math::normalize_or(direction, Vec3::Z),
        }
    }

    /// The viewer of a camera at `eye` looking at `target`: the infinite
    /// direction is `normalize(eye - target)` (the camera's backward axis).
    #[must_use]
    pub fn looking_at(eye: Vec3, target: Vec3) -> Self {
        Self::new(eye, eye - target)
    }

    /// The view vector `v` at `p` (unit, from `p` towards the viewer):
    /// `normalize(position - p)` for a local viewer, else `direction`. When
    /// `p` is the viewer's position the local view vector is 0.
    ///
    /// For [`Viewer::EYE`] this is OpenGL's `-normalize(V)`, bit for bit.
    #[must_use]
    #[inline]
    pub fn view_vector(&self, local_viewer: bool, p: Vec3) -> Vec3 {
        if local_viewer {
            (self.position - p).normalize_or_zero()
        } else {
            self.direction
        }
    }
}

impl Default for Viewer {
    /// [`Viewer::EYE`].
    fn default() -> Self {
        Self::EYE
    }
}
