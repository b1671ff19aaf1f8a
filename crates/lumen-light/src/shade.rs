//! The illumination model: the colour of one surface point, its terms, and a
//! prepared form of lights and material for per-pixel shading.

use alloc::vec::Vec;
use glam::Vec3;
use lumen_math::{Color, halfway, reflect};

use crate::arith::{dp3, normalize_dp3, pow_by};
pub use crate::prepared::PreparedLight;
use crate::{Light, LightModel, Material, SpecularModel, Viewer};

/// How many lights [`ShadeTerms`] itemises (OpenGL's `GL_MAX_LIGHTS`).
pub const MAX_LIGHTS: usize = 8;

/// The contribution of one light to one surface point, for teaching and
/// debugging.
///
/// `ambient`, `diffuse` and `specular` are the light's three terms as they
/// are added to the colour, i.e. already multiplied by `attenuation * spot`
/// (the ambient only when [`LightModel::ambient_attenuated`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightTerms {
    /// The ambient term `k_a L_a` (times attenuation and spot in OpenGL).
    pub ambient: Color,
    /// The diffuse term `k_d L_d max(n . l, 0)`, times attenuation and spot.
    pub diffuse: Color,
    /// The specular term `k_s L_s (n . h)^beta` or `(r . v)^alpha`, times
    /// attenuation and spot.
    pub specular: Color,
    /// The distance attenuation `1 / (a + b d + c d^2)`, times glTF's range
    /// window if any; 1 for directional lights.
    pub attenuation: f32,
    /// The spot factor (`cos^e phi` inside the cone, 0 outside, 1 for no
    /// spot).
    pub spot: f32,
    /// The cosine `n . l` of Lambert's law (may be negative).
    pub n_dot_l: f32,
}

impl LightTerms {
    /// All terms 0, factors 0.
    pub const ZERO: Self = Self {
        ambient: Color::BLACK,
        diffuse: Color::BLACK,
        specular: Color::BLACK,
        attenuation: 0.0,
        spot: 0.0,
        n_dot_l: 0.0,
    };

    /// `ambient + diffuse + specular` (may differ from the light's exact
    /// contribution to [`ShadeTerms::total`] by rounding: that is summed as
    /// OpenGL does, `att * ((ambient + diffuse) + specular)`).
    #[must_use]
    pub fn sum(&self) -> Color {
        self.ambient + self.diffuse + self.specular
    }
}

/// The colour of a surface point and all its terms (see [`shade_terms`]).
///
/// Holds at most [`MAX_LIGHTS`] per-light records inline so that computing
/// it never allocates; further lights are still included in `unclamped` and
/// `total` and counted in `unlisted_lights`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadeTerms {
    /// The material's emission `e_cm`.
    pub emission: Color,
    /// The global ambient term `k_a I_a` (`a_cm * a_cs`).
    pub global_ambient: Color,
    /// Per-light terms; the first `light_count` entries are valid.
    pub lights: [LightTerms; MAX_LIGHTS],
    /// How many entries of `lights` are valid.
    pub light_count: usize,
    /// Lights beyond [`MAX_LIGHTS`], included in the totals but not listed.
    pub unlisted_lights: usize,
    /// The colour before clamping.
    pub unclamped: Color,
    /// The colour, clamped if [`LightModel::clamp`]: exactly what [`shade`]
    /// returns.
    pub total: Color,
}

impl ShadeTerms {
    /// The valid per-light terms.
    #[must_use]
    pub fn lights(&self) -> &[LightTerms] {
        &self.lights[..self.light_count]
    }
}

/// The specular factor for cosine `cos` (`n . h` or `r . v`):
/// `max(cos, 0)^shininess` (evaluated with [`pow`](crate::pow)). With
/// shininess 0 it is 1 everywhere when `shininess_zero_is_one` (OpenGL),
/// else 0 where `cos <= 0`.
#[inline(always)]
pub(crate) fn specular_factor(model: &LightModel, cos: f32, shininess: f32) -> f32 {
    let power = |x: f32| pow_by(model.llvmpipe_arithmetic, x, shininess);
    if model.shininess_zero_is_one {
        if shininess == 0.0 {
            1.0
        } else {
            power(cos.max(0.0))
        }
    } else if cos > 0.0 {
        power(cos)
    } else {
        0.0
    }
}

