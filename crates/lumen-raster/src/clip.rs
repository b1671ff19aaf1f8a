//! Clipping against the view volume as Mesa's llvmpipe clips (its draw
//! module, `draw_pipe_clip.c`), so that the pixels a clipped edge decides
//! are the same.
//!
//! llvmpipe has no guard band (`lp_context.c` turns it off): a triangle that
//! reaches beyond any side of the view volume is clipped against the planes
//! it crosses, in the draw module's order and arithmetic, all in `f32`:
//!
//! - planes, in order: `w - x`, `x + w`, `w - y`, `y + w`, `z + w` (near),
//!   `w - z` (far); the distance of a vertex is that expression (the dot
//!   product with the plane, whose other terms are exact zeros);
//! - only the planes some vertex of the triangle is outside of (`d < 0`);
//! - Sutherland-Hodgman from the polygon's first vertex: a vertex with
//!   `d >= 0` is kept; an edge with `d_prev d <= 0` and `d != d_prev` gets a
//!   new vertex, interpolated from the edge's end nearer the plane:
//!   `v = a + t (b - a)`, `t = d_a / (d_a - d_b)` with `a` the nearer end
//!   (`t` as the draw module computes it, `d / (d - d_prev)` or
//!   `-d_prev / (d - d_prev)`), each component rounded once per operation;
//! - a new vertex's window position is `x (1/w) W/2 + W/2`,
//!   `y (1/w) (-H/2) + H/2` (PNG rows), each operation rounded (C code,
//!   not fused), then snapped like any vertex; the polygon's original
//!   vertices keep their snapped positions;
//! - a non-finite distance discards the triangle;
//! - one departure: a new vertex at `t = 0` or `1` (an end on the plane) is
//!   that end, snapped position included, which keeps shared edges
//!   watertight where the draw module would re-snap the same point with its
//!   unfused transform.
//!
//! The barycentrics of the new vertices follow with the same `t`, so that
//! varyings still come from the original triangle.

/// A vertex of the polygon being clipped: its clip position, its
/// barycentrics in the original triangle, its snapped position if it
/// is one of the original vertices, and a colour interpolated as the draw
/// module interpolates its attributes (used by [`mesa_piece`]; zero in the
/// triangle setup, which needs no colour).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MesaVert {
    pub p: [f32; 4],
    pub b: [f64; 3],
    pub fixed: Option<[i32; 2]>,
    pub c: [f32; 3],
}

/// Most vertices a triangle clipped by the six planes can have.
pub(crate) const MESA_MAX_POLY: usize = 10;

/// The distance of clip position `p` to plane `k` (0..6, the draw module's
/// order).
#[inline]
pub(crate) fn plane_dist(k: usize, p: &[f32; 4]) -> f32 {
    match k {
        0 => p[3] - p[0],
        1 => p[0] + p[3],
        2 => p[3] - p[1],
        3 => p[1] + p[3],
        4 => p[2] + p[3],
        _ => p[3] - p[2],
    }
}

/// The draw module's clip mask of a triangle: bit `k` when some vertex is
/// outside plane `k`.
#[must_use]
pub(crate) fn clip_mask(c: &[[f32; 4]; 3]) -> u32 {
    let mut m = 0;
    for p in c {
        for k in 0..6 {
            if plane_dist(k, p) < 0.0 {
                m |= 1 << k;
            }
        }
    }
    m
}

/// `out + t (in - out)` for each component, as the draw module's `interp`.
/// At `t = 0` or `1` (an end on the plane) it is that end itself, with its
/// snapped position: the draw module's arithmetic gives the same point
/// there up to rounding, and the end keeps shared edges watertight.
fn interp(t: f32, out: &MesaVert, inn: &MesaVert) -> MesaVert {
    if t == 0.0 {
        return *out;
    }
    if t == 1.0 {
        return *inn;
    }
    let mut v = MesaVert::default();
    for k in 0..4 {
        v.p[k] = out.p[k] + t * (inn.p[k] - out.p[k]);
    }
    let t64 = f64::from(t);
    for k in 0..3 {
        v.b[k] = out.b[k] + t64 * (inn.b[k] - out.b[k]);
        v.c[k] = out.c[k] + t * (inn.c[k] - out.c[k]);
    }
    v
}

/// A vertex of [`mesa_piece`]: clip position, colour, and whether it is
/// one of the submitted triangle's vertices.
pub(crate) type PieceVertex = ([f32; 4], [f32; 3], bool);

