//! The partition of a large node in parallel, with exactly the result of
//! the serial Hoare scheme (`build::hoare`), so the tree does not depend
//! on it.
//!
//! Hoare's scheme ends with the `mid` left references in front; on the
//! way it swaps the `k`-th right reference in `[0, mid)` (counted from the
//! front) with the `k`-th left reference in `[mid, n)` (counted from the
//! back), for every `k`, and moves nothing else. Here the sides are
//! classified in parallel pieces (a bit per reference, the counts and the
//! centroid bounds of each side, exact), and the swaps are done in
//! parallel: piece `c` of the front swaps its right references with the
//! left references of the back whose ranks follow those of the pieces
//! before it, found from the bits.

use super::build::PAR_CHUNK;
use super::refs::{Aabb, PrimRef};

/// Nodes of at least this many references are partitioned in parallel.
pub(super) const PARALLEL_PARTITION_MIN: usize = 1 << 18;

/// Bits per mask word.
const W: usize = 64;

/// A piece of the classification: its references, its mask words, and
/// what it found (how many go left, the centroid bounds of each side).
type Piece<'a> = (&'a [PrimRef], &'a mut [u64], usize, Aabb, Aabb);

/// [`super::build::partition`] of `refs`, with `left(c)` telling whether
/// a centroid coordinate along `A` goes to the front: how many do, and
/// the centroid bounds of each side.
pub(super) fn partition_par<const A: usize>(
    refs: &mut [PrimRef],
    left: impl Fn(f32) -> bool + Sync,
) -> (usize, Aabb, Aabb) {
    let n = refs.len();
    let pieces = n.div_ceil(PAR_CHUNK);
    // One bit per reference (1: left), the pieces' words in order.
    let mut mask = vec![0u64; n.div_ceil(W)];
    let mut work: Vec<Piece<'_>> = refs
        .chunks(PAR_CHUNK)
        .zip(mask.chunks_mut(PAR_CHUNK / W))
        .map(|(r, m)| (r, m, 0, Aabb::EMPTY, Aabb::EMPTY))
        .collect();
    crate::par::for_each_mut(&mut work, |_, (r, m, count, lcb, rcb)| {
        for (k, x) in r.iter().enumerate() {
            let c = x.c();
            let along = match A {
                0 => c.x,
                1 => c.y,
                _ => c.z,
            };
            if left(along) {
                m[k / W] |= 1 << (k % W);
                *count += 1;
                lcb.grow(c, c);
            } else {
                rcb.grow(c, c);
            }
        }
    });
    let mid: usize = work.iter().map(|w| w.2).sum();
    let (lcb, rcb) = work.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(l, r), w| {
        (l.union(&w.3), r.union(&w.4))
    });
    drop(work);
    let mask = &mask[..];
    let bit = |p: usize| mask[p / W] >> (p % W) & 1 == 1;
    // Lefts in [a, b), a word at a time.
    let lefts = |a: usize, b: usize| -> usize {
        let mut s = 0;
        let mut p = a;
        while p < b {
            let len = (b - p).min(W - p % W);
            let word = mask[p / W] >> (p % W);
            let keep = if len == W {
                u64::MAX
            } else {
                (1u64 << len) - 1
            };
            s += (word & keep).count_ones() as usize;
            p += len;
        }
        s
    };
    // The front pieces and the rank (from the front) of each one's first
    // right reference; the last rank is the number of swaps.
    let front: Vec<(usize, usize)> = (0..pieces)
        .map(|c| (c * PAR_CHUNK, ((c + 1) * PAR_CHUNK).min(mid)))
        .take_while(|&(a, b)| a < b)
        .collect();
    let mut rank = Vec::with_capacity(front.len() + 1);
    let mut swaps = 0;
    for &(a, b) in &front {
        rank.push(swaps);
        swaps += (b - a) - lefts(a, b);
    }
    rank.push(swaps);
    // For each rank, the position just above the left reference of that
    // rank counted from the back (`mid` for the rank `swaps`): one sweep
    // down the back, a word at a time.
    let mut cuts = vec![mid; rank.len()];
    let mut next = 0; // the next rank to place
    let mut seen = 0; // lefts above p
    let mut p = n;
    while p > mid && next < rank.len() && rank[next] < swaps {
        let a = ((p - 1) / W * W).max(mid);
        let c = lefts(a, p);
        while next < rank.len() && rank[next] < swaps && rank[next] < seen + c {
            // The (rank - seen)-th left from the top of [a, p).
            let mut k = seen;
            let mut q = p;
            loop {
                q -= 1;
                if bit(q) {
                    if k == rank[next] {
                        break;
                    }
                    k += 1;
                }
            }
            cuts[next] = q + 1;
            next += 1;
        }
        seen += c;
        p = a;
    }
    // Each piece's front part, and its back part: from the cut of the next
    // piece's rank up to its own (the first piece's up to the end).
    let (mut head, mut tail) = refs.split_at_mut(mid);
    let mut jobs = Vec::with_capacity(front.len());
    for (c, &(a, b)) in front.iter().enumerate() {
        let (f, h) = core::mem::take(&mut head).split_at_mut(b - a);
        head = h;
        let bottom = cuts[c + 1];
        let (t, back) = core::mem::take(&mut tail).split_at_mut(bottom - mid);
        tail = t;
        jobs.push((f, a, back, bottom));
    }
    crate::par::for_each_mut(&mut jobs, |_, (f, fa, back, ba)| {
        swap_piece(f, *fa, back, *ba, mask);
    });
    (mid, lcb, rcb)
}

