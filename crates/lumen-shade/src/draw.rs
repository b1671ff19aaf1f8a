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

/// The lit colour of one side of a vertex or triangle, as the colour
/// strategies interpolate it. Untextured: `lit` is the clamped colour and
/// `add` is zero. Textured: `lit` is the part the texture multiplies
/// (global ambient, ambient and diffuse terms) and `add` the part it does not
/// (emission and specular), both unclamped; alpha rides in `lit.w`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct SideColor {
    lit: Vec4,
    add: Vec3,
}

/// Lights one point for one side.
fn light_point(
    ctx: &Context<'_>,
    prepared: Option<&PreparedLights>,
    material: &Material,
    tint: Option<Color>,
    p: Vec3,
    n: Vec3,
) -> SideColor {
    let model = ctx.call.light_model;
    let mut m = *material;
    if let Some(c) = tint {
        m.diffuse *= c;
    }
    if ctx.uvs.is_some() {
        let t = lumen_light::shade_terms(model, ctx.lights, &m, p, n, &ctx.viewer);
        let mut modulated = t.global_ambient;
        let mut add = t.emission;
        for l in t.lights() {
            modulated += l.ambient + l.diffuse;
            add += l.specular;
        }
        SideColor {
            lit: Vec3::from(modulated).extend(m.alpha),
            add: add.into(),
        }
    } else {
        let c = match (prepared, tint) {
            (Some(pl), None) => pl.shade(p, n, &ctx.viewer),
            _ => shade(model, ctx.lights, &m, p, n, &ctx.viewer),
        };
        SideColor {
            lit: Vec3::from(c).extend(m.alpha),
            add: Vec3::ZERO,
        }
    }
}

enum ColorSource {
    /// Light every vertex; interpolate (Gouraud), or take the provoking
    /// vertex's colour (OpenGL flat shading).
    Vertex(Option<ProvokingVertex>),
    /// Light each triangle once at its centroid with its face normal.
    Centroid,
}

/// Lanes: per side `r g b a` (and `ar ag ab` when textured), then `u v`.
#[derive(Clone, Copy, Debug)]
struct ColorLayout {
    side_stride: usize,
    sides: usize,
    textured: bool,
    uv: usize,
}

impl ColorLayout {
    fn new(sides: usize, textured: bool) -> Self {
        let side_stride = if textured { 7 } else { 4 };
        Self {
            side_stride,
            sides,
            textured,
            uv: side_stride * sides,
        }
    }

    fn lanes(&self, with_colors: bool) -> usize {
        let colors = if with_colors {
            self.side_stride * self.sides
        } else {
            0
        };
        colors + if self.textured { 2 } else { 0 }
    }

    fn write_side(&self, out: &mut [f32], side: usize, c: &SideColor) {
        let o = side * self.side_stride;
        out[o..o + 4].copy_from_slice(&c.lit.to_array());
        if self.textured {
            out[o + 4..o + 7].copy_from_slice(&c.add.to_array());
        }
    }

    fn read_side(&self, lanes: &[f32], side: usize) -> SideColor {
        let o = side * self.side_stride;
        SideColor {
            lit: Vec4::from_slice(&lanes[o..o + 4]),
            add: if self.textured {
                Vec3::from_slice(&lanes[o + 4..o + 7])
            } else {
                Vec3::ZERO
            },
        }
    }
}

