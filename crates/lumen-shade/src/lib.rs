//! Shading strategies for lumen: flat, Gouraud and Phong shading, and debug
//! views, on lumen's rasterizer and lighting model.
//!
//! (Work in progress: the strategies are being connected to the
//! rasterizer.)

mod options;
mod texture;

pub use options::{AlphaMode, DebugView, Encoding, FlatSource, LightingSpace, Shading, Term};
pub use texture::{Filter, Sampler, Texture, Wrap};
