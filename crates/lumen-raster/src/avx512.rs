//! The AVX-512 form of the AVX2 row walker for direct-colour triangles
//! ([`crate::avx2::triangle`]): 16 lanes a chunk, so that the span of a
//! typical row of a small or medium triangle is one chunk, with lane masks
//! in mask registers (coverage, range and depth test combine as integers;
//! stores are masked). The same operations in the same order as the
//! portable code, so the same bits (tested against both other builds).
//!
//! Only called when the CPU has AVX-512F (the renderer's `avx512` flag,
//! set from `is_x86_feature_detected!`).
#![allow(unsafe_code)]

use std::arch::x86_64::*;

use crate::avx2::{Color, DirectTri};
use crate::state::DepthFunc;

/// Rasterizes `t` like [`crate::avx2::triangle`] and returns the number of
/// fragments written, or `None` (before writing anything) when the buffers
/// are shorter than the rectangle's rows or a row is narrower than 16
/// pixels.
///
/// Callers outside AVX-512 code must ensure that the CPU supports AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) fn triangle(t: DirectTri<'_>) -> Option<u32> {
    const N: u32 = 16;
    let [x0, y0, x1, y1] = t.rect;
    let w = t.width;
    let last_row = (y1.checked_sub(t.band_y0)?) as usize;
    if w < N as usize
        || x1 as usize >= w
        || x0 > x1
        || y0 > y1
        || y0 < t.band_y0
        || t.color.len() < (last_row + 1) * w
        || t.depth.len() < (last_row + 1) * w
    {
        return None;
    }
    let lanes: [i32; 16] = std::array::from_fn(|i| i as i32);
    let lanes_f: [f32; 16] = std::array::from_fn(|i| i as f32);
    // SAFETY: both point at 16 values of a local array.
    let (lane, lanef) = unsafe {
        (
            _mm512_loadu_si512(lanes.as_ptr().cast()),
            _mm512_loadu_ps(lanes_f.as_ptr()),
        )
    };
    let zero = _mm512_setzero_ps();
    let one = _mm512_set1_ps(1.0);
    let minus_one = _mm512_set1_epi32(-1);
    let lane_a: [__m512i; 3] =
        std::array::from_fn(|k| _mm512_mullo_epi32(_mm512_set1_epi32(t.a[k]), lane));
    let step: [__m512i; 3] = std::array::from_fn(|k| _mm512_set1_epi32(t.a[k].wrapping_mul(16)));
    let [ox, oy] = t.origin;
    // Lanes whose column lies in [lo, x1] for a chunk starting at x
    // (lo >= x >= 0 or lo < x: then from the first lane).
    let range = |x: u32, lo: u32| -> u32 {
        let from = lo.saturating_sub(x);
        let to = x1 - x; // x <= x1
        let upto = if to >= 15 {
            0xFFFF
        } else {
            (1u32 << (to + 1)) - 1
        };
        upto & !((1u32 << from.min(16)) - 1) & 0xFFFF
    };
    let mut written = 0u32;
    for y in y0..=y1 {
        let dy = (y - y0) as i32;
        let row_start: [i32; 3] =
            std::array::from_fn(|k| t.start[k].wrapping_add(t.b[k].wrapping_mul(dy)));
        let edges_at = |x: u32| -> [__m512i; 3] {
            let dx = (x as i32).wrapping_sub(x0 as i32);
            std::array::from_fn(|k| {
                let base = row_start[k].wrapping_add(t.a[k].wrapping_mul(dx));
                _mm512_add_epi32(_mm512_set1_epi32(base), lane_a[k])
            })
        };
        let covered = |e: &[__m512i; 3]| -> u32 {
            let v = _mm512_or_si512(_mm512_or_si512(e[0], e[1]), e[2]);
            u32::from(_mm512_cmpgt_epi32_mask(v, minus_one))
        };
        // The first covered pixel of the row.
        let mut x = x0;
        let mut e = edges_at(x);
        let first = loop {
            let bits = covered(&e) & range(x, x0);
            if bits != 0 {
                break Some(x + bits.trailing_zeros());
            }
            if x + N > x1 {
                break None;
            }
            x += N;
            for k in 0..3 {
                e[k] = _mm512_add_epi32(e[k], step[k]);
            }
        };
        let Some(first) = first else {
            continue;
        };
        let fy = (y - oy) as f32;
        let zr = t.z[0] + t.z[2] * fy;
        let fr: [f32; 3] = std::array::from_fn(|k| t.f[k][0] + t.f[k][2] * fy);
        let row = (y - t.band_y0) as usize * w;
        let mut lo = first;
        loop {
            // A chunk may not run past the row: shift it left and keep the
            // lanes from `lo` on.
            let cx = lo.min(w as u32 - N);
            let e = edges_at(cx);
            let bits = covered(&e) & range(cx, lo);
            if bits == 0 {
                break;
            }
            let fx = _mm512_add_ps(_mm512_set1_ps((cx as i32 - ox as i32) as f32), lanef);
            let z = _mm512_add_ps(
                _mm512_set1_ps(zr),
                _mm512_mul_ps(_mm512_set1_ps(t.z[1]), fx),
            );
            let z = _mm512_min_ps(one, _mm512_max_ps(zero, z));
            let at = row + cx as usize;
            let dp = t.depth[at..at + N as usize].as_mut_ptr();
            // SAFETY: `dp` points at 16 f32 of `t.depth` (the slice above).
            let d = unsafe { _mm512_loadu_ps(dp) };
            let pass = (bits & depth_test(t.func, z, d)) as u16;
            if pass != 0 {
                written += pass.count_ones();
                let packed = match t.colour {
                    Color::Constant(c) => _mm512_set1_epi32(c as i32),
                    Color::Varyings { base, d1, d2 } => {
                        let fv: [__m512; 3] = std::array::from_fn(|k| {
                            _mm512_add_ps(
                                _mm512_set1_ps(fr[k]),
                                _mm512_mul_ps(_mm512_set1_ps(t.f[k][1]), fx),
                            )
                        });
                        varyings_rgba(fv, base, d1, d2)
                    }
                };
                let cp = t.color[at..at + N as usize].as_mut_ptr().cast::<i32>();
                // SAFETY: `cp` points at 16 pixels of `t.color` (the slice
                // above); only the lanes of `pass` are written.
                unsafe { _mm512_mask_storeu_epi32(cp, pass, packed) };
                if t.depth_write {
                    // SAFETY: as the load above.
                    unsafe { _mm512_mask_storeu_ps(dp, pass, z) };
                }
            }
            if bits & 0x8000 == 0 || cx + N > x1 {
                break;
            }
            lo = cx + N;
        }
    }
    Some(written)
}

