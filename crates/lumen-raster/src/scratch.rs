//! The bands' fragment buffers, kept per thread between draws, so that a
//! frame after the first allocates nothing for them.
//!
//! Each band of a draw gathers fragments into a [`FragmentBlock`], has them
//! shaded into a [`BlockOutput`] and remembers their buffer positions, and
//! deferred shading keeps a tile's visibility buffer: about 19-24 KiB per
//! band (depending on the varying lanes `N`), and a 1920x1080
//! frame has 17-34 bands. They used to be boxed anew per band; now each
//! thread (the caller's and each of the renderer's pool threads) keeps one
//! set per lane count in a thread-local pool and lends it to the band it
//! draws. The set is reset to its default before each band, so no band
//! sees another's data.

use std::any::Any;
use std::cell::RefCell;

use crate::fragment::{BlockOutput, FragmentBlock};
use crate::raster::deferred::{ENTRIES, Entry};
use crate::raster::{BATCH, VIS_LEN};

/// One band's fragment buffers.
pub(crate) struct Scratch<const N: usize> {
    pub block: FragmentBlock<N>,
    pub out: BlockOutput,
    /// `pos[i]`: the buffer index (within the band) of block entry `i`.
    pub pos: [u32; BATCH],
    /// The visibility buffer of deferred shading (one tile; the `deferred`
    /// module of the traversal). All zero between tiles.
    pub vis: [u32; VIS_LEN],
    /// The deferred pass's triangles (each written before it is read, so
    /// never reset).
    pub entries: [Entry<N>; ENTRIES],
}

impl<const N: usize> Scratch<N> {
    /// A fresh set, boxed (about `(4 + N) * 256` bytes and the 16 KiB
    /// visibility buffer).
    pub(crate) fn boxed() -> Box<Self> {
        Box::new(Self {
            block: FragmentBlock::default(),
            out: BlockOutput::default(),
            pos: [0; BATCH],
            vis: [0; VIS_LEN],
            entries: [Entry::default(); ENTRIES],
        })
    }

    /// Back to what [`Scratch::boxed`] makes.
    fn reset(&mut self) {
        self.block = FragmentBlock::default();
        self.out = BlockOutput::default();
        self.pos = [0; BATCH];
        self.vis = [0; VIS_LEN];
    }
}

/// Most sets a thread keeps (one per lane count in use).
const KEPT: usize = 8;

thread_local! {
    static POOL: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` with this thread's set for `N` lanes (made on the first use),
/// reset to its default.
pub(crate) fn with<const N: usize, R>(f: impl FnOnce(&mut Scratch<N>) -> R) -> R {
    let kept = POOL
        .try_with(|p| {
            let mut p = p.try_borrow_mut().ok()?;
            let i = p.iter().position(|b| b.is::<Scratch<N>>())?;
            p.swap_remove(i).downcast::<Scratch<N>>().ok()
        })
        .ok()
        .flatten();
    let mut s = match kept {
        Some(mut s) => {
            s.reset();
            s
        }
        None => Scratch::boxed(),
    };
    let r = f(&mut s);
    // A thread being torn down, or a pool in use (a draw inside a shader
    // on this thread), just frees the set.
    let _ = POOL.try_with(|p| {
        if let Ok(mut p) = p.try_borrow_mut()
            && p.len() < KEPT
        {
            p.push(s);
        }
    });
    r
}
