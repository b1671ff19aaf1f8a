//! The lecture's scanline traversal, kept as a readable reference: for each
//! scan line, the values where it meets the left and right edges are
//! interpolated from the edges' end points (Gouraud step 3), then along the
//! span between them (step 4).

use crate::fragment::{Fragment, FragmentShader, Vertex};
use crate::raster::Band;
use crate::segments::{INDEXED_SEGMENT, clipped_segments};
use crate::setup::{Edge, Outcome, Piece, PreVertex, Setup, Viewport, setup_triangle};
use crate::state::{DrawStats, RasterState};
use crate::target::Target;

/// The values interpolated linearly in window space: window depth `z_w`,
/// `1/w`, and the barycentrics and varyings divided by `w`.
#[derive(Clone, Copy)]
struct Q<const N: usize> {
    zw: f64,
    inv_w: f64,
    bary: [f64; 3],
    var: [f64; N],
}

impl<const N: usize> Q<N> {
    /// `self + t (other - self)`.
    fn lerp(&self, other: &Self, t: f64) -> Self {
        let l = |a: f64, b: f64| a + t * (b - a);
        Self {
            zw: l(self.zw, other.zw),
            inv_w: l(self.inv_w, other.inv_w),
            bary: std::array::from_fn(|k| l(self.bary[k], other.bary[k])),
            var: std::array::from_fn(|k| l(self.var[k], other.var[k])),
        }
    }

    /// `sum s_j q_j`.
    fn combine(q: &[Self; 3], s: [f64; 3]) -> Self {
        let c = |f: &dyn Fn(&Self) -> f64| s[0] * f(&q[0]) + s[1] * f(&q[1]) + s[2] * f(&q[2]);
        Self {
            zw: c(&|q| q.zw),
            inv_w: c(&|q| q.inv_w),
            bary: std::array::from_fn(|k| c(&|q| q.bary[k])),
            var: std::array::from_fn(|k| c(&|q| q.var[k])),
        }
    }
}

/// Draws like [`draw_indexed`](crate::draw_indexed) (same setup, clipping,
/// snapping, fill rule and fragment stage, single-threaded, no tiles) but
/// traverses each triangle by scan lines.
///
/// Coverage: on pixel row `y`, each edge function `a x + b y + c > 0` bounds
/// `x` from one side: `x >= ceil((1 - n) / a)` for `a > 0` (a left edge) and
/// `x <= floor((n - 1) / -a)` for `a < 0` (a right edge), with `n = b y + c`,
/// so the span is computed exactly and equals the block traversal's coverage.
///
/// Values: at the row's centre line the left and right edges (from the
/// unsnapped vertex positions) give `z_w`, `1/w` and `a/w` by linear
/// interpolation between their end points, then the span gives them at each
/// pixel centre by linear interpolation between the two edge points;
/// finally `a = (a/w) / (1/w)`. Everything here is in f64, so the values
/// differ from the block traversal's f32 planes by rounding only.
pub fn draw_indexed_scanline<const N: usize, S: FragmentShader<N>>(
    target: &mut Target,
    state: &RasterState,
    vertices: &[Vertex<N>],
    indices: &[u32],
    shader: &S,
) -> DrawStats {
    let (w, h) = (target.width(), target.height());
    let vp = Viewport::new(w, h);
    let width = w as usize;
    let (color, depth) = target.buffers_mut();
    // The reference path: its own buffers, not the pool's.
    let mut scratch = crate::scratch::Scratch::<N>::boxed();
    let mut band = Band::new(
        state,
        vertices,
        shader,
        width,
        0,
        color,
        depth,
        &mut scratch,
    );
    let mut stats = DrawStats {
        triangles_in: (indices.len() / 3) as u64,
        ..DrawStats::default()
    };
    // The draw segments Mesa's pipeline culls (`crate::segments`).
    let mut segments = Vec::new();
    if state.cull != crate::CullMode::None {
        let count = indices.len() / 3;
        let outside = |i: usize| PreVertex::new(&vp, vertices[i].clip).outside_view();
        clipped_segments(Some(indices), count, vertices.len(), outside, &mut segments);
    }
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        let idx = [tri[0], tri[1], tri[2]];
        let (Some(a), Some(b), Some(c)) = (
            vertices.get(idx[0] as usize),
            vertices.get(idx[1] as usize),
            vertices.get(idx[2] as usize),
        ) else {
            stats.skipped_invalid += 1;
            continue;
        };
        let mut emit = |s: &Setup, p: &Piece| scan_piece(&vp, &mut band, s, p, [a, b, c]);
        let clip = [a.clip, b.clip, c.clip];
        let pre = clip.map(|c| PreVertex::new(&vp, c));
        let (outcome, clipped) = setup_triangle(
            &vp,
            state.winding_cull(),
            state.cw(),
            t as u32,
            idx,
            clip,
            pre,
            segments.get(t / INDEXED_SEGMENT).is_some_and(|&b| b),
            &mut emit,
        );
        stats.clipped += clipped as u64;
        match outcome {
            Outcome::Invalid => stats.skipped_invalid += 1,
            Outcome::Outside => stats.outside += 1,
            Outcome::Culled => stats.culled += 1,
            Outcome::Empty => stats.empty += 1,
            Outcome::Drawn => stats.drawn += 1,
        }
    }
    stats.pixels_shaded = band.shaded;
    stats
}

