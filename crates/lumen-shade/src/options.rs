//! What to draw and how: the shading strategy, debug views, output encoding
//! and alpha handling.

/// Where a flat-shaded triangle takes its one colour from.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FlatSource {
    /// The lecture's flat shading: "compute the colour at the middle of the
    /// polygon", lit at the centroid with the face normal
    /// `(p1 - p0) x (p2 - p0)`.
    #[default]
    Centroid,
    /// OpenGL's `glShadeModel(GL_FLAT)`: the colour computed at the
    /// provoking vertex, with that vertex's normal. OpenGL's provoking vertex
    /// is the last of the triangle.
    LastVertex,
    /// As [`LastVertex`](Self::LastVertex) with the first vertex as the
    /// provoking vertex (`GL_FIRST_VERTEX_CONVENTION`).
    FirstVertex,
}

/// A single term of the lighting sum, for the debug views that draw the
/// lecture's "Ambient + Diffuse + Specular = result" figure.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Term {
    /// The material's emission `e_cm`.
    Emission,
    /// Global ambient plus every light's ambient term, `k_a I_a + sum k_a L_a`.
    Ambient,
    /// The sum of the lights' Lambert diffuse terms `k_d L_d max(l.n, 0)`.
    Diffuse,
    /// The sum of the lights' specular terms `k_s L_s (n.h)^b` or `(r.v)^a`.
    Specular,
}

/// A debug view: per-pixel diagnostic pictures instead of the lit colour.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DebugView {
    /// The interpolated, renormalised eye-space normal as a colour,
    /// `0.5 n + 0.5` per channel.
    Normals,
    /// Eye-space depth as grey, linear in distance from white to black
    /// over the draw's depth range (the facade passes the range of the
    /// scene's bounds; see
    /// [`DrawCall::depth_range`](crate::DrawCall::depth_range)).
    Depth,
    /// One term of the lighting sum, lit per pixel as Phong shading does.
    Term(Term),
}

/// The shading strategy: where the lighting model is evaluated.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Shading {
    /// One colour per triangle (see [`FlatSource`]).
    Flat(FlatSource),
    /// Light each unique vertex once, clamp per vertex as OpenGL does, and
    /// interpolate the colours across the triangle (the lecture's Gouraud
    /// shading; OpenGL's `GL_SMOOTH`).
    Gouraud,
    /// Interpolate normals (and eye-space positions), renormalise, and light
    /// every pixel (Phong shading). The default.
    #[default]
    Phong,
    /// A debug view.
    Debug(DebugView),
}

/// How linear colours are stored in the 8-bit output.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Encoding {
    /// Linear values quantised directly, `floor(255 v + 0.5)`: what the
    /// OpenGL fixed-function pipeline writes (and what glref compares).
    #[default]
    Linear,
    /// sRGB-encoded before quantisation, for viewing physically based
    /// (glTF) scenes on a display.
    Srgb,
}

impl Encoding {
    /// Encodes a linear value in `[0, 1]` for storage: itself
    /// ([`Linear`](Self::Linear)) or [`lumen_math::linear_to_srgb`]
    /// ([`Srgb`](Self::Srgb)).
    #[must_use]
    pub fn encode(self, v: f32) -> f32 {
        match self {
            Encoding::Linear => v,
            Encoding::Srgb => lumen_math::linear_to_srgb(v),
        }
    }

    /// The inverse of [`encode`](Self::encode): a stored value in `[0, 1]`
    /// back to linear ([`lumen_math::srgb_to_linear`] for sRGB).
    #[must_use]
    pub fn decode(self, v: f32) -> f32 {
        match self {
            Encoding::Linear => v,
            Encoding::Srgb => lumen_math::srgb_to_linear(v),
        }
    }
}

/// How a material's alpha is used (glTF `alphaMode`).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum AlphaMode {
    /// Alpha is ignored; the surface is opaque.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are discarded, the rest are
    /// opaque.
    Mask(f32),
    /// The fragment is blended over the colour buffer,
    /// `c = a c_src + (1 - a) c_dst`; the caller draws such objects after the
    /// opaque ones, back to front.
    Blend,
}

/// The space in which lighting is computed. Both give the same picture (up
/// to rounding); OpenGL lights in eye space.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum LightingSpace {
    /// Eye space: the viewer at the origin looking down `-z` (OpenGL).
    #[default]
    Eye,
    /// World space: positions and normals transformed by the model matrix
    /// only; the viewer at the camera position.
    World,
}
