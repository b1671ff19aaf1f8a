//! The parallel pieces lumen-trace uses, from rayon with the `rayon`
//! feature (the default) and as their sequential equivalents without it.
//! Each splits its work into fixed pieces and combines them in a fixed
//! order with exact operations (min, max, integer counts), so the tree and
//! the pixels are the same bits with and without the feature and on any
//! number of threads.

/// `(a(), b())`, on two threads when rayon may.
#[inline]
pub(crate) fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA + Send,
    B: FnOnce() -> RB + Send,
    RA: Send,
    RB: Send,
{
    #[cfg(feature = "rayon")]
    {
        rayon::join(a, b)
    }
    #[cfg(not(feature = "rayon"))]
    {
        (a(), b())
    }
}

/// `map` over the `chunk`-sized pieces of `items` (in parallel with rayon),
/// combined by `merge` (which must be associative and exact, so any
/// grouping gives the same value); `None` for no items.
pub(crate) fn map_reduce<T, R>(
    items: &[T],
    chunk: usize,
    map: impl Fn(&[T]) -> R + Sync + Send,
    merge: impl Fn(R, R) -> R + Sync + Send,
) -> Option<R>
where
    T: Sync,
    R: Send,
{
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items.par_chunks(chunk.max(1)).map(map).reduce_with(merge)
    }
    #[cfg(not(feature = "rayon"))]
    {
        items.chunks(chunk.max(1)).map(map).reduce(merge)
    }
}

/// `f(i, &mut items[i])` for every item (in parallel with rayon).
pub(crate) fn for_each_mut<T: Send>(items: &mut [T], f: impl Fn(usize, &mut T) + Sync + Send) {
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items.par_iter_mut().enumerate().for_each(|(i, x)| f(i, x));
    }
    #[cfg(not(feature = "rayon"))]
    {
        items.iter_mut().enumerate().for_each(|(i, x)| f(i, x));
    }
}

/// `items.iter().enumerate().map(f).collect()`, in order (in parallel with
/// rayon, each result written in place; a large result on huge pages,
/// [`crate::pages`]).
pub(crate) fn map_collect<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(usize, &T) -> R + Sync + Send,
) -> Vec<R> {
    let mut out = crate::pages::vec_with_capacity(items.len());
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        items
            .par_iter()
            .enumerate()
            .map(|(i, t)| f(i, t))
            .collect_into_vec(&mut out);
    }
    #[cfg(not(feature = "rayon"))]
    {
        out.extend(items.iter().enumerate().map(|(i, t)| f(i, t)));
    }
    out
}

/// `len` values `make()`, written in parallel with rayon (so that the
/// pages of a large array are first touched on every thread; on huge
/// pages, [`crate::pages`]).
pub(crate) fn filled<T: Send>(len: usize, make: impl Fn() -> T + Sync + Send) -> Vec<T> {
    let mut out = crate::pages::vec_with_capacity(len);
    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        (0..len)
            .into_par_iter()
            .map(|_| make())
            .collect_into_vec(&mut out);
    }
    #[cfg(not(feature = "rayon"))]
    {
        out.extend((0..len).map(|_| make()));
    }
    out
}
