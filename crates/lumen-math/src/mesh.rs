//! Indexed triangle meshes: validation, face and vertex normals (uniform,
//! area- and angle-weighted), welding, crease angles, flat shading,
//! transforms and bounds.

use crate::Color;
use crate::map::FastMap;
use crate::normal::{flips_winding, normal_matrix, transform_normal};
use alloc::vec;
use alloc::vec::Vec;
use core::fmt;
use glam::{Mat4, Vec2, Vec3};
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use crate::float::Float as _;

/// An indexed triangle mesh.
///
/// Triangle `t` is `indices[3t..3t+3]`, wound counter-clockwise seen from the
/// front, so its face normal `(p1 - p0) x (p2 - p0)` points out of the front
/// face. Attribute arrays other than `positions` are optional; when present
/// each has exactly one entry per position (see [`Mesh::validate`]).
///
/// # Invalid meshes
///
/// The fields are public, so a mesh may break these rules. No method panics
/// on such a mesh (except [`Mesh::triangle`] with an out-of-range triangle
/// number, like slice indexing): trailing indices that do not make a whole
/// triangle are ignored, a triangle with an index out of range is treated as
/// degenerate (it contributes no normal, and the methods that build a new
/// mesh drop it), and the methods that build a new mesh or add vertices drop
/// an optional attribute whose length differs from the number of positions.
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

/// Why a [`Mesh`] is invalid (see [`Mesh::validate`]).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum MeshError {
    /// An optional attribute does not have one entry per position.
    AttributeLength {
        /// `"normals"`, `"colors"` or `"uvs"`.
        attribute: &'static str,
        /// The number of positions.
        expected: usize,
        /// The attribute's length.
        found: usize,
    },
    /// The number of indices is not a multiple of three.
    IndexCount {
        /// The number of indices.
        count: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle number.
        triangle: usize,
        /// The offending index.
        index: u32,
        /// The number of vertices.
        vertex_count: usize,
    },
    /// A position has a NaN or infinite coordinate.
    NonFinitePosition {
        /// The vertex number.
        vertex: usize,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::AttributeLength {
                attribute,
                expected,
                found,
            } => write!(
                f,
                "mesh has {found} {attribute} but {expected} positions (one each expected)"
            ),
            Self::IndexCount { count } => {
                write!(f, "mesh has {count} indices, not a multiple of 3")
            }
            Self::IndexOutOfRange {
                triangle,
                index,
                vertex_count,
            } => write!(
                f,
                "triangle {triangle} refers to vertex {index} but the mesh has {vertex_count} vertices"
            ),
            Self::NonFinitePosition { vertex } => {
                write!(f, "position of vertex {vertex} is not finite")
            }
        }
    }
}

impl core::error::Error for MeshError {}

/// How the face normals around a vertex are weighted when they are averaged
/// into a vertex normal (see [`Mesh::compute_vertex_normals`]).
///
/// In each case `N_i` is the unit face normal of the `i`-th triangle around
/// the vertex and the sum is normalised; degenerate triangles (zero area, or
/// non-finite positions) contribute nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum NormalWeighting {
    /// The lecture's formula for Gouraud shading:
    /// `N_v = sum N_i / |sum N_i|`. Every face counts the same, so a fan of
    /// many thin triangles outweighs one big one.
    #[default]
    Uniform,
    /// Area-weighted: `N_v = sum A_i N_i / |sum A_i N_i|` with `A_i` the
    /// triangle's area, i.e. the sum of the unnormalised cross products
    /// `(p1 - p0) x (p2 - p0)` (whose length is `2 A_i`). This is what
    /// glref's `mkmesh.py` uses for glTF meshes without normals.
    Area,
    /// Angle-weighted (Thürmer and Wüthrich):
    /// `N_v = sum a_i N_i / |sum a_i N_i|` with `a_i` the triangle's interior
    /// angle at the vertex. Independent of how the surface around the vertex
    /// is split into triangles.
    Angle,
}

