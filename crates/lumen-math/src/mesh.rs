//! Indexed triangle meshes and their vertex normals.

use crate::Color;
use glam::{Vec2, Vec3};

/// An indexed triangle mesh.
///
/// Triangle `t` is `indices[3t..3t+3]`, wound counter-clockwise seen from the
/// front. Attribute arrays other than `positions` are optional; when present
/// each has exactly one entry per position (see [`Mesh::validate`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals (unit length), if any.
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex linear RGB colours, if any.
    pub colors: Option<Vec<Color>>,
    /// Per-vertex texture coordinates, if any.
    pub uvs: Option<Vec<Vec2>>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}