/// One light added to the colour `acc` at `p`: the new colour and the
/// light's terms.
///
/// Evaluated exactly as OpenGL (GL 2.1 section 2.14.1, Mesa's order of
/// operations) when `model` is [`LightModel::OPENGL`]:
///
/// ```text
/// (l, att) = direction_and_attenuation(p);  att *= spot(l)
/// nl = n . l;  m = max(nl, 0)
/// h = normalize(l + v);  s = (nl > 0) ? (shininess == 0 ? 1 : max(n . h, 0)^shininess) : 0
/// acc + att (a_cl a_cm + d_cl d_cm m + s_cl s_cm s)          (glref's per-pixel GLSL)
/// ((acc + att a) + (att m) d) + (att s) sp                   (the vertex program)
/// ```
///
/// (the second when [`PreparedLight::vertex_program`] is set).
#[inline(always)]
pub(crate) fn light_accumulate(
    model: &LightModel,
    pl: &PreparedLight,
    shininess: f32,
    p: Vec3,
    n: Vec3,
    v: Vec3,
    acc: Color,
) -> (Color, LightTerms) {
    let (l, attenuation) = pl.direction_and_attenuation(p);
    let spot = pl.spot.factor(l);
    let att = attenuation * spot;
    let nl = dp3(n, l);
    let m = nl.max(0.0);
    let ambient = pl.ambient;
    let diffuse = pl.diffuse * m;
    let lit_specular = pl.has_specular && (nl > 0.0 || !model.specular_needs_lit);
    let sf = if lit_specular {
        if pl.specular_nl_power && shininess == 0.0 {
            // Mesa's `LIT` with `n . l` in every lane (see
            // `PreparedLights::with_vertex_program_shininess_zero`).
            if nl > 0.0 {
                pow_by(model.llvmpipe_arithmetic, nl, nl)
            } else {
                0.0
            }
        } else {
            let cos = match model.specular {
                // The vertex program normalises `l + v` with `DP3`s, but
                // takes the halfway vector of a distant light and an
                // infinite viewer from the CPU (`STATE_LIGHT_HALF_VECTOR`,
                // summed left to right as `halfway`).
                // glref's GLSL normalises `l + v` on every fragment, with
                // GLSL's `normalize` (the same `DP3`s).
                SpecularModel::BlinnPhong
                    if model.llvmpipe_arithmetic
                        && (!pl.vertex_program || !pl.directional || model.local_viewer) =>
                {
                    dp3(n, normalize_dp3(l + v))
                }
                SpecularModel::BlinnPhong => dp3(n, halfway(l, v)),
                SpecularModel::Phong => reflect(l, n).dot(v),
            };
            if pl.specular_lit_pow && shininess == 0.0 {
                // Mesa's `LIT` power `max(c, 0)^0`, with llvmpipe's
                // `pow(0, y) = 0` (see
                // `PreparedLights::with_vertex_program_lit`).
                if cos > 0.0 { 1.0 } else { 0.0 }
            } else {
                specular_factor(model, cos, shininess)
            }
        }
    } else {
        0.0
    };
    let specular = if lit_specular {
        pl.specular * sf
    } else {
        Color::BLACK
    };
    let (sum, ambient_term) = if pl.vertex_program {
        let a = if model.ambient_attenuated {
            ambient * att
        } else {
            ambient
        };
        let mut c = acc + a;
        c += pl.diffuse * (att * m);
        if pl.has_specular {
            c += pl.specular * (att * sf);
        }
        (c, a)
    } else if model.ambient_attenuated {
        (acc + att * (ambient + diffuse + specular), att * ambient)
    } else {
        (acc + (ambient + att * (diffuse + specular)), ambient)
    };
    let terms = LightTerms {
        ambient: ambient_term,
        diffuse: att * diffuse,
        specular: att * specular,
        attenuation,
        spot,
        n_dot_l: nl,
    };
    (sum, terms)
}