/// Options of [`Mesh::compute_normals`]: weighting, welding and crease angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct NormalOptions {
    /// How face normals are weighted.
    pub weighting: NormalWeighting,
    /// When `Some(epsilon)`, vertices whose positions are within `epsilon`
    /// of each other (see [`Mesh::position_groups`]) average their face
    /// normals together, so that normals are continuous across seams where
    /// vertices were split (for UVs, say). The vertices themselves are kept.
    pub weld_epsilon: Option<f32>,
    /// When `Some(angle)` (radians), faces around a vertex whose normals
    /// differ by more than `angle` are not averaged: the edge between them
    /// stays hard, and the vertex is split into one copy per smooth group.
    pub crease_angle: Option<f32>,
}

impl NormalOptions {
    /// Options with the given weighting, no welding and no crease angle.
    #[must_use]
    pub const fn new(weighting: NormalWeighting) -> Self {
        Self {
            weighting,
            weld_epsilon: None,
            crease_angle: None,
        }
    }

    /// The same options, welding positions within `epsilon`.
    #[must_use]
    pub const fn welded(mut self, epsilon: f32) -> Self {
        self.weld_epsilon = Some(epsilon);
        self
    }

    /// The same options, with a crease angle in radians.
    #[must_use]
    pub const fn with_crease_angle(mut self, radians: f32) -> Self {
        self.crease_angle = Some(radians);
        self
    }
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest coordinates.
    pub min: Vec3,
    /// The largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The box's centre `(min + max) / 2`.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The box's extent `max - min`.
    #[must_use]
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// True when `p` is inside the box or on its boundary.
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// The unit normal of a triangle and the weights of its three corners, or
/// `None` for a degenerate triangle (zero area or non-finite positions).
#[inline]
fn face_contribution(p: [Vec3; 3], weighting: NormalWeighting) -> Option<(Vec3, [f32; 3])> {
    let (e01, e02) = (p[1] - p[0], p[2] - p[0]);
    let cross = e01.cross(e02);
    let l2 = cross.length_squared();
    let (a, b, n, len, scale) = if (1e-30..=1e30).contains(&l2) {
        let len = l2.sqrt();
        (e01, e02, cross * len.recip(), len, 1.0)
    } else {
        // Scale the edges to a largest component of 1 so that the cross
        // product neither underflows (tiny triangles) nor overflows (huge).
        let scale = e01.abs().max(e02.abs()).max_element();
        if !(scale > 0.0 && scale.is_finite()) {
            return None;
        }
        let (a, b) = (e01 / scale, e02 / scale);
        let cross = a.cross(b);
        (a, b, crate::try_normalize(cross)?, cross.length(), scale)
    };
    let w = match weighting {
        NormalWeighting::Uniform => [1.0; 3],
        // Saturate: an infinite weight times a zero component would be NaN.
        NormalWeighting::Area => [(0.5 * len * scale * scale).min(f32::MAX); 3],
        NormalWeighting::Angle => {
            // |a x b| is the same at every corner (twice the area), so each
            // interior angle is atan2(|a x b|, a.b) with that corner's edges.
            let c = b - a;
            [
                len.atan2(a.dot(b)),
                len.atan2(-a.dot(c)),
                len.atan2(b.dot(c)),
            ]
        }
    };
    Some((n, w))
}

/// `-0.0` and `0.0` compare equal but differ in bits; map both to `+0.0`.
#[inline]
fn canonical_bits(v: f32) -> u32 {
    (v + 0.0).to_bits()
}

const NONE: u32 = u32::MAX;

/// The entries of an optional attribute at the given vertices.
fn gather<T: Copy>(a: Option<&[T]>, at: impl Iterator<Item = usize>) -> Option<Vec<T>> {
    a.map(|a| at.map(|i| a[i]).collect())
}

impl Mesh {
    /// The normal given to a vertex that no valid triangle contributes to
    /// (unreferenced, or only in degenerate triangles), and to degenerate
    /// triangles by [`Mesh::flat_shaded`]: `+Z`. Never NaN.
    pub const FALLBACK_NORMAL: Vec3 = Vec3::Z;

    /// A mesh with positions and indices and no other attributes.
    #[must_use]
    pub fn new(positions: Vec<Vec3>, indices: Vec<u32>) -> Self {
        Self {
            positions,
            indices,
            ..Self::default()
        }
    }

