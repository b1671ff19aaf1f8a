//! lumen: a software renderer for the classic lighting-and-shading pipeline,
//! the thin facade over lumen's crates.
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! the facade, on `lumen-math`, `lumen-light`, `lumen-raster` and `lumen-shade`; `lumen-gltf` and the `lumen` command build on it.
//!
//! A [`Scene`] holds [`Object`]s (a mesh, a model transform, front and back
//! materials) and lights; a [`Camera`] looks at it; [`RenderOptions`] choose
//! the size, the shading strategy (flat, Gouraud, Phong), the lighting model
//! (OpenGL's or the lecture's textbook form), culling, supersampling and
//! threads; [`render`] returns an RGBA image, and a [`FrameRenderer`] keeps
//! its buffers and threads across frames. Everything runs on the CPU,
//! deterministically: the same scene gives the same pixels on any number of
//! threads. Scenes can also come from a TOML file (`scene_file`, with the
//! `scene-file` feature, on by default).
//!
//! The layers are re-exported for direct use: [`math`] (vectors, colours,
//! normals, meshes), [`light`] (lights, materials, the illumination
//! model), [`raster`] (the triangle rasterizer) and [`shade`] (the shading
//! strategies).
//!
//! ```
//! use lumen_render::light::{Light, Material, Materials};
//! use lumen_render::math::{Color, Vec3, uv_sphere};
//! use lumen_render::shade::Shading;
//! use lumen_render::{Camera, Object, RenderOptions, Scene, render};
//!
//! let mut scene = Scene::new();
//! scene.add(Object::new(
//!     "ball",
//!     uv_sphere(32, 16),
//!     Materials::same(Material::matte(Color::new(0.8, 0.4, 0.1))),
//! ));
//! scene.add_light(Light::directional(Vec3::new(0.0, 0.0, 1.0), Color::WHITE));
//! let camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0);
//! let options = RenderOptions::default()
//!     .with_size(64, 48)
//!     .with_shading(Shading::Phong);
//! let image = render(&scene, &camera, &options)?;
//! assert_eq!(image.dimensions(), (64, 48));
//! // The ball faces the light at the centre: lit orange, red above blue.
//! let centre = image.get_pixel(32, 24).0;
//! assert!(centre[0] > 150 && centre[0] > centre[2]);
//! // The corner shows the background (black by default).
//! assert_eq!(image.get_pixel(0, 0).0, [0, 0, 0, 255]);
//! # Ok::<(), lumen_render::Error>(())
//! ```

mod camera;
pub mod fill;
mod framing;
pub mod input;
mod options;
pub mod passes;
mod render;
mod scene;
#[cfg(feature = "scene-file")]
pub mod scene_file;
mod traced;
pub mod views;

pub use camera::{Camera, Projection, look_at, mat4_from_rows_f64};
pub use framing::{HEADLIGHT, KEY_DIRECTION, KEY_LIGHT, default_lights, framing_camera};
pub use options::{Culling, MAX_DEPTH, MAX_SIZE, MaterialModel, RenderMethod, RenderOptions};
pub use render::{
    Error, FrameRenderer, TRACED_BYTES_PER_TRIANGLE, charge_render, render, render_with_budget,
    render_with_progress, resolve, try_resolve,
};
pub use scene::{Object, PbrObject, Scene};

pub use lumen_light as light;
pub use lumen_math as math;
pub use lumen_raster as raster;
pub use lumen_shade as shade;
pub use lumen_trace as trace;

/// The `image` crate of [`render`]'s [`image::RgbaImage`], re-exported so
/// that users need not match versions.
pub use image;
