//! The setup pass of a draw: each chunk of triangles validated, culled,
//! clipped and snapped into records (`crate::setup`), binned into the
//! 64x64 screen tiles they may touch. [`crate::renderer`] runs the chunks in
//! parallel and then rasterizes the tiles.

use crate::fragment::Vertex;
use crate::segments::{segment_clipped, segment_len};
use crate::setup::{
    Edge, Fast, GROUP, Outcome, Piece, PreVertex, Setup, Viewport, culled_group, setup_fast,
    setup_triangle,
};
use crate::state::{CullMode, DrawStats, RasterState};

/// Side of the square screen tiles triangles are binned into, in pixels.
pub const TILE: u32 = 64;

/// The setup records and tile bins of one contiguous range of triangles.
#[derive(Default)]
pub(crate) struct Chunk {
    pub(crate) records: Vec<Setup>,
    /// `bins[tile]`: indices into `records`, in submission order.
    pub(crate) bins: Vec<Vec<u32>>,
    pub(crate) stats: DrawStats,
}

/// Where a draw's triangles come from.
#[derive(Clone, Copy)]
pub(crate) enum Tris<'a> {
    Indexed(&'a [u32]),
    Sequential(usize),
}

impl Tris<'_> {
    pub(crate) fn count(&self) -> usize {
        match *self {
            Tris::Indexed(i) => i.len() / 3,
            Tris::Sequential(n) => n / 3,
        }
    }

    #[inline]
    pub(crate) fn get(&self, t: usize) -> [u32; 3] {
        match *self {
            Tris::Indexed(i) => [i[3 * t], i[3 * t + 1], i[3 * t + 2]],
            Tris::Sequential(_) => {
                let b = 3 * t as u32;
                [b, b + 1, b + 2]
            }
        }
    }
}

/// What setup reads: the viewport, the draw's state, its vertices (and
/// their outcodes and snapped positions) and triangles, and the tile grid's
/// width.
pub(crate) struct SetupInput<'a, const N: usize> {
    pub(crate) vp: &'a Viewport,
    pub(crate) state: &'a RasterState,
    pub(crate) vertices: &'a [Vertex<N>],
    pub(crate) pre: &'a [PreVertex],
    pub(crate) tris: Tris<'a>,
    pub(crate) tiles_x: usize,
}

/// Sets up triangles `range` into `chunk`'s records and bins; returns the
/// counts. With `simd` (AVX2 detected) and FMA, the AVX2 + FMA build runs
/// (the same bits: no operation is fused that the portable build rounds
/// twice).
#[allow(unsafe_code)]
pub(crate) fn setup_range<const N: usize>(
    input: &SetupInput<'_, N>,
    range: std::ops::Range<usize>,
    chunk: &mut Chunk,
    simd: bool,
) -> DrawStats {
    #[cfg(target_arch = "x86_64")]
    if simd && crate::setup::fma_detected() {
        // SAFETY: `simd` is only true when AVX2 was detected (see
        // `Renderer::with_simd`) and `fma_detected` checked FMA, so the CPU
        // supports every instruction of the build.
        return unsafe { setup_range_avx2(input, range, chunk) };
    }
    let _ = simd;
    setup_range_body::<N, false>(input, range, chunk)
}

/// [`setup_range_body`] compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn setup_range_avx2<const N: usize>(
    input: &SetupInput<'_, N>,
    range: std::ops::Range<usize>,
    chunk: &mut Chunk,
) -> DrawStats {
    setup_range_body::<N, true>(input, range, chunk)
}

