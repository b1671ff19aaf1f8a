//! The 8-wide BVH that renderers trace: collapsed from the binary SAH tree
//! ([`BinaryBvh`]) into nodes of up to 8 children whose boxes are stored
//! axis by axis (SoA, so one node is tested against a ray in one pass of
//! 8 lanes), with leaves of 4-triangle blocks (also SoA).

use glam::Vec3;

use crate::bvh::{BinaryBvh, BuildError, BuildOptions, Flat};
use crate::simd::Simd;

mod collapse;

/// Triangles per leaf block (the lanes of one triangle test).
pub(crate) const BLOCK: usize = 4;
/// Children per node (the lanes of one box test).
pub(crate) const WIDTH: usize = 8;
/// A child code with this bit set is a leaf: bits 0..29 the first block,
/// bits 29..31 the number of blocks minus 1.
pub(crate) const LEAF: u32 = 1 << 31;
const LEAF_SHIFT: u32 = 29;
const LEAF_INDEX: u32 = (1 << LEAF_SHIFT) - 1;
/// The code of an unused child slot (its box is empty, so no ray enters it).
pub(crate) const EMPTY: u32 = u32::MAX;

/// An 8-wide node: `b[2 axis + 0]` are the children's box minima along
/// `axis`, `b[2 axis + 1]` the maxima; unused slots hold the empty box
/// `(+inf, -inf)`. `child` holds the children's codes (a node index, or
/// [`LEAF`] with the leaf's blocks).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct WideNode {
    pub b: [[f32; WIDTH]; 6],
    pub child: [u32; WIDTH],
}

/// Four triangles, vertex by vertex and axis by axis:
/// `v[vertex][axis][lane]`; `id` the caller's triangle index. Unused lanes
/// have NaN vertices (no ray hits them) and the id `u32::MAX`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct TriBlock {
    pub v: [[[f32; BLOCK]; 3]; 3],
    pub id: [u32; BLOCK],
}

impl TriBlock {
    /// Lane `k`'s triangle.
    #[inline(always)]
    pub fn tri(&self, k: usize) -> [Vec3; 3] {
        [0, 1, 2].map(|i| Vec3::new(self.v[i][0][k], self.v[i][1][k], self.v[i][2][k]))
    }
}

/// Decodes a leaf code: `(first block, block count)`.
#[inline(always)]
pub(crate) fn leaf_blocks(code: u32) -> (usize, usize) {
    (
        (code & LEAF_INDEX) as usize,
        ((code >> LEAF_SHIFT) & 3) as usize + 1,
    )
}

/// A bounding volume hierarchy over triangles (either facing), 8 wide.
///
/// Built in two steps: the binary SAH tree of [`BinaryBvh`] (binned, in
/// parallel with rayon, independent of the thread count), then collapsed
/// top down: each node takes its binary node's two children and repeatedly
/// replaces the interior child of largest surface area by that child's own
/// two children, until it has 8 children or only leaves. The collapse
/// runs in parallel too (a first pass counts the wide nodes of every
/// subtree, a second writes each node and block straight into its place),
/// and its nodes are in depth-first order whatever the thread count; on
/// Linux the large arrays of the build are on transparent huge pages
/// (fewer page faults and TLB misses; the contents do not change). A binary leaf (at
/// most [`crate::MAX_LEAF`] triangles) becomes 1 or 2 blocks of 4 triangles.
/// Nodes are 224 bytes: the 8 boxes as 6 rows of 8 floats, and 8 child
/// codes; a block is 160 bytes.
///
/// Traversal ([`Bvh::closest_hit`], [`Bvh::any_hit`]) tests a node's 8
/// boxes at once and a leaf's 4 triangles at once: with AVX2 when the CPU
/// has it (chosen at run time, [`Simd::detect`]), else with portable
/// code; the answers are the same bits either way and equal to
/// [`crate::closest_hit_brute_force`].
#[derive(Clone, Debug)]
pub struct Bvh {
    pub(crate) nodes: Vec<WideNode>,
    pub(crate) blocks: Vec<TriBlock>,
    input_count: usize,
    bounds: Option<(Vec3, Vec3)>,
    pub(crate) simd: Simd,
}

