//! Per-pixel metallic-roughness shading (glTF 2.0 materials as authored):
//! base colour, metallic-roughness, normal, occlusion and emissive
//! textures on texture coordinate sets 0 and 1 with `KHR_texture_transform`,
//! mipmapped samplers, vertex colours, and the BRDF of
//! [`lumen_light::pbr`], then exposure and tone mapping before the output
//! encoding.
//!
//! Per pixel, with the interpolated (renormalised) normal `n`, tangent `t`
//! (`w` its handedness) and the unit vector `v` towards the viewer:
//!
//! ```text
//! baseColor = baseColorFactor * texture(baseColorTexture) * COLOR_0
//! specularFactor *= texture(specularTexture).a;  specularColor *= texture(specularColorTexture).rgb
//! roughness = roughnessFactor * texture(mr).g;  metallic = metallicFactor * texture(mr).b
//! normal:   tn = normalize((2 texture(normalTexture).rgb - 1) * (scale, scale, 1))
//!           b = (n x t) w;  n' = normalize(tn.x t + tn.y b + tn.z n)
//! occlusion ao = 1 + strength (texture(occlusionTexture).r - 1)
//! colour = sum over lights of pi f(l, v, n') L_d att spot (n'.l)       (lumen_light::PbrLights)
//!        + ambient * ambient_albedo(n'.v) * ao                          (uniform environment)
//!        + emissiveFactor * emissiveStrength * texture(emissiveTexture)
//! output = encode(tonemap(2^EV colour))
//! ```
//!
//! Back faces (of double-sided materials; single-sided ones are culled)
//! are shaded with `n`, `t` and `b` negated, as the glTF specification
//! requires. Without tangents the normal texture is not applied (the
//! loader generates MikkTSpace tangents for every primitive with a normal
//! texture, so this only happens without texture coordinates).
//!
//! Mip level: OpenGL takes `lod = log2(rho)` from the screen-space
//! derivatives of the texture coordinates per pixel; here `rho` is
//! computed once per triangle, `rho^2 = (texel area of the triangle) /
//! (its area in pixels)`, exact for a triangle seen head-on and an
//! average over a triangle seen in perspective (where the per-pixel LOD
//! changes across it).

use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3, Vec4};
use lumen_light::{MetallicRoughness, PbrLights};
use lumen_math::Color;
use lumen_raster::par::prelude::*;
use lumen_raster::{BlockOutput, DrawStats, FragmentBlock, Renderer, Target};

use crate::draw::{Context, FragInfo, LaneShader, Output, VertexBatch, rasterize, set_blend};
use crate::mip::{Decode, MipImage, MipSampler};
use crate::vertex::{ShadeCache, Transforms};
use crate::{AlphaMode, DrawCall, Encoding, Exposure};

/// A texture as a material uses it: an image (shared by every texture that
/// names it), a sampler, the texture coordinate set and the
/// `KHR_texture_transform` matrix (on homogeneous UVs).
#[derive(Clone, Debug)]
pub struct TextureRef {
    /// The image and its mip chain.
    pub image: Arc<MipImage>,
    /// Wrap and filter modes.
    pub sampler: MipSampler,
    /// `texCoord`: 0 or 1 (others are treated as 0 by the loader).
    pub set: u32,
    /// `KHR_texture_transform`, `uv' = T uv`; `None` is the identity.
    pub transform: Option<Mat3>,
}

impl TextureRef {
    /// A texture on set 0 with no transform.
    #[must_use]
    pub fn new(image: Arc<MipImage>, sampler: MipSampler) -> Self {
        Self {
            image,
            sampler,
            set: 0,
            transform: None,
        }
    }

    /// `0.5 log2(width height |det T|)`: what this texture adds to a
    /// triangle's `0.5 log2(uv area / pixel area)` to give its level of
    /// detail.
    fn lod_bias(&self) -> f32 {
        let det = self.transform.map_or(1.0, |t| {
            (t.x_axis.x * t.y_axis.y - t.x_axis.y * t.y_axis.x).abs()
        });
        0.5 * (self.image.width() as f32 * self.image.height() as f32 * det).log2()
    }
}