/// Swaps, in order, the right references of `front` (starting at `fa`)
/// with the left references of `back` (starting at `ba`) from its top.
fn swap_piece(front: &mut [PrimRef], fa: usize, back: &mut [PrimRef], ba: usize, mask: &[u64]) {
    let bit = |p: usize| mask[p / W] >> (p % W) & 1 == 1;
    let mut j = back.len();
    for (i, f) in front.iter_mut().enumerate() {
        if bit(fa + i) {
            continue;
        }
        loop {
            j -= 1;
            if bit(ba + j) {
                break;
            }
        }
        core::mem::swap(f, &mut back[j]);
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec4;

    use super::super::ID_BIAS;
    use super::super::build::hoare;
    use super::super::refs::PrimRef;
    use super::partition_par;

    /// The parallel partition leaves the references in exactly the order
    /// of the serial scheme, with the same count and centroid bounds, on
    /// sizes around the pieces' edges and on runs of either side (the
    /// shapes a sorted mesh gives) as well as on scattered ones.
    #[test]
    fn the_parallel_partition_equals_hoares() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        for n in [0, 1, 2, 63, 64, 65, 16_383, 16_384, 16_385, 50_000, 70_001] {
            for kind in 0..4 {
                let refs: Vec<PrimRef> = (0..n)
                    .map(|i| {
                        let x = match kind {
                            0 => rnd(),
                            1 => i as f32 / n as f32,
                            2 => 1.0 - i as f32 / n as f32,
                            _ => ((i / 1000) % 2) as f32 * 0.5 + 0.25 * rnd(),
                        };
                        let lo = Vec4::new(x, rnd(), rnd(), 0.0);
                        PrimRef {
                            lo: lo.with_w(f32::from_bits(i as u32 + ID_BIAS)),
                            hi: lo + Vec4::new(0.01, 0.01, 0.01, 0.0),
                        }
                    })
                    .collect();
                for t in [0.0, 0.3, 0.5, 0.9, 2.0] {
                    let (mut a, mut b) = (refs.clone(), refs.clone());
                    let s = hoare::<0>(&mut a, |c| c < t);
                    let p = partition_par::<0>(&mut b, |c| c < t);
                    assert_eq!(s.0, p.0, "n {n} kind {kind} t {t}");
                    let ids = |v: &[PrimRef]| v.iter().map(PrimRef::id).collect::<Vec<_>>();
                    assert_eq!(ids(&a), ids(&b), "n {n} kind {kind} t {t}");
                    for (x, y) in [(s.1, p.1), (s.2, p.2)] {
                        assert_eq!(x.lo.truncate(), y.lo.truncate());
                        assert_eq!(x.hi.truncate(), y.hi.truncate());
                    }
                }
            }
        }
    }
}
