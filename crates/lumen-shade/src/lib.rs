//! Shading strategies for lumen: flat, Gouraud and Phong shading, and debug
//! views, on lumen's rasterizer ([`lumen_raster`]) and lighting model
//! ([`lumen_light`]).
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! on `lumen-math`, `lumen-light` and `lumen-raster`; the facade `lumen-render` builds on it.
//!
//! The lecture names three ways to turn the illumination model into pixels;
//! they differ only in *where* [`lumen_light::shade`] is evaluated:
//!
//! - **Flat** ([`Shading::Flat`]): once per polygon. The lecture computes
//!   "the colour at the middle of the polygon" ([`FlatSource::Centroid`]:
//!   the centroid, lit with the face normal); OpenGL's `GL_FLAT` takes the
//!   colour computed at the triangle's provoking vertex
//!   ([`FlatSource::LastVertex`], OpenGL's default, or `FirstVertex`).
//! - **Gouraud** ([`Shading::Gouraud`]): once per unique vertex (never once
//!   per index), each colour clamped to `[0, 1]` as OpenGL does, then the
//!   colours interpolated perspective-correctly across the triangle (the
//!   lecture's steps 1-4; the rasterizer's barycentric interpolation is
//!   the same as the scanline interpolation along edges and spans).
//! - **Phong** ([`Shading::Phong`]): the normals (and lighting-space
//!   positions, for a local viewer and positional lights) are interpolated,
//!   the normal renormalised, and every pixel lit.
//!
//! Debug views ([`DebugView`]) draw normals, depth, or a single term of the
//! lighting sum, for the lecture's "Ambient + Diffuse + Specular" figure.
//!
//! Conventions: lighting happens in eye space by default, as OpenGL
//! ([`LightingSpace`]); world space gives the same picture up to rounding.
//! With two-sided lighting back-facing triangles (clockwise in the window)
//! use the back material and the negated normal. A base colour texture
//! multiplies the ambient and diffuse reflectances; vertex colours multiply
//! the diffuse reflectance. With a texture, Gouraud and flat shading
//! interpolate the texture-modulated part (ambient and diffuse) and the
//! added part (emission and specular) separately, as OpenGL's separate
//! specular colour does.
//!
//! ```
//! use lumen_shade::light::{Light, LightModel, Materials, Material};
//! use lumen_shade::math::{Color, Mat4, Vec3, uv_sphere};
//! use lumen_shade::raster::{Renderer, Target};
//! use lumen_shade::{draw, DrawCall, Shading};
//!
//! let mesh = uv_sphere(32, 16);
//! let materials = Materials::same(Material::default());
//! let lights = [Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE)];
//! let mut target = Target::new(64, 64).unwrap();
//! target.clear([0, 0, 0, 255], 1.0);
//! let call = DrawCall::new(&mesh, &materials)
//!     .with_matrices(
//!         Mat4::IDENTITY,
//!         Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0)),
//!         lumen_shade::math::glam::camera::rh::proj::opengl::perspective(45f32.to_radians(), 1.0, 0.1, 10.0),
//!     )
//!     .with_lights(&lights)
//!     .with_light_model(&LightModel::OPENGL)
//!     .with_shading(Shading::Gouraud);
//! let stats = draw(&mut Renderer::new(), &mut target, &call);
//! assert!(stats.drawn > 0);
//! // The sphere's centre is lit; the corner is background.
//! assert!(target.pixel(32, 32).unwrap()[0] > 100);
//! assert_eq!(target.pixel(0, 0).unwrap(), [0, 0, 0, 255]);
//! ```

mod call;
mod draw;
mod matrices;
pub mod mip;
mod options;
pub mod pbr;
mod texture;
mod tonemap;
mod vertex;

pub use call::DrawCall;
pub use draw::{draw, draw_with};
pub use matrices::{MatrixArithmetic, gl_matmul, gl_normal_matrix};
pub use options::{AlphaMode, DebugView, Encoding, FlatSource, LightingSpace, Shading, Term};
pub use pbr::{PbrDraw, PbrSurface, PbrVertices, TextureRef, draw_pbr};
pub use texture::{Filter, Sampler, Texture, Wrap};
pub use tonemap::{Exposure, ToneMap, aces_filmic, pbr_neutral};
pub use vertex::ShadeCache;

/// The layers below, re-exported so that a user depending only on
/// lumen-shade can build a [`DrawCall`]: [`math`] (vectors, colours,
/// meshes), [`light`] (lights, materials, the illumination model) and
/// [`raster`] (the rasterizer, its targets and state).
pub use lumen_light as light;
pub use lumen_math as math;
pub use lumen_raster as raster;