/// A glTF material as authored, for [`draw_pbr`].
#[derive(Clone, Debug)]
pub struct PbrSurface {
    /// The factors (`baseColorFactor.rgb`, `metallicFactor`,
    /// `roughnessFactor`, `KHR_materials_ior`, `KHR_materials_specular`).
    pub factors: MetallicRoughness,
    /// `baseColorFactor.a`.
    pub alpha: f32,
    /// `emissiveFactor * KHR_materials_emissive_strength`, linear.
    pub emissive: Color,
    /// `baseColorTexture` (sRGB).
    pub base_color_texture: Option<TextureRef>,
    /// `metallicRoughnessTexture` (linear; roughness in G, metallic in B).
    pub metallic_roughness_texture: Option<TextureRef>,
    /// `normalTexture` and its `scale`.
    pub normal_texture: Option<(TextureRef, f32)>,
    /// `occlusionTexture` (R) and its `strength`.
    pub occlusion_texture: Option<(TextureRef, f32)>,
    /// `emissiveTexture` (sRGB).
    pub emissive_texture: Option<TextureRef>,
    /// `KHR_materials_specular.specularTexture` (linear; its alpha
    /// multiplies `specularFactor`).
    pub specular_texture: Option<TextureRef>,
    /// `KHR_materials_specular.specularColorTexture` (sRGB; multiplies
    /// `specularColorFactor`).
    pub specular_color_texture: Option<TextureRef>,
}

impl Default for PbrSurface {
    /// glTF's default material: white, metallic 1, roughness 1.
    fn default() -> Self {
        Self {
            factors: MetallicRoughness::default(),
            alpha: 1.0,
            emissive: Color::BLACK,
            base_color_texture: None,
            metallic_roughness_texture: None,
            normal_texture: None,
            occlusion_texture: None,
            emissive_texture: None,
            specular_texture: None,
            specular_color_texture: None,
        }
    }
}

/// The vertex attributes the metallic-roughness path needs beyond the
/// mesh's positions, normals and colours: both texture coordinate sets
/// (as in the file, before any texture transform) and tangents (`xyz` and
/// the bitangent sign `w`), one per mesh vertex.
#[derive(Clone, Debug, Default)]
pub struct PbrVertices {
    /// `TEXCOORD_0` and `TEXCOORD_1`.
    pub uv: [Option<Vec<Vec2>>; 2],
    /// `TANGENT`, from the file or generated (MikkTSpace).
    pub tangents: Option<Vec<Vec4>>,
}

/// A metallic-roughness draw: the material, its vertices and the camera's
/// exposure.
#[derive(Clone, Copy, Debug)]
pub struct PbrDraw<'a> {
    /// The material.
    pub surface: &'a PbrSurface,
    /// The extra vertex attributes (checked: attributes of the wrong length
    /// are ignored).
    pub vertices: &'a PbrVertices,
    /// Exposure and tone mapping, before `call.encoding`.
    pub exposure: Exposure,
}

/// Lanes: position 0..3, normal 3..6, uv0 6..8, uv1 8..10, tangent
/// 10..14, colour 14..18.
const LANES: usize = 18;

