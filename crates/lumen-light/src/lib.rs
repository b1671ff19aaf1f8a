//! The classic local illumination model of the lecture on light and matter:
//! ambient, Lambert diffuse and Phong or Blinn-Phong specular reflection of
//! OpenGL's light sources (distant, point and spot lights with attenuation),
//! plus the same reflectances written as BRDFs.
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! on `lumen-math` only; `lumen-shade` evaluates its model.
//!
//! * [`Light`], [`Material`] / [`Materials`] and [`LightModel`] hold the
//!   state of OpenGL's `glLight`, `glMaterial` and `glLightModel`, with
//!   OpenGL's defaults, and glTF's spot cone and range as alternatives.
//! * [`shade`] computes the colour of one surface point; [`shade_terms`]
//!   also returns each term (emission, global ambient, and per light the
//!   ambient, diffuse and specular parts with the attenuation and spot
//!   factors). [`PreparedLights`] precomputes the per-light products for
//!   shading many points (per pixel) with bit-identical results.
//! * [`LightModel::OPENGL`] is exactly the OpenGL 2.1 fixed-function
//!   equation, evaluated in `f32` in the order Mesa evaluates it (see
//!   `shared/glref/README.md`); [`LightModel::TEXTBOOK`] is the lecture's
//!   combined formula. Each difference between them is a named option.
//! * [`Brdf`] and its implementations ([`Lambert`], [`Phong`],
//!   [`BlinnPhong`], [`NormalizedPhong`], [`NormalizedBlinnPhong`],
//!   [`ExactNormalizedBlinnPhong`]) give the reflectances as BRDFs, with
//!   [`phong_to_blinn_exponent`] between the two specular exponents.
//! * [`pbr`]: glTF 2.0's metallic-roughness BRDF ([`MetallicRoughness`],
//!   GGX, height-correlated Smith, Schlick Fresnel) and [`PbrLights`] to
//!   shade a point with it.
//!
//! Conventions. Shading happens in one space of the caller's choosing:
//! every point, normal, light position, spot direction and the [`Viewer`]
//! must be in it. OpenGL lights in eye space (camera at the origin looking
//! down `-Z`; [`Viewer::EYE`]); [`Light::transformed`] moves lights into it
//! as `glLightfv` does with the modelview matrix. Normals are unit length and
//! point out of the front face. Vectors `l` and `v` point from the surface
//! towards the light and the viewer. Colours are linear RGB, unclamped until
//! the final clamp. Nothing here panics: degenerate and non-finite input has
//! the defined results documented on each item.
//!
//! Apart from the [`pbr`] module this is the classic, not a physically
//! based model: no Fresnel, no shadows, no global illumination beyond the
//! ambient term.
//!
//! ```
//! use lumen_light::{
//!     Color, Light, LightModel, Material, PreparedLights, Vec3, Viewer, shade, shade_terms,
//! };
//!
//! let lights = [Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE)
//!     .with_ambient(Color::WHITE)];
//! let material = Material::shiny(Color::splat(0.8), Color::WHITE, 32.0);
//! let model = LightModel::OPENGL.with_ambient(Color::BLACK);
//! let (p, n) = (Vec3::new(0.0, 0.0, -4.0), Vec3::Z);
//!
//! let c = shade(&model, &lights, &material, p, n, &Viewer::EYE);
//! let terms = shade_terms(&model, &lights, &material, p, n, &Viewer::EYE);
//! assert_eq!(terms.total, c);
//! let l = &terms.lights()[0];
//! assert!((l.n_dot_l - 1.0 / 3f32.sqrt()).abs() < 1e-6); // Lambert's cos theta
//! assert!((l.diffuse.r - 0.8 / 3f32.sqrt()).abs() < 1e-6); // k_d L_d (n . l)
//!
//! let prepared = PreparedLights::new(&model, &lights, &material);
//! assert_eq!(prepared.shade(p, n, &Viewer::EYE), c); // bit-identical
//! ```
//!
//! # Features
//!
//! - `std` (default): the standard library: std's float functions and the
//!   run-time choice of the AVX2 kernels of [`SoaLights`]. Without it the
//!   crate is `no_std`, takes its float functions from the libm crate
//!   (feature `libm`, required then) and picks the AVX2 kernels at compile
//!   time (when built with `-C target-feature=+avx2`), the portable lanes
//!   otherwise; both give the same bits. CI builds it so for
//!   `thumbv7em-none-eabihf`.
//! - `libm`: the float functions of the libm crate where `std` is off.
//! - `serde`: `Serialize`/`Deserialize` for lights, materials and models
//!   (with serde's std: not for `no_std` builds).

// Unit tests link std (the test harness needs it).
#![cfg_attr(not(any(feature = "std", test)), no_std)]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!(
    "lumen-light needs its `std` feature (the default) or, for `no_std` targets, its `libm` feature"
);

extern crate alloc;

mod arith;
mod brdf;
mod light;
mod material;
mod model;
pub mod pbr;
mod pow;
mod pow_llvmpipe;
mod prepared;
mod shade;
pub mod simd;
mod spot;

pub use arith::{normalize_dp3, unit_normal_dp3};
pub use brdf::{
    BlinnPhong, Brdf, ExactNormalizedBlinnPhong, Lambert, NormalizedBlinnPhong, NormalizedPhong,
    Phong, blinn_to_phong_exponent, directional_albedo, phong_to_blinn_exponent,
};
pub use light::{Attenuation, Light, Spot};
/// The whole of lumen-math (vectors, colours, meshes).
pub use lumen_math as math;
/// The lumen-math types in this crate's signatures, re-exported so that a
/// user depending only on lumen-light can name them.
pub use lumen_math::{Color, Degrees, Mat3, Mat4, Radians, Vec3, Vec4};
pub use material::{Facing, Material, Materials};
pub use model::{LightModel, SpecularModel, Viewer};
pub use pbr::{MetallicRoughness, PbrLights};
pub use pow::pow;
pub use pow_llvmpipe::pow_llvmpipe;
pub use shade::{
    LightTerms, MAX_LIGHTS, PreparedLight, PreparedLights, ShadeTerms, scene_color, shade,
    shade_terms,
};
pub use simd::SoaLights;
pub use spot::PreparedSpot;
