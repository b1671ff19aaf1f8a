//! Binning of the references' centroids and the SAH sweep over the bins.

use super::build::{PAR_CHUNK, blocks};
use super::refs::{Aabb, PrimRef};
use super::{BINS, TRAVERSAL_COST};

/// The bin of a centroid coordinate `c` on `[lo, ..]`: `(c - lo) scale`,
/// truncated, at most `last` (`c >= lo`, so never negative). Clamped to
/// `[0, last]` as a float before the truncation (the same bin as
/// clamping after it, for these finite values; `max` and `min` also turn
/// a NaN product into 0), so the conversion needs no saturation
/// ([`truncate`]).
#[inline(always)]
pub(super) fn bin_of(c: f32, lo: f32, scale: f32, last: f32) -> usize {
    truncate(((c - lo) * scale).max(0.0).min(last)) as usize
}

/// `x as i32` for an `x` in `[0, 2^31)`, without the code `as` adds for
/// NaN and out-of-range values (one `cvttss2si` on x86-64).
#[inline(always)]
#[allow(unsafe_code)]
fn truncate(x: f32) -> i32 {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_mm_cvttss_si32, _mm_set_ss};
        // SAFETY: SSE is part of every x86-64 CPU (the target's baseline).
        unsafe { _mm_cvttss_si32(_mm_set_ss(x)) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        x as i32
    }
}

/// The least `t` in `(lo, hi]` with `bin_of(t, ..) >= bin`, for a `bin`
/// in `1..=last` with `bin_of(lo, ..) = 0 < bin <= last = bin_of(hi, ..)`:
/// `bin_of` is monotonic in `c` (subtraction, multiplication by
/// `scale > 0`, clamping and truncation all are), so for every `c` in
/// `[lo, hi]`, `bin_of(c, ..) < bin` exactly when `c < t`; found by
/// bisection over the floats between `lo` and `hi` in order.
pub(super) fn threshold(lo: f32, hi: f32, (scale, last): (f32, f32), bin: usize) -> f32 {
    // The floats in order as integers (negative ones reversed below the
    // positive ones; -0 just below +0, both in the same bin).
    let key = |x: f32| {
        let b = x.to_bits();
        if b >> 31 == 1 { !b } else { b | 1 << 31 }
    };
    let float = |k: u32| f32::from_bits(if k >> 31 == 1 { k & !(1 << 31) } else { !k });
    // bin_of(float(a)) < bin <= bin_of(float(b)).
    let (mut a, mut b) = (key(lo), key(hi));
    while b - a > 1 {
        let m = a + (b - a) / 2;
        if bin_of(float(m), lo, scale, last) < bin {
            a = m;
        } else {
            b = m;
        }
    }
    float(b)
}

/// The number of bins for a node of `n` references: `min(16, 4 + n / 20)`
/// (Embree's rule, capped at [`BINS`]): a small node has few distinct
/// split positions, and its sweeps cost per bin.
#[inline]
pub(super) fn bins_for(n: usize) -> usize {
    (4 + n / 20).min(BINS)
}

/// One set of bins: boxes and counts.
pub(super) type Bins<const N: usize> = ([Aabb; N], [u32; N]);

/// `N` empty bins.
#[inline(always)]
pub(super) fn no_bins<const N: usize>() -> Bins<N> {
    ([Aabb::EMPTY; N], [0; N])
}

#[inline(always)]
pub(super) fn bin_one<const A: usize, const N: usize>(
    bins: &mut Bins<N>,
    r: &PrimRef,
    lo: f32,
    scale: f32,
    last: f32,
) {
    // `b <= last < N` and `N` is a power of two: the mask changes nothing
    // and spares the bounds checks.
    let b = bin_of(r.c_along::<A>(), lo, scale, last) & (N - 1);
    bins.0[b].grow(r.lo, r.hi);
    bins.1[b] += 1;
}

