//! A light's spot cone prepared for shading ([`PreparedSpot`]): OpenGL's
//! cutoff and exponent, or glTF's inner and outer cone.

use glam::Vec3;
use lumen_math::clamp01;

#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

use crate::Spot;
use crate::shade::{dp3, pow_by};

/// A light's spot cone, prepared: normalised axis and the cosine form of
/// its limits.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum PreparedSpot {
    /// No cone (no spot, or an OpenGL cutoff of 180).
    None,
    /// OpenGL's cone: factor `sd^exponent` where `sd > cos_cutoff`, else 0.
    Cutoff {
        /// Unit spot axis (0 for a zero axis).
        direction: Vec3,
        /// `max(cos(cutoff), 0)`, computed in double and rounded, as Mesa.
        cos_cutoff: f32,
        /// Spot exponent, `>= 0`.
        exponent: f32,
        /// The power `sd^exponent` as llvmpipe computes it
        /// ([`pow_llvmpipe`](crate::pow_llvmpipe)), set from
        /// [`LightModel::llvmpipe_arithmetic`](crate::LightModel::llvmpipe_arithmetic) by [`PreparedLights::new`](crate::PreparedLights::new).
        llvmpipe_pow: bool,
    },
    /// glTF's cone: `t = clamp(cd * scale + offset, 0, 1)`, factor `t^2`.
    Cone {
        /// Unit spot axis (0 for a zero axis).
        direction: Vec3,
        /// `1 / max(cos_inner - cos_outer, 0.001)`.
        scale: f32,
        /// `-cos_outer * scale`.
        offset: f32,
    },
}

impl PreparedSpot {
    /// Prepares a [`Spot`].
    #[must_use]
    pub fn new(spot: &Spot) -> Self {
        match *spot {
            Spot::None => Self::None,
            Spot::Cutoff {
                direction,
                cutoff_deg,
                exponent,
            } => {
                if cutoff_deg == 180.0 {
                    Self::None
                } else {
                    Self::Cutoff {
                        direction: direction.normalize_or_zero(),
                        cos_cutoff: gl_cos_cutoff(cutoff_deg),
                        exponent: exponent.max(0.0),
                        llvmpipe_pow: false,
                    }
                }
            }
            Spot::Cone {
                direction,
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let cos_outer = outer_cone_angle.cos();
                let scale = 1.0 / (inner_cone_angle.cos() - cos_outer).max(0.001);
                Self::Cone {
                    direction: direction.normalize_or_zero(),
                    scale,
                    offset: -cos_outer * scale,
                }
            }
        }
    }

    /// The spot factor for the unit vector `l` from the surface towards the
    /// light. OpenGL: with `sd = (-l) . s`, `sd^e` (with [`pow`](crate::pow))
    /// if `sd > cos(cutoff)` (strictly), else 0. glTF: `t^2` with
    /// `t = clamp(((-l) . s - cos_outer) / (cos_inner - cos_outer), 0, 1)`.
    #[must_use]
    #[inline(always)]
    pub fn factor(&self, l: Vec3) -> f32 {
        match *self {
            Self::None => 1.0,
            Self::Cutoff {
                direction,
                cos_cutoff,
                exponent,
                llvmpipe_pow,
            } => {
                let sd = dp3(-l, direction);
                if sd > cos_cutoff {
                    pow_by(llvmpipe_pow, sd, exponent)
                } else {
                    0.0
                }
            }
            Self::Cone {
                direction,
                scale,
                offset,
            } => {
                let cd = (-l).dot(direction);
                // clamp01 rather than clamp: NaN becomes 0.
                let t = clamp01(cd * scale + offset);
                t * t
            }
        }
    }
}

/// Mesa's `_CosCutoff`: `cos(cutoff * pi / 180)` in double, rounded to
/// `f32`, clamped to `>= 0` (NaN becomes 0).
fn gl_cos_cutoff(cutoff_deg: f32) -> f32 {
    let c = (f64::from(cutoff_deg) * core::f64::consts::PI / 180.0).cos() as f32;
    c.max(0.0)
}
