//! Per-pixel Phong shading (and the debug views, which share its lanes):
//! the position and normal (and UV, colour) interpolated per pixel, the
//! normal renormalised, the lighting model evaluated per fragment (eight
//! or sixteen at a time by lumen-light's SIMD kernels). Moved from
//! `draw.rs` (over 1100 lines).

use super::*;

/// Phong lanes: position (3), normal (3), then UV (2) and colour (4) when
/// present.
#[derive(Clone, Copy, Debug)]
pub(super) struct PhongLayout {
    pub(super) uv: Option<usize>,
    pub(super) color: Option<usize>,
}

pub(super) fn draw_phong(
    target: &mut Output<'_>,
    ctx: &Context<'_>,
    debug: Option<DebugView>,
) -> DrawStats {
    let call = ctx.call;
    let model = call.light_model;
    let mut lanes = 6;
    let uv = ctx.uvs.map(|_| {
        lanes += 2;
        lanes - 2
    });
    let color = call
        .mesh
        .colors
        .as_ref()
        .filter(|c| c.len() == call.mesh.positions.len())
        .map(|_| {
            lanes += 4;
            lanes - 4
        });
    let layout = PhongLayout { uv, color };
    let prepared = [
        PreparedLights::new(model, ctx.lights, &call.materials.front),
        PreparedLights::new(model, ctx.lights, &call.materials.back),
    ];
    let shader = PhongShader {
        layout,
        prepared: &prepared,
        soa: [
            prepared[0].for_viewer(&ctx.viewer),
            prepared[1].for_viewer(&ctx.viewer),
        ],
        lights: ctx.lights,
        materials: call.materials,
        model,
        viewer: ctx.viewer,
        texture: call.texture.filter(|_| uv.is_some()),
        encoding: call.encoding,
        alpha_mode: call.alpha_mode,
        debug,
        // Only the depth view reads it; the mesh's own range is a pass
        // over every vertex.
        depth_range: call
            .depth_range
            .filter(|_| debug == Some(DebugView::Depth))
            .unwrap_or_else(|| {
                if debug != Some(DebugView::Depth) {
                    return (0.0, 1.0);
                }
                (0..call.mesh.positions.len())
                    .map(|i| {
                        eye_distance(&ctx.viewer, transform_vertex(ctx.t, call.mesh, &[], i).1)
                    })
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), d| {
                        (a.min(d), b.max(d))
                    })
            }),
    };
    let mut state = call.raster;
    set_blend(&mut state, call.alpha_mode);
    let uvs = ctx.uvs;
    let build = |out: &mut [f32], i: usize, p: Vec3, n: Vec3, _: &VertexBatch, _: usize| {
        out[0..3].copy_from_slice(&p.to_array());
        out[3..6].copy_from_slice(&n.to_array());
        if let (Some(o), Some(uvs)) = (layout.uv, uvs) {
            let t = uvs.get(i).copied().unwrap_or(Vec2::ZERO);
            out[o] = t.x;
            out[o + 1] = t.y;
        }
        if let (Some(o), Some(cs)) = (layout.color, call.mesh.colors.as_ref()) {
            let c = cs[i];
            out[o..o + 4].copy_from_slice(&[c.r, c.g, c.b, 1.0]);
        }
    };
    // Position and normal (6), plus UVs (8), vertex colours (10) or both
    // (12): the common untextured case keeps its 6 lanes, the others 12.
    dispatch_lanes!(
        [6, 12],
        target,
        ctx,
        &state,
        lanes,
        |_: &mut VertexBatch| {},
        build,
        &shader
    )
}

