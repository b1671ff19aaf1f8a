//! Render options: output size, shading strategy, light model, encoding,
//! supersampling, culling and threads.

use lumen_light::LightModel;
use lumen_shade::{Encoding, Exposure, LightingSpace, MatrixArithmetic, Shading};

/// The largest accepted output width or height, in pixels (after
/// supersampling the internal buffer may be up to 4 times larger per axis).
pub const MAX_SIZE: u32 = 16384;

/// Which faces are culled.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Culling {
    /// Each object decides: single-sided objects cull back faces,
    /// double-sided objects cull nothing.
    #[default]
    PerObject,
    /// Nothing is culled (OpenGL's default).
    None,
    /// Back faces (clockwise in the window) are culled.
    Back,
    /// Front faces are culled.
    Front,
}

/// Which renderer draws the image.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum RenderMethod {
    /// The rasterizer with the chosen shading strategy (the lecture's local
    /// illumination).
    #[default]
    Raster,
    /// The Whitted ray tracer of `lumen-trace`: a ray through each pixel
    /// centre, the local term at each hit with shadow rays, mirror and
    /// refracted rays up to [`RenderOptions::depth`]. Always shades per
    /// hit (as Phong shading); [`RenderOptions::shading`] is not used.
    Trace,
}

/// The deepest recursion [`RenderOptions::depth`] accepts.
pub const MAX_DEPTH: u32 = lumen_trace::whitted::MAX_DEPTH;

/// How objects that carry a glTF metallic-roughness material
/// ([`Object::pbr`](crate::Object::pbr)) are shaded.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MaterialModel {
    /// The lecture's Phong model with each object's mapped
    /// [`Materials`](lumen_light::Materials) (scene files, and glTF with
    /// `--material-model phong`).
    #[default]
    Phong,
    /// glTF's metallic-roughness BRDF per pixel with every texture
    /// ([`lumen_shade::draw_pbr`]); objects without a metallic-roughness
    /// material, and the flat, Gouraud and debug strategies, use the Phong
    /// model.
    Pbr,
}

/// How to render a scene.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct RenderOptions {
    /// Output width in pixels (1 to [`MAX_SIZE`]).
    pub width: u32,
    /// Output height in pixels (1 to [`MAX_SIZE`]).
    pub height: u32,
    /// The shading strategy.
    pub shading: Shading,
    /// The illumination model (global ambient, viewer, two-sided, specular
    /// term, ...).
    pub light_model: LightModel,
    /// How linear colours are written to the 8-bit image.
    pub encoding: Encoding,
    /// Supersampling factor per axis, 1 to 4: the scene is rendered at
    /// `ssaa` times the size and box-filtered down (in linear light).
    pub ssaa: u32,
    /// Face culling.
    pub culling: Culling,
    /// The space lighting is computed in.
    pub lighting_space: LightingSpace,
    /// How the object's, the camera's and the projection's matrices are
    /// multiplied: in `f64` (default) or in `f32` as OpenGL does
    /// ([`MatrixArithmetic`]).
    pub matrix_arithmetic: MatrixArithmetic,
    /// OpenGL's `GL_NORMALIZE` for flat and Gouraud shading: renormalise
    /// transformed normals (default `true`), or light with them at their
    /// length as OpenGL does with it off ([`lumen_shade::DrawCall::normalize`]).
    #[cfg_attr(feature = "serde", serde(default = "default_normalize"))]
    pub normalize: bool,
    /// Worker threads for rasterization: `None` uses rayon's global pool,
    /// `Some(1)` renders on the calling thread. The image does not depend
    /// on it.
    pub threads: Option<usize>,
    /// The renderer: rasterizer (default) or ray tracer.
    pub renderer: RenderMethod,
    /// The traced renderer's recursion depth (mirror and refracted rays),
    /// 0 to [`MAX_DEPTH`]; 0 is the local term only (default 5).
    pub depth: u32,
    /// Hard shadows: one shadow ray per light per hit in the traced
    /// renderer (default off). The rasterizer does not cast shadows yet.
    pub shadows: bool,
    /// The material model of objects with a glTF material.
    pub material_model: MaterialModel,
    /// Camera exposure and tone mapping of the metallic-roughness path
    /// (default: none, so scene files stay as OpenGL draws them).
    pub exposure: Exposure,
    /// The rasterizer's fill cap: the most times the set-up triangles'
    /// screen boxes may cover the frame (counted by the rasterizer after
    /// each draw's setup, before it touches a pixel:
    /// `lumen_raster::Renderer::with_max_fill`); a scene above it is
    /// [`Error::Overdraw`](crate::Error::Overdraw), after its vertex and
    /// setup work only. [`crate::fill::fill_estimate`] computes the same
    /// kind of bound ahead of a frame. Default [`DEFAULT_MAX_OVERDRAW`](crate::fill::DEFAULT_MAX_OVERDRAW);
    /// `f32::INFINITY` lifts it.
    #[cfg_attr(feature = "serde", serde(default = "default_max_overdraw"))]
    pub max_overdraw: f32,
}