/// Draws `call`'s mesh with the metallic-roughness material of `pbr`
/// (ignoring `call.materials`, `call.texture` and `call.shading`; the
/// light model's global ambient is the uniform environment's radiance;
/// two-sided lighting is glTF's: back faces flip the normal).
pub fn draw_pbr(
    renderer: &mut Renderer,
    target: &mut Target,
    call: &DrawCall<'_>,
    pbr: &PbrDraw<'_>,
    cache: &mut ShadeCache,
) -> DrawStats {
    let t = Transforms::new(call.model, call.view, call.projection, call.space);
    let lights = t.lights(call.lights, call.camera_lights);
    let normals = crate::draw::vertex_normals(call.mesh);
    let n = call.mesh.positions.len();
    let uv: [Option<&[Vec2]>; 2] = [0, 1].map(|s| {
        pbr.vertices.uv[s]
            .as_ref()
            .filter(|v| v.len() == n)
            .map(Vec::as_slice)
    });
    let tangents = pbr
        .vertices
        .tangents
        .as_ref()
        .filter(|v| v.len() == n)
        .map(Vec::as_slice);
    let colors = call.mesh.colors.as_ref().filter(|c| c.len() == n);
    let lods = [0, 1]
        .map(|s| uv[s].map(|uv| triangle_lods(call, &t, uv, target.width(), target.height())));
    let ctx = Context {
        call,
        lights: &lights,
        viewer: t.viewer,
        t: &t,
        normals: &normals,
        mirrored: t.to_lighting.determinant() < 0.0,
        uvs: None,
    };
    let shader = PbrShader {
        surface: pbr.surface,
        lights: PbrLights::new(&lights),
        ambient: call.light_model.ambient,
        viewer_position: t.viewer.position,
        has_tangents: tangents.is_some(),
        has_uv: [uv[0].is_some(), uv[1].is_some()],
        lods: [lods[0].as_deref(), lods[1].as_deref()],
        srgb: Decode::srgb(),
        linear: Decode::linear(),
        exposure: pbr.exposure,
        encoding: call.encoding,
        alpha_mode: call.alpha_mode,
    };
    let mut state = call.raster;
    set_blend(&mut state, call.alpha_mode);
    let to_lighting = t.to_lighting;
    let build = |out: &mut [f32], i: usize, p: Vec3, nn: Vec3, _: &VertexBatch, _: usize| {
        out[0..3].copy_from_slice(&p.to_array());
        out[3..6].copy_from_slice(&nn.to_array());
        for (s, set) in uv.iter().enumerate() {
            let v = set.map_or(Vec2::ZERO, |u| u[i]);
            out[6 + 2 * s] = v.x;
            out[7 + 2 * s] = v.y;
        }
        let tg = tangents.map_or(Vec4::ZERO, |tg| {
            let t3 = to_lighting.transform_vector3(tg[i].truncate());
            t3.extend(if tg[i].w < 0.0 { -1.0 } else { 1.0 })
        });
        out[10..14].copy_from_slice(&tg.to_array());
        let c = colors.map_or([1.0; 4], |c| [c[i].r, c[i].g, c[i].b, 1.0]);
        out[14..18].copy_from_slice(&c);
    };
    let mut output = Output {
        renderer,
        target,
        cache,
    };
    rasterize::<LANES, _>(
        &mut output,
        &ctx,
        &state,
        &|_: &mut VertexBatch| {},
        &build,
        &shader,
    )
}

/// `0.5 log2(uv area / pixel area)` per triangle (see the module docs),
/// `-inf` (magnified) for triangles crossing the eye plane or degenerate.
fn triangle_lods(call: &DrawCall<'_>, t: &Transforms, uv: &[Vec2], w: u32, h: u32) -> Vec<f32> {
    let mesh = call.mesh;
    let half = Vec2::new(w as f32 * 0.5, h as f32 * 0.5);
    mesh.indices
        .par_chunks(3)
        .map(|tri| {
            let Some(ids) = tri
                .iter()
                .map(|&i| {
                    let i = i as usize;
                    (i < mesh.positions.len()).then_some(i)
                })
                .collect::<Option<Vec<_>>>()
            else {
                return f32::NEG_INFINITY;
            };
            let mut s = [Vec2::ZERO; 3];
            for (k, &i) in ids.iter().enumerate() {
                let c = t.mvp * mesh.positions[i].extend(1.0);
                if c.w.is_nan() || c.w <= 1e-6 {
                    return f32::NEG_INFINITY;
                }
                s[k] = Vec2::new(c.x / c.w, c.y / c.w) * half;
            }
            let area_px = (s[1] - s[0]).perp_dot(s[2] - s[0]).abs();
            let (a, b, c) = (uv[ids[0]], uv[ids[1]], uv[ids[2]]);
            let area_uv = (b - a).perp_dot(c - a).abs();
            if area_px > 0.0 && area_uv > 0.0 {
                0.5 * (area_uv / area_px).log2()
            } else {
                f32::NEG_INFINITY
            }
        })
        .collect()
}

