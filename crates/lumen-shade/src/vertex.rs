//! The vertex stage: transforms, the lighting space, and the post-transform
//! buffer (each unique vertex transformed once).

use std::any::Any;

use glam::{DMat3, DMat4, Mat3, Mat4, Vec3, Vec4};
use lumen_light::{Light, Viewer};
use lumen_math::Mesh;
use lumen_raster::Vertex;
use lumen_raster::par::prelude::*;

use crate::LightingSpace;
use crate::matrices::{
    MatrixArithmetic, gl_inverse_linear, gl_is_length_preserving, gl_matmul, gl_normal_matrix,
};

/// Vertices per parallel work item of the vertex stage. Each vertex is
/// independent, so the split does not change any result.
const VERTEX_CHUNK: usize = 16 * 1024;

/// The matrices of one draw: model (object to world), view (world to eye)
/// and projection (eye to clip), with the derived products computed once in
/// `f64` and rounded once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Transforms {
    /// Object space to lighting space (the modelview `MV = V M` for eye
    /// space, `M` for world space).
    pub to_lighting: Mat4,
    /// The normal matrix of `to_lighting`: the inverse transpose of its
    /// upper 3x3.
    pub normal: Mat3,
    /// Object space to clip space, `P V M`.
    pub mvp: Mat4,
    /// Eye space to lighting space (the identity for eye space, `V^-1` for
    /// world space): converts lights given in eye space.
    pub lighting_from_eye: Mat4,
    /// World space to lighting space (`V` for eye space, the identity for
    /// world space): converts lights given in world space.
    pub lighting_from_world: Mat4,
    /// The viewer in lighting space.
    pub viewer: Viewer,
    /// Normals transformed and renormalised as Mesa's fixed-function vertex
    /// program does it (three `DP3`s with the rows of the normal matrix,
    /// then `DP3`, `RSQ`, `MUL`; each `DP3` summed `x + (y + z)`), for the
    /// per-vertex lighting of [`MatrixArithmetic::OpenGl`]; otherwise as
    /// glam's `Mat3 * Vec3` and `try_normalize` (sums left to right).
    pub vertex_program_normals: bool,
    /// Normals transformed as glam's `Mat3 * Vec3` (GLSL's
    /// `gl_NormalMatrix * gl_Normal`, summed column by column left to
    /// right) and renormalised as GLSL's `normalize` (`DP3`, `1/sqrt`,
    /// `MUL`; summed `x + (y + z)`): glref's Phong vertex shader, for the
    /// per-pixel lighting of [`MatrixArithmetic::OpenGl`].
    pub glsl_normals: bool,
    /// Transformed normals are renormalised (OpenGL's `GL_NORMALIZE`); off,
    /// they keep their length (a zero or non-finite one still becomes `+Z`).
    pub renormalize: bool,
    /// Eye space to object space, when lighting is done in object space
    /// ([`Transforms::light_in_object_space`]): applied to every light after
    /// its conversion to eye space.
    pub object_from_eye: Option<Mat4>,
}

impl Transforms {
    pub(crate) fn new(model: Mat4, view: Mat4, projection: Mat4, space: LightingSpace) -> Self {
        Self::with_arithmetic(model, view, projection, space, MatrixArithmetic::F64)
    }