/// [`crate::avx2`]'s weights, colour lanes, quantisation and packing, 16
/// lanes wide (`|inv|` by clearing the sign bit, the same value as `andnot`).
#[inline]
#[target_feature(enable = "avx512f")]
fn varyings_rgba(f: [__m512; 3], base: [f32; 3], d1: [f32; 3], d2: [f32; 3]) -> __m512i {
    let one = _mm512_set1_ps(1.0);
    let inv = _mm512_div_ps(one, _mm512_add_ps(_mm512_add_ps(f[0], f[1]), f[2]));
    let abs = _mm512_castsi512_ps(_mm512_and_si512(
        _mm512_castps_si512(inv),
        _mm512_set1_epi32(0x7FFF_FFFF),
    ));
    let finite = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs, _mm512_set1_ps(f32::INFINITY));
    let third = _mm512_set1_ps(1.0 / 3.0);
    let b1 = _mm512_mask_blend_ps(finite, third, _mm512_mul_ps(f[1], inv));
    let b2 = _mm512_mask_blend_ps(finite, third, _mm512_mul_ps(f[2], inv));
    let ch = |j: usize| {
        let a = _mm512_add_ps(
            _mm512_set1_ps(base[j]),
            _mm512_mul_ps(b1, _mm512_set1_ps(d1[j])),
        );
        let v = _mm512_add_ps(a, _mm512_mul_ps(b2, _mm512_set1_ps(d2[j])));
        let v = _mm512_min_ps(_mm512_max_ps(v, _mm512_setzero_ps()), one);
        let y = _mm512_add_ps(_mm512_mul_ps(v, _mm512_set1_ps(255.0)), _mm512_set1_ps(0.5));
        _mm512_cvttps_epi32(y)
    };
    let (r, g, bl) = (ch(0), ch(1), ch(2));
    _mm512_or_si512(
        _mm512_or_si512(r, _mm512_slli_epi32::<8>(g)),
        _mm512_or_si512(
            _mm512_slli_epi32::<16>(bl),
            _mm512_set1_epi32(0xFF00_0000_u32 as i32),
        ),
    )
}

/// The depth test of 16 lanes as a bit mask: `incoming OP stored`, false
/// for NaN except `!=` (as [`DepthFunc::test`]).
#[inline]
#[target_feature(enable = "avx512f")]
fn depth_test(func: DepthFunc, z: __m512, d: __m512) -> u32 {
    u32::from(match func {
        DepthFunc::Never => 0,
        DepthFunc::Less => _mm512_cmp_ps_mask::<_CMP_LT_OQ>(z, d),
        DepthFunc::Equal => _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(z, d),
        DepthFunc::LessEqual => _mm512_cmp_ps_mask::<_CMP_LE_OQ>(z, d),
        DepthFunc::Greater => _mm512_cmp_ps_mask::<_CMP_GT_OQ>(z, d),
        DepthFunc::NotEqual => _mm512_cmp_ps_mask::<_CMP_NEQ_UQ>(z, d),
        DepthFunc::GreaterEqual => _mm512_cmp_ps_mask::<_CMP_GE_OQ>(z, d),
        DepthFunc::Always => 0xFFFF,
    })
}
