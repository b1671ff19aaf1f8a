//! The collapse of a binary tree into the 8-wide BVH, in two parallel
//! passes over the tree: the first counts the wide nodes of every subtree
//! that becomes a wide node, the second writes each wide node and each
//! leaf's blocks straight into their places in the final arrays (depth
//! first, as a serial collapse would append them), so subtrees are written
//! in parallel without moving anything afterwards.

use core::sync::atomic::Ordering::Relaxed;

use glam::Vec3;

use super::{BLOCK, Bvh, EMPTY, LEAF, LEAF_SHIFT, TriBlock, WIDTH, WideNode};
use crate::bvh::{BinaryView, MAX_LEAF};

/// Subtrees of at least this many blocks have their children collapsed in
/// parallel.
const PARALLEL_BLOCKS: usize = 1024;

impl Bvh {
    /// Collapses a non-empty binary tree (flat [`crate::BinaryBvh`] nodes or
    /// the build's own tree: the same wide tree).
    pub(super) fn collapse_view<V: BinaryView>(bin: V, input_count: usize) -> Self {
        let root = bin.root();
        let mut out = Self::empty(input_count);
        out.bounds = Some(bin.bounds(root));
        let blocks = bin.blocks(root);
        out.blocks = crate::par::filled(blocks, empty_block);
        if bin.leaf(root).is_some() {
            // A single leaf: a root node with one child.
            let mut node = empty_node();
            let code = write_leaf(&bin, root, &mut out.blocks, 0);
            set_child(&mut node, 0, bin.bounds(root), code);
            out.nodes = vec![node];
        } else {
            let count = count_wide(&bin, root) as usize;
            out.nodes = crate::par::filled(count, empty_node);
            write_wide(&bin, root, 0, &mut out.nodes, &mut out.blocks, 0);
        }
        out
    }
}

/// The children of the wide node made from the binary interior node `i`,
/// in slot order, and how many: its two children, then repeatedly the
/// interior child of largest surface area (the first on ties) replaced by
/// its own two children, until there are 8 or only leaves.
fn children<V: BinaryView>(bin: &V, i: V::N) -> ([V::N; WIDTH], usize) {
    let mut kids = [i; WIDTH];
    // The area of each interior child; `None` for a leaf.
    let mut areas = [None; WIDTH];
    let area_of = |j: V::N| bin.leaf(j).is_none().then(|| area(bin.bounds(j)));
    [kids[0], kids[1]] = bin.kids(i);
    areas[0] = area_of(kids[0]);
    areas[1] = area_of(kids[1]);
    let mut len = 2;
    while len < WIDTH {
        let mut open: Option<(usize, f32)> = None;
        for (k, a) in areas[..len].iter().enumerate() {
            if let Some(a) = *a
                && open.is_none_or(|(_, b)| a > b)
            {
                open = Some((k, a));
            }
        }
        let Some((k, _)) = open else { break };
        let [l, r] = bin.kids(kids[k]);
        kids.copy_within(k + 1..len, k + 2);
        areas.copy_within(k + 1..len, k + 2);
        kids[k] = l;
        kids[k + 1] = r;
        areas[k] = area_of(l);
        areas[k + 1] = area_of(r);
        len += 1;
    }
    (kids, len)
}

/// The number of wide nodes the subtree of the binary interior node `i`
/// collapses into, stored in its slot ([`BinaryView::wide`]) and in the
/// slots of every interior node that becomes a wide node below it.
fn count_wide<V: BinaryView>(bin: &V, i: V::N) -> u32 {
    let (kids, len) = children(bin, i);
    let mut inner = [i; WIDTH];
    let mut n = 0;
    for &j in &kids[..len] {
        if bin.leaf(j).is_none() {
            inner[n] = j;
            n += 1;
        }
    }
    let inner = &inner[..n];
    let below = if bin.blocks(i) >= PARALLEL_BLOCKS {
        crate::par::map_reduce(inner, 1, |j| count_wide(bin, j[0]), |a, b| a + b).unwrap_or(0)
    } else {
        inner.iter().map(|&j| count_wide(bin, j)).sum()
    };
    let count = 1 + below;
    bin.wide(i).store(count, Relaxed);
    count
}

/// A child subtree still to be written: the binary node, the index of its
/// wide node, and its parts of the node and block arrays (from its own
/// node and its first block).
struct Job<'a, N> {
    node: N,
    index: u32,
    nodes: &'a mut [WideNode],
    blocks: &'a mut [TriBlock],
    first_block: u32,
}