/// The body of [`setup_range`]: the common case through [`setup_fast`],
/// the rest through [`setup_triangle`]. `SIMD`: the AVX2 build.
#[inline(always)]
fn setup_range_body<const N: usize, const SIMD: bool>(
    input: &SetupInput<'_, N>,
    range: std::ops::Range<usize>,
    chunk: &mut Chunk,
) -> DrawStats {
    let SetupInput {
        vp,
        state,
        tris,
        pre,
        vertices,
        ..
    } = *input;
    let Chunk { records, bins, .. } = chunk;
    let mut stats = DrawStats::default();
    let n = vertices.len().min(pre.len());
    // Whether triangle `t`'s draw segment has a vertex outside the view
    // volume, so that Mesa's draw pipeline culls it (`crate::segments`;
    // only with culling on). Each segment is scanned once per chunk, just
    // before its triangles are set up.
    let indices = match tris {
        Tris::Indexed(ix) => Some(ix),
        Tris::Sequential(_) => None,
    };
    let per = segment_len(indices.is_some());
    let count = tris.count();
    let mut segment = (usize::MAX, false);
    let mut pipeline = |t: usize| {
        if state.cull == CullMode::None {
            return false;
        }
        let k = t / per;
        if segment.0 != k {
            let outside = |i: usize| pre[i].outside_view();
            segment = (k, segment_clipped(indices, count, n, outside, k));
        }
        segment.1
    };
    let mut t = range.start;
    while t < range.end {
        // Eight indexed triangles at a time through the group cull (the
        // AVX2 build): the culled ones are counted, the others set up one
        // by one, in order.
        if SIMD
            && state.cull != CullMode::None
            && t + GROUP <= range.end
            && let Tris::Indexed(ix) = tris
        {
            #[cfg(target_arch = "x86_64")]
            {
                // The index stream ahead, as for one triangle.
                use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
                let ahead = ix.as_ptr().wrapping_add(3 * t + 128) as *const i8;
                #[allow(unsafe_code)]
                // SAFETY: SSE is part of the x86-64 baseline, and a prefetch
                // reads nothing (any address is fine).
                unsafe {
                    _mm_prefetch::<_MM_HINT_T0>(ahead);
                    _mm_prefetch::<_MM_HINT_T0>(ahead.wrapping_add(64));
                };
            }
            let culled = culled_group(vp, state.winding_cull(), ix, &pre[..n], t);
            for k in 0..GROUP {
                if culled >> k & 1 == 1 {
                    stats.culled += 1;
                } else {
                    let p = pipeline(t + k);
                    setup_one::<N, SIMD>(input, t + k, p, &mut stats, records, bins);
                }
            }
            t += GROUP;
            continue;
        }
        let p = pipeline(t);
        setup_one::<N, SIMD>(input, t, p, &mut stats, records, bins);
        t += 1;
    }
    stats
}