    /// [`Transforms::new`] with the products `MV` and `MVP` computed in
    /// `arithmetic`: for [`MatrixArithmetic::OpenGl`], `MV = V x M` and
    /// `MVP = P x MV` in `f32` ([`gl_matmul`]), and in eye space the
    /// lighting matrix is that `MV` and the normal matrix Mesa's
    /// ([`gl_normal_matrix`]); otherwise the normal matrix is the `f64`
    /// inverse transpose of the lighting matrix.
    pub(crate) fn with_arithmetic(
        model: Mat4,
        view: Mat4,
        projection: Mat4,
        space: LightingSpace,
        arithmetic: MatrixArithmetic,
    ) -> Self {
        let m = model.as_dmat4();
        let v = view.as_dmat4();
        let p = projection.as_dmat4();
        let mv = v * m;
        let mvp = p * mv;
        // In eye space, lights given in world space are multiplied by V
        // (OpenGL stores `V P` when a light is specified under the view
        // matrix) and lights given in eye space are used as they are; in
        // world space it is the other way round.
        let (to_lighting, lighting_from_world, lighting_from_eye, viewer) = match space {
            LightingSpace::Eye => (mv, v, DMat4::IDENTITY, Viewer::EYE),
            LightingSpace::World => {
                let inv_v = v.inverse();
                let pos = inv_v.transform_point3(glam::DVec3::ZERO).as_vec3();
                let dir = inv_v.transform_vector3(glam::DVec3::Z).as_vec3();
                (m, DMat4::IDENTITY, inv_v, Viewer::new(pos, dir))
            }
        };
        let (to_lighting, mvp, normal) = match arithmetic {
            MatrixArithmetic::OpenGl => {
                let mv32 = gl_matmul(&view, &model);
                let (lighting, normal) = match space {
                    LightingSpace::Eye => (mv32, gl_normal_matrix(&mv32)),
                    LightingSpace::World => (model, normal_matrix_f64(m).as_mat3()),
                };
                (lighting, gl_matmul(&projection, &mv32), normal)
            }
            _ => (
                to_lighting.as_mat4(),
                mvp.as_mat4(),
                normal_matrix_f64(to_lighting).as_mat3(),
            ),
        };
        Self {
            to_lighting,
            normal,
            mvp,
            lighting_from_eye: lighting_from_eye.as_mat4(),
            lighting_from_world: lighting_from_world.as_mat4(),
            viewer,
            vertex_program_normals: false,
            glsl_normals: false,
            renormalize: true,
            object_from_eye: None,
        }
    }

    /// Lighting in object space, as Mesa's fixed-function vertex program
    /// lights when OpenGL does not need eye coordinates (`_NeedEyeCoords`
    /// false: [`mesa_lights_in_object_space`]), for the modelview `mv` (Mesa's
    /// `f32` product). Then Mesa (`compute_light_positions`, `ffvertex_prog.c`)
    ///
    /// - leaves normals untransformed (only renormalised: `DP3`, `RSQ`, `MUL`);
    /// - takes each light's position to object space by its `f32` inverse
    ///   of `mv`, `P_obj = MV^-1 P_eye` (`TRANSFORM_POINT`, sums left to right),
    ///   and `l = normalize(P_obj)` (`NORMALIZE_3FV`);
    /// - takes the infinite viewer's direction `(0, 0, 1)` to object space
    ///   as the third row of `mv` (`TRANSFORM_NORMAL`, not renormalised), so
    ///   that the halfway vector is `normalize(l + (mv_20, mv_21, mv_22))`.
    ///
    /// Exactly, for a length-preserving `mv`, these are the eye-space
    /// terms; in `f32` they round differently (one or two ulps of `n . l`).
    pub(crate) fn light_in_object_space(&mut self, mv: &Mat4) {
        self.to_lighting = Mat4::IDENTITY;
        self.normal = Mat3::IDENTITY;
        self.object_from_eye = Some(gl_inverse_linear(mv));
        self.viewer = Viewer {
            position: Vec3::ZERO,
            direction: mv.row(2).truncate(),
        };
    }

    /// World-space and eye-space lights converted to the lighting space.
    pub(crate) fn lights(&self, world: &[Light], eye: &[Light]) -> Vec<Light> {
        let lights = world
            .iter()
            .map(|l| l.transformed(&self.lighting_from_world))
            .chain(eye.iter().map(|l| l.transformed(&self.lighting_from_eye)));
        match &self.object_from_eye {
            Some(m) => lights.map(|l| l.transformed(m)).collect(),
            None => lights.collect(),
        }
    }
}

/// Whether Mesa lights a draw in object space (its `_NeedEyeCoords` false,
/// `light.c`: `_mesa_update_lighting`, `_mesa_update_tnl_spaces`): when
/// every enabled light is distant and not a spot (no `LIGHT_POSITIONAL`,
/// no `LIGHT_SPOT`), the viewer is infinite, and the modelview `mv` is
/// length preserving ([`gl_is_length_preserving`]). (Separate specular
/// colour, texture generation in eye space and point attenuation, which
/// also need eye coordinates, are not lumen states.)
pub(crate) fn mesa_lights_in_object_space<'a>(
    mut lights: impl Iterator<Item = &'a Light>,
    local_viewer: bool,
    mv: &Mat4,
) -> bool {
    !local_viewer
        && lights.all(|l| l.position.w == 0.0 && !l.spot.is_cone())
        && gl_is_length_preserving(mv)
}