fn draw_colors(target: &mut Output<'_>, ctx: &Context<'_>, source: ColorSource) -> DrawStats {
    let call = ctx.call;
    let model = call.light_model;
    let sides = if ctx.two_sided() { 2 } else { 1 };
    let layout = ColorLayout::new(sides, ctx.uvs.is_some());
    // Per-vertex and per-face lighting reproduces Mesa's fixed-function
    // vertex program, whose shininess-0 evaluation differs from GLSL's when
    // every lit side has shininess 0 (`with_vertex_program_shininess_zero`).
    let shininess_zero = call.materials.front.shininess == 0.0
        && (sides == 1 || call.materials.back.shininess == 0.0);
    // Otherwise it evaluates `LIT`, whose power gives a side of shininess
    // 0 a specular factor of 0 where `n . h <= 0`
    // (`with_vertex_program_lit`).
    let vertex_program = |p: PreparedLights| {
        if shininess_zero {
            p.with_vertex_program_shininess_zero()
        } else {
            p.with_vertex_program_lit()
        }
    };
    let prepared = [
        vertex_program(PreparedLights::new(
            model,
            ctx.lights,
            &call.materials.front,
        )),
        vertex_program(PreparedLights::new(model, ctx.lights, &call.materials.back)),
    ];
    let mut state = call.raster;
    let mut tri_colors = None;
    let with_vertex_colors = match source {
        ColorSource::Vertex(provoking) => {
            if let Some(pv) = provoking {
                let colour_lanes = layout.side_stride * sides;
                state.flat_mask = (1u64 << colour_lanes) - 1;
                state.provoking_vertex = pv;
            }
            true
        }
        ColorSource::Centroid => {
            tri_colors = Some(centroid_colors(ctx, &prepared, sides));
            false
        }
    };
    let lanes = layout.lanes(with_vertex_colors);
    let shader = ColorShader {
        layout,
        with_vertex_colors,
        tri_colors: tri_colors.as_deref(),
        texture: call.texture.filter(|_| layout.textured),
        encoding: call.encoding,
        alpha_mode: call.alpha_mode,
        two_sided: ctx.two_sided(),
    };
    set_blend(&mut state, call.alpha_mode);
    let uvs = ctx.uvs;
    // Untextured and without vertex colours, each batch of vertices is lit
    // eight at a time (`PreparedLights::shade_soa`, bit-identical to the
    // per-vertex `PreparedLights::shade` that `light_point` uses).
    let batch_lit = with_vertex_colors && !layout.textured && call.mesh.colors.is_none();
    let soa = [
        prepared[0].for_viewer(&ctx.viewer),
        prepared[1].for_viewer(&ctx.viewer),
    ];
    let prelight = |b: &mut VertexBatch| {
        if !batch_lit {
            return;
        }
        for (side, pl) in soa.iter().enumerate().take(sides) {
            // Two-sided: the back side is lit with the flipped normal
            // (`Materials::for_facing`).
            let flip = side == 1 && model.two_sided;
            let flipped;
            let n = if flip {
                let mut m = b.n;
                for c in &mut m {
                    for v in c.iter_mut() {
                        *v = -*v;
                    }
                }
                flipped = m;
                &flipped
            } else {
                &b.n
            };
            let [r, g, bl] = &mut b.rgb[side];
            pl.shade(
                b.len,
                [&b.p[0], &b.p[1], &b.p[2]],
                [&n[0], &n[1], &n[2]],
                [r, g, bl],
            );
        }
        b.lit = true;
    };
    // Light each unique vertex once, both sides when two-sided, as its
    // post-transform vertex is written.
    let build = |out: &mut [f32], i: usize, p: Vec3, nn: Vec3, b: &VertexBatch, k: usize| {
        if with_vertex_colors && b.lit {
            for (side, pl) in prepared.iter().enumerate().take(sides) {
                let c = SideColor {
                    lit: Vec4::new(
                        b.rgb[side][0][k],
                        b.rgb[side][1][k],
                        b.rgb[side][2][k],
                        pl.material().alpha,
                    ),
                    add: Vec3::ZERO,
                };
                layout.write_side(out, side, &c);
            }
        } else if with_vertex_colors {
            let tint = ctx.vertex_color(i);
            for (side, pl) in prepared.iter().enumerate().take(sides) {
                let facing = if side == 0 {
                    Facing::Front
                } else {
                    Facing::Back
                };
                let (m, nside) = call.materials.for_facing(model, facing, nn);
                let c = light_point(ctx, Some(pl), m, tint, p, nside);
                layout.write_side(out, side, &c);
            }
        }
        if let Some(uvs) = uvs {
            let uv = uvs.get(i).copied().unwrap_or(Vec2::ZERO);
            let o = if with_vertex_colors { layout.uv } else { 0 };
            out[o] = uv.x;
            out[o + 1] = uv.y;
        }
    };
    // Untextured: 4 (one side) or 8 (two sides), 0 for centroid colours;
    // textured: 2 (UVs), 9 or 16, rounded up to 4 and 16.
    dispatch_lanes!(
        [0, 4, 8, 16],
        target,
        ctx,
        &state,
        lanes,
        prelight,
        build,
        &shader
    )
}

/// Lights each triangle once at its centroid with its face normal.
fn centroid_colors(
    ctx: &Context<'_>,
    prepared: &[PreparedLights; 2],
    sides: usize,
) -> Vec<[SideColor; 2]> {
    let call = ctx.call;
    let model = call.light_model;
    let post = PostTransform::new(call.mesh, ctx.normals, ctx.t);
    let tris = call.mesh.indices.len() / 3;
    let mut colors = vec![[SideColor::default(); 2]; tris];
    let npos = post.position.len();
    colors
        .par_chunks_mut(4096)
        .enumerate()
        .for_each(|(chunk, out)| {
            for (k, o) in out.iter_mut().enumerate() {
                let t = chunk * 4096 + k;
                let idx = &call.mesh.indices[3 * t..3 * t + 3];
                if idx.iter().any(|&i| i as usize >= npos) {
                    continue; // the rasterizer skips this triangle
                }
                let [a, b, c] = [0, 1, 2].map(|j| post.position[idx[j] as usize]);
                let centroid = (a + b + c) / 3.0;
                let mut n = lumen_math::face_normal(a, b, c).unwrap_or(Vec3::Z);
                if ctx.mirrored {
                    n = -n;
                }
                let tint = call.mesh.colors.as_ref().map(|cs| {
                    let s = idx
                        .iter()
                        .map(|&i| cs.get(i as usize).copied().unwrap_or(Color::WHITE))
                        .fold(Color::BLACK, |x, y| x + y);
                    s * (1.0 / 3.0)
                });
                for (side, slot) in o.iter_mut().enumerate().take(sides) {
                    let facing = if side == 0 {
                        Facing::Front
                    } else {
                        Facing::Back
                    };
                    let (m, nside) = call.materials.for_facing(model, facing, n);
                    *slot = light_point(ctx, Some(&prepared[side]), m, tint, centroid, nside);
                }
            }
        });
    colors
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

struct ColorShader<'a> {
    layout: ColorLayout,
    with_vertex_colors: bool,
    tri_colors: Option<&'a [[SideColor; 2]]>,
    texture: Option<&'a Texture>,
    encoding: Encoding,
    alpha_mode: AlphaMode,
    two_sided: bool,
}