pub(super) struct PhongShader<'a> {
    pub(super) layout: PhongLayout,
    pub(super) prepared: &'a [PreparedLights; 2],
    /// `prepared` set up for the viewer, for blocks.
    pub(super) soa: [SoaLights<'a>; 2],
    pub(super) lights: &'a [Light],
    pub(super) materials: &'a Materials,
    pub(super) model: &'a LightModel,
    pub(super) viewer: Viewer,
    pub(super) texture: Option<&'a Texture>,
    pub(super) encoding: Encoding,
    pub(super) alpha_mode: AlphaMode,
    pub(super) debug: Option<DebugView>,
    /// The depth view's `(near, far)` eye distances.
    pub(super) depth_range: (f32, f32),
}

impl LaneShader for PhongShader<'_> {
    #[inline]
    fn shade_lanes(&self, lanes: &[f32], frag: FragInfo) -> Option<[f32; 4]> {
        let p = Vec3::from_slice(&lanes[0..3]);
        // Renormalise the interpolated normal per pixel.
        let n = unit_normal(
            Vec3::from_slice(&lanes[3..6]),
            self.model.llvmpipe_arithmetic,
        );
        let facing = Facing::from_front(frag.front_facing);
        let (material, n) = self.materials.for_facing(self.model, facing, n);
        let side = usize::from(self.model.two_sided && !frag.front_facing);
        match self.debug {
            Some(DebugView::Normals) => {
                return finish(n * 0.5 + 0.5, 1.0, AlphaMode::Opaque, Encoding::Linear);
            }
            Some(DebugView::Depth) => {
                let d = eye_distance(&self.viewer, p);
                let (near, far) = self.depth_range;
                let g = 1.0 - (d - near) / (far - near).max(f32::MIN_POSITIVE);
                return finish(Vec3::splat(g), 1.0, AlphaMode::Opaque, Encoding::Linear);
            }
            _ => {}
        }
        let tex = match (self.texture, self.layout.uv) {
            (Some(t), Some(o)) => Some(t.sample(Vec2::new(lanes[o], lanes[o + 1]))),
            _ => None,
        };
        let tint = self
            .layout
            .color
            .map(|o| Vec4::from_slice(&lanes[o..o + 4]));
        let mut alpha = material.alpha;
        let custom = tex.is_some() || tint.is_some();
        let mut m = *material;
        if let Some(t) = tex {
            let c = Color::new(t.x, t.y, t.z);
            m.diffuse *= c;
            m.ambient *= c;
            alpha *= t.w;
        }
        if let Some(c) = tint {
            m.diffuse *= Color::new(c.x, c.y, c.z);
            alpha *= c.w;
        }
        let rgb: Vec3 = match self.debug {
            Some(DebugView::Term(term)) => {
                let t = lumen_light::shade_terms(self.model, self.lights, &m, p, n, &self.viewer);
                let c = match term {
                    Term::Emission => t.emission,
                    Term::Ambient => t
                        .lights()
                        .iter()
                        .fold(t.global_ambient, |c, l| c + l.ambient),
                    Term::Diffuse => t.lights().iter().fold(Color::BLACK, |c, l| c + l.diffuse),
                    Term::Specular => t.lights().iter().fold(Color::BLACK, |c, l| c + l.specular),
                };
                return finish(c.into(), 1.0, AlphaMode::Opaque, self.encoding);
            }
            _ if custom => shade(self.model, self.lights, &m, p, n, &self.viewer).into(),
            _ => self.prepared[side].shade(p, n, &self.viewer).into(),
        };
        finish(rgb, alpha, self.alpha_mode, self.encoding)
    }

    /// Every fragment is kept unless alpha masking may discard it, and no
    /// result depends on the triangle's index.
    #[inline]
    fn batches_triangles(&self) -> bool {
        !matches!(self.alpha_mode, AlphaMode::Mask(_))
    }

    /// The OpenGL preset interpolates the position and normal as llvmpipe
    /// interpolates glref's `v_pos` and `v_nrm`.
    #[inline]
    fn llvmpipe_varyings(&self) -> bool {
        self.model.llvmpipe_arithmetic
    }

    /// The common case (no debug view, texture or vertex colours): the
    /// normals renormalised and flipped for the side as in
    /// [`LaneShader::shade_lanes`], then all fragments lit eight at a time by
    /// [`SoaLights::shade`] (bit-identical to
    /// [`PreparedLights::shade`]), then [`finish`].
    #[inline]
    fn shade_block_lanes<const N: usize>(&self, block: &FragmentBlock<N>, out: &mut BlockOutput) {
        let info = FragInfo {
            front_facing: block.front_facing,
            primitive: block.primitive,
        };
        let len = block.len.min(BATCH);
        // Blocks of one or two fragments (tiny triangles) are cheaper one
        // by one than as a group of 8.
        if len <= 2
            || self.debug.is_some()
            || self.texture.is_some()
            || self.layout.color.is_some()
            || N < 6
        {
            for i in 0..len {
                let lanes: [f32; N] = std::array::from_fn(|k| block.varyings[k][i]);
                store(out, i, self.shade_lanes(&lanes, info));
            }
            return;
        }
        let facing = Facing::from_front(block.front_facing);
        let (material, _) = self.materials.for_facing(self.model, facing, Vec3::Z);
        let side = usize::from(self.model.two_sided && !block.front_facing);
        let flip = self.model.two_sided && !block.front_facing;
        let (vx, vy, vz) = (&block.varyings[3], &block.varyings[4], &block.varyings[5]);
        let [r, g, b, _] = &mut out.rgba;
        let position: [&[f32]; 3] = [&block.varyings[0], &block.varyings[1], &block.varyings[2]];
        if self.model.llvmpipe_arithmetic {
            // GLSL's `normalize` (`unit_normal`), inside the SIMD kernels.
            self.soa[side].shade_raw_normals(len, position, [vx, vy, vz], flip, [r, g, b]);
        } else {
            let mut n = [[0.0f32; BATCH]; 3];
            let end = (len.div_ceil(8) * 8).min(BATCH);
            for (i, ((x, y), z)) in vx.iter().zip(vy).zip(vz).enumerate().take(end) {
                let v = unit_normal(Vec3::new(*x, *y, *z), false);
                let v = if flip { -v } else { v };
                (n[0][i], n[1][i], n[2][i]) = (v.x, v.y, v.z);
            }
            let [nx, ny, nz] = &n;
            self.soa[side].shade(len, position, [nx, ny, nz], [r, g, b]);
        }
        if self.alpha_mode == AlphaMode::Opaque && self.encoding == Encoding::Linear {
            // `finish` of an opaque linear colour, channel by channel in
            // loops that vectorise: clamped, alpha 1, kept.
            for ch in &mut out.rgba[..3] {
                for v in &mut ch[..len] {
                    *v = clamp01(*v);
                }
            }
            out.rgba[3][..len].fill(1.0);
            out.keep[..len].fill(true);
            return;
        }
        for i in 0..len {
            let rgb = Vec3::new(out.rgba[0][i], out.rgba[1][i], out.rgba[2][i]);
            store(
                out,
                i,
                finish(rgb, material.alpha, self.alpha_mode, self.encoding),
            );
        }
    }
}

/// The interpolated normal `v` made unit length per pixel: as glref's GLSL
/// does, `normalize(v_nrm)` ([`lumen_light::normalize_dp3`]), when `glsl`
/// (the OpenGL preset, [`LightModel::llvmpipe_arithmetic`]), else
/// [`Vec3::try_normalize`]; `+z` where that fails (a zero normal).
#[inline(always)]
fn unit_normal(v: Vec3, glsl: bool) -> Vec3 {
    if glsl {
        lumen_light::unit_normal_dp3(v)
    } else {
        v.try_normalize().unwrap_or(Vec3::Z)
    }
}

/// The distance of `p` in front of the viewer, along its viewing axis
/// (`-z` in eye space).
fn eye_distance(viewer: &Viewer, p: Vec3) -> f32 {
    (viewer.position - p).dot(viewer.direction)
}