/// Clips the triangle with clip positions `clip` and colours `rgb` (in
/// submitted order) as the triangle setup does, and returns piece `k` of
/// the fan (see `Setup::piece`) as the draw module emits it, `a_k, a_k+1,
/// a_0`: each vertex's clip position, its colour (a new vertex's
/// `c = c_out + t (c_in - c_out)`, the draw module's `interp_attr`, in
/// `f32`) and whether it is an original vertex (whose window position
/// llvmpipe computes fused; a new one's is the C code's, unfused). `None`
/// when the polygon has no such piece.
#[must_use]
pub(crate) fn mesa_piece(
    clip: [[f32; 4]; 3],
    rgb: [[f32; 3]; 3],
    k: u8,
) -> Option<[PieceVertex; 3]> {
    let mut a = [MesaVert::default(); MESA_MAX_POLY];
    let mut b = [MesaVert::default(); MESA_MAX_POLY];
    for i in 0..3 {
        a[i] = MesaVert {
            p: clip[i],
            b: [0.0; 3],
            fixed: Some([0, 0]),
            c: rgb[i],
        };
    }
    let mut n = 3;
    let mut mask = clip_mask(&clip);
    while mask != 0 {
        let plane = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        n = clip_plane(&a[..n], &mut b, plane)?;
        std::mem::swap(&mut a, &mut b);
        if n < 3 {
            return None;
        }
    }
    let k = usize::from(k);
    if k == 0 || k + 1 >= n {
        return None;
    }
    let v = |m: &MesaVert| (m.p, m.c, m.fixed.is_some());
    Some([v(&a[k]), v(&a[k + 1]), v(&a[0])])
}

/// Clips the polygon `src` against plane `k` into `dst`; returns the new
/// vertex count, or `None` when a distance is not finite (the draw module
/// then drops the triangle).
pub(crate) fn clip_plane(
    src: &[MesaVert],
    dst: &mut [MesaVert; MESA_MAX_POLY],
    k: usize,
) -> Option<usize> {
    let n = src.len();
    let mut out = 0;
    let mut prev = src[0];
    let mut dp_prev = plane_dist(k, &prev.p);
    if !dp_prev.is_finite() {
        return None;
    }
    for i in 1..=n {
        let vert = src[i % n];
        let dp = plane_dist(k, &vert.p);
        if !dp.is_finite() {
            return None;
        }
        if dp_prev >= 0.0 && out < MESA_MAX_POLY {
            dst[out] = prev;
            out += 1;
        }
        let different_sign = dp_prev * dp <= 0.0 && dp - dp_prev != 0.0;
        if different_sign && out < MESA_MAX_POLY {
            let denom = dp - dp_prev;
            let v = if dp < 0.0 {
                // Going out.
                if -dp < dp_prev {
                    interp(dp / denom, &vert, &prev)
                } else {
                    interp(-dp_prev / denom, &prev, &vert)
                }
            } else if -dp_prev < dp {
                // Coming back in, the previous vertex nearer.
                interp(-dp_prev / denom, &prev, &vert)
            } else {
                interp(dp / denom, &vert, &prev)
            };
            dst[out] = v;
            out += 1;
        }
        prev = vert;
        dp_prev = dp;
    }
    Some(out)
}

/// The window position of a new vertex, unsnapped, in PNG coordinates (y
/// down): `x (1/w) W/2 + W/2` and `y (1/w) (-H/2) + H/2`, every operation
/// rounded to `f32`.
#[must_use]
pub(crate) fn window_unfused(p: &[f32; 4], half_w: f32, half_h: f32) -> [f32; 2] {
    let oow = 1.0 / p[3];
    let x = p[0] * oow;
    let y = p[1] * oow;
    let xw = x * half_w + half_w;
    let yw = y * -half_h + half_h;
    [xw, yw]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(p: [f32; 4]) -> MesaVert {
        MesaVert {
            p,
            b: [1.0, 0.0, 0.0],
            fixed: Some([0, 0]),
            c: [0.0; 3],
        }
    }

    #[test]
    fn a_triangle_across_the_right_side_is_cut_on_it() {
        let src = [
            v([0.0, 0.0, 0.0, 1.0]),
            v([3.0, 0.0, 0.0, 1.0]),
            v([0.0, 1.0, 0.0, 1.0]),
        ];
        assert_eq!(clip_mask(&[src[0].p, src[1].p, src[2].p]), 1);
        let mut dst = [MesaVert::default(); MESA_MAX_POLY];
        let n = clip_plane(&src, &mut dst, 0).unwrap();
        assert_eq!(n, 4);
        for d in &dst[..n] {
            assert!(d.p[0] <= 1.0);
        }
        assert!(dst[..n].iter().filter(|d| d.fixed.is_none()).count() == 2);
        assert!(dst[..n].iter().any(|d| d.p[0] == 1.0 && d.p[1] == 0.0));
    }

    #[test]
    fn non_finite_distances_drop_the_triangle() {
        let src = [
            v([0.0, 0.0, 0.0, 1.0]),
            v([f32::NAN, 0.0, 0.0, 1.0]),
            v([0.0, 1.0, 0.0, 1.0]),
        ];
        let mut dst = [MesaVert::default(); MESA_MAX_POLY];
        assert!(clip_plane(&src, &mut dst, 0).is_none());
    }

    #[test]
    fn window_positions_round_each_operation() {
        let [x, y] = window_unfused(&[0.5, -0.5, 0.0, 1.0], 50.0, 40.0);
        assert_eq!((x, y), (75.0, 60.0));
    }
}
