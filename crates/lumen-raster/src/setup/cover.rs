//! What a snapped piece covers: its bounding box and, for a small piece, its
//! coverage mask.

use super::*;

/// What a piece with a nonzero snapped area covers.
pub(super) enum Cover {
    /// No pixel centre in its bounding box (or the box is off the target).
    Empty,
    /// A small piece covering no pixel centre (drawn, nothing emitted).
    Nothing,
    /// The record without its planes: vertices in positive order, the
    /// bounding box and the small-triangle mask, and the vertex order.
    Pixels {
        v: [[i32; 2]; 3],
        bbox: [i64; 4],
        mask: u64,
        order: [usize; 3],
    },
}

/// The bounding box and, for a small piece, the coverage of the snapped
/// piece `s` with signed area `area != 0` (`(s1 - s0) x (s2 - s0)`).
#[inline(always)]
pub(super) fn piece_cover<const SIMD: bool>(vp: &Viewport, area: i64, s: [[i32; 2]; 3]) -> Cover {
    let order = if area > 0 { [0, 1, 2] } else { [0, 2, 1] };
    let v = [s[order[0]], s[order[1]], s[order[2]]];
    let xmin = v[0][0].min(v[1][0]).min(v[2][0]) as i64;
    let xmax = v[0][0].max(v[1][0]).max(v[2][0]) as i64;
    let ymin = v[0][1].min(v[1][1]).min(v[2][1]) as i64;
    let ymax = v[0][1].max(v[1][1]).max(v[2][1]) as i64;
    // Pixel x's centre 256 x + 128 lies in [min, max]:
    // x >= ceil((min - 128) / 256), x <= floor((max - 128) / 256).
    let x0 = ((xmin - HALF + ONE - 1) >> SUBPIXEL_BITS).max(0);
    let x1 = ((xmax - HALF) >> SUBPIXEL_BITS).min(vp.width as i64 - 1);
    let y0 = ((ymin - HALF + ONE - 1) >> SUBPIXEL_BITS).max(0);
    let y1 = ((ymax - HALF) >> SUBPIXEL_BITS).min(vp.height as i64 - 1);
    if x0 > x1 || y0 > y1 {
        return Cover::Empty;
    }
    // Small triangles: coverage now, and no planes when nothing is covered
    // (still counted as drawn: handed to the rasterizer, covering nothing).
    let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
    let mask = if w <= 8 && h <= 8 && w * h <= SMALL_AREA {
        let m = small_mask::<SIMD>(&v, x0, y0, w, h);
        if m == 0 {
            return Cover::Nothing;
        }
        m
    } else {
        0
    };
    Cover::Pixels {
        v,
        bbox: [x0, y0, x1, y1],
        mask,
        order,
    }
}

/// The coverage mask (bit `8 dy + dx`) of the `w x h` pixels from `(x0, y0)`
/// (`w, h <= 8`) of the positively ordered snapped triangle `v`: pixel
/// `(x, y)` is covered iff every edge function `a x + b y + c` of
/// [`Edge::triangle`] is positive.
///
/// When the vertices span less than `2^13` fixed-point units (32 pixels)
/// each way, every value involved fits in an i32: `|a|, |b| < 2^13`, and at
/// a pixel centre inside the vertices' bounding box (the pixel box lies in
/// it) `|a x + b y + c| <= 2 * 2^13 * 2^13 / 256 + 1 = 2^19 + 1`. Then one
/// row of 8 pixels is evaluated lane-parallel: pixel `dx` is covered iff
/// `(e_0 - 1) | (e_1 - 1) | (e_2 - 1) >= 0` (all `e_k > 0`), its sign bit
/// giving the bit (which the AVX2 build computes 8 lanes at a time).
/// Larger vertex spans use the i64 edge functions pixel by pixel.
#[inline(always)]
pub(super) fn small_mask<const SIMD: bool>(
    v: &[[i32; 2]; 3],
    x0: i64,
    y0: i64,
    w: i64,
    h: i64,
) -> u64 {
    let e = Edge::triangle(v);
    let span = |k: usize| {
        let lo = v[0][k].min(v[1][k]).min(v[2][k]) as i64;
        let hi = v[0][k].max(v[1][k]).max(v[2][k]) as i64;
        hi - lo
    };
    let mut m = 0u64;
    if span(0) < 1 << 13 && span(1) < 1 << 13 {
        let a = e.map(|e| e.a as i32);
        let b = e.map(|e| e.b as i32);
        let row = e.map(|e| (e.eval(x0, y0) - 1) as i32);
        #[cfg(target_arch = "x86_64")]
        if SIMD {
            #[allow(unsafe_code)]
            // SAFETY: `SIMD` is only set in the AVX2 build of setup, which
            // runs only when AVX2 was detected.
            return unsafe { small_rows_avx2(a, b, row, w, h) };
        }
        let mut row = row;
        let keep = (1u64 << w) - 1;
        for dy in 0..h {
            let mut out = 0u32;
            for l in 0..8i32 {
                let s = (row[0] + a[0] * l) | (row[1] + a[1] * l) | (row[2] + a[2] * l);
                out |= ((s as u32) >> 31) << l;
            }
            m |= (!out as u64 & keep) << (8 * dy);
            row = [row[0] + b[0], row[1] + b[1], row[2] + b[2]];
        }
        return m;
    }
    let mut row = [e[0].eval(x0, y0), e[1].eval(x0, y0), e[2].eval(x0, y0)];
    for dy in 0..h {
        let mut c = row;
        for dx in 0..w {
            let inside = c[0] > 0 && c[1] > 0 && c[2] > 0;
            m |= (inside as u64) << (8 * dy + dx);
            c = [c[0] + e[0].a, c[1] + e[1].a, c[2] + e[2].a];
        }
        row = [row[0] + e[0].b, row[1] + e[1].b, row[2] + e[2].b];
    }
    m
}

/// The i32 rows of [`small_mask`] with AVX2: the 8 lanes of a row at once
/// (`row` holds `e_k(x0, y0) - 1`; the same bits as the portable loop).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn small_rows_avx2(a: [i32; 3], b: [i32; 3], row: [i32; 3], w: i64, h: i64) -> u64 {
    use std::arch::x86_64::*;
    let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let start = |k: usize| {
        _mm256_add_epi32(
            _mm256_set1_epi32(row[k]),
            _mm256_mullo_epi32(_mm256_set1_epi32(a[k]), lanes),
        )
    };
    let (mut e0, mut e1, mut e2) = (start(0), start(1), start(2));
    let (b0, b1, b2) = (
        _mm256_set1_epi32(b[0]),
        _mm256_set1_epi32(b[1]),
        _mm256_set1_epi32(b[2]),
    );
    let keep = (1u64 << w) - 1;
    let mut m = 0u64;
    for dy in 0..h {
        let s = _mm256_or_si256(_mm256_or_si256(e0, e1), e2);
        let out = _mm256_movemask_ps(_mm256_castsi256_ps(s)) as u32;
        m |= (!out as u64 & keep) << (8 * dy);
        e0 = _mm256_add_epi32(e0, b0);
        e1 = _mm256_add_epi32(e1, b1);
        e2 = _mm256_add_epi32(e2, b2);
    }
    m
}
