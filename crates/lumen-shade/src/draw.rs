//! One draw call: the vertex stage, the chosen strategy's per-vertex or
//! per-triangle lighting, and the fragment shaders handed to the rasterizer.

use std::borrow::Cow;

use glam::{Vec2, Vec3, Vec4};
use lumen_light::{
    Facing, Light, LightModel, Material, Materials, PreparedLights, SoaLights, Viewer, shade,
};
use lumen_math::{Color, Mesh, NormalWeighting, clamp01, linear_to_srgb};
use lumen_raster::par::prelude::*;
use lumen_raster::{
    BATCH, BlendMode, BlockColor, BlockOutput, DrawStats, Fragment, FragmentBlock, FragmentShader,
    ProvokingVertex, RasterState, Renderer, Target, Vertex,
};

use crate::vertex::{
    BatchScratch, PostTransform, ShadeCache, Transforms, mesa_lights_in_object_space,
    transform_batch, transform_vertex,
};
use crate::{
    AlphaMode, DebugView, DrawCall, Encoding, FlatSource, LightingSpace, MatrixArithmetic, Shading,
    Term, Texture, gl_matmul,
};

/// Picks the smallest lane count of `$sizes` that is `>= lanes`, builds the
/// post-transform vertices and rasterizes.
///
/// Each lane count is a separate copy of the whole rasterizer (setup,
/// traversal, the AVX2 and AVX-512 kernels) for that shader, so each
/// strategy lists only the counts its layouts need, rounded up to few
/// sizes: lanes beyond a layout's are zeros that nothing reads, so the
/// pixels do not depend on the rounding. This is most of lumen-shade's
/// compile time (16 copies before, 6 now).
macro_rules! dispatch_lanes {
    ([$($n:literal),*], $target:expr, $ctx:expr, $state:expr, $lanes:expr,
     $prelight:expr, $build:expr, $shader:expr) => {{
        let lanes: usize = $lanes;
        let (prelight, build) = (&$prelight, &$build);
        'dispatch: {
            $(if lanes <= $n {
                break 'dispatch rasterize::<$n, _>($target, $ctx, $state, prelight, build, $shader);
            })*
            // More lanes than the layouts need cannot happen.
            DrawStats::default()
        }
    }};
}

/// Draws `call` into `target` with `renderer` (which owns the rasterizer's
/// reusable buffers and its threads; the picture does not depend on the
/// thread count) and returns the rasterizer's statistics.
///
/// Each unique vertex is transformed once (and, for Gouraud and OpenGL-style
/// flat shading, lit once) before rasterization; see [`Shading`] for where
/// each strategy evaluates the lighting model.
pub fn draw(renderer: &mut Renderer, target: &mut Target, call: &DrawCall<'_>) -> DrawStats {
    draw_with(renderer, target, call, &mut ShadeCache::new())
}

