//! The build's tree and the binary view the wide collapse reads.

use core::sync::atomic::AtomicU32;
use core::sync::atomic::Ordering::Relaxed;

use glam::Vec3;

use super::{Aabb, BinaryBvh};

/// A node of the build's tree, before [`super::flatten`]: what [`BinaryBvh`]
/// stores as nodes, and what the wide BVH collapses directly
/// (`BinaryView`). 48 bytes.
pub(crate) struct Tmp {
    /// The node's box moved outward ([`crate::bvh::widened`]): the box
    /// the flat binary nodes and the wide nodes store.
    pub bb: Aabb,
    /// An interior node's two children; `None` for a leaf.
    pub kids: Option<Box<(Tmp, Tmp)>>,
    /// A leaf's first triangle; an interior node's split axis (bits 30
    /// and 31) and the number of leaf blocks in its subtree (bits 0..30).
    a: u32,
    /// A leaf's triangle count; an interior node's slot for the number of
    /// wide nodes its subtree collapses into (the collapse's first pass
    /// fills it in).
    b: AtomicU32,
}

impl Tmp {
    /// A leaf of `count` triangles from `start` (leaf order) in the box
    /// `bb`.
    pub fn leaf(bb: Aabb, start: u32, count: u32) -> Self {
        Self {
            bb: bb.widened(),
            kids: None,
            a: start,
            b: AtomicU32::new(count),
        }
    }

    /// An interior node in the box `bb`, split along `axis`.
    pub fn inner(bb: Aabb, axis: u32, kids: (Tmp, Tmp)) -> Self {
        let blocks = kids.0.blocks() + kids.1.blocks();
        debug_assert!(blocks < 1 << 30);
        Self {
            bb: bb.widened(),
            kids: Some(Box::new(kids)),
            a: axis << 30 | blocks as u32,
            b: AtomicU32::new(0),
        }
    }

    /// `(first triangle, count)` of a leaf, `None` for an interior node.
    #[inline]
    pub fn range(&self) -> Option<(u32, u32)> {
        match self.kids {
            None => Some((self.a, self.b.load(Relaxed))),
            Some(_) => None,
        }
    }

    /// An interior node's split axis.
    #[inline]
    pub fn axis(&self) -> u32 {
        self.a >> 30
    }

    /// The 4-triangle blocks of the wide BVH's leaves in this subtree.
    #[inline]
    pub fn blocks(&self) -> usize {
        match self.kids {
            None => self.b.load(Relaxed).div_ceil(crate::wide::BLOCK as u32) as usize,
            Some(_) => (self.a & ((1 << 30) - 1)) as usize,
        }
    }

    /// Drops the tree, its large subtrees in parallel.
    pub fn drop_in_parallel(self) {
        let Some(kids) = self.kids else { return };
        if self.a & ((1 << 30) - 1) < DROP_PARALLEL_BLOCKS {
            return;
        }
        let (l, r) = *kids;
        crate::par::join(|| l.drop_in_parallel(), || r.drop_in_parallel());
    }
}

/// Subtrees of at least this many blocks are dropped in parallel.
const DROP_PARALLEL_BLOCKS: u32 = 1024;

/// A built tree over the caller's triangles, with their indices in leaf
/// order: the binary BVH's parts before its nodes are flattened and its
/// triangles copied into leaf order (the wide BVH needs neither).
pub(crate) struct Tree<'a> {
    pub root: Option<Tmp>,
    pub input: &'a [[Vec3; 3]],
    pub ids: Vec<u32>,
}

/// A binary tree as the wide collapse reads it: each node's box, leaf
/// range, children and size, and a slot per interior node for the
/// collapse's first pass. Implemented by [`Flat`] (a [`BinaryBvh`]'s node
/// indices) and by the build's [`Tree`] (so [`crate::Bvh::build`] needs no
/// flat binary nodes); the same tree gives the same answers either way.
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
    /// The number of 4-triangle blocks of the leaves under a node.
    fn blocks(&self, n: Self::N) -> usize;
    /// An interior node's slot for the number of wide nodes its subtree
    /// collapses into.
    fn wide(&self, n: Self::N) -> &AtomicU32;
    /// The `k`-th triangle in leaf order and the caller's index of it.
    fn tri(&self, k: usize) -> ([Vec3; 3], u32);
}

/// A [`BinaryBvh`] as the collapse reads it: its nodes, with each node's
/// block count and a wide-count slot beside them.
pub(crate) struct Flat<'a> {
    bvh: &'a BinaryBvh,
    blocks: Vec<u32>,
    wide: Vec<AtomicU32>,
}

impl<'a> Flat<'a> {
    /// The view of a non-empty `bvh`.
    pub fn new(bvh: &'a BinaryBvh) -> Self {
        // Children follow their parent (depth first), so one backward pass
        // sums the blocks.
        let mut blocks = vec![0u32; bvh.nodes.len()];
        for i in (0..bvh.nodes.len()).rev() {
            let n = &bvh.nodes[i];
            blocks[i] = if n.count() > 0 {
                n.count().div_ceil(crate::wide::BLOCK as u32)
            } else {
                blocks[i + 1] + blocks[n.a as usize]
            };
        }
        let wide = bvh.nodes.iter().map(|_| AtomicU32::new(0)).collect();
        Self { bvh, blocks, wide }
    }
}

impl BinaryView for Flat<'_> {
    type N = usize;
    fn root(&self) -> usize {
        0
    }
    fn bounds(&self, n: usize) -> (Vec3, Vec3) {
        (self.bvh.nodes[n].lo, self.bvh.nodes[n].hi)
    }
    fn leaf(&self, n: usize) -> Option<(usize, usize)> {
        let node = &self.bvh.nodes[n];
        (node.count() > 0).then_some((node.a as usize, node.count() as usize))
    }
    fn kids(&self, n: usize) -> [usize; 2] {
        [n + 1, self.bvh.nodes[n].a as usize]
    }
    fn blocks(&self, n: usize) -> usize {
        self.blocks[n] as usize
    }
    fn wide(&self, n: usize) -> &AtomicU32 {
        &self.wide[n]
    }
    fn tri(&self, k: usize) -> ([Vec3; 3], u32) {
        (self.bvh.tris[k], self.bvh.ids[k])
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
        (n.bb.lo3(), n.bb.hi3())
    }
    fn leaf(&self, n: &'a Tmp) -> Option<(usize, usize)> {
        n.range().map(|(s, c)| (s as usize, c as usize))
    }
    fn kids(&self, n: &'a Tmp) -> [&'a Tmp; 2] {
        let kids = n.kids.as_deref().expect("kids of a leaf");
        [&kids.0, &kids.1]
    }
    fn blocks(&self, n: &'a Tmp) -> usize {
        n.blocks()
    }
    fn wide(&self, n: &'a Tmp) -> &AtomicU32 {
        &n.b
    }
    fn tri(&self, k: usize) -> ([Vec3; 3], u32) {
        let id = self.ids[k];
        (self.input[id as usize], id)
    }
}

// The build's memory estimate (`BinaryBvh::estimate_bytes`) counts 48
// bytes per temporary node.
const _: () = assert!(size_of::<Tmp>() == 48);
