//! The binary bounding volume hierarchy: a binned SAH build (parallel with
//! rayon) into compact 32-byte nodes. [`crate::Bvh`] is collapsed from it
//! into 8-wide nodes; its own traversal (`traverse.rs`) is kept as the
//! reference the wide one is tested against.

use glam::{Vec3, Vec4};

/// Why a BVH was not built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BuildError {
    /// The estimated memory of the build exceeds the limit; nothing was
    /// allocated.
    TooLarge {
        /// Estimated bytes for this many triangles ([`crate::Bvh::estimate_bytes`]).
        needed: u64,
        /// The limit ([`BuildOptions::max_bytes`]).
        limit: u64,
    },
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooLarge { needed, limit } => write!(
                f,
                "the scene's BVH would need about {needed} bytes, above the limit of {limit} bytes"
            ),
        }
    }
}

impl std::error::Error for BuildError {}

/// Options of [`crate::Bvh::build_with`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildOptions {
    /// The largest estimated build memory accepted, in bytes (default 8 GiB).
    pub max_bytes: u64,
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self { max_bytes: 8 << 30 }
    }
}

/// A node: its box and two words. Interior: `a` is the right child's index
/// (the left child follows the node), `b = axis << 30` (the split axis).
/// Leaf: `a` is the first triangle, `b` the triangle count (1 to
/// [`MAX_LEAF`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Node {
    pub lo: Vec3,
    pub a: u32,
    pub hi: Vec3,
    pub b: u32,
}

const COUNT_MASK: u32 = (1 << 30) - 1;

impl Node {
    #[inline(always)]
    pub fn count(&self) -> u32 {
        self.b & COUNT_MASK
    }
    #[inline(always)]
    pub fn axis(&self) -> usize {
        (self.b >> 30) as usize
    }
}

/// The most triangles in a leaf.
pub const MAX_LEAF: usize = 8;
const BINS: usize = 16;
/// Below this many triangles a subtree is built on the calling thread.
const PARALLEL_MIN: usize = 4096;
/// SAH cost of a traversal step relative to one triangle test.
const TRAVERSAL_COST: f32 = 1.0;
/// The deepest level split by SAH (then by halving: depth <= 64 + 32).
const MAX_SAH_DEPTH: usize = 64;
/// The traversal stack's size (enough for the deepest tree).
pub(crate) const STACK: usize = 128;

/// The binary bounding volume hierarchy over triangles (either facing) that
/// [`crate::Bvh`] is collapsed from. Its traversal ([`BinaryBvh::closest_hit`],
/// [`BinaryBvh::any_hit`]) is the simple reference the wide one is tested
/// and benchmarked against; renderers use [`crate::Bvh`].
///
/// Built by binned SAH: at each node of `N` triangles the centroids are
/// sorted into `min(16, 4 + N / 20)` bins along the longest axis of their
/// bounds, and the split
/// between bins with the least surface-area cost
/// `C = C_t + (A_L B(N_L) + A_R B(N_R)) / A` is taken (`A` the surface area
/// of a box, `N` a triangle count, `B(N) = ceil(N / 4)` the number of
/// 4-triangle blocks the wide BVH tests them in, `C_t = 1` the cost of a
/// traversal step against 1 per block), or a leaf when that is not cheaper
/// than `B(N)` (at most [`MAX_LEAF`] triangles). Subtrees of 4096 triangles and more are built in
/// parallel (`rayon::join`); the tree depends only on the triangles, never
/// on the thread count. Triangles with a non-finite vertex are left out
/// (no ray hits them). Nodes are 32 bytes (box and two `u32`s), in depth
/// first order.
///
/// Written here rather than taken from a crate so that the node layout,
/// the traversal order and the tie rules are ours to keep bit-identical
/// across threads and SIMD levels.
#[derive(Clone, Debug, PartialEq)]
pub struct BinaryBvh {
    pub(crate) nodes: Vec<Node>,
    /// The triangles in leaf order.
    pub(crate) tris: Vec<[Vec3; 3]>,
    /// The caller's index of each triangle in `tris`.
    pub(crate) ids: Vec<u32>,
    pub(crate) input_count: usize,
}