/// [`draw`] reusing the post-transform vertex buffer kept in `cache`
/// between draws (a frame loop keeps one [`ShadeCache`], so that the vertex
/// stage allocates nothing in the steady state). The picture is the same as
/// [`draw`]'s, bit for bit.
///
/// The vertex stage is one parallel pass over the unique vertices (in fixed
/// chunks, so the split does not change any result): transform to clip and
/// lighting space, the normal matrix and renormalisation, the per-vertex
/// lighting of Gouraud and OpenGL flat shading, and the rasterizer's vertex
/// written in place.
pub fn draw_with(
    renderer: &mut Renderer,
    target: &mut Target,
    call: &DrawCall<'_>,
    cache: &mut ShadeCache,
) -> DrawStats {
    let mut t = Transforms::with_arithmetic(
        call.model,
        call.view,
        call.projection,
        call.space,
        call.matrix_arithmetic,
    );
    let per_vertex = matches!(
        call.shading,
        Shading::Gouraud | Shading::Flat(FlatSource::LastVertex | FlatSource::FirstVertex)
    );
    // Mesa lights flat and Gouraud shading in its fixed-function vertex
    // program, which transforms and renormalises normals with `DP3`s.
    t.vertex_program_normals = call.matrix_arithmetic == MatrixArithmetic::OpenGl && per_vertex;
    // Per-pixel lighting reproduces glref's Phong vertex shader:
    // `normalize(gl_NormalMatrix * gl_Normal)` (or, `GL_NORMALIZE` off, the
    // normal at its length), interpolated, normalised again per pixel.
    t.glsl_normals = call.matrix_arithmetic == MatrixArithmetic::OpenGl && !per_vertex;
    t.renormalize = call.normalize;
    if t.vertex_program_normals && call.space == LightingSpace::Eye {
        let mv = gl_matmul(&call.view, &call.model);
        let lights = call.lights.iter().chain(call.camera_lights);
        if mesa_lights_in_object_space(lights, call.light_model.local_viewer, &mv) {
            t.light_in_object_space(&mv);
        }
    }
    let lights = t.lights(call.lights, call.camera_lights);
    let normals = vertex_normals(call.mesh);
    let ctx = Context {
        call,
        lights: &lights,
        viewer: t.viewer,
        t: &t,
        normals: &normals,
        mirrored: t.to_lighting.determinant() < 0.0,
        uvs: call.texture.and(call.mesh.uvs.as_deref()),
    };
    let mut out = Output {
        renderer,
        target,
        cache,
    };
    let (target, ctx) = (&mut out, &ctx);
    match call.shading {
        Shading::Gouraud => draw_colors(target, ctx, ColorSource::Vertex(None)),
        Shading::Flat(FlatSource::LastVertex) => draw_colors(
            target,
            ctx,
            ColorSource::Vertex(Some(ProvokingVertex::Last)),
        ),
        Shading::Flat(FlatSource::FirstVertex) => draw_colors(
            target,
            ctx,
            ColorSource::Vertex(Some(ProvokingVertex::First)),
        ),
        Shading::Flat(FlatSource::Centroid) => draw_colors(target, ctx, ColorSource::Centroid),
        Shading::Phong => draw_phong(target, ctx, None),
        Shading::Debug(view) => draw_phong(target, ctx, Some(view)),
    }
}

/// The mesh's normals, or area-weighted vertex normals when it has none.
pub(crate) fn vertex_normals(mesh: &Mesh) -> Cow<'_, [Vec3]> {
    match &mesh.normals {
        Some(n) if n.len() == mesh.positions.len() => Cow::Borrowed(n),
        _ => {
            let mut m = Mesh::new(mesh.positions.clone(), mesh.indices.clone());
            m.compute_vertex_normals(NormalWeighting::Area);
            Cow::Owned(m.normals.unwrap_or_default())
        }
    }
}

/// Where a draw goes: the rasterizer, the target and the reusable buffers.
pub(crate) struct Output<'a> {
    pub(crate) renderer: &'a mut Renderer,
    pub(crate) target: &'a mut Target,
    pub(crate) cache: &'a mut ShadeCache,
}

/// The immutable state of one draw, shared by the vertex stage's threads.
pub(crate) struct Context<'a> {
    pub(crate) call: &'a DrawCall<'a>,
    pub(crate) lights: &'a [Light],
    pub(crate) viewer: Viewer,
    pub(crate) t: &'a Transforms,
    /// The mesh's normals (or computed ones), per vertex.
    pub(crate) normals: &'a [Vec3],
    /// The model matrix flips orientation: face normals by cross product
    /// point inwards and are negated.
    pub(crate) mirrored: bool,
    pub(crate) uvs: Option<&'a [Vec2]>,
}

impl Context<'_> {
    fn two_sided(&self) -> bool {
        self.call.light_model.two_sided
    }

    fn vertex_color(&self, i: usize) -> Option<Color> {
        self.call
            .mesh
            .colors
            .as_ref()
            .and_then(|c| c.get(i).copied())
    }
}

pub(crate) fn set_blend(state: &mut RasterState, alpha: AlphaMode) {
    state.blend = match alpha {
        AlphaMode::Blend => BlendMode::SrcAlphaOver,
        _ => BlendMode::Replace,
    };
}

/// Vertices per parallel work item of the vertex stage. Each vertex is
/// independent, so the split does not change any result.
const VERTEX_CHUNK: usize = 8192;

/// Vertices of one batch of the vertex stage.
const VERTEX_BATCH: usize = 64;