/// The inverse transpose of the upper 3x3 of `m`, computed in `f64` (so
/// that the rounded result is as close to OpenGL's as possible). A singular
/// matrix has no inverse: then [`lumen_math::normal_matrix`]'s defined result
/// (the cofactor matrix, the normals of the flattened image) is used.
fn normal_matrix_f64(m: DMat4) -> DMat3 {
    let m3 = DMat3::from_mat4(m);
    let det = m3.determinant();
    if det == 0.0 || !det.is_finite() {
        lumen_math::normal_matrix(&m.as_mat4()).as_dmat3()
    } else {
        m3.inverse().transpose()
    }
}

/// Buffers of the vertex stage kept between draws (see
/// [`draw_with`](crate::draw_with)): the post-transform vertex array, which
/// is resized, never cleared, so that drawing the same mesh frame after
/// frame neither allocates nor touches fresh memory.
///
/// One cache serves draws of any layout; a draw whose vertex layout differs
/// from the previous one's replaces the buffer. A cache never changes a
/// picture.
#[derive(Default)]
pub struct ShadeCache {
    /// A `Vec<Vertex<N>>` for the `N` of the last draw.
    vertices: Option<Box<dyn Any + Send + Sync>>,
}

impl std::fmt::Debug for ShadeCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShadeCache")
            .field("has_vertices", &self.vertices.is_some())
            .finish()
    }
}

impl ShadeCache {
    /// An empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The kept vertex buffer if it has `N` lanes, else an empty one (boxed:
    /// the box goes back with [`ShadeCache::keep_vertices`], so that a
    /// frame like the last allocates nothing here).
    // The box is the cache's type-erased slot, lent out and given back.
    #[allow(clippy::box_collection)]
    pub(crate) fn take_vertices<const N: usize>(&mut self) -> Box<Vec<Vertex<N>>> {
        self.vertices
            .take()
            .and_then(|b| b.downcast::<Vec<Vertex<N>>>().ok())
            .unwrap_or_default()
    }

    /// Keeps `v` for the next draw.
    #[allow(clippy::box_collection)]
    pub(crate) fn keep_vertices<const N: usize>(&mut self, v: Box<Vec<Vertex<N>>>) {
        self.vertices = Some(v);
    }
}

/// Vertex `i` of `mesh` transformed: its clip position `P V M p`, its
/// lighting-space position, and its unit lighting-space normal (the normal
/// matrix times `normals[i]`, renormalised unless [`Transforms::renormalize`]
/// is off; a missing, zero or non-finite one becomes `+Z`, never NaN).
#[inline(always)]
pub(crate) fn transform_vertex(
    t: &Transforms,
    mesh: &Mesh,
    normals: &[Vec3],
    i: usize,
) -> (Vec4, Vec3, Vec3) {
    let p = mesh.positions[i];
    let clip = t.mvp * p.extend(1.0);
    let pos = t.to_lighting.transform_point3(p);
    let nn = normals.get(i).copied().unwrap_or(Vec3::Z);
    let n = if t.vertex_program_normals || t.glsl_normals {
        let m = &t.normal;
        let v = if t.vertex_program_normals {
            let row = |c: usize| m.x_axis[c] * nn.x + (m.y_axis[c] * nn.y + m.z_axis[c] * nn.z);
            Vec3::new(row(0), row(1), row(2))
        } else {
            *m * nn
        };
        let rcp = 1.0 / (v.x * v.x + (v.y * v.y + v.z * v.z)).sqrt();
        match (rcp.is_finite() && rcp > 0.0, t.renormalize) {
            (true, true) => v * rcp,
            (true, false) => v,
            _ => Vec3::Z,
        }
    } else if !t.renormalize {
        let v = t.normal * nn;
        let l2 = v.length_squared();
        if l2 > 0.0 && l2.is_finite() {
            v
        } else {
            Vec3::Z
        }
    } else {
        (t.normal * nn).try_normalize().unwrap_or(Vec3::Z)
    };
    (clip, pos, n)
}

/// Work arrays of [`transform_batch`], kept by the caller between batches
/// (zeroing them per batch would cost as much as the transform).
pub(crate) struct BatchScratch<const B: usize> {
    /// Clip positions, `clip[c][k]`: the output.
    pub clip: [[f32; B]; 4],
    p: [[f32; B]; 3],
    n: [[f32; B]; 3],
    m: [[f32; B]; 3],
}