/// The view vector at `p` under `model` ([`PreparedLights::view_vector`]).
#[inline(always)]
fn view_vector_for(model: &LightModel, viewer: &Viewer, p: Vec3) -> Vec3 {
    if model.llvmpipe_arithmetic && model.local_viewer {
        normalize_dp3(viewer.position - p)
    } else {
        viewer.view_vector(model.local_viewer, p)
    }
}

/// The scene colour `e_cm + a_cm a_cs`: emission plus the global ambient
/// term `k_a I_a`.
#[must_use]
#[inline]
pub fn scene_color(model: &LightModel, material: &Material) -> Color {
    material.emission + material.ambient * model.ambient
}

#[inline(always)]
pub(crate) fn finish(model: &LightModel, c: Color) -> Color {
    if model.clamp { c.clamp01() } else { c }
}

/// The colour of the surface point `p` with unit normal `n`, lit by
/// `lights` and seen by `viewer` (all in one common space, e.g. eye space
/// with [`Viewer::EYE`]).
///
/// The illumination model, with the lecture's names:
///
/// ```text
/// I = e + k_a I_a + sum_lights [ att spot k_a L_a
///       + att spot ( k_d L_d max(n . l, 0) + k_s L_s f s ) ]
/// ```
///
/// where `I_a` is the global ambient [`LightModel::ambient`], `att` the
/// distance attenuation `1 / (a + b d + c d^2)` (1 for distant lights),
/// `spot` the spot factor `cos^e phi` (1 for no spot), `f = 1` if `n . l > 0`
/// else 0 (OpenGL; 1 without [`LightModel::specular_needs_lit`]), and `s` the
/// specular factor: Blinn-Phong `max(n . h, 0)^beta` with the halfway vector
/// `h = (l + v) / |l + v|`, or Phong `max(r . v, 0)^alpha` with
/// `r = 2 (n . l) n - l`. The view vector `v` is
/// `normalize(viewer.position - p)` for a local viewer, else
/// `viewer.direction`. With [`LightModel::ambient_attenuated`] off, the
/// per-light ambient is added without `att spot`. The result is clamped to
/// `[0, 1]` if [`LightModel::clamp`].
///
/// With [`LightModel::OPENGL`] this is the OpenGL 2.1 fixed-function
/// equation, evaluated in `f32` in Mesa's order of operations (see
/// `shared/glref/README.md`). The material and normal of two-sided lighting
/// are chosen by the caller ([`Materials::for_facing`](crate::Materials::for_facing)).
///
/// Degenerate input: a zero `l` (light at `p`) or `h` (`l = -v`) gives zero
/// cosines; a zero attenuation denominator switches the light off (see
/// [`Attenuation::factor`](crate::Attenuation::factor)); NaN propagates to the unclamped colour and
/// clamping turns it into 0. Never panics.
///
/// ```
/// use lumen_light::{Light, LightModel, Material, Viewer, shade};
/// use lumen_math::{Color, Vec3};
///
/// let light = Light::directional(Vec3::Z, Color::WHITE);
/// let c = shade(&LightModel::OPENGL, &[light], &Material::default(), Vec3::ZERO, Vec3::Z, &Viewer::EYE);
/// // 0.2 * 0.2 global ambient + 0.8 diffuse
/// assert!((c.r - 0.84).abs() < 1e-6);
/// ```
#[must_use]
pub fn shade(
    model: &LightModel,
    lights: &[Light],
    material: &Material,
    p: Vec3,
    n: Vec3,
    viewer: &Viewer,
) -> Color {
    let v = view_vector_for(model, viewer, p);
    let shininess = material.shininess.max(0.0);
    let mut c = scene_color(model, material);
    for light in lights {
        let pl = PreparedLight::for_model(light, material, model);
        c = light_accumulate(model, &pl, shininess, p, n, v, c).0;
    }
    finish(model, c)
}

/// Like [`shade`], and returns every term: emission, global ambient, and per
/// light the ambient, diffuse and specular parts with the attenuation and
/// spot factors. `total` is bit-identical to [`shade`]'s result. Does not
/// allocate (see [`ShadeTerms`] for more than [`MAX_LIGHTS`] lights).
#[must_use]
pub fn shade_terms(
    model: &LightModel,
    lights: &[Light],
    material: &Material,
    p: Vec3,
    n: Vec3,
    viewer: &Viewer,
) -> ShadeTerms {
    let v = view_vector_for(model, viewer, p);
    let shininess = material.shininess.max(0.0);
    terms_of(
        model,
        material,
        lights
            .iter()
            .map(|l| PreparedLight::for_model(l, material, model)),
        shininess,
        p,
        n,
        v,
    )
}

