//! Vector maths, colours, normals and triangle meshes for lumen.
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! the bottom rung: every other crate builds on it, and it depends on none of them.
//!
//! This is the lowest crate of the lumen workspace: every other crate builds
//! on its types. It re-exports [`glam`]'s vectors and matrices and adds what
//! the lecture on light and matter needs: linear RGB [`Color`]s with sRGB and
//! 8-bit conversion, homogeneous points and directions ([`Homogeneous`]), the
//! reflection and halfway vectors ([`reflect`], [`halfway`]), barycentric
//! coordinates, planes and face normals; and the normals that Gouraud and
//! Phong shading interpolate:
//!
//! - [`Mesh`], an indexed triangle mesh, with vertex normals averaged from
//!   face normals ([`NormalWeighting`]: the lecture's uniform
//!   `N_v = sum N_i / |sum N_i|`, area- or angle-weighted), welding across
//!   split seams and a crease angle ([`NormalOptions`]), flat shading,
//!   validation ([`MeshError`]), transforms and bounds ([`Aabb`]);
//! - the normal matrix, the inverse transpose of the model matrix's 3x3
//!   ([`normal_matrix`], [`transform_normal`]);
//! - normals of implicit surfaces `f(p) = 0` as the normalised gradient
//!   ([`sphere_normal`], [`gradient_normal`]);
//! - angles with their unit in the type ([`Degrees`], [`Radians`]);
//! - procedural meshes with exact normals ([`uv_sphere`], [`icosphere`],
//!   [`plane_grid`], [`cube`], [`cylinder`], [`torus`]), the first three
//!   identical to glref's `mkmesh.py` output.
//!
//! It does no rendering and no lighting: those are `lumen-raster` and
//! `lumen-light`.
//!
//! Conventions: right-handed coordinates; triangles wound counter-clockwise
//! seen from the front (OpenGL and glTF), so the face normal
//! `(p1 - p0) x (p2 - p0)` points out of the front face; colours are linear.
//! Where a normal cannot be defined (a degenerate triangle, a vertex no
//! triangle contributes to), meshes use [`Mesh::FALLBACK_NORMAL`] (`+Z`) and
//! the free functions return the zero vector or `None`; no normalisation
//! produces NaN from finite input.
//!
//! ```
//! use lumen_math::{
//!     Color, Mat4, NormalOptions, NormalWeighting, Vec3, cube, face_normal, halfway, reflect,
//!     sphere_normal, uv_sphere,
//! };
//!
//! let n = face_normal(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
//! assert_eq!(n, Vec3::Z);
//! let l = Vec3::new(1.0, 0.0, 1.0).normalize();
//! let r = reflect(l, n); // r = 2 (n.l) n - l
//! assert!((r - Vec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-6);
//! let h = halfway(l, Vec3::Z); // (l + v) / |l + v|
//! assert!(h.dot(n) > 0.9);
//! assert_eq!(Color::new(0.5, 1.0, 2.0).to_rgb8(), [128, 255, 255]);
//!
//! // Vertex normals by averaging face normals approximate the sphere's
//! // exact normals n = p (the gradient of f(p) = p.p - 1, normalised).
//! let mut sphere = uv_sphere(32, 16);
//! let exact = sphere.normals.take().unwrap();
//! // The seam is duplicated: weld so normals average across it.
//! sphere.compute_normals(&NormalOptions::new(NormalWeighting::Angle).welded(1e-6));
//! for (n, e) in sphere.normals.as_ref().unwrap().iter().zip(&exact) {
//!     assert!(n.dot(*e) > 0.999);
//! }
//! assert!((sphere_normal(Vec3::new(0.0, 2.0, 0.0)) - Vec3::Y).length() < 1e-6);
//!
//! // Normals transform by the inverse transpose; a mirror flips the winding.
//! let mirror = Mat4::from_scale(Vec3::new(-2.0, 1.0, 1.0));
//! let mut cube = cube();
//! cube.transform(&mirror);
//! assert_eq!(cube.validate(), Ok(()));
//! for (t, f) in cube.face_normals().iter().enumerate() {
//!     let [a, _, _] = cube.triangle(t);
//!     assert_eq!(*f, cube.normals.as_ref().unwrap()[a as usize]);
//! }
//! ```
//!
//! # Features
//!
//! - `std` (default): the standard library. Without it the crate is
//!   `no_std` (it needs `alloc`), takes its float functions from the libm
//!   crate (feature `libm`, required then) and has no `budget` module;
//!   hash maps become B-tree maps (the same results: they are only looked
//!   up, never iterated). CI builds it so for `thumbv7em-none-eabihf`.
//! - `libm`: the float functions (`sqrt`, `sin`, `cos`, ...) of the libm
//!   crate where `std` is off (the trait `float::Float`). With `std` on,
//!   std's functions are used and it only adds the `float` module.
//! - `serde`: `Serialize`/`Deserialize` for the value types (with serde's
//!   std: not for `no_std` builds).

// Unit tests link std (the test harness needs it).
#![cfg_attr(not(any(feature = "std", test)), no_std)]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!(
    "lumen-math needs its `std` feature (the default) or, for `no_std` targets, its `libm` feature"
);

extern crate alloc;

mod angle;
#[cfg(feature = "std")]
pub mod budget;
mod color;
#[cfg(feature = "libm")]
pub mod float;
mod implicit;
mod map;
mod mesh;
mod normal;
mod procedural;
mod vector;

pub use angle::{Degrees, Radians};
pub use color::{Color, clamp01, linear_to_srgb, quantize, srgb_to_linear};
pub use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};
pub use implicit::{DEFAULT_STEP, gradient, gradient_normal, sphere_normal};
pub use mesh::{Aabb, Mesh, MeshError, NormalOptions, NormalWeighting};
pub use normal::{cofactor, flips_winding, normal_matrix, transform_normal};
pub use procedural::{
    MAX_TRIANGLES, cube, cylinder, icosphere, icosphere_with_radius, plane_grid, torus, uv_sphere,
    uv_sphere_with_radius,
};
pub use vector::{
    Homogeneous, Plane, barycentric, face_normal, face_normal_unnormalized, halfway, normalize_or,
    reflect, try_normalize,
};

/// The `glam` crate lumen is built on, re-exported so that users need not
/// match versions.
pub use glam;