/// One batch of transformed vertices in structure-of-arrays layout, and
/// what `prelight` computed for it.
pub(crate) struct VertexBatch {
    /// Valid entries (the rest are zeros or earlier vertices).
    len: usize,
    /// Lighting-space positions, `p[k][i]`.
    p: [[f32; VERTEX_BATCH]; 3],
    /// Unit lighting-space normals.
    n: [[f32; VERTEX_BATCH]; 3],
    /// Lit colours per side, `rgb[side][channel][i]`, when `lit`.
    rgb: [[[f32; VERTEX_BATCH]; 3]; 2],
    lit: bool,
}

/// The vertex stage and the rasterizer: one parallel pass transforms each
/// unique vertex (clip position, lighting-space position and unit normal,
/// see [`transform_vertex`]), in batches of [`VERTEX_BATCH`]: `prelight`
/// may light a whole batch at once, then `build` writes each vertex's
/// varyings in place, into the cache's reused buffer.
pub(crate) fn rasterize<const N: usize, S: LaneShader>(
    target: &mut Output<'_>,
    ctx: &Context<'_>,
    state: &RasterState,
    prelight: &(impl Fn(&mut VertexBatch) + Sync),
    build: &(impl Fn(&mut [f32], usize, Vec3, Vec3, &VertexBatch, usize) + Sync),
    shader: &S,
) -> DrawStats {
    let mesh = ctx.call.mesh;
    let mut verts = target.cache.take_vertices::<N>();
    verts.resize(mesh.positions.len(), Vertex::new(Vec4::ZERO, [0.0; N]));
    let (t, normals) = (ctx.t, ctx.normals);
    verts
        .par_chunks_mut(VERTEX_CHUNK)
        .enumerate()
        .for_each(|(chunk, out)| {
            let mut b = VertexBatch {
                len: 0,
                p: [[0.0; VERTEX_BATCH]; 3],
                n: [[0.0; VERTEX_BATCH]; 3],
                rgb: [[[0.0; VERTEX_BATCH]; 3]; 2],
                lit: false,
            };
            let mut scratch = BatchScratch::<VERTEX_BATCH>::new();
            for (sub, vs) in out.chunks_mut(VERTEX_BATCH).enumerate() {
                let start = chunk * VERTEX_CHUNK + sub * VERTEX_BATCH;
                b.len = vs.len();
                b.lit = false;
                let end = start + vs.len();
                match normals.get(start..end) {
                    Some(nn) => {
                        transform_batch(
                            t,
                            &mesh.positions[start..end],
                            nn,
                            &mut scratch,
                            &mut b.p,
                            &mut b.n,
                        );
                        let clip = &scratch.clip;
                        for (k, v) in vs.iter_mut().enumerate() {
                            v.clip = Vec4::new(clip[0][k], clip[1][k], clip[2][k], clip[3][k]);
                        }
                    }
                    None => {
                        for (k, v) in vs.iter_mut().enumerate() {
                            let (clip, p, n) = transform_vertex(t, mesh, normals, start + k);
                            v.clip = clip;
                            (b.p[0][k], b.p[1][k], b.p[2][k]) = (p.x, p.y, p.z);
                            (b.n[0][k], b.n[1][k], b.n[2][k]) = (n.x, n.y, n.z);
                        }
                    }
                }
                prelight(&mut b);
                for (k, v) in vs.iter_mut().enumerate() {
                    let p = Vec3::new(b.p[0][k], b.p[1][k], b.p[2][k]);
                    let n = Vec3::new(b.n[0][k], b.n[1][k], b.n[2][k]);
                    build(&mut v.varyings, start + k, p, n, &b, k);
                }
            }
        });
    let adapter = Adapter::<S, N> { shader };
    let stats = target
        .renderer
        .draw_indexed(target.target, state, &verts, &mesh.indices, &adapter);
    target.cache.keep_vertices(verts);
    stats
}

/// A fragment shader over a runtime lane layout.
pub(crate) trait LaneShader: Sync {
    fn shade_lanes(&self, lanes: &[f32], frag: FragInfo) -> Option<[f32; 4]>;