fn terms_of(
    model: &LightModel,
    material: &Material,
    lights: impl Iterator<Item = PreparedLight>,
    shininess: f32,
    p: Vec3,
    n: Vec3,
    v: Vec3,
) -> ShadeTerms {
    let mut t = ShadeTerms {
        emission: material.emission,
        global_ambient: material.ambient * model.ambient,
        lights: [LightTerms::ZERO; MAX_LIGHTS],
        light_count: 0,
        unlisted_lights: 0,
        unclamped: Color::BLACK,
        total: Color::BLACK,
    };
    let mut c = scene_color(model, material);
    for pl in lights {
        let (sum, terms) = light_accumulate(model, &pl, shininess, p, n, v, c);
        c = sum;
        if t.light_count < MAX_LIGHTS {
            t.lights[t.light_count] = terms;
            t.light_count += 1;
        } else {
            t.unlisted_lights += 1;
        }
    }
    t.unclamped = c;
    t.total = finish(model, c);
    t
}

/// Lights, material and light model prepared for shading many points: the
/// per-light products and the scene colour are computed once.
///
/// [`PreparedLights::shade`] returns results bit-identical to [`shade`] with
/// the same arguments (both run the same per-light code on the same
/// precomputed products; this is tested).
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedLights {
    pub(crate) model: LightModel,
    material: Material,
    pub(crate) lights: Vec<PreparedLight>,
    pub(crate) scene: Color,
    pub(crate) shininess: f32,
    /// Every light in the vertex program's order
    /// ([`PreparedLight::vertex_program`]); the local viewer's `v` is then
    /// normalised as the program does ([`PreparedLights::view_vector`]).
    pub(crate) vertex_program: bool,
}

impl PreparedLights {
    /// Prepares `lights` for surfaces of `material` under `model`.
    #[must_use]
    pub fn new(model: &LightModel, lights: &[Light], material: &Material) -> Self {
        Self {
            model: *model,
            material: *material,
            lights: lights
                .iter()
                .map(|l| PreparedLight::for_model(l, material, model))
                .collect(),
            scene: scene_color(model, material),
            shininess: material.shininess.max(0.0),
            vertex_program: false,
        }
    }

    /// The view vector at `p`: [`Viewer::view_vector`], or under
    /// [`LightModel::llvmpipe_arithmetic`] a local viewer's
    /// `normalize(position - p)` with `DP3`s, as the vertex program
    /// (`get_eye_position_normalized`; `-p` normalised is its `-eye_hat`)
    /// and glref's GLSL (`-normalize(v_pos)`) compute it.
    #[inline(always)]
    pub(crate) fn view_vector(&self, viewer: &Viewer, p: Vec3) -> Vec3 {
        view_vector_for(&self.model, viewer, p)
    }

