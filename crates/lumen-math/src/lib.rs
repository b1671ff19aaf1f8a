//! Vector maths, colours, normals and triangle meshes for lumen.
//!
//! This is the lowest crate of the lumen workspace: every other crate builds
//! on its types. It re-exports [`glam`]'s vectors and matrices and adds what
//! the lecture on light and matter needs: linear RGB [`Color`]s with sRGB and
//! 8-bit conversion, homogeneous points and directions ([`Homogeneous`]), the
//! reflection and halfway vectors ([`reflect`], [`halfway`]), barycentric
//! coordinates, planes and face normals.
//!
//! Conventions: right-handed coordinates; triangles wound counter-clockwise
//! seen from the front (OpenGL and glTF), so the face normal
//! `(p1 - p0) x (p2 - p0)` points out of the front face; colours are linear.
//!
//! ```
//! use lumen_math::{Color, Vec3, face_normal, halfway, reflect};
//!
//! let n = face_normal(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
//! assert_eq!(n, Vec3::Z);
//! let l = Vec3::new(1.0, 0.0, 1.0).normalize();
//! let r = reflect(l, n); // r = 2 (n.l) n - l
//! assert!((r - Vec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-6);
//! let h = halfway(l, Vec3::Z); // (l + v) / |l + v|
//! assert!(h.dot(n) > 0.9);
//! assert_eq!(Color::new(0.5, 1.0, 2.0).to_rgb8(), [128, 255, 255]);
//! ```

mod color;
mod mesh;
mod vector;

pub use mesh::Mesh;
pub use color::{Color, clamp01, linear_to_srgb, quantize, srgb_to_linear};
pub use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};
pub use vector::{
    Homogeneous, Plane, barycentric, face_normal, face_normal_unnormalized, halfway,
    normalize_or, reflect,
};

/// The `glam` crate lumen is built on, re-exported so that users need not
/// match versions.
pub use glam;
