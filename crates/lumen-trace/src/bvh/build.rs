//! The recursive binned-SAH build: node bounds, the split decision and
//! the partition.

use super::binning::{best_split, bin_of, threshold};
use super::refs::{Aabb, PrimRef};
use super::split_par::{PARALLEL_PARTITION_MIN, partition_par};
use super::tmp::{BOXED, Slot, Sub, Tmp};
use super::{MAX_LEAF, MAX_SAH_DEPTH, PARALLEL_MIN};

/// Pieces of this many references are bounded and binned in parallel.
pub(super) const PAR_CHUNK: usize = 1 << 14;

/// The bounds of the references' boxes and of their centroids (exact, so
/// the same in any grouping: in parallel pieces for large nodes).
pub(super) fn bounds_of(refs: &[PrimRef]) -> (Aabb, Aabb) {
    if refs.len() < 4 * PAR_CHUNK {
        return bounds_seq(refs);
    }
    crate::par::map_reduce(refs, PAR_CHUNK, bounds_seq, |(a, b), (c, d)| {
        (a.union(&c), b.union(&d))
    })
    .unwrap_or((Aabb::EMPTY, Aabb::EMPTY))
}

pub(super) fn bounds_seq(refs: &[PrimRef]) -> (Aabb, Aabb) {
    let mut bb = Aabb::EMPTY;
    let mut cb = Aabb::EMPTY;
    for r in refs {
        bb.grow(r.lo, r.hi);
        let c = r.c();
        cb.grow(c, c);
    }
    (bb, cb)
}

/// What to do with a node: make it a leaf, or split it.
enum Step {
    Leaf,
    /// The first `mid` references (after the partition) go left; the
    /// box and centroid bounds of each side; the split axis.
    Split {
        mid: usize,
        left: (Aabb, Aabb),
        right: (Aabb, Aabb),
        axis: usize,
    },
}

/// Decides the node of `refs`, whose box and centroid bounds are
/// `(bb, cb)` ([`bounds_of`]; the parent's split knows them), at `depth`,
/// and partitions `refs` when it is split.
fn decide(refs: &mut [PrimRef], depth: usize, (bb, cb): (Aabb, Aabb)) -> Step {
    let n = refs.len();
    // At most one block: a split costs C_t + (A_L + A_R) / A >= 1 =
    // B(n), never less, so this is a leaf (what the SAH below decides).
    if n <= crate::wide::BLOCK {
        return Step::Leaf;
    }
    let ext = cb.hi - cb.lo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    // Past MAX_SAH_DEPTH levels (very uneven SAH splits) halve by order, so
    // the tree stays shallower than the traversal stack.
    let split = if depth < MAX_SAH_DEPTH {
        best_split(refs, &bb, &cb, axis)
    } else {
        None
    };
    let (mid, left, right) = match split {
        Some(s) => {
            if s.cost >= blocks(n as u32) && n <= MAX_LEAF {
                return Step::Leaf;
            }
            let range = (cb.lo[axis], cb.hi[axis]);
            let (mid, lc, rc) = match axis {
                0 => partition::<0>(refs, range, (s.scale, s.last), s.bin),
                1 => partition::<1>(refs, range, (s.scale, s.last), s.bin),
                _ => partition::<2>(refs, range, (s.scale, s.last), s.bin),
            };
            (mid, (s.left, lc), (s.right, rc))
        }
        None if n <= MAX_LEAF => return Step::Leaf,
        // All centroids in one bin (or coincident): split by order.
        None => (n / 2, bounds_of(&refs[..n / 2]), bounds_of(&refs[n / 2..])),
    };
    Step::Split {
        mid,
        left,
        right,
        axis,
    }
}

/// Builds the subtree of `refs` (the triangles from `start` in leaf
/// order), whose box and centroid bounds are `bounds`: its two halves in
/// parallel (`rayon::join`) from [`PARALLEL_MIN`] references, below that
/// on this thread into one array ([`Sub`]).
pub(super) fn build_node(
    refs: &mut [PrimRef],
    start: usize,
    depth: usize,
    bounds: (Aabb, Aabb),
) -> Tmp {
    if refs.len() < PARALLEL_MIN {
        // Enough for the nodes of leaves of about 2 triangles and more;
        // the array grows when there are more.
        let mut nodes = Vec::with_capacity(refs.len());
        build_seq(&mut nodes, refs, start, depth, bounds);
        return Tmp::Sub(Sub { nodes });
    }
    let bb = bounds.0;
    match decide(refs, depth, bounds) {
        // (Not reached: a leaf has at most MAX_LEAF references.)
        Step::Leaf => Tmp::Sub(Sub {
            nodes: vec![Slot::leaf(bb, start as u32, refs.len() as u32)],
        }),
        Step::Split {
            mid,
            left,
            right,
            axis,
        } => {
            let (l, r) = refs.split_at_mut(mid);
            let kids = crate::par::join(
                || build_node(l, start, depth + 1, left),
                || build_node(r, start + mid, depth + 1, right),
            );
            let blocks = kids.0.node().blocks() + kids.1.node().blocks();
            Tmp::Inner {
                node: Slot::inner(bb, axis as u32, blocks, BOXED),
                kids: Box::new(kids),
            }
        }
    }
}

