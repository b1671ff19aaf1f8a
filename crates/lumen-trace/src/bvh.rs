//! The binary bounding volume hierarchy: a binned SAH build (parallel with
//! rayon) into compact 32-byte nodes. [`crate::Bvh`] is collapsed from it
//! into 8-wide nodes; its own traversal (`traverse.rs`) is kept as the
//! reference the wide one is tested against.

use glam::{Vec3, Vec4};

mod binning;
mod build;
mod refs;
mod split_par;
mod tmp;
mod view;

use build::{bounds_of, build_node};
pub(crate) use refs::Aabb;
use refs::{ID_BIAS, PrimRef};
pub(crate) use view::{BinaryView, Flat, Tree};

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
/// parallel (`rayon::join`), and nodes of 65,536 and more are bounded and
/// binned in parallel pieces; the tree depends only on the triangles, never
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
        if tree.root.is_some() {
            nodes.reserve(2 * tree.ids.len());
            let view = &tree;
            flatten(&view, view.root(), &mut nodes);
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
            // `0 x` is (+-)0 for a finite `x` and NaN for an infinite or
            // NaN one (no overflow): all nine coordinates finite at once.
            let zero = t[0] * 0.0 + t[1] * 0.0 + t[2] * 0.0;
            if !zero.cmpeq(Vec3::ZERO).all() {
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

/// A box's faces moved outward by one `f32` step, and at least by
/// [`WIDEN_ABS`]: the slab tests replace a zero direction component by
/// `f32::MIN_POSITIVE` (inverse `H = 1 / MIN_POSITIVE`), which turns an
/// origin lying exactly in a box's face plane into an exit at `t = 0` (the
/// ray would miss the triangles on that face, e.g. an axis-aligned ray
/// along a mesh's boundary edge). With the face moved out by `s`, such an
/// origin is inside the slab until `t = s H >= 2^-64 H > 4e18`; an origin on
/// the moved face is beyond every triangle of the box, so missing it is
/// right. Every kernel (single rays, packets, each SIMD level) reads the
/// same planes.
///
/// `x.next_down().min(x - WIDEN_ABS)` per coordinate (and `next_up`, `max`
/// for `hi`), computed on the bits: for a nonzero finite `x` the step is
/// the neighbouring bit pattern; for `x = 0` (of either sign) the pattern
/// becomes a NaN or the least subnormal, and `min` (`max`) returns
/// `x -+ WIDEN_ABS`, as the library's step would; so the same bits for
/// every finite and infinite `x` (boxes of finite triangles never hold a
/// NaN; `widened_equals_the_library_steps` tests it).
pub(crate) fn widened(lo: Vec3, hi: Vec3) -> (Vec3, Vec3) {
    // A step towards -inf: the magnitude grows when negative.
    let down = |x: f32| {
        let b = x.to_bits();
        let step = if b >> 31 == 0 {
            b.wrapping_sub(1)
        } else {
            b + 1
        };
        f32::from_bits(step).min(x - WIDEN_ABS)
    };
    let up = |x: f32| {
        let b = x.to_bits();
        let step = if b >> 31 == 0 {
            b + 1
        } else {
            b.wrapping_sub(1)
        };
        f32::from_bits(step).max(x + WIDEN_ABS)
    };
    (
        Vec3::new(down(lo.x), down(lo.y), down(lo.z)),
        Vec3::new(up(hi.x), up(hi.y), up(hi.z)),
    )
}

/// The least outward move of a box face ([`widened`]), `2^-64`.
const WIDEN_ABS: f32 = 1.0 / 18_446_744_073_709_551_616.0;

/// Appends the flat nodes of the subtree of `n` (depth first, the left
/// child after its parent) to `out`.
fn flatten<V: BinaryView>(bin: &V, n: V::N, out: &mut Vec<Node>) {
    // The build's boxes are already moved outward.
    let (lo, hi) = bin.bounds(n);
    if let Some((start, count)) = bin.leaf(n) {
        out.push(Node {
            lo,
            a: start as u32,
            hi,
            b: count as u32,
        });
        return;
    }
    let me = out.len();
    out.push(Node {
        lo,
        a: 0,
        hi,
        b: bin.axis(n) << 30,
    });
    let [l, r] = bin.kids(n);
    flatten(bin, l, out);
    out[me].a = out.len() as u32;
    flatten(bin, r, out);
}

#[cfg(test)]
mod tests {
    use super::{Vec3, WIDEN_ABS, widened};

    /// The bit-level steps of [`widened`] equal the library's `next_down`
    /// and `next_up` (with the least move) on every special value and on
    /// a sweep of bit patterns over the whole range, both signs.
    #[test]
    fn widened_equals_the_library_steps() {
        let mut xs = vec![
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            WIDEN_ABS,
            -WIDEN_ABS,
            1.0,
            -1.0,
        ];
        xs.extend((0..(1u32 << 20)).map(|k| f32::from_bits(k.wrapping_mul(4099))));
        for x in xs.into_iter().filter(|x| !x.is_nan()) {
            let (lo, hi) = widened(Vec3::splat(x), Vec3::splat(x));
            let down = x.next_down().min(x - WIDEN_ABS);
            let up = x.next_up().max(x + WIDEN_ABS);
            assert_eq!(lo.x.to_bits(), down.to_bits(), "down {x:e}");
            assert_eq!(hi.x.to_bits(), up.to_bits(), "up {x:e}");
        }
    }
}