    /// These lights as Mesa's fixed-function vertex program lights a vertex
    /// at shininess 0 (flat and Gouraud shading of the OpenGL preset; the
    /// caller decides that the vertex program is what it reproduces).
    ///
    /// When the material's shininess is 0 (on both sides, under two-sided
    /// lighting: the caller checks the back) and the model takes shininess 0
    /// as OpenGL does ([`LightModel::shininess_zero_is_one`]), Mesa
    /// (`ffvertex_prog.c`, `build_lighting`) writes `n . l` into every
    /// component of the `dots` register. For a light whose attenuation it
    /// computes ([`PreparedLight::vertex_program_attenuates`]: a spot cone,
    /// or a positional light with attenuation other than `(1, 0, 0)`) it
    /// then evaluates the specular factor with `LIT`, whose exponent is
    /// `dots.w = n . l`:
    ///
    /// ```text
    /// s = (n . l > 0) ? (n . l)^(n . l) : 0      instead of   s = (n . l > 0) ? 1 : 0
    /// ```
    ///
    /// Other lights keep `f` (1 where `n . l > 0`). GLSL (glref's per-pixel
    /// phong) evaluates 1, so per-pixel shading does not use this.
    ///
    /// ```
    /// use lumen_light::{Light, LightModel, Material, PreparedLights, Viewer};
    /// use lumen_math::{Color, Vec3};
    ///
    /// let spot = Light::spot(Vec3::new(0.0, 0.0, 2.0), Vec3::NEG_Z, 60.0, 0.0, Color::WHITE);
    /// let m = Material::shiny(Color::BLACK, Color::WHITE, 0.0);
    /// let model = LightModel::OPENGL.with_ambient(Color::BLACK);
    /// let n = Vec3::new(0.6, 0.0, 0.8);
    /// let gl = PreparedLights::new(&model, &[spot], &m);
    /// let vp = gl.clone().with_vertex_program_shininess_zero();
    /// let white = Viewer::EYE;
    /// assert_eq!(gl.shade(Vec3::ZERO, n, &white).r, 1.0);
    /// let c = vp.shade(Vec3::ZERO, n, &white).r;
    /// assert!((c - 0.8f32.powf(0.8)).abs() < 1e-5);
    /// ```
    #[must_use]
    pub fn with_vertex_program_shininess_zero(mut self) -> Self {
        let on = self.model.shininess_zero_is_one && self.shininess == 0.0;
        let order = self.model.llvmpipe_arithmetic;
        self.vertex_program = order;
        for pl in &mut self.lights {
            pl.specular_nl_power = on && pl.vertex_program_attenuates();
            if order {
                pl.use_vertex_program();
            }
        }
        self
    }

    /// These lights as Mesa's fixed-function vertex program lights a vertex
    /// with `LIT` (flat and Gouraud shading of the OpenGL preset) when the
    /// material of this side has shininess 0 but the program does not take
    /// the shininess-0 shortcut (under two-sided lighting, the other side's
    /// shininess is not 0).
    ///
    /// Mesa (`ffvertex_prog.c`, `build_lighting`) then evaluates the
    /// specular factor as `LIT` does, `pow(max(n . h, 0), 0)`, and
    /// llvmpipe's `pow` (`lp_build_pow`) returns 0 for a base of 0:
    ///
    /// ```text
    /// s = (n . l > 0) ? ((n . h > 0) ? 1 : 0) : 0      instead of   s = (n . l > 0) ? 1 : 0
    /// ```
    ///
    /// A material with shininess above 0 keeps its specular factor. Under
    /// [`LightModel::llvmpipe_arithmetic`] both this and
    /// [`PreparedLights::with_vertex_program_shininess_zero`] also switch
    /// every light to the vertex program's order of operations
    /// ([`PreparedLight::vertex_program`]) and spot axis
    /// ([`PreparedSpot::for_vertex_program`](crate::PreparedSpot::for_vertex_program)).
    ///
    /// ```
    /// use lumen_light::{Light, LightModel, Material, PreparedLights, Viewer};
    /// use lumen_math::{Color, Vec3};
    ///
    /// // A light behind the surface's back, the viewer in front: n . l > 0
    /// // but n . h < 0.
    /// let light = Light::directional(Vec3::new(0.2, 0.0, -1.0), Color::WHITE);
    /// let m = Material::shiny(Color::BLACK, Color::WHITE, 0.0);
    /// let model = LightModel::OPENGL.with_ambient(Color::BLACK);
    /// let gl = PreparedLights::new(&model, &[light], &m);
    /// let vp = gl.clone().with_vertex_program_lit();
    /// let n = Vec3::new(-0.6, 0.0, -0.8);
    /// assert_eq!(gl.shade(Vec3::ZERO, n, &Viewer::EYE).r, 1.0);
    /// assert_eq!(vp.shade(Vec3::ZERO, n, &Viewer::EYE).r, 0.0);
    /// ```
    #[must_use]
    pub fn with_vertex_program_lit(mut self) -> Self {
        let on = self.model.shininess_zero_is_one && self.shininess == 0.0;
        let order = self.model.llvmpipe_arithmetic;
        self.vertex_program = order;
        for pl in &mut self.lights {
            pl.specular_lit_pow = on;
            if order {
                pl.use_vertex_program();
            }
        }
        self
    }