/// Writes the wide node of the binary interior node `i` as `nodes[0]`
/// (index `index`) and its subtree after it, and the subtree's leaf blocks
/// into `blocks` (whose first block is `first_block`); [`count_wide`] has
/// filled in the counts, and both arrays hold empty nodes and blocks.
fn write_wide<V: BinaryView>(
    bin: &V,
    i: V::N,
    index: u32,
    nodes: &mut [WideNode],
    blocks: &mut [TriBlock],
    first_block: u32,
) {
    let (kids, len) = children(bin, i);
    let parallel = blocks.len() >= PARALLEL_BLOCKS;
    let (node, mut rest) = nodes.split_first_mut().expect("a node for each wide node");
    let mut free = blocks;
    let (mut next_node, mut next_block) = (index + 1, first_block);
    let mut jobs: [Option<Job<'_, V::N>>; WIDTH] = Default::default();
    for (slot, &j) in kids[..len].iter().enumerate() {
        let nb = bin.blocks(j);
        let (mine, others) = core::mem::take(&mut free).split_at_mut(nb);
        free = others;
        let code = if bin.leaf(j).is_some() {
            write_leaf(bin, j, mine, next_block)
        } else {
            let count = bin.wide(j).load(Relaxed);
            let (sub, others) = core::mem::take(&mut rest).split_at_mut(count as usize);
            rest = others;
            let job = Job {
                node: j,
                index: next_node,
                nodes: sub,
                blocks: mine,
                first_block: next_block,
            };
            if parallel {
                jobs[slot] = Some(job);
            } else {
                run(bin, job);
            }
            let code = next_node;
            next_node += count;
            code
        };
        next_block += nb as u32;
        set_child(node, slot, bin.bounds(j), code);
    }
    if parallel {
        crate::par::for_each_mut(&mut jobs, |_, job| {
            if let Some(job) = job.take() {
                run(bin, job);
            }
        });
    }
}

/// Writes a [`Job`]'s subtree.
fn run<V: BinaryView>(bin: &V, job: Job<'_, V::N>) {
    write_wide(
        bin,
        job.node,
        job.index,
        job.nodes,
        job.blocks,
        job.first_block,
    );
}

/// Writes the blocks of the binary leaf `n` into `blocks` (NaN padded
/// already), the first of which is `first`; returns the leaf's code.
fn write_leaf<V: BinaryView>(bin: &V, n: V::N, blocks: &mut [TriBlock], first: u32) -> u32 {
    let (start, count) = bin.leaf(n).unwrap_or((0, 0));
    debug_assert!((1..=MAX_LEAF).contains(&count));
    for (b, c0) in blocks.iter_mut().zip((start..start + count).step_by(BLOCK)) {
        for (lane, k) in (c0..(c0 + BLOCK).min(start + count)).enumerate() {
            let (tri, id) = bin.tri(k);
            for (vi, p) in tri.iter().enumerate() {
                b.v[vi][0][lane] = p.x;
                b.v[vi][1][lane] = p.y;
                b.v[vi][2][lane] = p.z;
            }
            b.id[lane] = id;
        }
    }
    LEAF | ((blocks.len() as u32 - 1) << LEAF_SHIFT) | first
}

/// A block of no triangles: NaN vertices, ids `u32::MAX`.
fn empty_block() -> TriBlock {
    TriBlock {
        v: [[[f32::NAN; BLOCK]; 3]; 3],
        id: [u32::MAX; BLOCK],
    }
}

/// A node of no children: empty boxes, codes [`EMPTY`].
pub(super) fn empty_node() -> WideNode {
    let mut b = [[f32::INFINITY; WIDTH]; 6];
    for axis in 0..3 {
        b[2 * axis + 1] = [f32::NEG_INFINITY; WIDTH];
    }
    WideNode {
        b,
        child: [EMPTY; WIDTH],
    }
}

fn set_child(w: &mut WideNode, slot: usize, (lo, hi): (Vec3, Vec3), code: u32) {
    for axis in 0..3 {
        w.b[2 * axis][slot] = lo[axis];
        w.b[2 * axis + 1][slot] = hi[axis];
    }
    w.child[slot] = code;
}

fn area((lo, hi): (Vec3, Vec3)) -> f32 {
    let d = (hi - lo).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}
