//! A light combined with one material, prepared for shading
//! ([`PreparedLight`]): the products OpenGL's equation needs, the unit
//! direction or the distance attenuation at a point, and the order of
//! operations of Mesa's fixed-function vertex program. Moved unchanged from
//! `shade.rs` (which was over 800 lines).

use glam::Vec3;
use lumen_math::{Color, clamp01};
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use lumen_math::float::Float as _;

use crate::arith::dp3;
use crate::spot::PreparedSpot;
use crate::{Attenuation, Light, LightModel, Material};

/// One light combined with one material: the products OpenGL's equation
/// needs, computed once (`a_cl a_cm`, `d_cl d_cm`, `s_cl s_cm`, the unit
/// direction of a distant light, the spot's cosine limits, flags).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct PreparedLight {
    /// True for a distant light (`w = 0`).
    pub directional: bool,
    /// `xyz` of the light's position (used as is, without dividing by `w`).
    pub position: Vec3,
    /// For a distant light, `l = normalize(P.xyz)` (0 for a zero vector).
    pub to_light: Vec3,
    /// Distance attenuation coefficients.
    pub attenuation: Attenuation,
    /// False when the attenuation is `(1, 0, 0)` (the factor is then 1).
    pub has_attenuation: bool,
    /// `1 / range` of glTF's range window, 0 for none.
    pub inv_range: f32,
    /// The prepared spot cone.
    pub spot: PreparedSpot,
    /// `a_cl * a_cm` (the lecture's `k_a L_a`).
    pub ambient: Color,
    /// `d_cl * d_cm` (`k_d L_d`).
    pub diffuse: Color,
    /// `s_cl * s_cm` (`k_s L_s`).
    pub specular: Color,
    /// False when `specular` is black, so the specular term is skipped.
    pub has_specular: bool,
    /// The specular factor at shininess 0 is `(n . l)^(n . l)` (where
    /// `n . l > 0`) instead of 1: Mesa's fixed-function vertex program, see
    /// [`PreparedLights::with_vertex_program_shininess_zero`](crate::PreparedLights::with_vertex_program_shininess_zero). False unless
    /// that sets it.
    pub specular_nl_power: bool,
    /// The specular factor at shininess 0 is `max(c, 0)^0` with `0^0 = 0`
    /// (1 where `c = n . h > 0`, else 0) instead of 1: Mesa's fixed-function
    /// vertex program when the other side's shininess is not 0, see
    /// [`PreparedLights::with_vertex_program_lit`](crate::PreparedLights::with_vertex_program_lit). False unless that sets
    /// it.
    pub specular_lit_pow: bool,
    /// Mesa's fixed-function vertex program's order of operations (set by
    /// [`PreparedLights::with_vertex_program_lit`](crate::PreparedLights::with_vertex_program_lit) and
    /// [`PreparedLights::with_vertex_program_shininess_zero`](crate::PreparedLights::with_vertex_program_shininess_zero) when the
    /// model has [`LightModel::llvmpipe_arithmetic`](crate::LightModel::llvmpipe_arithmetic)); `ffvertex_prog.c`'s
    /// `build_lighting` on llvmpipe, which does not fuse its `MAD`s:
    ///
    /// ```text
    /// d = P - p;  r = 1 / sqrt(d . d);  l = d r          (DP3, RSQ, MUL)
    /// att = 1 / (k0 (r sqrt(d . d)) + (k1 sqrt(d . d) + k2 (d . d)))   (RCP, MUL, DP3, RCP)
    /// c = c + att a;  c = c + (att max(n . l, 0)) d;  c = c + (att s) sp
    /// ```
    ///
    /// The program writes `1/r` (`RCP` of the `RSQ`) and its square; NIR
    /// turns `frcp(frsq(x))` into `fsqrt(x)` and `fsqrt(x) fsqrt(x)` into
    /// `x`, so llvmpipe computes `sqrt(d . d)` and `d . d` (found by reading
    /// vertex colours back in `f32`: with `k2` alone `(1/r)(1/r)` was 1-2
    /// ulps off, `d . d` is exact; `tests/gl_cases/atten_fuzz_44_309`).
    ///
    /// (`a`, `d`, `sp` the light-material products, `s` the specular
    /// factor, `c` starting at the scene colour); otherwise lumen computes
    /// `l = d / |d|`, `1 / ((k0 + k1 |d|) + (k2 |d|) |d|)` and
    /// `c = c + att (a + d max(n . l, 0) + sp s)`, as glref's per-pixel
    /// GLSL does.
    pub vertex_program: bool,
}

impl PreparedLight {
    /// Prepares `light` for surfaces of `material`.
    #[must_use]
    pub fn new(light: &Light, material: &Material) -> Self {
        let directional = light.position.w == 0.0;
        let position = light.position.truncate();
        let specular = light.specular * material.specular;
        let inv_range = match light.range {
            Some(r) if r > 0.0 && !directional => 1.0 / r,
            _ => 0.0,
        };
        Self {
            directional,
            position,
            to_light: if directional {
                position.normalize_or_zero()
            } else {
                Vec3::ZERO
            },
            attenuation: light.attenuation,
            has_attenuation: !light.attenuation.is_none(),
            inv_range,
            spot: PreparedSpot::new(&light.spot),
            ambient: light.ambient * material.ambient,
            diffuse: light.diffuse * material.diffuse,
            specular,
            has_specular: specular != Color::BLACK,
            specular_nl_power: false,
            specular_lit_pow: false,
            vertex_program: false,
        }
    }

