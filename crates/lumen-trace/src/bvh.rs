//! The binary bounding volume hierarchy: a binned SAH build (parallel with
//! rayon) into compact 32-byte nodes. [`crate::Bvh`] is collapsed from it
//! into 8-wide nodes; its own traversal (`traverse.rs`) is kept as the
//! reference the wide one is tested against.

use glam::Vec3;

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
/// Built by binned SAH: at each node the triangles' centroids are sorted
/// into 16 bins along the longest axis of their bounds, and the split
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

#[derive(Clone, Copy, Debug)]
struct PrimRef {
    lo: Vec3,
    hi: Vec3,
    c: Vec3,
    id: u32,
}

#[derive(Clone, Copy, Debug)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Self = Self {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, lo: Vec3, hi: Vec3) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }
    fn union(&self, o: &Self) -> Self {
        Self {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
    /// Half the surface area (enough for cost ratios); 0 when empty.
    fn area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        let a = d.x * d.y + d.y * d.z + d.z * d.x;
        if a.is_finite() { a } else { f32::MAX }
    }
}

enum Tmp {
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
        if needed > options.max_bytes || triangles.len() >= COUNT_MASK as usize {
            return Err(BuildError::TooLarge {
                needed,
                limit: options.max_bytes,
            });
        }
        let mut refs: Vec<PrimRef> = crate::par::filter_map_collect(triangles, |i, t| {
            if !(t[0].is_finite() && t[1].is_finite() && t[2].is_finite()) {
                return None;
            }
            let lo = t[0].min(t[1]).min(t[2]);
            let hi = t[0].max(t[1]).max(t[2]);
            // The centroid as the box centre; halve first so huge
            // coordinates never overflow.
            let c = lo * 0.5 + hi * 0.5;
            Some(PrimRef {
                lo,
                hi,
                c,
                id: i as u32,
            })
        });
        let mut bvh = BinaryBvh {
            nodes: Vec::new(),
            tris: Vec::new(),
            ids: Vec::new(),
            input_count: triangles.len(),
        };
        if refs.is_empty() {
            return Ok(bvh);
        }
        let bounds = bounds_of(&refs);
        let root = build_node(&mut refs, 0, 0, bounds);
        bvh.nodes.reserve(2 * refs.len());
        flatten(&root, &mut bvh.nodes);
        bvh.ids = refs.iter().map(|r| r.id).collect();
        bvh.tris = bvh.ids.iter().map(|&i| triangles[i as usize]).collect();
        Ok(bvh)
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
        cb.grow(r.c, r.c);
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
    if n <= 2 {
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
            let mid = partition(refs, |r| bin_of(r.c[axis], lo, s.scale) < s.bin);
            (mid, s.left, s.right)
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

#[inline]
fn bin_of(c: f32, lo: f32, scale: f32) -> usize {
    let b = ((c - lo) * scale) as usize;
    b.min(BINS - 1)
}

/// A split found by [`best_split`].
struct Split {
    cost: f32,
    /// The first bin of the right side.
    bin: usize,
    scale: f32,
    /// The box and centroid bounds of each side (the union of its bins',
    /// so exactly what [`bounds_of`] would find for it).
    left: (Aabb, Aabb),
    right: (Aabb, Aabb),
}

/// The best split of `refs` along `axis`, or `None` when the centroids do
/// not spread over two bins.
fn best_split(refs: &[PrimRef], bb: &Aabb, cb: &Aabb, axis: usize) -> Option<Split> {
    let extent = cb.hi[axis] - cb.lo[axis];
    if extent.is_nan() || extent <= 0.0 || !extent.is_finite() {
        return None;
    }
    let scale = BINS as f32 * (1.0 - 1e-6) / extent;
    let bin = |refs: &[PrimRef]| {
        let mut boxes = [Aabb::EMPTY; BINS];
        let mut cents = [Aabb::EMPTY; BINS];
        let mut counts = [0u32; BINS];
        for r in refs {
            let b = bin_of(r.c[axis], cb.lo[axis], scale);
            boxes[b].grow(r.lo, r.hi);
            cents[b].grow(r.c, r.c);
            counts[b] += 1;
        }
        (boxes, cents, counts)
    };
    // Large nodes are binned in parallel pieces, merged exactly.
    let (boxes, cents, counts) = if refs.len() < 4 * PAR_CHUNK {
        bin(refs)
    } else {
        crate::par::map_reduce(
            refs,
            PAR_CHUNK,
            bin,
            |(mut b, mut e, mut c), (b2, e2, c2)| {
                for i in 0..BINS {
                    b[i] = b[i].union(&b2[i]);
                    e[i] = e[i].union(&e2[i]);
                    c[i] += c2[i];
                }
                (b, e, c)
            },
        )?
    };
    // Right-side sweeps: area and count of bins i.. .
    let mut right_area = [0.0f32; BINS];
    let mut right_count = [0u32; BINS];
    let mut acc = Aabb::EMPTY;
    let mut cnt = 0;
    for i in (1..BINS).rev() {
        acc.grow(boxes[i].lo, boxes[i].hi);
        cnt += counts[i];
        right_area[i] = acc.area();
        right_count[i] = cnt;
    }
    let parent = bb.area().max(f32::MIN_POSITIVE);
    let mut best: Option<(f32, usize)> = None;
    let mut acc = Aabb::EMPTY;
    let mut cnt = 0;
    for i in 1..BINS {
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
    let side = |r: core::ops::Range<usize>| {
        r.fold((Aabb::EMPTY, Aabb::EMPTY), |(b, c), i| {
            (b.union(&boxes[i]), c.union(&cents[i]))
        })
    };
    Some(Split {
        cost,
        bin,
        scale,
        left: side(0..bin),
        right: side(bin..BINS),
    })
}

/// Moves the refs for which `left` holds to the front, returns how many.
fn partition(refs: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let mut i = 0;
    let mut j = refs.len();
    while i < j {
        if left(&refs[i]) {
            i += 1;
        } else {
            j -= 1;
            refs.swap(i, j);
        }
    }
    i
}

fn flatten(t: &Tmp, out: &mut Vec<Node>) {
    match t {
        Tmp::Leaf { bb, start, count } => out.push(Node {
            lo: bb.lo,
            a: *start,
            hi: bb.hi,
            b: *count,
        }),
        Tmp::Inner { bb, axis, kids } => {
            let me = out.len();
            out.push(Node {
                lo: bb.lo,
                a: 0,
                hi: bb.hi,
                b: axis << 30,
            });
            flatten(&kids.0, out);
            out[me].a = out.len() as u32;
            flatten(&kids.1, out);
        }
    }
}
