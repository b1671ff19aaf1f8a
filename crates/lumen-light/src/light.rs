//! Light sources: directional, point and spot lights, with OpenGL's
//! attenuation and spot cone and glTF's smooth cone and range.

use glam::{Mat4, Vec3, Vec4};
use lumen_math::{Color, Degrees, Radians};

/// OpenGL's distance attenuation of a positional light: the coefficients
/// `a`, `b`, `c` of the lecture's `1 / (a + b d + c d^2)` (GL's constant,
/// linear and quadratic attenuation, `k0`, `k1`, `k2`).
///
/// Directional lights (`w = 0`) are never attenuated.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// The constant coefficient `a` (GL `k0`, default 1).
    pub constant: f32,
    /// The linear coefficient `b` (GL `k1`, default 0).
    pub linear: f32,
    /// The quadratic coefficient `c` (GL `k2`, default 0).
    pub quadratic: f32,
}

impl Attenuation {
    /// No attenuation, `(1, 0, 0)`: OpenGL's default.
    pub const NONE: Self = Self::new(1.0, 0.0, 0.0);
    /// The physical inverse-square law, `(0, 0, 1)`: `1 / d^2`, as the
    /// lecture's `i(p, p0) = I(p0) / |p - p0|^2`.
    pub const INVERSE_SQUARE: Self = Self::new(0.0, 0.0, 1.0);

    /// Attenuation with the coefficients `(constant, linear, quadratic)`.
    #[must_use]
    pub const fn new(constant: f32, linear: f32, quadratic: f32) -> Self {
        Self {
            constant,
            linear,
            quadratic,
        }
    }

    /// True for `(1, 0, 0)`, when the factor is 1 at every distance.
    #[must_use]
    pub fn is_none(&self) -> bool {
        *self == Self::NONE
    }

    /// The attenuation factor at distance `d`:
    /// `1 / (a + b d + c d^2)`, evaluated as GL does,
    /// `1 / ((k0 + k1 d) + (k2 d) d)`.
    ///
    /// When the denominator is not positive (all coefficients 0, `k0 = 0` at
    /// the light's own position, negative coefficients, NaN) the factor is
    /// defined as 0: the light is treated as absent rather than infinitely
    /// bright. OpenGL requires non-negative coefficients.
    #[must_use]
    #[inline]
    pub fn factor(&self, d: f32) -> f32 {
        let den = self.constant + self.linear * d + self.quadratic * d * d;
        if den > 0.0 { 1.0 / den } else { 0.0 }
    }
}

impl Default for Attenuation {
    /// OpenGL's default, [`Attenuation::NONE`].
    fn default() -> Self {
        Self::NONE
    }
}

/// The cone of a spot light.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Spot {
    /// Not a spot light: light is emitted equally in all directions.
    None,
    /// OpenGL's spot light: with `sd = (-l) . normalize(direction)` (the
    /// cosine of the angle `phi` between the spot axis and the direction from
    /// the light to the surface), the spot factor is `sd^exponent` (the
    /// lecture's `cos^e phi`) where `sd > cos(cutoff)` (strictly) and 0
    /// elsewhere. `cutoff_deg = 180` makes it a point light again (factor 1).
    ///
    /// As in Mesa, `cos(cutoff)` is computed in double precision, rounded to
    /// `f32` and clamped to `>= 0`; OpenGL allows cutoffs in `[0, 90]` and
    /// 180, and any other value (including NaN) thus acts as 90 degrees or
    /// less. A zero spot direction lights nothing. A negative or NaN exponent
    /// is taken as 0.
    Cutoff {
        /// The axis of the cone, pointing away from the light (GL default
        /// `(0, 0, -1)`); normalised when the light is prepared.
        direction: Vec3,
        /// The half-angle of the cone in degrees, `[0, 90]`, or 180.
        cutoff_deg: f32,
        /// The spot exponent `e` of `cos^e phi`, `[0, 128]` in OpenGL.
        exponent: f32,
    },
    /// glTF's `KHR_lights_punctual` spot light: full intensity inside
    /// `inner_cone_angle`, none outside `outer_cone_angle`, and between them
    /// `t^2` with `t = clamp((cd - cos_outer) / (cos_inner - cos_outer), 0, 1)`
    /// and `cd = (-l) . normalize(direction)`, as the glTF specification's
    /// reference implementation (which guards the denominator with
    /// `max(cos_inner - cos_outer, 0.001)`).
    Cone {
        /// The axis of the cone, pointing away from the light (glTF: the
        /// node's `-Z`); normalised when the light is prepared.
        direction: Vec3,
        /// Angle in radians from the axis where the falloff begins (glTF
        /// default 0).
        inner_cone_angle: f32,
        /// Angle in radians from the axis where the light ends (glTF
        /// default pi/4).
        outer_cone_angle: f32,
    },
}