    /// [`PreparedLight::new`] for `model`. Under
    /// [`LightModel::llvmpipe_arithmetic`](crate::LightModel::llvmpipe_arithmetic)
    /// the spot power is llvmpipe's, and the distant light's `l` and the spot
    /// axis are normalised as glref's per-pixel GLSL normalises its uniforms
    /// on every fragment, `normalize(gl_LightSource[i].position.xyz)` and
    /// `normalize(gl_LightSource[i].spotDirection)`
    /// ([`normalize_dp3`](crate::normalize_dp3): `x + (y + z)`; glam sums
    /// left to right). The vertex program's forms (Mesa's CPU
    /// normalisation) come back with
    /// [`PreparedLights::with_vertex_program_lit`](crate::PreparedLights::with_vertex_program_lit)
    /// and its sibling.
    #[must_use]
    pub(crate) fn for_model(light: &Light, material: &Material, model: &LightModel) -> Self {
        let mut pl = Self::new(light, material);
        if let PreparedSpot::Cutoff { llvmpipe_pow, .. } = &mut pl.spot {
            *llvmpipe_pow = model.llvmpipe_arithmetic;
        }
        if model.llvmpipe_arithmetic {
            if pl.directional {
                pl.to_light = crate::normalize_dp3(pl.position);
            }
            if let (
                PreparedSpot::Cutoff { direction, .. },
                crate::Spot::Cutoff { direction: raw, .. },
            ) = (&mut pl.spot, &light.spot)
            {
                *direction = crate::normalize_dp3(*raw);
            }
        }
        pl
    }

    /// This light with the vertex program's forms of what
    /// [`PreparedLight::for_model`] normalised as GLSL does: the distant
    /// light's `l` normalised on the CPU (`_VP_inf_norm`, summed left to
    /// right) and the spot axis of
    /// [`PreparedSpot::for_vertex_program`](crate::PreparedSpot::for_vertex_program).
    pub(crate) fn use_vertex_program(&mut self) {
        self.vertex_program = true;
        if self.directional {
            self.to_light = self.position.normalize_or_zero();
        }
        self.spot = self.spot.for_vertex_program();
    }

    /// Whether Mesa's fixed-function vertex program computes an attenuation
    /// for this light (its `att` register is defined): the light has a spot
    /// cone, or it is positional with attenuation other than `(1, 0, 0)`.
    #[must_use]
    pub fn vertex_program_attenuates(&self) -> bool {
        !matches!(self.spot, PreparedSpot::None) || (!self.directional && self.has_attenuation)
    }

    /// The unit vector `l` from `p` towards the light and the distance
    /// attenuation (times the range window) there.
    ///
    /// Distant light: `l = normalize(P.xyz)`, attenuation 1. Positional
    /// light: `d = P.xyz - p`, `dist = |d| = sqrt(d . d)` with `d . d`
    /// summed in Mesa's `DP3` order `x + (y + z)` (as GLSL's `length` and
    /// the fixed-function `DP3`/`RSQ` compute it on llvmpipe; glam's
    /// `length` sums `(x + y) + z`, which moved a spot cosine lying 0.73 ulp
    /// above the cutoff onto it in glref's fill8 scene), `l = d / dist`, attenuation
    /// `1 / (a + b dist + c dist^2)` (see [`Attenuation::factor`]) times
    /// glTF's window `clamp(1 - (dist / range)^4, 0, 1)`. At the light's own
    /// position `l` is 0.
    #[must_use]
    #[inline(always)]
    pub fn direction_and_attenuation(&self, p: Vec3) -> (Vec3, f32) {
        if self.directional {
            return (self.to_light, 1.0);
        }
        let d = self.position - p;
        if self.vertex_program {
            return self.vertex_program_direction(d);
        }
        let dist = dp3(d, d).sqrt();
        let l = if dist > 0.0 { d / dist } else { Vec3::ZERO };
        let att = if self.has_attenuation {
            self.attenuation.factor(dist)
        } else {
            1.0
        };
        (l, att * self.range_window(dist))
    }

    /// glTF's range window at distance `dist`, `clamp(1 - (dist / range)^4,
    /// 0, 1)`; 1 for a light without a range (not an OpenGL state).
    #[inline(always)]
    fn range_window(&self, dist: f32) -> f32 {
        if self.inv_range > 0.0 {
            let q = dist * self.inv_range;
            let q2 = q * q;
            clamp01(1.0 - q2 * q2)
        } else {
            1.0
        }
    }

    /// `l` and the distance attenuation of a positional light as Mesa's
    /// vertex program computes them (see [`PreparedLight::vertex_program`]),
    /// for `d = P - p`; `l = 0` at the light's position and a denominator
    /// that is not positive switches the light off, as
    /// [`Attenuation::factor`].
    #[inline(always)]
    fn vertex_program_direction(&self, d: Vec3) -> (Vec3, f32) {
        let dd = dp3(d, d);
        // The program's `RCP` of the `RSQ` is `sqrt(d . d)` and the square
        // of that is `d . d` (NIR's `frcp(frsq(a)) -> fsqrt(a)` and
        // `fsqrt(a) fsqrt(a) -> |a|`).
        let inv = dd.sqrt();
        let r = 1.0 / inv;
        let finite = (0.0..=f32::MAX).contains(&r);
        let l = if finite { d * r } else { Vec3::ZERO };
        let att = if self.has_attenuation {
            let a = self.attenuation;
            let den = a.constant * (r * inv) + (a.linear * inv + a.quadratic * dd);
            let att = if den > 0.0 { 1.0 / den } else { 0.0 };
            if finite { att } else { 0.0 }
        } else {
            1.0
        };
        (l, att * self.range_window(inv))
    }
}