impl LaneShader for ColorShader<'_> {
    #[inline]
    fn shade_lanes(&self, lanes: &[f32], frag: FragInfo) -> Option<[f32; 4]> {
        let side = usize::from(self.two_sided && !frag.front_facing);
        let c = match self.tri_colors {
            Some(tc) => tc.get(frag.primitive as usize)?[side],
            None => self.layout.read_side(lanes, side),
        };
        let (rgb, alpha) = match self.texture {
            Some(tex) => {
                let o = if self.with_vertex_colors {
                    self.layout.uv
                } else {
                    0
                };
                let t = tex.sample(Vec2::new(lanes[o], lanes[o + 1]));
                (c.lit.truncate() * t.truncate() + c.add, c.lit.w * t.w)
            }
            None => (c.lit.truncate(), c.lit.w),
        };
        finish(rgb, alpha, self.alpha_mode, self.encoding)
    }

    /// Untextured, opaque and linear: the chosen side's colour lanes
    /// (Gouraud, GL flat) or the triangle's colour (flat from the
    /// centroid), written by the rasterizer itself; exactly
    /// [`ColorShader::shade_block_lanes`]'s clamp-and-copy (quantisation
    /// clamps).
    #[inline]
    fn block_color(&self, front_facing: bool, primitive: u32) -> BlockColor {
        if self.texture.is_some()
            || self.alpha_mode != AlphaMode::Opaque
            || self.encoding != Encoding::Linear
        {
            return BlockColor::Shader;
        }
        let side = usize::from(self.two_sided && !front_facing);
        match self.tri_colors {
            Some(tc) => match tc.get(primitive as usize) {
                Some(c) => {
                    let c = c[side].lit;
                    BlockColor::Constant([clamp01(c.x), clamp01(c.y), clamp01(c.z), 1.0])
                }
                None => BlockColor::Shader,
            },
            None => BlockColor::Varyings(side * self.layout.side_stride),
        }
    }

    /// Untextured: the chosen side's four colour lanes (per-vertex) or the
    /// triangle's colour, through [`finish`]; the opaque linear case is a
    /// plain clamp-and-copy loop.
    #[inline]
    fn shade_block_lanes<const N: usize>(&self, block: &FragmentBlock<N>, out: &mut BlockOutput) {
        let len = block.len.min(BATCH);
        let side = usize::from(self.two_sided && !block.front_facing);
        if self.texture.is_some() {
            let info = FragInfo {
                front_facing: block.front_facing,
                primitive: block.primitive,
            };
            for i in 0..len {
                let lanes: [f32; N] = std::array::from_fn(|k| block.varyings[k][i]);
                store(out, i, self.shade_lanes(&lanes, info));
            }
            return;
        }
        let c = match self.tri_colors {
            Some(tc) => match tc.get(block.primitive as usize) {
                Some(c) => Some(c[side].lit),
                None => {
                    out.keep[..len].fill(false);
                    return;
                }
            },
            None => None,
        };
        let o = side * self.layout.side_stride;
        let lane = |k: usize, i: usize| match c {
            Some(c) => c[k],
            None => block.varyings[o + k][i],
        };
        if c.is_none() && o + 4 > N {
            return; // no colour lanes (cannot happen: the layout has them)
        }
        if self.alpha_mode == AlphaMode::Opaque && self.encoding == Encoding::Linear {
            // Whole groups of 8 up to `len`: a clamp-and-copy per channel.
            let end = (len.div_ceil(8) * 8).min(BATCH);
            for k in 0..3 {
                let dst = &mut out.rgba[k][..end];
                match c {
                    Some(c) => dst.fill(clamp01(c[k])),
                    None => {
                        for (d, v) in dst.iter_mut().zip(&block.varyings[o + k][..end]) {
                            *d = clamp01(*v);
                        }
                    }
                }
            }
            out.rgba[3][..end].fill(1.0);
            out.keep[..end].fill(true);
            return;
        }
        for i in 0..len {
            let rgb = Vec3::new(lane(0, i), lane(1, i), lane(2, i));
            store(
                out,
                i,
                finish(rgb, lane(3, i), self.alpha_mode, self.encoding),
            );
        }
    }
}

/// Per-pixel Phong (and the debug views): its lanes, shader and draw.
mod phong;
use phong::draw_phong;
#[cfg(test)]
use phong::{PhongLayout, PhongShader};

#[cfg(test)]
mod tests;