impl Spot {
    /// OpenGL's spot cone ([`Spot::Cutoff`]) along `direction`, with the
    /// half-angle `cutoff` (in [`Degrees`], or [`Radians`] converted to
    /// degrees) and the exponent `e` of `cos^e phi`. The typed angle keeps
    /// the cutoff and the exponent from being swapped.
    ///
    /// ```
    /// use lumen_light::{Degrees, Spot, Vec3};
    /// let s = Spot::cutoff(Vec3::NEG_Z, Degrees(30.0), 2.0);
    /// assert!(matches!(s, Spot::Cutoff { cutoff_deg: 30.0, exponent: 2.0, .. }));
    /// ```
    #[must_use]
    pub fn cutoff(direction: Vec3, cutoff: impl Into<Degrees>, exponent: f32) -> Self {
        Spot::Cutoff {
            direction,
            cutoff_deg: cutoff.into().0,
            exponent,
        }
    }

    /// glTF's smooth spot cone ([`Spot::Cone`]) along `direction`, between
    /// the `inner` and `outer` angles from the axis (in [`Radians`], or
    /// [`Degrees`] converted to radians).
    ///
    /// ```
    /// use lumen_light::{Degrees, Radians, Spot, Vec3};
    /// let a = Spot::cone(Vec3::NEG_Z, Radians(0.0), Degrees(45.0));
    /// let b = Spot::cone(Vec3::NEG_Z, Radians(0.0), Radians(std::f32::consts::FRAC_PI_4));
    /// assert_eq!(a, b);
    /// ```
    #[must_use]
    pub fn cone(direction: Vec3, inner: impl Into<Radians>, outer: impl Into<Radians>) -> Self {
        Spot::Cone {
            direction,
            inner_cone_angle: inner.into().0,
            outer_cone_angle: outer.into().0,
        }
    }

    /// The cone's half-angle: OpenGL's cutoff, or glTF's outer cone angle;
    /// `None` without a cone.
    #[must_use]
    pub fn outer_angle(&self) -> Option<Radians> {
        match *self {
            Spot::None => None,
            Spot::Cutoff { cutoff_deg, .. } => Some(Degrees(cutoff_deg).to_radians()),
            Spot::Cone {
                outer_cone_angle, ..
            } => Some(Radians(outer_cone_angle)),
        }
    }

    /// The spot's axis, if it has one.
    #[must_use]
    pub fn direction(&self) -> Option<Vec3> {
        match *self {
            Spot::None => None,
            Spot::Cutoff { direction, .. } | Spot::Cone { direction, .. } => Some(direction),
        }
    }

    /// The same spot with its axis replaced by `direction`.
    #[must_use]
    pub fn with_direction(self, direction: Vec3) -> Self {
        match self {
            Spot::None => Spot::None,
            Spot::Cutoff {
                cutoff_deg,
                exponent,
                ..
            } => Spot::Cutoff {
                direction,
                cutoff_deg,
                exponent,
            },
            Spot::Cone {
                inner_cone_angle,
                outer_cone_angle,
                ..
            } => Spot::Cone {
                direction,
                inner_cone_angle,
                outer_cone_angle,
            },
        }
    }

    /// True when this spot restricts the light at all (`Cutoff` with
    /// `cutoff_deg != 180`, or any `Cone`).
    #[must_use]
    pub fn is_cone(&self) -> bool {
        match *self {
            Spot::None => false,
            Spot::Cutoff { cutoff_deg, .. } => cutoff_deg != 180.0,
            Spot::Cone { .. } => true,
        }
    }
}