struct PbrShader<'a> {
    surface: &'a PbrSurface,
    lights: PbrLights,
    ambient: Color,
    viewer_position: Vec3,
    has_tangents: bool,
    has_uv: [bool; 2],
    lods: [Option<&'a [f32]>; 2],
    srgb: Decode,
    linear: Decode,
    exposure: Exposure,
    encoding: Encoding,
    alpha_mode: AlphaMode,
}

impl PbrShader<'_> {
    /// Samples `tex` for the fragment (its set's UVs from `lanes`, its
    /// transform, the triangle's level of detail).
    fn sample(&self, tex: &TextureRef, lanes: &[f32], primitive: u32, srgb: bool) -> Vec4 {
        let set = usize::from(tex.set == 1 && self.has_uv[1]);
        let o = 6 + 2 * set;
        let uv = Vec2::new(lanes[o], lanes[o + 1]);
        let uv = tex.transform.map_or(uv, |m| m.transform_point2(uv));
        let lod = self.lods[set]
            .and_then(|l| l.get(primitive as usize))
            .map_or(0.0, |l| l + tex.lod_bias());
        let d = if srgb { &self.srgb } else { &self.linear };
        tex.image.sample(uv, lod, &tex.sampler, d)
    }
}

/// One fragment after its textures, ready for the lights: the sanitized
/// material, the shading point, the (normal-mapped) unit normal, the unit
/// view vector, and what [`PbrShader::finish`] adds.
#[derive(Clone, Copy, Debug)]
struct Prepared {
    mr: MetallicRoughness,
    p: Vec3,
    n: Vec3,
    v: Vec3,
    /// The fragment's alpha before the blend mode.
    alpha: f32,
    /// The occlusion factor `ao` (1 without ambient light).
    ao: f32,
    /// The emissive radiance.
    emissive: Color,
}