/// A triangle's box during the build, 32 bytes in two 4-float vectors
/// (SSE on x86-64: a box grows by one `min` and one `max`): `lo.w` holds
/// the caller's index as the bits `index + 2^23` (a normal float, never a
/// denormal that would slow the arithmetic on `w`), `hi.w` is 0. The centroid is the box
/// centre `lo / 2 + hi / 2` (halved first so huge coordinates never
/// overflow), computed where needed.
#[derive(Clone, Copy, Debug)]
struct PrimRef {
    lo: Vec4,
    hi: Vec4,
}

impl PrimRef {
    #[inline(always)]
    fn id(&self) -> u32 {
        self.lo.w.to_bits() - ID_BIAS
    }
    /// The centroid (its `w` is meaningless).
    #[inline(always)]
    fn c(&self) -> Vec4 {
        self.lo * 0.5 + self.hi * 0.5
    }
    /// The centroid's coordinate along `A`.
    #[inline(always)]
    fn c_along<const A: usize>(&self) -> f32 {
        let (lo, hi) = match A {
            0 => (self.lo.x, self.hi.x),
            1 => (self.lo.y, self.hi.y),
            _ => (self.lo.z, self.hi.z),
        };
        lo * 0.5 + hi * 0.5
    }
}

/// Added to an index before its bits go into `PrimRef::lo.w` (indices are
/// below `2^30`, so the float is normal and finite).
const ID_BIAS: u32 = 1 << 23;

/// A box (or centroid bounds) in 4-float vectors; `w` is ignored (the
/// references' index bits flow through it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    lo: Vec4,
    hi: Vec4,
}

impl Aabb {
    const EMPTY: Self = Self {
        lo: Vec4::splat(f32::INFINITY),
        hi: Vec4::splat(f32::NEG_INFINITY),
    };
    #[inline(always)]
    fn grow(&mut self, lo: Vec4, hi: Vec4) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }
    #[inline(always)]
    fn union(&self, o: &Self) -> Self {
        Self {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
    /// Half the surface area (enough for cost ratios); 0 when empty.
    #[inline(always)]
    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec4::ZERO);
        let a = d.x * d.y + d.y * d.z + d.z * d.x;
        if a.is_finite() { a } else { f32::MAX }
    }
    fn lo3(&self) -> Vec3 {
        self.lo.truncate()
    }
    fn hi3(&self) -> Vec3 {
        self.hi.truncate()
    }
}

/// The build's tree, before [`flatten`]: what [`BinaryBvh`] stores as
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
        let (Tmp::Leaf { bb, .. } | Tmp::Inner { bb, .. }) = n;
        (bb.lo3(), bb.hi3())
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

impl BinaryBvh {
    /// The estimated peak memory of building over `triangles` triangles:
    /// 40 bytes per triangle reference during the build, 40 for the stored
    /// triangle and its index, and up to two nodes (32 bytes each, plus the
    /// build's temporary node of 48) per triangle.
    #[must_use]
    pub fn estimate_bytes(triangles: usize) -> u64 {
        (triangles as u64).saturating_mul(40 + 40 + 2 * (32 + 48))
    }

    /// Builds with [`BuildOptions::default`].
    ///
    /// # Errors
    /// [`BuildError::TooLarge`] before anything is allocated.
    pub fn build(triangles: &[[Vec3; 3]]) -> Result<Self, BuildError> {
        Self::build_with(triangles, &BuildOptions::default())
    }

    /// Builds a BVH over `triangles`; hits report indices into it.
    ///
    /// # Errors
    /// [`BuildError::TooLarge`] when [`BinaryBvh::estimate_bytes`] exceeds
    /// `options.max_bytes` (or the count exceeds `u32`), checked before
    /// anything is allocated.
    pub fn build_with(triangles: &[[Vec3; 3]], options: &BuildOptions) -> Result<Self, BuildError> {
        Self::build_checked(triangles, Self::estimate_bytes(triangles.len()), options)
    }

    /// [`BinaryBvh::build_with`] with the estimate `needed` of the caller
    /// (the wide BVH's, which also counts what it adds).
    pub(crate) fn build_checked(
        triangles: &[[Vec3; 3]],
        needed: u64,
        options: &BuildOptions,
    ) -> Result<Self, BuildError> {
        let tree = Self::build_tree(triangles, needed, options)?;
        let mut nodes = Vec::new();
        if let Some(root) = &tree.root {
            nodes.reserve(2 * tree.ids.len());
            flatten(root, &mut nodes);
        }
        let tris = crate::par::map_collect(&tree.ids, |_, &i| triangles[i as usize]);
        Ok(BinaryBvh {
            nodes,
            tris,
            ids: tree.ids,
            input_count: triangles.len(),
        })
    }

