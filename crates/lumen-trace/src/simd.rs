//! The SIMD level of the wide BVH's traversal, chosen at run time.

/// How [`crate::Bvh`] tests a node's 8 boxes and a leaf's 4 triangles.
/// Every level computes the same operations in the same order (no fused
/// multiply-add), so the hits are the same bits at every level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[non_exhaustive]
pub enum Simd {
    /// Plain Rust lane loops (what LLVM makes of them), on every CPU.
    Portable,
    /// x86-64 AVX2 (8 boxes in one 256-bit pass, 4 triangles in 128 bits).
    Avx2,
}

impl Simd {
    /// The best level this CPU runs (`is_x86_feature_detected!`).
    #[must_use]
    pub fn detect() -> Self {
        if avx2_detected() {
            Self::Avx2
        } else {
            Self::Portable
        }
    }

    /// `self` when this CPU runs it, else the best level below it.
    #[must_use]
    pub fn supported(self) -> Self {
        self.min(Self::detect())
    }

    /// The level's name: `portable` or `avx2`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Portable => "portable",
            Self::Avx2 => "avx2",
        }
    }
}

fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
