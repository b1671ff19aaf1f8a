//! [`DrawCall`]: what one draw needs, with a constructor and builders so
//! that new fields do not break callers.

use glam::Mat4;
use lumen_light::{Light, LightModel, Materials};
use lumen_math::Mesh;
use lumen_raster::RasterState;

use crate::matrices::MatrixArithmetic;

use crate::{AlphaMode, Encoding, LightingSpace, Shading, Texture};

/// Everything one draw needs: a mesh, its matrices, materials and lights,
/// and how to shade it.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct DrawCall<'a> {
    /// The mesh in object space. Missing normals are computed (area-weighted
    /// vertex normals) for the strategies that need them.
    pub mesh: &'a Mesh,
    /// Object space to world space.
    pub model: Mat4,
    /// World space to eye space.
    pub view: Mat4,
    /// Eye space to clip space.
    pub projection: Mat4,
    /// Front and back materials.
    pub materials: &'a Materials,
    /// A base colour texture multiplying the ambient and diffuse
    /// reflectances (needs the mesh's UVs; ignored without them).
    pub texture: Option<&'a Texture>,
    /// Lights given in world space.
    pub lights: &'a [Light],
    /// Lights given in eye space (moving with the camera).
    pub camera_lights: &'a [Light],
    /// The illumination model.
    pub light_model: &'a LightModel,
    /// The shading strategy.
    pub shading: Shading,
    /// The space lighting is computed in.
    pub space: LightingSpace,
    /// How colours are encoded in the output.
    pub encoding: Encoding,
    /// How the material's alpha is used.
    pub alpha_mode: AlphaMode,
    /// The eye-space distance range `(near, far)` the depth debug view maps
    /// to white and black; `None` uses the range of this mesh's vertices.
    pub depth_range: Option<(f32, f32)>,
    /// Culling, depth test and write. Its flat lanes, provoking vertex and
    /// blending are set by the strategy.
    pub raster: RasterState,
    /// How the model, view and projection matrices are multiplied
    /// ([`MatrixArithmetic`]; default `f64`). The metallic-roughness path
    /// ([`crate::draw_pbr`]) always uses `f64`.
    pub matrix_arithmetic: MatrixArithmetic,
    /// OpenGL's `GL_NORMALIZE`: `true` (default) renormalises each
    /// transformed normal; `false` lights (flat and Gouraud) with the normal
    /// matrix times the mesh's normal at its length, as OpenGL does with
    /// `GL_NORMALIZE` off, and Phong interpolates that normal at its length
    /// (as a vertex shader that honours the state, glref's, passes it on)
    /// before normalising it per pixel.
    pub normalize: bool,
}

impl<'a> DrawCall<'a> {
    /// A draw of `mesh` with `materials`: identity matrices (so object
    /// space is clip space), no lights, [`LightModel::OPENGL`], Phong
    /// shading in eye space, linear output, opaque, the depth range of the
    /// mesh and the default raster state. Set the rest with the `with_`
    /// methods or by assigning the public fields.
    #[must_use]
    pub fn new(mesh: &'a Mesh, materials: &'a Materials) -> Self {
        Self {
            mesh,
            model: Mat4::IDENTITY,
            view: Mat4::IDENTITY,
            projection: Mat4::IDENTITY,
            materials,
            texture: None,
            lights: &[],
            camera_lights: &[],
            light_model: &LightModel::OPENGL,
            shading: Shading::default(),
            space: LightingSpace::default(),
            encoding: Encoding::default(),
            alpha_mode: AlphaMode::default(),
            depth_range: None,
            raster: RasterState::default(),
            matrix_arithmetic: MatrixArithmetic::F64,
            normalize: true,
        }
    }

    /// The same draw with the model (object to world), view (world to eye)
    /// and projection (eye to clip) matrices.
    #[must_use]
    pub fn with_matrices(mut self, model: Mat4, view: Mat4, projection: Mat4) -> Self {
        self.model = model;
        self.view = view;
        self.projection = projection;
        self
    }

    /// The same draw with another model matrix.
    #[must_use]
    pub fn with_model(mut self, model: Mat4) -> Self {
        self.model = model;
        self
    }

    /// The same draw with a base colour texture.
    #[must_use]
    pub fn with_texture(mut self, texture: Option<&'a Texture>) -> Self {
        self.texture = texture;
        self
    }

    /// The same draw with world-space `lights`.
    #[must_use]
    pub fn with_lights(mut self, lights: &'a [Light]) -> Self {
        self.lights = lights;
        self
    }

    /// The same draw with eye-space `camera_lights`.
    #[must_use]
    pub fn with_camera_lights(mut self, camera_lights: &'a [Light]) -> Self {
        self.camera_lights = camera_lights;
        self
    }

    /// The same draw with another illumination model.
    #[must_use]
    pub fn with_light_model(mut self, light_model: &'a LightModel) -> Self {
        self.light_model = light_model;
        self
    }

    /// The same draw with another shading strategy.
    #[must_use]
    pub fn with_shading(mut self, shading: Shading) -> Self {
        self.shading = shading;
        self
    }

    /// The same draw lit in another space.
    #[must_use]
    pub fn with_space(mut self, space: LightingSpace) -> Self {
        self.space = space;
        self
    }

    /// The same draw with another output encoding.
    #[must_use]
    pub fn with_encoding(mut self, encoding: Encoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// The same draw with another alpha mode.
    #[must_use]
    pub fn with_alpha_mode(mut self, alpha_mode: AlphaMode) -> Self {
        self.alpha_mode = alpha_mode;
        self
    }

    /// The same draw with the depth view's range (see
    /// [`DrawCall::depth_range`]).
    #[must_use]
    pub fn with_depth_range(mut self, depth_range: Option<(f32, f32)>) -> Self {
        self.depth_range = depth_range;
        self
    }

    /// The same draw with another raster state (culling, depth test).
    #[must_use]
    pub fn with_raster(mut self, raster: RasterState) -> Self {
        self.raster = raster;
        self
    }

    /// The same call with its matrices multiplied in `arithmetic`.
    #[must_use]
    pub fn with_matrix_arithmetic(mut self, arithmetic: MatrixArithmetic) -> Self {
        self.matrix_arithmetic = arithmetic;
        self
    }

    /// The same draw with `GL_NORMALIZE` on or off ([`DrawCall::normalize`]).
    #[must_use]
    pub fn with_normalize(mut self, normalize: bool) -> Self {
        self.normalize = normalize;
        self
    }
}