    /// The tree of [`BinaryBvh::build_checked`] before its nodes are
    /// flattened.
    pub(crate) fn build_tree<'a>(
        triangles: &'a [[Vec3; 3]],
        needed: u64,
        options: &BuildOptions,
    ) -> Result<Tree<'a>, BuildError> {
        if needed > options.max_bytes || triangles.len() >= COUNT_MASK as usize {
            return Err(BuildError::TooLarge {
                needed,
                limit: options.max_bytes,
            });
        }
        // One reference per triangle, written in place in parallel; those
        // of triangles with a non-finite vertex (marked by a NaN, and by
        // the flag) are then removed, keeping the order.
        let non_finite = core::sync::atomic::AtomicBool::new(false);
        let mut refs: Vec<PrimRef> = crate::par::map_collect(triangles, |i, t| {
            if !(t[0].is_finite() && t[1].is_finite() && t[2].is_finite()) {
                non_finite.store(true, core::sync::atomic::Ordering::Relaxed);
                return PrimRef {
                    lo: Vec4::NAN,
                    hi: Vec4::NAN,
                };
            }
            let lo = t[0].min(t[1]).min(t[2]);
            let hi = t[0].max(t[1]).max(t[2]);
            PrimRef {
                lo: lo.extend(f32::from_bits(i as u32 + ID_BIAS)),
                hi: hi.extend(0.0),
            }
        });
        if non_finite.into_inner() {
            refs.retain(|r| !r.lo.x.is_nan());
        }
        let mut tree = Tree {
            root: None,
            input: triangles,
            ids: Vec::new(),
        };
        if refs.is_empty() {
            return Ok(tree);
        }
        let bounds = bounds_of(&refs);
        tree.root = Some(build_node(&mut refs, 0, 0, bounds));
        tree.ids = crate::par::map_collect(&refs, |_, r| r.id());
        Ok(tree)
    }

    /// The number of triangles given to the build (also those left out).
    #[must_use]
    pub fn len(&self) -> usize {
        self.input_count
    }

    /// True when no triangle was given.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.input_count == 0
    }

    /// The number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The bytes held by the nodes, triangles and indices.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node>() + self.tris.len() * (36 + 4)
    }

    /// The deepest leaf's depth (the root is at 0).
    #[must_use]
    pub fn depth(&self) -> usize {
        fn walk(nodes: &[Node], i: usize) -> usize {
            let n = &nodes[i];
            if n.count() > 0 {
                0
            } else {
                1 + walk(nodes, i + 1).max(walk(nodes, n.a as usize))
            }
        }
        if self.nodes.is_empty() {
            0
        } else {
            walk(&self.nodes, 0)
        }
    }

    /// The world bounds `(lo, hi)` of the hittable triangles.
    #[must_use]
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.nodes.first().map(|n| (n.lo, n.hi))
    }
}

/// Pieces of this many references are bounded and binned in parallel.
const PAR_CHUNK: usize = 1 << 14;

/// The bounds of the references' boxes and of their centroids (exact, so
/// the same in any grouping: in parallel pieces for large nodes).
fn bounds_of(refs: &[PrimRef]) -> (Aabb, Aabb) {
    if refs.len() < 4 * PAR_CHUNK {
        return bounds_seq(refs);
    }
    crate::par::map_reduce(refs, PAR_CHUNK, bounds_seq, |(a, b), (c, d)| {
        (a.union(&c), b.union(&d))
    })
    .unwrap_or((Aabb::EMPTY, Aabb::EMPTY))
}

fn bounds_seq(refs: &[PrimRef]) -> (Aabb, Aabb) {
    let mut bb = Aabb::EMPTY;
    let mut cb = Aabb::EMPTY;
    for r in refs {
        bb.grow(r.lo, r.hi);
        let c = r.c();
        cb.grow(c, c);
    }
    (bb, cb)
}