#[cfg(feature = "serde")]
fn default_max_overdraw() -> f32 {
    crate::fill::DEFAULT_MAX_OVERDRAW
}

#[cfg(feature = "serde")]
fn default_normalize() -> bool {
    true
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            shading: Shading::Phong,
            light_model: LightModel::OPENGL,
            encoding: Encoding::Linear,
            ssaa: 1,
            culling: Culling::PerObject,
            lighting_space: LightingSpace::Eye,
            matrix_arithmetic: MatrixArithmetic::F64,
            normalize: true,
            threads: None,
            renderer: RenderMethod::Raster,
            depth: 5,
            shadows: false,
            material_model: MaterialModel::Phong,
            exposure: Exposure::default(),
            max_overdraw: crate::fill::DEFAULT_MAX_OVERDRAW,
        }
    }
}

impl RenderOptions {
    /// The same options at another size.
    #[must_use]
    pub fn with_size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// The same options with another shading strategy.
    #[must_use]
    pub fn with_shading(mut self, shading: Shading) -> Self {
        self.shading = shading;
        self
    }

    /// The same options with another light model.
    #[must_use]
    pub fn with_light_model(mut self, light_model: LightModel) -> Self {
        self.light_model = light_model;
        self
    }

    /// The same options with another output encoding.
    #[must_use]
    pub fn with_encoding(mut self, encoding: Encoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// The same options with supersampling factor `ssaa` per axis (1 to 4).
    #[must_use]
    pub fn with_ssaa(mut self, ssaa: u32) -> Self {
        self.ssaa = ssaa;
        self
    }

    /// The same options with another face culling.
    #[must_use]
    pub fn with_culling(mut self, culling: Culling) -> Self {
        self.culling = culling;
        self
    }

    /// The same options lit in another space.
    #[must_use]
    pub fn with_lighting_space(mut self, lighting_space: LightingSpace) -> Self {
        self.lighting_space = lighting_space;
        self
    }

    /// The same options with the matrices multiplied in `arithmetic`.
    #[must_use]
    pub fn with_matrix_arithmetic(mut self, arithmetic: MatrixArithmetic) -> Self {
        self.matrix_arithmetic = arithmetic;
        self
    }

    /// The same options with `GL_NORMALIZE` on or off
    /// ([`RenderOptions::normalize`]).
    #[must_use]
    pub fn with_normalize(mut self, normalize: bool) -> Self {
        self.normalize = normalize;
        self
    }

    /// The same options with `threads` worker threads (`None`: rayon's
    /// global pool; `Some(1)`: the calling thread).
    #[must_use]
    pub fn with_threads(mut self, threads: Option<usize>) -> Self {
        self.threads = threads;
        self
    }
}