/// One triangle of [`setup_range_body`]: the common case through
/// [`setup_fast`], the rest through [`setup_triangle`]. A function of its
/// own, always inlined: as a closure called from the two loops of
/// `setup_range_body` it was compiled out of line, which cost 7% more
/// instructions per frame on the million-triangle cases (callgrind).
#[inline(always)]
fn setup_one<const N: usize, const SIMD: bool>(
    input: &SetupInput<'_, N>,
    t: usize,
    pipeline: bool,
    stats: &mut DrawStats,
    records: &mut Vec<Setup>,
    bins: &mut [Vec<u32>],
) {
    let SetupInput {
        vp,
        state,
        vertices,
        pre,
        tris,
        tiles_x,
    } = *input;
    let n = vertices.len().min(pre.len());
    let count = |stats: &mut DrawStats, outcome| match outcome {
        Outcome::Invalid => stats.skipped_invalid += 1,
        Outcome::Outside => stats.outside += 1,
        Outcome::Culled => stats.culled += 1,
        Outcome::Empty => stats.empty += 1,
        Outcome::Drawn => stats.drawn += 1,
    };
    #[cfg(target_arch = "x86_64")]
    if let Tris::Indexed(i) = tris {
        // The index stream, some 40 triangles ahead (a prefetch never
        // faults, whatever the address).
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let ahead = i.as_ptr().wrapping_add(3 * t + 128) as *const i8;
        #[allow(unsafe_code)]
        // SAFETY: SSE is part of the x86-64 baseline, and a prefetch
        // reads nothing (any address is fine).
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(ahead)
        };
    }
    let idx = tris.get(t);
    // One range check for both slices (`pre` has one entry per vertex).
    let [i0, i1, i2] = idx.map(|i| i as usize);
    if i0 >= n || i1 >= n || i2 >= n {
        stats.skipped_invalid += 1;
        return;
    }
    let (a, b, c) = (&vertices[i0], &vertices[i1], &vertices[i2]);
    let p = [pre[i0], pre[i1], pre[i2]];
    let clip = || [a.clip, b.clip, c.clip];
    // A triangle of a segment with a clipped vertex (`pipeline`) is culled
    // as Mesa's draw pipeline culls it, in `setup_triangle` (see
    // `crate::segments`).
    if !pipeline {
        match setup_fast::<SIMD>(vp, state.winding_cull(), state.cw(), t as u32, idx, clip, p) {
            Fast::Record(s) => {
                stats.drawn += 1;
                stats.boxed_pixels += boxed_pixels(&s);
                // Pushed first and binned from its place in `records`, so
                // the record goes from registers to the vector directly.
                let ri = records.len();
                records.push(s);
                bin(&records[ri], ri as u32, tiles_x, bins);
                return;
            }
            Fast::Done(outcome) => {
                count(stats, outcome);
                return;
            }
            Fast::General => {}
        }
    }
    let mut boxed = 0u64;
    let mut emit = |s: &Setup, _: &Piece| {
        boxed += boxed_pixels(s);
        let ri = records.len() as u32;
        records.push(*s);
        bin(s, ri, tiles_x, bins);
    };
    let (outcome, clipped) = setup_triangle(
        vp,
        state.winding_cull(),
        state.cw(),
        t as u32,
        idx,
        clip(),
        p,
        pipeline,
        &mut emit,
    );
    stats.clipped += clipped as u64;
    stats.boxed_pixels += boxed;
    count(stats, outcome);
}

/// The pixels of a record's bounding box (inclusive pixel corners).
#[inline(always)]
fn boxed_pixels(s: &Setup) -> u64 {
    let w = (i64::from(s.bbox[2]) - i64::from(s.bbox[0]) + 1).max(0) as u64;
    let h = (i64::from(s.bbox[3]) - i64::from(s.bbox[1]) + 1).max(0) as u64;
    w * h
}

/// Appends record `ri` to the bins of the tiles its bounding box touches,
/// skipping (for triangles spanning more than 4 tiles) tiles wholly outside
/// one of its edges.
#[inline]
fn bin(s: &Setup, ri: u32, tiles_x: usize, bins: &mut [Vec<u32>]) {
    let tx0 = (s.bbox[0] as u32 / TILE) as usize;
    let ty0 = (s.bbox[1] as u32 / TILE) as usize;
    let tx1 = (s.bbox[2] as u32 / TILE) as usize;
    let ty1 = (s.bbox[3] as u32 / TILE) as usize;
    if tx0 == tx1 && ty0 == ty1 {
        bins[ty0 * tiles_x + tx0].push(ri);
        return;
    }
    let test = (tx1 - tx0 + 1) * (ty1 - ty0 + 1) > 4;
    let e = Edge::triangle(&s.v);
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            if test {
                let x = (tx as u32 * TILE).max(s.bbox[0] as u32) as i64;
                let y = (ty as u32 * TILE).max(s.bbox[1] as u32) as i64;
                let sx = ((tx as u32 + 1) * TILE - 1).min(s.bbox[2] as u32) as i64 - x;
                let sy = ((ty as u32 + 1) * TILE - 1).min(s.bbox[3] as u32) as i64 - y;
                let outside = e
                    .iter()
                    .any(|e| e.eval(x, y) + e.a.max(0) * sx + e.b.max(0) * sy <= 0);
                if outside {
                    continue;
                }
            }
            bins[ty * tiles_x + tx].push(ri);
        }
    }
}