impl<const B: usize> BatchScratch<B> {
    pub(crate) fn new() -> Self {
        Self {
            clip: [[0.0; B]; 4],
            p: [[0.0; B]; 3],
            n: [[0.0; B]; 3],
            m: [[0.0; B]; 3],
        }
    }
}

/// [`transform_vertex`] for the `len = positions.len() <= B` vertices
/// `positions[k]` with normals `normals[k]` (`normals.len() >= len`), in
/// structure-of-arrays layout: `scratch.clip[c][k]`, `pos[c][k]`, `nrm[c][k]`.
/// The same operations in the same order as glam's `Mat4 * Vec4`,
/// `Mat4::transform_point3`, `Mat3 * Vec3` and `Vec3::try_normalize`, so
/// the same bits; written as loops over the batch that LLVM vectorises.
pub(crate) fn transform_batch<const B: usize>(
    t: &Transforms,
    positions: &[Vec3],
    normals: &[Vec3],
    scratch: &mut BatchScratch<B>,
    pos: &mut [[f32; B]; 3],
    nrm: &mut [[f32; B]; 3],
) {
    let len = positions.len().min(B).min(normals.len());
    let positions = &positions[..len];
    let normals = &normals[..len];
    let BatchScratch {
        clip,
        p: [px, py, pz],
        n: [nx, ny, nz],
        m: [mx, my, mz],
    } = scratch;
    for (k, (p, n)) in positions.iter().zip(normals).enumerate() {
        (px[k], py[k], pz[k]) = (p.x, p.y, p.z);
        (nx[k], ny[k], nz[k]) = (n.x, n.y, n.z);
    }
    let (px, py, pz) = (&px[..len], &py[..len], &pz[..len]);
    let (nx, ny, nz) = (&nx[..len], &ny[..len], &nz[..len]);
    // `((x_c p.x + y_c p.y) + z_c p.z) + w_c w` with w = 1 (exact).
    let affine = |m: &Mat4, c: usize, out: &mut [f32]| {
        let (a, b, cc, d) = (m.x_axis[c], m.y_axis[c], m.z_axis[c], m.w_axis[c]);
        for (k, o) in out.iter_mut().enumerate().take(len) {
            *o = a * px[k] + b * py[k] + cc * pz[k] + d;
        }
    };
    for (c, out) in clip.iter_mut().enumerate() {
        affine(&t.mvp, c, &mut out[..len]);
    }
    for (c, out) in pos.iter_mut().enumerate() {
        affine(&t.to_lighting, c, &mut out[..len]);
    }
    let m = &t.normal;
    let rows = t.vertex_program_normals;
    let dp3 = rows || t.glsl_normals;
    for (c, out) in [&mut *mx, &mut *my, &mut *mz].into_iter().enumerate() {
        let (a, b, cc) = (m.x_axis[c], m.y_axis[c], m.z_axis[c]);
        if rows {
            for (k, o) in out.iter_mut().enumerate().take(len) {
                *o = a * nx[k] + (b * ny[k] + cc * nz[k]);
            }
        } else {
            for (k, o) in out.iter_mut().enumerate().take(len) {
                *o = a * nx[k] + b * ny[k] + cc * nz[k];
            }
        }
    }
    let [ox, oy, oz] = nrm;
    let (ox, oy, oz) = (&mut ox[..len], &mut oy[..len], &mut oz[..len]);
    for k in 0..len {
        let (x, y, z) = (mx[k], my[k], mz[k]);
        let l2 = if dp3 {
            x * x + (y * y + z * z)
        } else {
            x * x + y * y + z * z
        };
        let rcp = 1.0 / l2.sqrt();
        let good = rcp.is_finite() && rcp > 0.0;
        // Without renormalisation the normal keeps its length.
        let rcp = if t.renormalize { rcp } else { 1.0 };
        ox[k] = if good { x * rcp } else { 0.0 };
        oy[k] = if good { y * rcp } else { 0.0 };
        oz[k] = if good { z * rcp } else { 1.0 };
    }
}

/// The post-transform buffer: for each unique vertex of the mesh, its clip
/// position, its lighting-space position and its unit lighting-space
/// normal.
#[derive(Clone, Debug, Default)]
pub(crate) struct PostTransform {
    pub clip: Vec<Vec4>,
    pub position: Vec<Vec3>,
    pub normal: Vec<Vec3>,
}