    /// The number of vertices (positions).
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The number of triangles, `indices.len() / 3` (trailing indices that
    /// do not make a whole triangle are not counted).
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The three vertex indices of triangle `t`.
    ///
    /// # Panics
    ///
    /// When `t >= triangle_count()`, like slice indexing; see
    /// [`Mesh::get_triangle`] for the checked variant.
    #[must_use]
    pub fn triangle(&self, t: usize) -> [u32; 3] {
        let i = &self.indices[3 * t..3 * t + 3];
        [i[0], i[1], i[2]]
    }

    /// The three vertex indices of triangle `t`, or `None` when there is no
    /// such triangle.
    #[must_use]
    pub fn get_triangle(&self, t: usize) -> Option<[u32; 3]> {
        (t < self.triangle_count()).then(|| self.triangle(t))
    }

    /// The triangles' vertex indices, in order.
    pub fn triangles(&self) -> impl ExactSizeIterator<Item = [u32; 3]> + '_ {
        self.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]])
    }

    /// The positions of triangle `t`'s corners, or `None` when an index is
    /// out of range.
    fn corner_positions(&self, tri: [u32; 3]) -> Option<[Vec3; 3]> {
        let p = &self.positions;
        Some([
            *p.get(tri[0] as usize)?,
            *p.get(tri[1] as usize)?,
            *p.get(tri[2] as usize)?,
        ])
    }

    /// Checks the mesh: each optional attribute has one entry per position,
    /// the number of indices is a multiple of 3, every index is in range and
    /// every position is finite. Reports the first problem found, in that
    /// order. Degenerate (zero-area) triangles are valid.
    ///
    /// # Errors
    ///
    /// The [`MeshError`] describing the first problem.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        let lengths = [
            ("normals", self.normals.as_ref().map(Vec::len)),
            ("colors", self.colors.as_ref().map(Vec::len)),
            ("uvs", self.uvs.as_ref().map(Vec::len)),
        ];
        for (attribute, len) in lengths {
            if let Some(found) = len
                && found != n
            {
                return Err(MeshError::AttributeLength {
                    attribute,
                    expected: n,
                    found,
                });
            }
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::IndexCount {
                count: self.indices.len(),
            });
        }
        if let Some(k) = self.indices.iter().position(|&i| i as usize >= n) {
            return Err(MeshError::IndexOutOfRange {
                triangle: k / 3,
                index: self.indices[k],
                vertex_count: n,
            });
        }
        if let Some(vertex) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinitePosition { vertex });
        }
        Ok(())
    }

    /// The unit face normal of each triangle, `(p1 - p0) x (p2 - p0)`
    /// normalised (counter-clockwise = front).
    ///
    /// A degenerate triangle (zero area, a non-finite position or an index
    /// out of range) has no normal and gets the zero vector, so that it
    /// contributes nothing when summed.
    #[must_use]
    pub fn face_normals(&self) -> Vec<Vec3> {
        self.triangles()
            .map(|t| {
                self.corner_positions(t)
                    .and_then(|p| face_contribution(p, NormalWeighting::Uniform))
                    .map_or(Vec3::ZERO, |(n, _)| n)
            })
            .collect()
    }

    /// Sets `normals` to vertex normals made by averaging the face normals of
    /// the triangles that share each vertex (by index), weighted as
    /// `weighting` says; with [`NormalWeighting::Uniform`] this is the
    /// lecture's `N_v = sum N_i / |sum N_i|`.
    ///
    /// Degenerate triangles contribute nothing; a vertex with no valid
    /// contribution (unreferenced, only in degenerate triangles, or whose
    /// contributions cancel) gets [`Mesh::FALLBACK_NORMAL`]. Every normal is
    /// unit length, never NaN. Vertices split along a seam (same position,
    /// different index) are averaged separately; use
    /// [`Mesh::compute_normals`] with [`NormalOptions::welded`] to average
    /// across seams, or with a crease angle to keep hard edges hard.
    pub fn compute_vertex_normals(&mut self, weighting: NormalWeighting) {
        self.compute_normals(&NormalOptions::new(weighting));
    }

    /// Sets `normals` to vertex normals as [`Mesh::compute_vertex_normals`]
    /// does, with welding and a crease angle as `options` says.
    ///
    /// - With `weld_epsilon`, the sum for a vertex runs over the triangles
    ///   around every vertex in its position group ([`Mesh::position_groups`]),
    ///   and all vertices of a group get the same normal (within a smooth
    ///   group, see below). Vertices, indices and other attributes are kept.
    /// - With `crease_angle = a`, the triangles around a vertex (or position
    ///   group) are split into smooth groups: two triangles are in the same
    ///   group when their face normals `N_i`, `N_j` satisfy
    ///   `N_i . N_j >= cos a`, and groups are closed under that relation
    ///   (transitively). Each smooth group is averaged on its own, and a
    ///   vertex used by several smooth groups is duplicated (all attributes
    ///   copied, new vertices appended after the existing ones) so that each
    ///   copy carries its group's normal: hard edges stay hard. Degenerate
    ///   triangles join the first smooth group of the vertex and never cause
    ///   a split. A NaN angle means no creases; the angle is clamped to
    ///   `[0, pi]`, and `pi` also means no creases. Around a vertex shared by
    ///   more than 4096 triangle corners the grouping compares each triangle
    ///   only with the first triangle of each group, to bound the work.
    pub fn compute_normals(&mut self, options: &NormalOptions) {
        let n = self.positions.len();
        let groups: Option<Vec<u32>> = options.weld_epsilon.map(|e| self.position_groups(e));
        let crease_cos = options
            .crease_angle
            .filter(|a| !a.is_nan())
            .map(|a| a.clamp(0.0, core::f32::consts::PI))
            .filter(|&a| a < core::f32::consts::PI)
            .map(f32::cos);
        if let Some(cos) = crease_cos {
            self.creased_normals(options.weighting, groups.as_deref(), cos);
            return;
        }
        let mut sum = vec![Vec3::ZERO; n];
        let group_of = |v: u32| match &groups {
            Some(g) => g[v as usize] as usize,
            None => v as usize,
        };
        for t in 0..self.triangle_count() {
            let tri = self.triangle(t);
            let Some(p) = self.corner_positions(tri) else {
                continue;
            };
            if let Some((nf, w)) = face_contribution(p, options.weighting) {
                for k in 0..3 {
                    sum[group_of(tri[k])] += w[k] * nf;
                }
            }
        }
        let normals = (0..n)
            .map(|v| crate::try_normalize(sum[group_of(v as u32)]).unwrap_or(Self::FALLBACK_NORMAL))
            .collect();
        self.normals = Some(normals);
    }

    /// The crease-angle path of [`Mesh::compute_normals`].
    fn creased_normals(&mut self, weighting: NormalWeighting, groups: Option<&[u32]>, cos: f32) {
        const EXACT_LIMIT: usize = 4096;
        self.drop_mismatched_attributes();
        let n = self.positions.len();
        let tcount = self.triangle_count();
        let group_of = |v: u32| groups.map_or(v as usize, |g| g[v as usize] as usize);
        // Face normals and corner weights; `None` for out-of-range triangles.
        let mut faces: Vec<Option<(Vec3, [f32; 3])>> = Vec::with_capacity(tcount);
        let mut in_range = vec![false; tcount];
        for (t, flag) in in_range.iter_mut().enumerate() {
            let p = self.corner_positions(self.triangle(t));
            *flag = p.is_some();
            faces.push(p.and_then(|p| face_contribution(p, weighting)));
        }
        // Corners of each position group (compressed rows).
        let mut start = vec![0usize; n + 1];
        for (c, &v) in self.indices[..3 * tcount].iter().enumerate() {
            if in_range[c / 3] {
                start[group_of(v) + 1] += 1;
            }
        }
        for g in 0..n {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut corners = vec![0u32; start[n]];
        for (c, &v) in self.indices[..3 * tcount].iter().enumerate() {
            if in_range[c / 3] {
                let g = group_of(v);
                corners[fill[g]] = c as u32;
                fill[g] += 1;
            }
        }
        drop(fill);
        // Smooth groups: `cluster[c]` is a slot in `sums`, unique per group.
        let mut cluster = vec![NONE; 3 * tcount];
        let mut sums = vec![Vec3::ZERO; corners.len()];
        let mut parent: Vec<u32> = Vec::new();
        let mut local: Vec<Option<Vec3>> = Vec::new();
        for g in 0..n {
            let list = &corners[start[g]..start[g + 1]];
            if list.is_empty() {
                continue;
            }
            let normal_of = |c: u32| faces[c as usize / 3].map(|(nf, _)| nf);
            parent.clear();
            parent.extend(0..list.len() as u32);
            let find = |parent: &mut Vec<u32>, mut i: u32| {
                while parent[i as usize] != i {
                    let up = parent[parent[i as usize] as usize];
                    parent[i as usize] = up;
                    i = up;
                }
                i
            };
            let mut seeds: Vec<(u32, Vec3)> = Vec::new();
            local.clear();
            local.extend(list.iter().map(|&c| normal_of(c)));
            for (i, ni) in local.iter().enumerate() {
                let Some(ni) = *ni else {
                    continue;
                };
                if list.len() <= EXACT_LIMIT {
                    for (j, nj) in local[..i].iter().enumerate() {
                        if let Some(nj) = *nj
                            && ni.dot(nj) >= cos
                        {
                            let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j as u32));
                            if a != b {
                                parent[a.max(b) as usize] = a.min(b);
                            }
                        }
                    }
                } else if let Some(&(s, _)) = seeds.iter().find(|(_, ns)| ni.dot(*ns) >= cos) {
                    parent[i] = s;
                } else {
                    seeds.push((i as u32, ni));
                }
            }
            let first_valid = local.iter().position(Option::is_some);
            let fallback_root = first_valid.map_or(0, |i| find(&mut parent, i as u32));
            for (i, &c) in list.iter().enumerate() {
                let root = match faces[c as usize / 3] {
                    Some((nf, w)) => {
                        let r = find(&mut parent, i as u32);
                        sums[start[g] + r as usize] += w[c as usize % 3] * nf;
                        r
                    }
                    None => fallback_root,
                };
                cluster[c as usize] = (start[g] + root as usize) as u32;
            }
        }
        // Assign corners to vertices, splitting a vertex used by several
        // smooth groups.
        let mut normals = vec![Self::FALLBACK_NORMAL; n];
        let mut owner = vec![NONE; n];
        let mut copies: FastMap<(u32, u32), u32> = FastMap::default();
        for (c, &k) in cluster.iter().enumerate() {
            if k == NONE {
                continue;
            }
            let v = self.indices[c];
            let nc = crate::try_normalize(sums[k as usize]).unwrap_or(Self::FALLBACK_NORMAL);
            if owner[v as usize] == NONE {
                owner[v as usize] = k;
                normals[v as usize] = nc;
            } else if owner[v as usize] != k {
                if let Some(&copy) = copies.get(&(v, k)) {
                    self.indices[c] = copy;
                } else if let Ok(copy) = u32::try_from(self.positions.len())
                    && copy != NONE
                {
                    self.push_copy(v as usize);
                    normals.push(nc);
                    copies.insert((v, k), copy);
                    self.indices[c] = copy;
                }
            }
        }
        self.normals = Some(normals);
    }

    /// Appends a copy of vertex `v`'s position, colour and UV (not normal).
    fn push_copy(&mut self, v: usize) {
        self.positions.push(self.positions[v]);
        if let Some(c) = &mut self.colors {
            c.push(c[v]);
        }
        if let Some(uv) = &mut self.uvs {
            uv.push(uv[v]);
        }
    }

    /// Removes optional attributes whose length differs from the number of
    /// positions.
    fn drop_mismatched_attributes(&mut self) {
        let n = self.positions.len();
        if self.normals.as_ref().is_some_and(|a| a.len() != n) {
            self.normals = None;
        }
        if self.colors.as_ref().is_some_and(|a| a.len() != n) {
            self.colors = None;
        }
        if self.uvs.as_ref().is_some_and(|a| a.len() != n) {
            self.uvs = None;
        }
    }

    /// The position group of every vertex: `groups[v]` is the smallest-index
    /// vertex (in order of first appearance) whose position is within
    /// `epsilon` of `v`'s (Euclidean distance `<= epsilon`), or `v` itself.
    ///
    /// `epsilon` that is not finite and positive means exact equality of
    /// positions (with `-0.0 == 0.0`). Vertices with non-finite positions
    /// are never grouped with others. With `epsilon > 0` the grouping is
    /// greedy: each vertex joins the first earlier group representative
    /// within `epsilon`, so a chain of points each within `epsilon` of the
    /// next may form several groups. Expected time linear in the number of
    /// vertices (a hash grid of cell size `8 epsilon`).
    #[must_use]
    pub fn position_groups(&self, epsilon: f32) -> Vec<u32> {
        let n = self.positions.len();
        let mut rep = Vec::with_capacity(n);
        if !(epsilon.is_finite() && epsilon > 0.0) {
            let mut map: FastMap<[u32; 3], u32> = crate::map::with_capacity(n);
            for (i, p) in self.positions.iter().enumerate() {
                let i = i as u32;
                if !p.is_finite() {
                    rep.push(i);
                    continue;
                }
                let key = [
                    canonical_bits(p.x),
                    canonical_bits(p.y),
                    canonical_bits(p.z),
                ];
                rep.push(*map.entry(key).or_insert(i));
            }
            return rep;
        }
        // Cells of 8 epsilon: the epsilon-ball around a point overlaps one
        // cell per axis with probability 3/4, so about 2 cells are searched.
        let cell_size = 8.0 * f64::from(epsilon);
        let eps2 = epsilon * epsilon;
        // Float-to-int casts saturate, so huge coordinates stay defined.
        let cell = |x: f32, d: f64| ((f64::from(x) + d) / cell_size).floor() as i64;
        let e = f64::from(epsilon);
        // Each cell holds the first representative in it; `next` chains the
        // others (no allocation per cell).
        let mut grid: FastMap<[i64; 3], u32> = crate::map::with_capacity(n);
        let mut next = vec![NONE; n];
        for (i, &p) in self.positions.iter().enumerate() {
            let i = i as u32;
            if !p.is_finite() {
                rep.push(i);
                continue;
            }
            let (lo, hi) = (
                [cell(p.x, -e), cell(p.y, -e), cell(p.z, -e)],
                [cell(p.x, e), cell(p.y, e), cell(p.z, e)],
            );
            let mut best = NONE;
            for cx in lo[0]..=hi[0] {
                for cy in lo[1]..=hi[1] {
                    for cz in lo[2]..=hi[2] {
                        let mut r = grid.get(&[cx, cy, cz]).copied().unwrap_or(NONE);
                        while r != NONE {
                            if r < best && (self.positions[r as usize] - p).length_squared() <= eps2
                            {
                                best = r;
                            }
                            r = next[r as usize];
                        }
                    }
                }
            }
            let c = [cell(p.x, 0.0), cell(p.y, 0.0), cell(p.z, 0.0)];
            if best == NONE {
                if let Some(head) = grid.insert(c, i) {
                    next[i as usize] = head;
                }
                rep.push(i);
            } else {
                rep.push(best);
            }
        }
        rep
    }

    /// A copy of the mesh with vertices whose positions are within `epsilon`
    /// merged (see [`Mesh::position_groups`]; `epsilon = 0` merges exactly
    /// equal positions).
    ///
    /// Each merged vertex keeps the attributes (normal, colour, UV) of the
    /// first vertex of its group, so attribute seams (UVs at a sphere's seam)
    /// are lost: to average normals across seams while keeping UVs, use
    /// [`Mesh::compute_normals`] with [`NormalOptions::welded`] instead.
    /// Vertices keep their order of first appearance; unreferenced vertices
    /// are kept. Triangles that collapse (two corners merged) or have an
    /// index out of range are removed.
    #[must_use]
    pub fn weld(&self, epsilon: f32) -> Mesh {
        let mut src = self.clone();
        src.drop_mismatched_attributes();
        let groups = src.position_groups(epsilon);
        let mut remap = vec![NONE; groups.len()];
        let mut kept = Vec::new();
        for (v, &g) in groups.iter().enumerate() {
            if g as usize == v {
                remap[v] = kept.len() as u32;
                kept.push(v);
            }
        }
        let mut out = Mesh {
            positions: kept.iter().map(|&v| src.positions[v]).collect(),
            normals: gather(src.normals.as_deref(), kept.iter().copied()),
            colors: gather(src.colors.as_deref(), kept.iter().copied()),
            uvs: gather(src.uvs.as_deref(), kept.iter().copied()),
            indices: Vec::with_capacity(src.indices.len()),
        };
        for tri in src.triangles() {
            if tri.iter().any(|&i| i as usize >= groups.len()) {
                continue;
            }
            let t = tri.map(|i| remap[groups[i as usize] as usize]);
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                out.indices.extend_from_slice(&t);
            }
        }
        out
    }

    /// A flat-shaded copy: every triangle gets three vertices of its own
    /// (positions, colours and UVs copied) whose normals are its face normal,
    /// so lighting is constant across each face whatever the interpolation.
    ///
    /// Has `3 * triangle_count()` vertices and indices `0, 1, 2, ...`. A
    /// degenerate triangle gets [`Mesh::FALLBACK_NORMAL`]; a triangle with an
    /// index out of range is removed.
    #[must_use]
    pub fn flat_shaded(&self) -> Mesh {
        let mut src = self.clone();
        src.drop_mismatched_attributes();
        let tris: Vec<[u32; 3]> = src
            .triangles()
            .filter(|t| src.corner_positions(*t).is_some())
            .collect();
        let corners = || tris.iter().flat_map(|t| t.iter().map(|&i| i as usize));
        let normals = tris
            .iter()
            .flat_map(|&t| {
                let n = src
                    .corner_positions(t)
                    .and_then(|p| face_contribution(p, NormalWeighting::Uniform))
                    .map_or(Self::FALLBACK_NORMAL, |(n, _)| n);
                [n; 3]
            })
            .collect();
        Mesh {
            positions: corners().map(|i| src.positions[i]).collect(),
            normals: Some(normals),
            colors: gather(src.colors.as_deref(), corners()),
            uvs: gather(src.uvs.as_deref(), corners()),
            indices: (0..3 * tris.len() as u32).collect(),
        }
    }

    /// Transforms the mesh by the model matrix `m` in place.
    ///
    /// Positions become `m p` (an affine transform: `p` is `(x, y, z, 1)` and
    /// the bottom row of `m` is ignored). Normals become `N n / |N n|` with
    /// `N` the inverse transpose of `m`'s 3x3 ([`normal_matrix`], which also
    /// says what happens for a singular `m`); a normal that `N` annihilates
    /// becomes [`Mesh::FALLBACK_NORMAL`]. When `m` mirrors space (negative
    /// determinant, [`flips_winding`]) the second and third index of every
    /// triangle are swapped, so counter-clockwise stays the front and face
    /// normals computed from the new positions agree with the transformed
    /// normals.
    pub fn transform(&mut self, m: &Mat4) {
        for p in &mut self.positions {
            *p = m.transform_point3(*p);
        }
        if let Some(normals) = &mut self.normals {
            let nm = normal_matrix(m);
            for n in normals {
                let t = transform_normal(&nm, *n);
                *n = if t == Vec3::ZERO {
                    Self::FALLBACK_NORMAL
                } else {
                    t
                };
            }
        }
        if flips_winding(m) {
            self.flip_winding();
        }
    }

    /// A transformed copy; see [`Mesh::transform`].
    #[must_use]
    pub fn transformed(&self, m: &Mat4) -> Mesh {
        let mut out = self.clone();
        out.transform(m);
        out
    }

    /// Reverses the winding of every triangle (swaps its second and third
    /// index), turning front faces into back faces. Normals are not changed.
    pub fn flip_winding(&mut self) {
        for t in self.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }

    /// The axis-aligned bounding box of the finite positions (referenced or
    /// not), or `None` when there are none.
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        let mut it = self.positions.iter().filter(|p| p.is_finite());
        let first = *it.next()?;
        let (min, max) = it.fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Some(Aabb { min, max })
    }
}

#[cfg(test)]
mod tests;
