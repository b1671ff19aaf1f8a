//! The binary views the wide collapse (and the flat binary nodes) read:
//! the build's tree, and a flat [`BinaryBvh`].

use core::sync::atomic::AtomicU32;

use glam::Vec3;

use super::BinaryBvh;
use super::tmp::{Slot, Tmp};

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
    /// An interior node's split axis.
    fn axis(&self, n: Self::N) -> u32;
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
    fn axis(&self, n: usize) -> u32 {
        self.bvh.nodes[n].axis() as u32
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

/// A node of the build's tree as the collapse reads it: the node, and
/// where its children are (boxed, or in the array of its [`super::tmp::Sub`]).
#[derive(Clone, Copy)]
pub(crate) struct TreeNode<'a> {
    node: &'a Slot,
    kids: Kids<'a>,
}

#[derive(Clone, Copy)]
enum Kids<'a> {
    Boxed(&'a (Tmp, Tmp)),
    In(&'a [Slot]),
}

impl<'a> TreeNode<'a> {
    fn of(t: &'a Tmp) -> Self {
        match t {
            Tmp::Inner { node, kids } => Self {
                node,
                kids: Kids::Boxed(kids),
            },
            Tmp::Sub(s) => Self {
                node: s.root(),
                kids: Kids::In(&s.nodes),
            },
        }
    }
}

impl<'a> BinaryView for &'a Tree<'_> {
    type N = TreeNode<'a>;
    fn root(&self) -> TreeNode<'a> {
        TreeNode::of(self.root.as_ref().expect("a non-empty tree"))
    }
    fn bounds(&self, n: TreeNode<'a>) -> (Vec3, Vec3) {
        // Moved outward at build, as the flat binary nodes are
        // (`widened`), so that both views collapse into the same wide tree.
        (n.node.bb.lo3(), n.node.bb.hi3())
    }
    fn leaf(&self, n: TreeNode<'a>) -> Option<(usize, usize)> {
        n.node.range().map(|(s, c)| (s as usize, c as usize))
    }
    fn kids(&self, n: TreeNode<'a>) -> [TreeNode<'a>; 2] {
        match n.kids {
            Kids::Boxed(pair) => [TreeNode::of(&pair.0), TreeNode::of(&pair.1)],
            Kids::In(nodes) => n.node.kids.map(|k| TreeNode {
                node: &nodes[k as usize],
                kids: Kids::In(nodes),
            }),
        }
    }
    fn axis(&self, n: TreeNode<'a>) -> u32 {
        n.node.axis()
    }
    fn blocks(&self, n: TreeNode<'a>) -> usize {
        n.node.blocks()
    }
    fn wide(&self, n: TreeNode<'a>) -> &AtomicU32 {
        &n.node.b
    }
    fn tri(&self, k: usize) -> ([Vec3; 3], u32) {
        let id = self.ids[k];
        (self.input[id as usize], id)
    }
}
