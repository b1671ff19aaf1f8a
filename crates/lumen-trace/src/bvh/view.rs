//! The build's tree and the binary view the wide collapse reads.

use glam::Vec3;

use super::{Aabb, BinaryBvh};

/// The build's tree, before [`super::flatten`]: what [`BinaryBvh`] stores as
/// nodes, and what the wide BVH collapses directly (`BinaryView`).
pub(crate) enum Tmp {
    Leaf {
        bb: Aabb,
        start: u32,
        count: u32,
    },
    Inner {
        bb: Aabb,
        axis: u32,
        kids: Box<(Tmp, Tmp)>,
    },
}

/// A built tree over the caller's triangles, with their indices in leaf
/// order: the binary BVH's parts before its nodes are flattened and its
/// triangles copied into leaf order (the wide BVH needs neither).
pub(crate) struct Tree<'a> {
    pub root: Option<Tmp>,
    pub input: &'a [[Vec3; 3]],
    pub ids: Vec<u32>,
}

/// A binary tree as the wide collapse reads it: each node's box, leaf
/// range and children. Implemented by [`BinaryBvh`] (node indices) and by
/// the build's [`Tree`] (so [`crate::Bvh::build`] needs no flat binary
/// nodes); the same tree gives the same answers either way.
pub(crate) trait BinaryView: Sync {
    type N: Copy + Send + Sync;
    /// The root (the tree is not empty).
    fn root(&self) -> Self::N;
    /// `(lo, hi)` of the node's box.
    fn bounds(&self, n: Self::N) -> (Vec3, Vec3);
    /// `(first triangle, count)` of a leaf, `None` for an interior node.
    fn leaf(&self, n: Self::N) -> Option<(usize, usize)>;
    /// An interior node's two children.
    fn kids(&self, n: Self::N) -> [Self::N; 2];
    /// The `k`-th triangle in leaf order and the caller's index of it.
    fn tri(&self, k: usize) -> ([Vec3; 3], u32);
    /// The number of triangles in the leaves.
    fn tri_count(&self) -> usize;
}

impl BinaryView for &BinaryBvh {
    type N = usize;
    fn root(&self) -> usize {
        0
    }
    fn bounds(&self, n: usize) -> (Vec3, Vec3) {
        (self.nodes[n].lo, self.nodes[n].hi)
    }
    fn leaf(&self, n: usize) -> Option<(usize, usize)> {
        let node = &self.nodes[n];
        (node.count() > 0).then_some((node.a as usize, node.count() as usize))
    }
    fn kids(&self, n: usize) -> [usize; 2] {
        [n + 1, self.nodes[n].a as usize]
    }
    fn tri(&self, k: usize) -> ([Vec3; 3], u32) {
        (self.tris[k], self.ids[k])
    }
    fn tri_count(&self) -> usize {
        self.ids.len()
    }
}

impl<'a> BinaryView for &'a Tree<'_> {
    type N = &'a Tmp;
    fn root(&self) -> &'a Tmp {
        self.root.as_ref().expect("a non-empty tree")
    }
    fn bounds(&self, n: &'a Tmp) -> (Vec3, Vec3) {
        // Moved outward as the flat binary nodes are (`widened`), so that
        // both views collapse into the same wide tree.
        let (Tmp::Leaf { bb, .. } | Tmp::Inner { bb, .. }) = n;
        crate::bvh::widened(bb.lo3(), bb.hi3())
    }
    fn leaf(&self, n: &'a Tmp) -> Option<(usize, usize)> {
        match n {
            Tmp::Leaf { start, count, .. } => Some((*start as usize, *count as usize)),
            Tmp::Inner { .. } => None,
        }
    }
    fn kids(&self, n: &'a Tmp) -> [&'a Tmp; 2] {
        match n {
            Tmp::Inner { kids, .. } => [&kids.0, &kids.1],
            Tmp::Leaf { .. } => unreachable!("kids of a leaf"),
        }
    }
    fn tri(&self, k: usize) -> ([Vec3; 3], u32) {
        let id = self.ids[k];
        (self.input[id as usize], id)
    }
    fn tri_count(&self) -> usize {
        self.ids.len()
    }
}
