//! A light's spot cone prepared for shading ([`PreparedSpot`]): OpenGL's
//! cutoff and exponent, or glTF's inner and outer cone.

use glam::Vec3;
use lumen_math::clamp01;

#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

use crate::Spot;
use crate::arith::{dp3, pow_by};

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
        /// The axis normalised a second time, as Mesa leaves it for its
        /// fixed-function vertex program (see
        /// [`PreparedSpot::for_vertex_program`]).
        vertex_program_direction: Vec3,
        /// `max(cos(cutoff), 0)` as Mesa computes it: `cosf` of the angle
        /// `cutoff pi / 180` rounded to `f32`.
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
                    let direction = direction.normalize_or_zero();
                    Self::Cutoff {
                        direction,
                        vertex_program_direction: direction.normalize_or_zero(),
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

    /// This cone with the axis Mesa's fixed-function vertex program uses
    /// (flat and Gouraud shading of the OpenGL preset): `compute_light_positions`
    /// (`light.c`) normalises the eye-space spot direction and then
    /// normalises the result again, `s = N(N(d))` with
    /// `N(v) = v (1 / sqrt((v_x v_x + v_y v_y) + v_z v_z))` in `f32`; the
    /// second pass moves a component by an ulp now and then, which the
    /// power `sd^e` magnifies `e` times (1-9 ulps of a vertex colour at
    /// `e = 98`). glref's per-pixel shader normalises once.
    #[must_use]
    pub fn for_vertex_program(self) -> Self {
        match self {
            Self::Cutoff {
                vertex_program_direction,
                cos_cutoff,
                exponent,
                llvmpipe_pow,
                ..
            } => Self::Cutoff {
                direction: vertex_program_direction,
                vertex_program_direction,
                cos_cutoff,
                exponent,
                llvmpipe_pow,
            },
            other => other,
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
                ..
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

/// Mesa's `_CosCutoff` (`light.c`): `cosf(cutoff * M_PI / 180.0)`, the
/// angle formed in double and rounded to `f32` for `cosf`, clamped to
/// `>= 0` (NaN becomes 0). Rounding the double cosine instead differs by an
/// ulp for about a third of the cutoffs (read back from Mesa 22.3's
/// `gl_LightSource[0].spotCosCutoff`).
pub(crate) fn gl_cos_cutoff(cutoff_deg: f32) -> f32 {
    let angle = (f64::from(cutoff_deg) * core::f64::consts::PI / 180.0) as f32;
    angle.cos().max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cos_cutoff_is_mesas() {
        // `gl_LightSource[0].spotCosCutoff` read back in f32 from Mesa 22.3
        // (llvmpipe) for these cutoffs; rounding the double cosine gives
        // one ulp less for each.
        for (deg, bits) in [
            (76.269_035_f32, 0x3e73_0f56_u32),
            (68.739_716, 0x3eb9_a769),
            (40.454_197, 0x3f42_cbfa),
        ] {
            assert_eq!(gl_cos_cutoff(deg).to_bits(), bits, "{deg}");
        }
        assert_eq!(gl_cos_cutoff(90.0), 0.0);
        assert_eq!(gl_cos_cutoff(f32::NAN), 0.0);
    }

    #[test]
    fn the_vertex_program_axis_is_normalised_twice() {
        let mut moved = 0;
        for i in 0..1000u32 {
            let f = |k: u32| ((i * 7919 + k * 104_729) % 2001) as f32 / 1000.0 - 1.0;
            let d = Vec3::new(f(1), f(2), f(3) + 0.01);
            let spot = PreparedSpot::new(&Spot::Cutoff {
                direction: d,
                cutoff_deg: 45.0,
                exponent: 2.0,
            });
            let once = d.normalize_or_zero();
            let twice = once.normalize_or_zero();
            let PreparedSpot::Cutoff { direction, .. } = spot else {
                panic!("a cone")
            };
            assert_eq!(direction, once);
            let PreparedSpot::Cutoff { direction, .. } = spot.for_vertex_program() else {
                panic!("a cone")
            };
            assert_eq!(direction, twice);
            moved += usize::from(once != twice);
        }
        // The second pass is not the identity in f32.
        assert!(moved > 0);
    }
}
