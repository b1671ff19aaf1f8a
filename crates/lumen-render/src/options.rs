//! Render options: output size, shading strategy, light model, encoding,
//! supersampling, culling and threads.

use lumen_light::LightModel;
use lumen_shade::{Encoding, Exposure, LightingSpace, Shading};

/// The largest accepted output width or height, in pixels (after
/// supersampling the internal buffer may be up to 4 times larger per axis).
pub const MAX_SIZE: u32 = 16384;

/// Which faces are culled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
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

/// How objects that carry a glTF metallic-roughness material
/// ([`Object::pbr`](crate::Object::pbr)) are shaded.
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
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// Worker threads for rasterization: `None` uses rayon's global pool,
    /// `Some(1)` renders on the calling thread. The image does not depend
    /// on it.
    pub threads: Option<usize>,
    /// The material model of objects with a glTF material.
    pub material_model: MaterialModel,
    /// Camera exposure and tone mapping of the metallic-roughness path
    /// (default: none, so scene files stay as OpenGL draws them).
    pub exposure: Exposure,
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
            threads: None,
            material_model: MaterialModel::Phong,
            exposure: Exposure::default(),
        }
    }
}

impl RenderOptions {
    /// The default options at another size.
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
}