    /// Whether some light's specular factor at shininess 0 is not the
    /// constant 1 of the SIMD kernels: `(n . l)^(n . l)` (see
    /// [`PreparedLights::with_vertex_program_shininess_zero`]) or `LIT`'s
    /// power (see [`PreparedLights::with_vertex_program_lit`]).
    #[must_use]
    pub(crate) fn has_specular_nl_power(&self) -> bool {
        self.shininess == 0.0
            && self
                .lights
                .iter()
                .any(|pl| pl.specular_nl_power || pl.specular_lit_pow)
    }

    /// The light model.
    #[must_use]
    pub fn model(&self) -> &LightModel {
        &self.model
    }

    /// The material.
    #[must_use]
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// The prepared lights, in order.
    #[must_use]
    pub fn lights(&self) -> &[PreparedLight] {
        &self.lights
    }

    /// The scene colour `e_cm + a_cm a_cs` (see [`scene_color`]).
    #[must_use]
    pub fn scene_color(&self) -> Color {
        self.scene
    }

    /// The colour at `p` with unit normal `n`: the same as [`shade`], bit
    /// for bit.
    #[must_use]
    #[inline]
    pub fn shade(&self, p: Vec3, n: Vec3, viewer: &Viewer) -> Color {
        let v = self.view_vector(viewer, p);
        let mut c = self.scene;
        for pl in &self.lights {
            c = light_accumulate(&self.model, pl, self.shininess, p, n, v, c).0;
        }
        finish(&self.model, c)
    }

    /// The colour at `p` with light visibility: like [`PreparedLights::shade`],
    /// but a light for which `visible(index, light)` returns false (a shadow
    /// ray found an occluder) adds only its ambient term (ambient light is
    /// not directional and casts no shadow), never its diffuse and specular
    /// terms. `visible` is asked only about lights whose diffuse or specular
    /// term is not zero at `p`. When every light is visible the result is
    /// bit-identical to [`PreparedLights::shade`].
    #[must_use]
    pub fn shade_with_visibility(
        &self,
        p: Vec3,
        n: Vec3,
        viewer: &Viewer,
        mut visible: impl FnMut(usize, &PreparedLight) -> bool,
    ) -> Color {
        let v = self.view_vector(viewer, p);
        let mut c = self.scene;
        for (i, pl) in self.lights.iter().enumerate() {
            let (sum, terms) = light_accumulate(&self.model, pl, self.shininess, p, n, v, c);
            let directional = terms.diffuse != Color::BLACK || terms.specular != Color::BLACK;
            if !directional || visible(i, pl) {
                c = sum;
            } else {
                c += terms.ambient;
            }
        }
        finish(&self.model, c)
    }

    /// The colour at `p` and its terms: the same as [`shade_terms`].
    #[must_use]
    pub fn shade_terms(&self, p: Vec3, n: Vec3, viewer: &Viewer) -> ShadeTerms {
        let v = self.view_vector(viewer, p);
        terms_of(
            &self.model,
            &self.material,
            self.lights.iter().copied(),
            self.shininess,
            p,
            n,
            v,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vertex 618 of glref's `uvsphere 32 24` lies on the terminator of the
    /// light `(-1, 1, 1, 0)`: its `y` and `z` products cancel exactly and
    /// only the tiny `x` term is left, so `n . l > 0` and, at shininess 0,
    /// Mesa adds the whole specular term. Summed left to right the tiny
    /// term is lost and `f` would be 0.
    #[test]
    fn n_dot_l_is_summed_as_mesa_sums_it() {
        let n = Vec3::new(-1.298_934e-16, -0.707_106_77, 0.707_106_77);
        let l = Vec3::new(-1.0, 1.0, 1.0).normalize();
        assert_eq!(n.dot(l), 0.0);
        assert!(dp3(n, l) > 0.0);
        let light = Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE);
        let m = Material {
            ambient: Color::BLACK,
            diffuse: Color::BLACK,
            specular: Color::splat(0.25),
            ..Material::GL_DEFAULT
        };
        let c = shade(
            &LightModel::OPENGL,
            &[light],
            &m,
            Vec3::ZERO,
            n,
            &Viewer::EYE,
        );
        assert_eq!(c, Color::splat(0.25));
    }
}
