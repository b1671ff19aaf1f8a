//! The colour strategies, flat and Gouraud: lighting per vertex (Mesa's
//! fixed-function vertex program under the OpenGL preset) or per triangle,
//! the lanes the colours travel in, and the shader that writes them (or lets
//! the rasterizer write them). Moved from `draw.rs` (over 800 lines).

use super::*;

/// The lit colour of one side of a vertex or triangle, as the colour
/// strategies interpolate it. Untextured: `lit` is the clamped colour and
/// `add` is zero. Textured: `lit` is the part the texture multiplies
/// (global ambient, ambient and diffuse terms) and `add` the part it does not
/// (emission and specular), both unclamped; alpha rides in `lit.w`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct SideColor {
    pub(super) lit: Vec4,
    pub(super) add: Vec3,
}

/// Lights one point for one side.
pub(super) fn light_point(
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

pub(super) enum ColorSource {
    /// Light every vertex; interpolate (Gouraud), or take the provoking
    /// vertex's colour (OpenGL flat shading).
    Vertex(Option<ProvokingVertex>),
    /// Light each triangle once at its centroid with its face normal.
    Centroid,
}

/// Lanes: per side `r g b a` (and `ar ag ab` when textured), then `u v`.
#[derive(Clone, Copy, Debug)]
pub(super) struct ColorLayout {
    pub(super) side_stride: usize,
    pub(super) sides: usize,
    pub(super) textured: bool,
    pub(super) uv: usize,
}

impl ColorLayout {
    pub(super) fn new(sides: usize, textured: bool) -> Self {
        let side_stride = if textured { 7 } else { 4 };
        Self {
            side_stride,
            sides,
            textured,
            uv: side_stride * sides,
        }
    }

    pub(super) fn lanes(&self, with_colors: bool) -> usize {
        let colors = if with_colors {
            self.side_stride * self.sides
        } else {
            0
        };
        colors + if self.textured { 2 } else { 0 }
    }

    pub(super) fn write_side(&self, out: &mut [f32], side: usize, c: &SideColor) {
        let o = side * self.side_stride;
        out[o..o + 4].copy_from_slice(&c.lit.to_array());
        if self.textured {
            out[o + 4..o + 7].copy_from_slice(&c.add.to_array());
        }
    }

    pub(super) fn read_side(&self, lanes: &[f32], side: usize) -> SideColor {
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

pub(super) fn draw_colors(
    target: &mut Output<'_>,
    ctx: &Context<'_>,
    source: ColorSource,
) -> DrawStats {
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
pub(super) fn centroid_colors(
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

pub(super) struct ColorShader<'a> {
    pub(super) layout: ColorLayout,
    pub(super) with_vertex_colors: bool,
    pub(super) tri_colors: Option<&'a [[SideColor; 2]]>,
    pub(super) texture: Option<&'a Texture>,
    pub(super) encoding: Encoding,
    pub(super) alpha_mode: AlphaMode,
    pub(super) two_sided: bool,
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