/// Scan-converts one piece.
fn scan_piece<const N: usize, S: FragmentShader<N>>(
    vp: &Viewport,
    band: &mut Band<'_, N, S>,
    s: &Setup,
    piece: &Piece,
    tri: [&Vertex<N>; 3],
) {
    let edges = Edge::triangle(&s.v);
    // Per-vertex values of the piece: its clip-space barycentrics in the
    // submitted triangle give the varyings (exactly the vertex's own for an
    // unclipped triangle).
    let pos: [[f64; 2]; 3] = piece.clip.map(|c| vp.window_png(c));
    let q: [Q<N>; 3] = std::array::from_fn(|j| {
        let c = piece.clip[j];
        let inv_w = 1.0 / c[3] as f64;
        let b = piece.bary[j];
        let var: [f64; N] = std::array::from_fn(|k| {
            b[0] * tri[0].varyings[k] as f64
                + b[1] * tri[1].varyings[k] as f64
                + b[2] * tri[2].varyings[k] as f64
        });
        Q {
            zw: 0.5 + 0.5 * c[2] as f64 * inv_w,
            inv_w,
            bary: b.map(|v| v * inv_w),
            var: var.map(|v| v * inv_w),
        }
    });
    let provoking = tri[band.state.provoking_vertex.index()].varyings;
    let flat = band.state.flat_mask;

    for y in s.bbox[1] as i64..=s.bbox[3] as i64 {
        // Step 3a: the covered span of this scan line, exactly.
        let mut xl = s.bbox[0] as i64;
        let mut xr = s.bbox[2] as i64;
        for e in &edges {
            let n = e.b * y + e.c;
            if e.a > 0 {
                xl = xl.max(-(n - 1).div_euclid(e.a));
            } else if e.a < 0 {
                xr = xr.min((n - 1).div_euclid(-e.a));
            } else if n <= 0 {
                xr = xl - 1;
            }
        }
        if xl > xr {
            continue;
        }
        // Step 3b: the values where the row's centre line meets the left and
        // right edges.
        let yc = y as f64 + 0.5;
        let left = edge_point(&pos, &q, yc, true);
        let right = edge_point(&pos, &q, yc, false);
        for x in xl..=xr {
            let xc = x as f64 + 0.5;
            // Step 4: along the span.
            let v = match (left, right) {
                (Some((x_l, q_l)), Some((x_r, q_r))) if (x_r - x_l).abs() > 1e-9 => {
                    q_l.lerp(&q_r, (xc - x_l) / (x_r - x_l))
                }
                _ => Q::combine(&q, screen_barycentrics(&pos, xc, yc)),
            };
            let varyings: [f32; N] = std::array::from_fn(|k| {
                if k < 64 && flat >> k & 1 == 1 {
                    provoking[k]
                } else {
                    (v.var[k] / v.inv_w) as f32
                }
            });
            let frag = Fragment {
                x: x as u32,
                y: y as u32,
                depth: crate::depth::quantize_depth((v.zw as f32).clamp(0.0, 1.0)),
                varyings,
                barycentric: v.bary.map(|b| (b / v.inv_w) as f32),
                front_facing: s.front,
                primitive: s.prim,
            };
            band.shade_one(&frag);
        }
    }
}

/// Where the line `y = yc` meets a left (`dy < 0` in a positively oriented
/// triangle, y down) or right (`dy > 0`) edge, and the values there: the edge
/// whose y range contains `yc`, else the nearest one.
fn edge_point<const N: usize>(
    pos: &[[f64; 2]; 3],
    q: &[Q<N>; 3],
    yc: f64,
    left: bool,
) -> Option<(f64, Q<N>)> {
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..3 {
        let j = (i + 1) % 3;
        let dy = pos[j][1] - pos[i][1];
        if (left && dy >= 0.0) || (!left && dy <= 0.0) {
            continue;
        }
        let (lo, hi) = (pos[i][1].min(pos[j][1]), pos[i][1].max(pos[j][1]));
        let miss = (lo - yc).max(yc - hi).max(0.0);
        if best.is_none_or(|(m, _, _)| miss < m) {
            best = Some((miss, i, j));
        }
    }
    let (_, i, j) = best?;
    let t = (yc - pos[i][1]) / (pos[j][1] - pos[i][1]);
    Some((pos[i][0] + t * (pos[j][0] - pos[i][0]), q[i].lerp(&q[j], t)))
}

/// Screen-space barycentrics of `(x, y)` in the triangle `pos` (the fallback
/// for a degenerate span); `(1, 0, 0)` for a zero-area triangle.
fn screen_barycentrics(pos: &[[f64; 2]; 3], x: f64, y: f64) -> [f64; 3] {
    let area = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let total = area(pos[0], pos[1], pos[2]);
    if total == 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let p = [x, y];
    [
        area(p, pos[1], pos[2]) / total,
        area(pos[0], p, pos[2]) / total,
        area(pos[0], pos[1], p) / total,
    ]
}