/// Equal trees: the same nodes and blocks bit for bit (NaN padding
/// included), whatever SIMD level each one traverses with.
impl PartialEq for Bvh {
    fn eq(&self, other: &Self) -> bool {
        fn bits(v: &[f32]) -> impl Iterator<Item = u32> + '_ {
            v.iter().map(|x| x.to_bits())
        }
        self.input_count == other.input_count
            && self.nodes.len() == other.nodes.len()
            && self.blocks.len() == other.blocks.len()
            && self.nodes.iter().zip(&other.nodes).all(|(a, b)| {
                a.child == b.child && bits(a.b.as_flattened()).eq(bits(b.b.as_flattened()))
            })
            && self.blocks.iter().zip(&other.blocks).all(|(a, b)| {
                a.id == b.id
                    && bits(a.v.as_flattened().as_flattened())
                        .eq(bits(b.v.as_flattened().as_flattened()))
            })
    }
}

impl Bvh {
    /// The estimated peak memory of building over `triangles` triangles:
    /// the binary tree's ([`BinaryBvh::estimate_bytes`]) plus, at worst, one
    /// block (160 bytes) and one node (224 bytes) per triangle.
    #[must_use]
    pub fn estimate_bytes(triangles: usize) -> u64 {
        BinaryBvh::estimate_bytes(triangles).saturating_add(
            (triangles as u64)
                .saturating_mul((size_of::<TriBlock>() + size_of::<WideNode>()) as u64),
        )
    }

    /// Builds with [`BuildOptions::default`].
    ///
    /// # Errors
    /// [`BuildError::TooLarge`] before anything is allocated.
    pub fn build(triangles: &[[Vec3; 3]]) -> Result<Self, BuildError> {
        Self::build_with(triangles, &BuildOptions::default())
    }

    /// Builds a BVH over `triangles`; hits report indices into it.
    /// Triangles with a non-finite vertex are left out (no ray hits them).
    ///
    /// # Errors
    /// [`BuildError::TooLarge`] when [`Bvh::estimate_bytes`] exceeds
    /// `options.max_bytes` (or the count exceeds `2^28`), checked before
    /// anything is allocated.
    pub fn build_with(triangles: &[[Vec3; 3]], options: &BuildOptions) -> Result<Self, BuildError> {
        let needed = Self::estimate_bytes(triangles.len());
        if triangles.len() >= 1 << 28 {
            return Err(BuildError::TooLarge {
                needed,
                limit: options.max_bytes,
            });
        }
        // Collapsed straight from the build's tree (no flat binary nodes).
        let tree = BinaryBvh::build_tree(triangles, needed, options)?;
        if tree.root.is_none() {
            return Ok(Self::empty(triangles.len()));
        }
        Ok(Self::collapse_view(&tree, triangles.len()))
    }

    /// Collapses a binary tree into the wide one.
    #[must_use]
    pub fn from_binary(binary: &BinaryBvh) -> Self {
        Self::collapse(binary)
    }

    fn collapse(bin: &BinaryBvh) -> Self {
        if bin.nodes.is_empty() {
            return Self::empty(bin.input_count);
        }
        Self::collapse_view(Flat::new(bin), bin.input_count)
    }

    fn empty(input_count: usize) -> Self {
        Self {
            nodes: Vec::new(),
            blocks: Vec::new(),
            input_count,
            bounds: None,
            simd: Simd::detect(),
        }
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

    /// The number of (8-wide) nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The number of 4-triangle leaf blocks.
    #[must_use]
    pub fn block_count(&self) -> usize {
        self.blocks.len()
    }

    /// The bytes held by the nodes and blocks.
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<WideNode>() + self.blocks.len() * size_of::<TriBlock>()
    }

    /// The world bounds `(lo, hi)` of the hittable triangles.
    #[must_use]
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.bounds
    }

    /// The SIMD level traversal runs at.
    #[must_use]
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// The same tree traversed at `simd`, or at the best level below it
    /// this CPU has ([`Simd::supported`]); the answers do not change.
    #[must_use]
    pub fn with_simd(mut self, simd: Simd) -> Self {
        self.simd = simd.supported();
        self
    }
}