/// Builds the subtree of `refs`, whose box and centroid bounds are
/// `(bb, cb)` ([`bounds_of`]; the parent's split knows them).
fn build_node(refs: &mut [PrimRef], start: usize, depth: usize, (bb, cb): (Aabb, Aabb)) -> Tmp {
    let n = refs.len();
    let leaf = |bb: Aabb| Tmp::Leaf {
        bb,
        start: start as u32,
        count: n as u32,
    };
    // At most one block: a split costs C_t + (A_L + A_R) / A >= 1 =
    // B(n), never less, so this is a leaf (what the SAH below decides).
    if n <= crate::wide::BLOCK {
        return leaf(bb);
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
    let (mid, lb, rb) = match split {
        Some(s) => {
            if s.cost >= blocks(n as u32) && n <= MAX_LEAF {
                return leaf(bb);
            }
            let lo = cb.lo[axis];
            let (mid, lc, rc) = match axis {
                0 => partition::<0>(refs, lo, (s.scale, s.last), s.bin),
                1 => partition::<1>(refs, lo, (s.scale, s.last), s.bin),
                _ => partition::<2>(refs, lo, (s.scale, s.last), s.bin),
            };
            (mid, (s.left, lc), (s.right, rc))
        }
        None if n <= MAX_LEAF => return leaf(bb),
        // All centroids in one bin (or coincident): split by order.
        None => (n / 2, bounds_of(&refs[..n / 2]), bounds_of(&refs[n / 2..])),
    };
    let (l, r) = refs.split_at_mut(mid);
    let (left, right) = if n >= PARALLEL_MIN {
        crate::par::join(
            || build_node(l, start, depth + 1, lb),
            || build_node(r, start + mid, depth + 1, rb),
        )
    } else {
        (
            build_node(l, start, depth + 1, lb),
            build_node(r, start + mid, depth + 1, rb),
        )
    };
    Tmp::Inner {
        bb,
        axis: axis as u32,
        kids: Box::new((left, right)),
    }
}

/// `B(n) = ceil(n / 4)`: the 4-triangle blocks the wide BVH's leaves test
/// `n` triangles in.
#[inline]
fn blocks(n: u32) -> f32 {
    n.div_ceil(crate::wide::BLOCK as u32) as f32
}

/// The bin of a centroid coordinate `c` on `[lo, ..]`: `(c - lo) scale`,
/// truncated, at most `last` (`c >= lo`, so never negative). Clamped to
/// `[0, last]` as a float before the truncation (the same bin as
/// clamping after it, for these finite values), so the conversion needs
/// no saturation.
#[inline(always)]
fn bin_of(c: f32, lo: f32, scale: f32, last: f32) -> usize {
    ((c - lo) * scale).max(0.0).min(last) as i32 as usize
}

/// The number of bins for a node of `n` references: `min(16, 4 + n / 20)`
/// (Embree's rule, capped at [`BINS`]): a small node has few distinct
/// split positions, and its sweeps cost per bin.
#[inline]
fn bins_for(n: usize) -> usize {
    (4 + n / 20).min(BINS)
}

/// One set of bins: boxes and counts.
type Bins = ([Aabb; BINS], [u32; BINS]);

const NO_BINS: Bins = ([Aabb::EMPTY; BINS], [0; BINS]);

#[inline(always)]
fn bin_one<const A: usize>(bins: &mut Bins, r: &PrimRef, lo: f32, scale: f32, last: f32) {
    let b = bin_of(r.c_along::<A>(), lo, scale, last);
    bins.0[b].grow(r.lo, r.hi);
    bins.1[b] += 1;
}

/// Bins the references' boxes and counts along `A`.
///
/// Neighbouring references usually fall into the same bin, so one set of
/// bins makes every update wait for the previous one (a store and its
/// reload); the references go alternately into two sets, merged at the
/// end (`min`, `max` and counts: exact, the same bins either way).
fn bin_along<const A: usize>(refs: &[PrimRef], lo: f32, scale: f32, last: f32) -> Bins {
    let mut a = NO_BINS;
    if refs.len() < 32 {
        for r in refs {
            bin_one::<A>(&mut a, r, lo, scale, last);
        }
        return a;
    }
    let mut b = NO_BINS;
    let pairs = refs.chunks_exact(2);
    if let [r] = pairs.remainder() {
        bin_one::<A>(&mut a, r, lo, scale, last);
    }
    for p in pairs {
        bin_one::<A>(&mut a, &p[0], lo, scale, last);
        bin_one::<A>(&mut b, &p[1], lo, scale, last);
    }
    merge_bins(a, &b)
}

#[inline(always)]
fn merge_bins(mut a: Bins, b: &Bins) -> Bins {
    for i in 0..BINS {
        a.0[i] = a.0[i].union(&b.0[i]);
        a.1[i] += b.1[i];
    }
    a
}

/// A split found by [`best_split`].
struct Split {
    cost: f32,
    /// The first bin of the right side.
    bin: usize,
    scale: f32,
    /// The last bin (their number minus 1, [`bins_for`]).
    last: f32,
    /// The box of each side (the union of its bins', so exactly what
    /// [`bounds_of`] would find for it; the centroid bounds come from the
    /// partition).
    left: Aabb,
    right: Aabb,
}

/// The best split of `refs` along `axis`, or `None` when the centroids do
/// not spread over two bins.
fn best_split(refs: &[PrimRef], bb: &Aabb, cb: &Aabb, axis: usize) -> Option<Split> {
    let extent = cb.hi[axis] - cb.lo[axis];
    if extent.is_nan() || extent <= 0.0 || !extent.is_finite() {
        return None;
    }
    let nb = bins_for(refs.len());
    let last = (nb - 1) as f32;
    let scale = nb as f32 * (1.0 - 1e-6) / extent;
    let lo = cb.lo[axis];
    let bin = |refs: &[PrimRef]| match axis {
        0 => bin_along::<0>(refs, lo, scale, last),
        1 => bin_along::<1>(refs, lo, scale, last),
        _ => bin_along::<2>(refs, lo, scale, last),
    };
    // Large nodes are binned in parallel pieces, merged exactly.
    let (boxes, counts) = if refs.len() < 4 * PAR_CHUNK {
        bin(refs)
    } else {
        crate::par::map_reduce(refs, PAR_CHUNK, bin, |a, b| merge_bins(a, &b))?
    };
    // Right-side sweeps: area and count of bins i.. .
    let mut right_area = [0.0f32; BINS];
    let mut right_count = [0u32; BINS];
    let mut acc = Aabb::EMPTY;
    let mut cnt = 0;
    for i in (1..nb).rev() {
        acc.grow(boxes[i].lo, boxes[i].hi);
        cnt += counts[i];
        right_area[i] = acc.area();
        right_count[i] = cnt;
    }
    let parent = bb.area().max(f32::MIN_POSITIVE);
    let mut best: Option<(f32, usize)> = None;
    let mut acc = Aabb::EMPTY;
    let mut cnt = 0;
    for i in 1..nb {
        acc.grow(boxes[i - 1].lo, boxes[i - 1].hi);
        cnt += counts[i - 1];
        if cnt == 0 || right_count[i] == 0 {
            continue;
        }
        let cost = TRAVERSAL_COST
            + (acc.area() * blocks(cnt) + right_area[i] * blocks(right_count[i])) / parent;
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, i));
        }
    }
    let (cost, bin) = best?;
    let side = |r: core::ops::Range<usize>| r.fold(Aabb::EMPTY, |b, i| b.union(&boxes[i]));
    Some(Split {
        cost,
        bin,
        scale,
        last,
        left: side(0..bin),
        right: side(bin..nb),
    })
}