/// A light source: OpenGL's light with separate ambient, diffuse and
/// specular colours (the lecture's `L_a`, `L_d`, `L_s`, the rows of its 3x3
/// illumination matrix `L_i`).
///
/// The position is homogeneous, as in the lecture: `w = 0` is a distant
/// (directional) light whose `xyz` points from the surface towards the light;
/// any `w != 0` is a positional light at `xyz`. Like Mesa, lumen does **not**
/// divide by `w`: a light at `(2, 4, 6, 2)` sits at `(2, 4, 6)`.
///
/// All vectors are in the space shading happens in (see the crate docs);
/// [`Light::transformed`] moves a light between spaces like
/// `glLightfv(GL_POSITION)` does.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Homogeneous position: `w = 0` directional (`xyz` towards the light),
    /// otherwise the point `xyz`.
    pub position: Vec4,
    /// Ambient colour `L_a` (GL default black).
    pub ambient: Color,
    /// Diffuse colour `L_d` (GL default white for light 0, black otherwise).
    pub diffuse: Color,
    /// Specular colour `L_s` (GL default white for light 0, black otherwise).
    pub specular: Color,
    /// Distance attenuation, positional lights only.
    pub attenuation: Attenuation,
    /// Spot cone, if any.
    pub spot: Spot,
    /// glTF's `range`: for a positional light, the distance at which its
    /// intensity reaches 0. `None` (OpenGL, and glTF's default) is infinite
    /// range. `Some(r)` multiplies the attenuation by glTF's recommended
    /// window `clamp(1 - (d / r)^4, 0, 1)` in every light model. A range that
    /// is not positive (0, negative, NaN) is ignored, as if `None`.
    /// Directional lights ignore it.
    pub range: Option<f32>,
}

impl Light {
    /// A light with homogeneous `position`, diffuse and specular `color`,
    /// no ambient, no attenuation, no spot and no range.
    #[must_use]
    pub const fn from_homogeneous(position: Vec4, color: Color) -> Self {
        Self {
            position,
            ambient: Color::BLACK,
            diffuse: color,
            specular: color,
            attenuation: Attenuation::NONE,
            spot: Spot::None,
            range: None,
        }
    }

    /// A distant (directional) light: `towards_light` points from the
    /// surface towards the light (`w = 0`). Diffuse and specular `color`.
    #[must_use]
    pub fn directional(towards_light: Vec3, color: Color) -> Self {
        Self::from_homogeneous(towards_light.extend(0.0), color)
    }

    /// A point light at `position` (`w = 1`). Diffuse and specular `color`.
    #[must_use]
    pub fn point(position: Vec3, color: Color) -> Self {
        Self::from_homogeneous(position.extend(1.0), color)
    }