/// Adds the references' boxes and counts along `A` to `bins` (the first
/// `last + 1` of them).
///
/// Neighbouring references usually fall into the same bin, so one set of
/// bins makes every update wait for the previous one (a store and its
/// reload); the references go alternately into `bins` and a second set,
/// merged at the end (`min`, `max` and counts: exact, the same bins either
/// way). The sets are filled and merged in place (no copy of a set).
pub(super) fn bin_along<const A: usize, const N: usize>(
    bins: &mut Bins<N>,
    refs: &[PrimRef],
    lo: f32,
    scale: f32,
    last: f32,
) {
    if refs.len() < 32 {
        for r in refs {
            bin_one::<A, N>(bins, r, lo, scale, last);
        }
        return;
    }
    let mut b = no_bins::<N>();
    let pairs = refs.chunks_exact(2);
    if let [r] = pairs.remainder() {
        bin_one::<A, N>(bins, r, lo, scale, last);
    }
    for p in pairs {
        bin_one::<A, N>(bins, &p[0], lo, scale, last);
        bin_one::<A, N>(&mut b, &p[1], lo, scale, last);
    }
    merge_bins(bins, &b, last as usize + 1);
}

/// Merges the first `nb` bins of `b` into `a` (the others are empty in
/// both).
#[inline(always)]
pub(super) fn merge_bins<const N: usize>(a: &mut Bins<N>, b: &Bins<N>, nb: usize) {
    for i in 0..nb {
        a.0[i] = a.0[i].union(&b.0[i]);
        a.1[i] += b.1[i];
    }
}

/// A split found by [`best_split`].
pub(super) struct Split {
    pub(super) cost: f32,
    /// The first bin of the right side.
    pub(super) bin: usize,
    pub(super) scale: f32,
    /// The last bin (their number minus 1, [`bins_for`]).
    pub(super) last: f32,
    /// The box of each side (the union of its bins', so exactly what
    /// [`super::build::bounds_of`] would find for it; the centroid bounds come from the
    /// partition).
    pub(super) left: Aabb,
    pub(super) right: Aabb,
}

/// The best split of `refs` along `axis`, or `None` when the centroids do
/// not spread over two bins.
pub(super) fn best_split(refs: &[PrimRef], bb: &Aabb, cb: &Aabb, axis: usize) -> Option<Split> {
    // Below 80 references a node has at most 7 bins (`bins_for`): its
    // bin sets are 8 wide (less to clear; the same bins and split).
    if refs.len() < 80 {
        best_split_in::<8>(refs, bb, cb, axis)
    } else {
        best_split_in::<BINS>(refs, bb, cb, axis)
    }
}

/// [`best_split`] with bin sets of `N >= bins_for(refs.len())` bins.
fn best_split_in<const N: usize>(
    refs: &[PrimRef],
    bb: &Aabb,
    cb: &Aabb,
    axis: usize,
) -> Option<Split> {
    const { assert!(N.is_power_of_two()) };
    let extent = cb.hi[axis] - cb.lo[axis];
    if extent.is_nan() || extent <= 0.0 || !extent.is_finite() {
        return None;
    }
    let nb = bins_for(refs.len());
    let last = (nb - 1) as f32;
    let scale = nb as f32 * (1.0 - 1e-6) / extent;
    let lo = cb.lo[axis];
    let bin = |bins: &mut Bins<N>, refs: &[PrimRef]| match axis {
        0 => bin_along::<0, N>(bins, refs, lo, scale, last),
        1 => bin_along::<1, N>(bins, refs, lo, scale, last),
        _ => bin_along::<2, N>(bins, refs, lo, scale, last),
    };
    // Large nodes are binned in parallel pieces, merged exactly; small
    // ones into bins that stay in place (no copy of a set).
    let mut bins = no_bins::<N>();
    if refs.len() < 4 * PAR_CHUNK {
        bin(&mut bins, refs);
    } else {
        let piece = |refs: &[PrimRef]| {
            let mut bins = no_bins::<N>();
            bin(&mut bins, refs);
            bins
        };
        bins = crate::par::map_reduce(refs, PAR_CHUNK, piece, |mut a, b| {
            merge_bins(&mut a, &b, nb);
            a
        })?;
    }
    let (boxes, counts) = (&bins.0, &bins.1);
    // Right-side sweeps: area and count of bins i.. .
    let mut right_area = [0.0f32; N];
    let mut right_count = [0u32; N];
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