/// Appends the subtree of `refs` to `nodes` (children first, depth first,
/// left before right); returns its root's index.
fn build_seq(
    nodes: &mut Vec<Slot>,
    refs: &mut [PrimRef],
    start: usize,
    depth: usize,
    bounds: (Aabb, Aabb),
) -> u32 {
    let bb = bounds.0;
    let node = match decide(refs, depth, bounds) {
        Step::Leaf => Slot::leaf(bb, start as u32, refs.len() as u32),
        Step::Split {
            mid,
            left,
            right,
            axis,
        } => {
            let (l, r) = refs.split_at_mut(mid);
            let li = build_seq(nodes, l, start, depth + 1, left);
            let ri = build_seq(nodes, r, start + mid, depth + 1, right);
            let blocks = nodes[li as usize].blocks() + nodes[ri as usize].blocks();
            Slot::inner(bb, axis as u32, blocks, [li, ri])
        }
    };
    nodes.push(node);
    (nodes.len() - 1) as u32
}

/// `B(n) = ceil(n / 4)`: the 4-triangle blocks the wide BVH's leaves test
/// `n` triangles in.
#[inline]
pub(super) fn blocks(n: u32) -> f32 {
    n.div_ceil(crate::wide::BLOCK as u32) as f32
}

/// Moves the refs whose centroid along `A` falls in a bin below `bin` to
/// the front: how many, and the centroid bounds of each side (exact, so
/// the same as [`bounds_of`] of each side). `(lo, hi)` are the centroid
/// bounds along `A`.
///
/// Hoare's scheme: a scan from the front stops at a reference of the
/// right side, one from the back at a reference of the left side, the two
/// are swapped; each reference is read and classified once, and a swapped
/// one is never read again. A large node compares each centroid with the
/// bin's lower boundary ([`threshold`]) instead of computing its bin: the
/// same sides; a very large one is partitioned in parallel, with the same
/// result ([`partition_par`]).
pub(super) fn partition<const A: usize>(
    refs: &mut [PrimRef],
    (lo, hi): (f32, f32),
    (scale, last): (f32, f32),
    bin: usize,
) -> (usize, Aabb, Aabb) {
    if refs.len() >= PARALLEL_PARTITION_MIN {
        let t = threshold(lo, hi, (scale, last), bin);
        partition_par::<A>(refs, |c| c < t)
    } else if refs.len() >= THRESHOLD_MIN {
        let t = threshold(lo, hi, (scale, last), bin);
        hoare::<A>(refs, |c| c < t)
    } else {
        hoare::<A>(refs, |c| bin_of(c, lo, scale, last) < bin)
    }
}

/// Nodes of at least this many references are partitioned by a
/// threshold (its bisection costs about as much as classifying this many).
const THRESHOLD_MIN: usize = 48;

/// [`partition`]'s scheme, with `left(c)` telling whether a centroid
/// coordinate along `A` goes to the front.
#[inline(always)]
pub(super) fn hoare<const A: usize>(
    refs: &mut [PrimRef],
    left: impl Fn(f32) -> bool,
) -> (usize, Aabb, Aabb) {
    let side = |r: &PrimRef| {
        let c = r.c();
        let along = match A {
            0 => c.x,
            1 => c.y,
            _ => c.z,
        };
        (left(along), c)
    };
    let mut left = Aabb::EMPTY;
    let mut right = Aabb::EMPTY;
    let mut i = 0;
    let mut j = refs.len();
    loop {
        // refs[..i] are left and refs[j..] right.
        let ci = loop {
            if i == j {
                return (i, left, right);
            }
            let (is_left, c) = side(&refs[i]);
            if !is_left {
                break c;
            }
            left.grow(c, c);
            i += 1;
        };
        right.grow(ci, ci);
        // refs[i] is right; find a left one from the back.
        let cj = loop {
            j -= 1;
            if j == i {
                return (i, left, right);
            }
            let (is_left, c) = side(&refs[j]);
            if is_left {
                break c;
            }
            right.grow(c, c);
        };
        left.grow(cj, cj);
        refs.swap(i, j);
        i += 1;
    }
}