    /// An OpenGL spot light at `position` shining along `direction` with
    /// cone half-angle `cutoff_deg` and falloff exponent (see
    /// [`Spot::Cutoff`]). Diffuse and specular `color`.
    #[deprecated(
        since = "0.1.0",
        note = "two adjacent f32s are easy to swap: use `Light::spot_cutoff(position, direction, Degrees(cutoff), exponent, color)`"
    )]
    #[must_use]
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        cutoff_deg: f32,
        exponent: f32,
        color: Color,
    ) -> Self {
        Self::spot_cutoff(position, direction, Degrees(cutoff_deg), exponent, color)
    }

    /// An OpenGL spot light at `position` shining along `direction` with
    /// the cone half-angle `cutoff` (a typed angle: [`Degrees`] or
    /// [`Radians`]) and the falloff exponent `e` of `cos^e phi` (see
    /// [`Spot::Cutoff`]). Diffuse and specular `color`.
    ///
    /// ```
    /// use lumen_light::{Color, Degrees, Light, Vec3};
    /// let l = Light::spot_cutoff(Vec3::Y, Vec3::NEG_Y, Degrees(20.0), 8.0, Color::WHITE);
    /// assert!(l.spot.is_cone());
    /// ```
    #[must_use]
    pub fn spot_cutoff(
        position: Vec3,
        direction: Vec3,
        cutoff: impl Into<Degrees>,
        exponent: f32,
        color: Color,
    ) -> Self {
        Self::point(position, color).with_spot(Spot::cutoff(direction, cutoff, exponent))
    }

    /// A glTF spot light at `position` shining along `direction`, full
    /// intensity inside `inner` and none outside `outer` (typed angles, see
    /// [`Spot::Cone`]). Diffuse and specular `color`.
    #[must_use]
    pub fn spot_cone(
        position: Vec3,
        direction: Vec3,
        inner: impl Into<Radians>,
        outer: impl Into<Radians>,
        color: Color,
    ) -> Self {
        Self::point(position, color).with_spot(Spot::cone(direction, inner, outer))
    }

    /// OpenGL's initial state of light `index`: position `(0, 0, 1, 0)`,
    /// ambient black, diffuse and specular white for light 0 and black for
    /// the others, attenuation `(1, 0, 0)`, spot direction `(0, 0, -1)`,
    /// cutoff 180 and exponent 0.
    #[must_use]
    pub fn gl_default(index: usize) -> Self {
        let c = if index == 0 {
            Color::WHITE
        } else {
            Color::BLACK
        };
        Self::from_homogeneous(Vec4::new(0.0, 0.0, 1.0, 0.0), c).with_spot(Spot::Cutoff {
            direction: Vec3::NEG_Z,
            cutoff_deg: 180.0,
            exponent: 0.0,
        })
    }

    /// The same light with ambient colour `L_a`.
    #[must_use]
    pub fn with_ambient(mut self, ambient: Color) -> Self {
        self.ambient = ambient;
        self
    }

    /// The same light with diffuse colour `L_d`.
    #[must_use]
    pub fn with_diffuse(mut self, diffuse: Color) -> Self {
        self.diffuse = diffuse;
        self
    }

    /// The same light with specular colour `L_s`.
    #[must_use]
    pub fn with_specular(mut self, specular: Color) -> Self {
        self.specular = specular;
        self
    }

    /// The same light with distance attenuation `1 / (a + b d + c d^2)`.
    #[must_use]
    pub fn with_attenuation(mut self, attenuation: Attenuation) -> Self {
        self.attenuation = attenuation;
        self
    }

    /// The same light with a spot cone.
    #[must_use]
    pub fn with_spot(mut self, spot: Spot) -> Self {
        self.spot = spot;
        self
    }

    /// The same light with glTF's range (see [`Light::range`]).
    #[must_use]
    pub fn with_range(mut self, range: Option<f32>) -> Self {
        self.range = range;
        self
    }

    /// The same light with every colour (ambient, diffuse, specular)
    /// multiplied by `s`, e.g. glTF's `intensity`.
    #[must_use]
    pub fn scaled(mut self, s: f32) -> Self {
        self.ambient *= s;
        self.diffuse *= s;
        self.specular *= s;
        self
    }

    /// True for a distant light (`w == 0`).
    #[must_use]
    pub fn is_directional(&self) -> bool {
        self.position.w == 0.0
    }

    /// The light moved by the matrix `m`, as `glLightfv` does with the
    /// modelview matrix: the homogeneous position becomes `m P` and the spot
    /// direction `m3 s`, with `m3` the upper-left 3x3 of `m`.
    #[must_use]
    pub fn transformed(&self, m: &Mat4) -> Self {
        let mut l = *self;
        l.position = *m * self.position;
        if let Some(d) = self.spot.direction() {
            l.spot = self.spot.with_direction(m.transform_vector3(d));
        }
        l
    }
}

impl Default for Light {
    /// [`Light::gl_default`]`(0)`.
    fn default() -> Self {
        Self::gl_default(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gl_defaults() {
        let l0 = Light::gl_default(0);
        assert_eq!(l0.position, Vec4::new(0.0, 0.0, 1.0, 0.0));
        assert_eq!(l0.diffuse, Color::WHITE);
        assert_eq!(l0.specular, Color::WHITE);
        assert_eq!(l0.ambient, Color::BLACK);
        assert!(!l0.spot.is_cone());
        let l3 = Light::gl_default(3);
        assert_eq!(l3.diffuse, Color::BLACK);
        assert!(l3.is_directional());
    }

    #[test]
    fn attenuation_factor() {
        assert_eq!(Attenuation::NONE.factor(7.0), 1.0);
        assert_eq!(Attenuation::INVERSE_SQUARE.factor(2.0), 0.25);
        assert_eq!(Attenuation::new(1.0, 1.0, 0.0).factor(3.0), 0.25);
        assert_eq!(Attenuation::INVERSE_SQUARE.factor(0.0), 0.0);
        assert_eq!(Attenuation::new(0.0, 0.0, 0.0).factor(1.0), 0.0);
        assert_eq!(Attenuation::NONE.factor(f32::NAN), 0.0);
    }

    #[test]
    fn transform_moves_position_and_spot_axis() {
        let m = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
        let l = Light::spot_cutoff(Vec3::ZERO, Vec3::NEG_Z, Degrees(30.0), 2.0, Color::WHITE)
            .transformed(&m);
        assert_eq!(l.position, Vec4::new(1.0, 2.0, 3.0, 1.0));
        assert_eq!(l.spot.direction(), Some(Vec3::NEG_Z));
        let d = Light::directional(Vec3::Z, Color::WHITE).transformed(&m);
        assert_eq!(d.position, Vec4::new(0.0, 0.0, 1.0, 0.0));
    }
}
