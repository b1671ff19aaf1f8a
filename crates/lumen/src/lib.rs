//! lumen: a software renderer for the classic lighting-and-shading pipeline.
//!
//! (Work in progress: `render` is being connected.)

mod camera;
mod options;
mod render;
mod scene;
pub mod scene_file;

pub use camera::{Camera, Projection, look_at, mat4_from_rows_f64};
pub use options::{Culling, MAX_SIZE, RenderOptions};
pub use render::{Error, FrameRenderer, render, resolve};
pub use scene::{Object, Scene};

pub use lumen_light as light;
pub use lumen_math as math;
pub use lumen_raster as raster;
pub use lumen_shade as shade;
