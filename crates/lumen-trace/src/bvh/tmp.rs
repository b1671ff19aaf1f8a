//! The build's tree, before [`super::flatten`] or the wide collapse: a
//! few boxed nodes at the top (those of 4096 references or more, whose
//! halves were built in parallel) over subtrees built on one thread, each
//! in one array of its own (children before parents), so that the build
//! allocates a few hundred times instead of once per node, and the
//! collapse reads each subtree from contiguous memory.

use core::sync::atomic::AtomicU32;
use core::sync::atomic::Ordering::Relaxed;

use super::Aabb;

/// A node of the build's tree: 48 bytes.
pub(crate) struct Slot {
    /// The node's box moved outward ([`crate::bvh::widened`]): the box
    /// the flat binary nodes and the wide nodes store.
    pub bb: Aabb,
    /// A leaf's first triangle; an interior node's split axis (bits 30
    /// and 31) and the number of leaf blocks in its subtree (bits 0..30).
    a: u32,
    /// A leaf's triangle count; an interior node's slot for the number of
    /// wide nodes its subtree collapses into (the collapse's first pass
    /// fills it in).
    pub(super) b: AtomicU32,
    /// In a [`Sub`], an interior node's children (indices into it);
    /// [`NO_KIDS`] for a leaf, [`BOXED`] for a [`Tmp::Inner`]'s own node.
    pub(super) kids: [u32; 2],
}

/// [`Slot::kids`] of a leaf.
const NO_KIDS: [u32; 2] = [u32::MAX; 2];
/// [`Slot::kids`] of a node whose children are boxed ([`Tmp::Inner`]).
pub(super) const BOXED: [u32; 2] = [u32::MAX - 1; 2];

// The build's memory estimate (`BinaryBvh::estimate_bytes`) counts 48
// bytes per temporary node.
const _: () = assert!(size_of::<Slot>() == 48);

impl Slot {
    /// A leaf of `count` triangles from `start` (leaf order) in the box
    /// `bb`.
    pub fn leaf(bb: Aabb, start: u32, count: u32) -> Self {
        Self {
            bb: bb.widened(),
            a: start,
            b: AtomicU32::new(count),
            kids: NO_KIDS,
        }
    }

    /// An interior node in the box `bb`, split along `axis`, with `blocks`
    /// leaf blocks below it and the children `kids` (in a [`Sub`]).
    pub fn inner(bb: Aabb, axis: u32, blocks: usize, kids: [u32; 2]) -> Self {
        debug_assert!(blocks < 1 << 30 && axis < 3);
        Self {
            bb: bb.widened(),
            a: axis << 30 | blocks as u32,
            b: AtomicU32::new(0),
            kids,
        }
    }

    /// True for a leaf.
    #[inline]
    fn is_leaf(&self) -> bool {
        self.kids == NO_KIDS
    }

    /// `(first triangle, count)` of a leaf, `None` for an interior node.
    #[inline]
    pub fn range(&self) -> Option<(u32, u32)> {
        self.is_leaf().then(|| (self.a, self.b.load(Relaxed)))
    }

    /// An interior node's split axis.
    #[inline]
    pub fn axis(&self) -> u32 {
        self.a >> 30
    }

    /// The 4-triangle blocks of the wide BVH's leaves in this subtree.
    #[inline]
    pub fn blocks(&self) -> usize {
        if self.is_leaf() {
            self.b.load(Relaxed).div_ceil(crate::wide::BLOCK as u32) as usize
        } else {
            (self.a & ((1 << 30) - 1)) as usize
        }
    }
}

/// A subtree built on one thread: its nodes, children before parents, the
/// root last.
pub(crate) struct Sub {
    pub nodes: Vec<Slot>,
}

impl Sub {
    /// The subtree's root.
    #[inline]
    pub fn root(&self) -> &Slot {
        self.nodes.last().expect("a subtree has a root")
    }
}

/// The build's tree.
pub(crate) enum Tmp {
    /// A node whose two halves were built in parallel.
    Inner { node: Slot, kids: Box<(Tmp, Tmp)> },
    /// A subtree built on one thread.
    Sub(Sub),
}

impl Tmp {
    /// The tree's root node.
    #[inline]
    pub fn node(&self) -> &Slot {
        match self {
            Tmp::Inner { node, .. } => node,
            Tmp::Sub(s) => s.root(),
        }
    }
}