impl PostTransform {
    /// Transforms every vertex of `mesh` once. `normals` are the mesh's
    /// normals (or computed ones); a zero or non-finite transformed normal
    /// becomes `+Z`, never NaN.
    pub(crate) fn new(mesh: &Mesh, normals: &[Vec3], t: &Transforms) -> Self {
        let n = mesh.positions.len();
        let mut out = Self {
            clip: vec![Vec4::ZERO; n],
            position: vec![Vec3::ZERO; n],
            normal: vec![Vec3::Z; n],
        };
        out.clip
            .par_chunks_mut(VERTEX_CHUNK)
            .zip(out.position.par_chunks_mut(VERTEX_CHUNK))
            .zip(out.normal.par_chunks_mut(VERTEX_CHUNK))
            .enumerate()
            .for_each(|(chunk, ((clip, pos), nrm))| {
                let start = chunk * VERTEX_CHUNK;
                for i in 0..clip.len() {
                    (clip[i], pos[i], nrm[i]) = transform_vertex(t, mesh, normals, start + i);
                }
            });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The batched transform gives `transform_vertex`'s bits, for any
        /// matrices (also singular and mirroring ones) and degenerate normals.
        #[test]
        fn transform_batch_equals_transform_vertex(
            m in prop::array::uniform16(-3.0f32..3.0),
            pts in prop::collection::vec(prop::array::uniform3(-5.0f32..5.0), 0..64),
            zero_normal in 0usize..64,
            space in any::<bool>(),
        ) {
            let model = Mat4::from_cols_array(&m);
            let view = Mat4::from_translation(Vec3::new(0.1, -0.2, -4.0));
            let proj = glam::camera::rh::proj::opengl::perspective(0.8, 1.3, 0.5, 20.0);
            let space = if space { LightingSpace::World } else { LightingSpace::Eye };
            let t = Transforms::new(model, view, proj, space);
            let positions: Vec<Vec3> = pts.iter().map(|p| Vec3::from(*p)).collect();
            let mut normals: Vec<Vec3> = positions.iter().map(|p| Vec3::new(p.y, p.z, p.x) - 0.5).collect();
            if let Some(n) = normals.get_mut(zero_normal) {
                *n = Vec3::ZERO;
            }
            let mesh = Mesh::new(positions.clone(), Vec::new());
            let mut scratch = BatchScratch::<64>::new();
            let mut pos = [[0.0; 64]; 3];
            let mut nrm = [[0.0; 64]; 3];
            transform_batch(&t, &positions, &normals, &mut scratch, &mut pos, &mut nrm);
            let clip = scratch.clip;
            for k in 0..positions.len() {
                let (c, p, n) = transform_vertex(&t, &mesh, &normals, k);
                let got_c = [clip[0][k], clip[1][k], clip[2][k], clip[3][k]];
                prop_assert_eq!(got_c.map(f32::to_bits), c.to_array().map(f32::to_bits));
                prop_assert_eq!([pos[0][k], pos[1][k], pos[2][k]].map(f32::to_bits), p.to_array().map(f32::to_bits));
                prop_assert_eq!([nrm[0][k], nrm[1][k], nrm[2][k]].map(f32::to_bits), n.to_array().map(f32::to_bits));
            }
        }
    }

    #[test]
    fn eye_and_world_spaces_agree_on_geometry() {
        let model = Mat4::from_scale(Vec3::new(2.0, 1.0, 0.5));
        let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0));
        let proj = Mat4::IDENTITY;
        let e = Transforms::new(model, view, proj, LightingSpace::Eye);
        let w = Transforms::new(model, view, proj, LightingSpace::World);
        let p = Vec3::new(1.0, 1.0, 1.0);
        // Eye-space position is V times the world-space one.
        let pe = e.to_lighting.transform_point3(p);
        let pw = w.to_lighting.transform_point3(p);
        assert!((view.transform_point3(pw) - pe).length() < 1e-6);
        // The normal matrix undoes the non-uniform scale for normals.
        let n = (e.normal * Vec3::new(1.0, 0.0, 1.0)).normalize();
        let tangent = model.transform_vector3(Vec3::new(1.0, 0.0, -1.0));
        assert!(n.dot(tangent).abs() < 1e-6);
        // The world-space viewer sits at the camera.
        assert!((w.viewer.position - Vec3::new(0.0, 0.0, 5.0)).length() < 1e-6);
        assert!((w.viewer.direction - Vec3::Z).length() < 1e-6);
    }
}