/// Moves the refs whose centroid along `A` falls in a bin below `bin` to
/// the front: how many, and the centroid bounds of each side (exact, so
/// the same as [`bounds_of`] of each side).
///
/// Hoare's scheme: a scan from the front stops at a reference of the
/// right side, one from the back at a reference of the left side, the two
/// are swapped; each reference is read and classified once, and a swapped
/// one is never read again.
fn partition<const A: usize>(
    refs: &mut [PrimRef],
    lo: f32,
    (scale, last): (f32, f32),
    bin: usize,
) -> (usize, Aabb, Aabb) {
    let side = |r: &PrimRef| {
        let c = r.c();
        let along = match A {
            0 => c.x,
            1 => c.y,
            _ => c.z,
        };
        (bin_of(along, lo, scale, last) < bin, c)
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

fn flatten(t: &Tmp, out: &mut Vec<Node>) {
    match t {
        Tmp::Leaf { bb, start, count } => out.push(Node {
            lo: bb.lo3(),
            a: *start,
            hi: bb.hi3(),
            b: *count,
        }),
        Tmp::Inner { bb, axis, kids } => {
            let me = out.len();
            out.push(Node {
                lo: bb.lo3(),
                a: 0,
                hi: bb.hi3(),
                b: axis << 30,
            });
            flatten(&kids.0, out);
            out[me].a = out.len() as u32;
            flatten(&kids.1, out);
        }
    }
}