    /// [`FragmentShader::block_color`]: the default shades every block.
    #[inline]
    fn block_color(&self, _front_facing: bool, _primitive: u32) -> BlockColor {
        BlockColor::Shader
    }

    /// [`FragmentShader::batches_triangles`]: the default does not batch.
    #[inline]
    fn batches_triangles(&self) -> bool {
        false
    }

    /// [`FragmentShader::llvmpipe_varyings`]: the default keeps lumen's
    /// interpolation.
    #[inline]
    fn llvmpipe_varyings(&self) -> bool {
        false
    }

    /// Shades the fragments `0..block.len` of one block; the same results as
    /// [`LaneShader::shade_lanes`] per fragment (the default does exactly
    /// that).
    #[inline]
    fn shade_block_lanes<const N: usize>(&self, block: &FragmentBlock<N>, out: &mut BlockOutput) {
        let info = FragInfo {
            front_facing: block.front_facing,
            primitive: block.primitive,
        };
        for i in 0..block.len.min(BATCH) {
            let lanes: [f32; N] = std::array::from_fn(|k| block.varyings[k][i]);
            store(out, i, self.shade_lanes(&lanes, info));
        }
    }
}

/// Writes one fragment's result into a block's output.
#[inline(always)]
fn store(out: &mut BlockOutput, i: usize, c: Option<[f32; 4]>) {
    match c {
        Some(c) => {
            for (ch, v) in out.rgba.iter_mut().zip(c) {
                ch[i] = v;
            }
            out.keep[i] = true;
        }
        None => out.keep[i] = false,
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct FragInfo {
    pub(crate) front_facing: bool,
    pub(crate) primitive: u32,
}

struct Adapter<'a, S, const N: usize> {
    shader: &'a S,
}

impl<S: LaneShader, const N: usize> FragmentShader<N> for Adapter<'_, S, N> {
    #[inline]
    fn shade(&self, frag: &Fragment<N>) -> Option<[f32; 4]> {
        self.shader.shade_lanes(
            &frag.varyings,
            FragInfo {
                front_facing: frag.front_facing,
                primitive: frag.primitive,
            },
        )
    }

    #[inline]
    fn shade_block(&self, block: &FragmentBlock<N>, out: &mut BlockOutput) {
        self.shader.shade_block_lanes(block, out);
    }

    #[inline]
    fn block_color(&self, front_facing: bool, primitive: u32) -> BlockColor {
        self.shader.block_color(front_facing, primitive)
    }

    #[inline]
    fn batches_triangles(&self) -> bool {
        self.shader.batches_triangles()
    }

    #[inline]
    fn llvmpipe_varyings(&self) -> bool {
        self.shader.llvmpipe_varyings()
    }
}

/// The final colour: alpha test, clamp, encoding.
#[inline]
fn finish(rgb: Vec3, alpha: f32, alpha_mode: AlphaMode, encoding: Encoding) -> Option<[f32; 4]> {
    // A NaN alpha fails the mask test.
    if let AlphaMode::Mask(cutoff) = alpha_mode
        && alpha.partial_cmp(&cutoff).is_none_or(|o| o.is_lt())
    {
        return None;
    }
    let a = match alpha_mode {
        AlphaMode::Opaque | AlphaMode::Mask(_) => 1.0,
        AlphaMode::Blend => clamp01(alpha),
    };
    let c = [clamp01(rgb.x), clamp01(rgb.y), clamp01(rgb.z)];
    Some(match encoding {
        Encoding::Linear => [c[0], c[1], c[2], a],
        Encoding::Srgb => [
            linear_to_srgb(c[0]),
            linear_to_srgb(c[1]),
            linear_to_srgb(c[2]),
            a,
        ],
    })
}

/// The colour strategies (flat and Gouraud): per-vertex or per-triangle
/// lighting, and the shader that writes or interpolates the colours.
mod colors;
#[cfg(test)]
use colors::{ColorLayout, ColorShader, SideColor};
use colors::{ColorSource, draw_colors};

/// Per-pixel Phong (and the debug views): its lanes, shader and draw.
mod phong;
use phong::draw_phong;
#[cfg(test)]
use phong::{PhongLayout, PhongShader};

#[cfg(test)]
mod tests;