impl PbrShader<'_> {
    /// Everything before the lights (see the module docs): the material
    /// after textures and vertex colours, the alpha mask (`None`: the
    /// fragment is discarded), the normal map, the view vector, occlusion
    /// and emission.
    #[inline]
    fn prepare(&self, lanes: &[f32], frag: FragInfo) -> Option<Prepared> {
        let s = self.surface;
        let p = Vec3::from_slice(&lanes[0..3]);
        let sign = if frag.front_facing { 1.0 } else { -1.0 };
        let mut n = Vec3::from_slice(&lanes[3..6])
            .try_normalize()
            .unwrap_or(Vec3::Z)
            * sign;
        let textured = self.has_uv[0] || self.has_uv[1];
        let prim = frag.primitive;
        let mut mr = s.factors;
        let vc = Vec4::from_slice(&lanes[14..18]);
        let mut alpha = s.alpha * vc.w;
        mr.base_color *= Color::new(vc.x, vc.y, vc.z);
        if let (Some(t), true) = (&s.base_color_texture, textured) {
            let c = self.sample(t, lanes, prim, true);
            mr.base_color *= Color::new(c.x, c.y, c.z);
            alpha *= c.w;
        }
        if let AlphaMode::Mask(cutoff) = self.alpha_mode
            && alpha.partial_cmp(&cutoff).is_none_or(|o| o.is_lt())
        {
            return None;
        }
        if let (Some(t), true) = (&s.metallic_roughness_texture, textured) {
            let c = self.sample(t, lanes, prim, false);
            mr.roughness *= c.y;
            mr.metallic *= c.z;
        }
        if let (Some(t), true) = (&s.specular_texture, textured) {
            mr.specular_factor *= self.sample(t, lanes, prim, false).w;
        }
        if let (Some(t), true) = (&s.specular_color_texture, textured) {
            let c = self.sample(t, lanes, prim, true);
            mr.specular_color *= Color::new(c.x, c.y, c.z);
        }
        let mr = mr.sanitized();
        if let (Some((t, scale)), true, true) = (&s.normal_texture, textured, self.has_tangents) {
            let tl = Vec4::from_slice(&lanes[10..14]);
            if let Some(tg) = tl.truncate().try_normalize() {
                let tg = (tg - n * n.dot(tg)).try_normalize().unwrap_or(tg) * sign;
                let b = n.cross(tg) * if tl.w < 0.0 { -1.0 } else { 1.0 };
                let c = self.sample(t, lanes, prim, false);
                let tn = (Vec3::new(c.x, c.y, c.z) * 2.0 - 1.0) * Vec3::new(*scale, *scale, 1.0);
                if let Some(tn) = tn.try_normalize() {
                    n = (tg * tn.x + b * tn.y + n * tn.z)
                        .try_normalize()
                        .unwrap_or(n);
                }
            }
        }
        let v = (self.viewer_position - p).normalize_or(n);
        let ao = match (&s.occlusion_texture, textured) {
            (Some((t, strength)), true) if self.ambient != Color::BLACK => {
                1.0 + strength * (self.sample(t, lanes, prim, false).x - 1.0)
            }
            _ => 1.0,
        };
        let mut emissive = s.emissive;
        if let (Some(t), true) = (&s.emissive_texture, textured)
            && emissive != Color::BLACK
        {
            let c = self.sample(t, lanes, prim, true);
            emissive *= Color::new(c.x, c.y, c.z);
        }
        Some(Prepared {
            mr,
            p,
            n,
            v,
            alpha,
            ao,
            emissive,
        })
    }

    /// Everything after the lights, given their `(diffuse, specular)`
    /// radiance: the uniform environment, emission, exposure and tone
    /// mapping, the blend alpha and the output encoding.
    #[inline]
    fn finish(&self, f: &Prepared, diffuse: Color, specular: Color) -> [f32; 4] {
        let mut rgb = diffuse + specular;
        if self.ambient != Color::BLACK {
            rgb += self.ambient * f.mr.ambient_albedo(f.n.dot(f.v)) * f.ao;
        }
        rgb += f.emissive;
        let c = self.exposure.apply(Vec3::new(rgb.r, rgb.g, rgb.b));
        let a = match self.alpha_mode {
            AlphaMode::Blend => lumen_math::clamp01(f.alpha),
            _ => 1.0,
        };
        match self.encoding {
            Encoding::Linear => [c.x, c.y, c.z, a],
            Encoding::Srgb => [
                lumen_math::linear_to_srgb(c.x),
                lumen_math::linear_to_srgb(c.y),
                lumen_math::linear_to_srgb(c.z),
                a,
            ],
        }
    }
}

impl LaneShader for PbrShader<'_> {
    fn shade_lanes(&self, lanes: &[f32], frag: FragInfo) -> Option<[f32; 4]> {
        let f = self.prepare(lanes, frag)?;
        let (d, s) = self.lights.shade(&f.mr, f.p, f.n, f.v);
        Some(self.finish(&f, d, s))
    }

    /// Every fragment is kept unless alpha masking may discard it, and the
    /// triangle's index is read only to choose a texture's mip level: a
    /// material that samples no texture lets the rasterizer gather the
    /// fragments of small triangles into full blocks.
    fn batches_triangles(&self) -> bool {
        let s = self.surface;
        let samples = (self.has_uv[0] || self.has_uv[1])
            && (s.base_color_texture.is_some()
                || s.metallic_roughness_texture.is_some()
                || s.normal_texture.is_some()
                || s.occlusion_texture.is_some()
                || s.emissive_texture.is_some()
                || s.specular_texture.is_some()
                || s.specular_color_texture.is_some());
        !samples && !matches!(self.alpha_mode, AlphaMode::Mask(_))
    }

    /// The lights eight fragments at a time (`pbr_block.rs`), the same
    /// bits as [`LaneShader::shade_lanes`] per fragment.
    fn shade_block_lanes<const N: usize>(&self, block: &FragmentBlock<N>, out: &mut BlockOutput) {
        self.shade_block_groups(block, out);
    }
}

/// The block shader.
#[path = "pbr_block.rs"]
mod block;
