//! The data-parallel iterators lumen uses, from rayon with the `rayon`
//! feature (the default) and as their sequential `std` equivalents without
//! it, so that the same code builds either way. Every parallel pass in lumen
//! splits its work into fixed chunks and combines them in order, so the
//! output is the same bits with and without the feature.
//!
//! Not part of the stable API: lumen-shade uses it so that its `rayon`
//! feature is this crate's.

#[cfg(feature = "rayon")]
pub use rayon::prelude;

/// Sequential stand-ins for the rayon slice methods lumen calls.
#[cfg(not(feature = "rayon"))]
pub mod prelude {
    /// `par_iter_mut` and `par_chunks_mut` as `iter_mut` and `chunks_mut`.
    pub trait ParallelSliceMut<T> {
        /// [`slice::iter_mut`].
        fn par_iter_mut(&mut self) -> core::slice::IterMut<'_, T>;
        /// [`slice::chunks_mut`].
        fn par_chunks_mut(&mut self, n: usize) -> core::slice::ChunksMut<'_, T>;
    }

    /// `par_iter` and `par_chunks` as `iter` and `chunks`.
    pub trait ParallelSlice<T> {
        /// [`slice::iter`].
        fn par_iter(&self) -> core::slice::Iter<'_, T>;
        /// [`slice::chunks`].
        fn par_chunks(&self, n: usize) -> core::slice::Chunks<'_, T>;
    }

    impl<T> ParallelSliceMut<T> for [T] {
        fn par_iter_mut(&mut self) -> core::slice::IterMut<'_, T> {
            self.iter_mut()
        }
        fn par_chunks_mut(&mut self, n: usize) -> core::slice::ChunksMut<'_, T> {
            self.chunks_mut(n)
        }
    }

    impl<T> ParallelSlice<T> for [T] {
        fn par_iter(&self) -> core::slice::Iter<'_, T> {
            self.iter()
        }
        fn par_chunks(&self, n: usize) -> core::slice::Chunks<'_, T> {
            self.chunks(n)
        }
    }
}
