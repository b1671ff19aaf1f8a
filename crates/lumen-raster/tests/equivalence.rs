//! The traversals and thread counts agree: the scanline reference covers
//! exactly the pixels of the block traversal with the same values (within a
//! stated tolerance), and any number of threads gives the single-threaded
//! image bit for bit.

mod common;

use common::*;
use lumen_math::Vec4;
use lumen_raster::{
    Clear, CullMode, DepthFunc, DrawStats, Fragment, RasterState, Renderer, Vertex, draw_indexed,
    draw_indexed_scanline,
};
use proptest::prelude::*;

/// Random triangles in clip space: mostly on screen, with perspective
/// (w in [0.25, 4]) and some crossing the near plane.
fn scene(seed: u64, n: usize, near_cross: bool) -> (Vec<Vertex<4>>, Vec<u32>) {
    let mut rng = XorShift(seed | 1);
    let mut v = Vec::new();
    for _ in 0..3 * n {
        let w = 0.25 + rng.unit() as f32 * 3.75;
        let x = (rng.unit() as f32 * 2.4 - 1.2) * w;
        let y = (rng.unit() as f32 * 2.4 - 1.2) * w;
        let z = if near_cross && rng.range(0, 4) == 0 {
            -2.0 * w
        } else {
            (rng.unit() as f32 * 1.8 - 0.9) * w
        };
        let a = [
            rng.unit() as f32,
            rng.unit() as f32,
            rng.unit() as f32,
            rng.unit() as f32,
        ];
        v.push(Vertex::new(Vec4::new(x, y, z, w), a));
    }
    // Some small triangles: move the second and third vertex near the first.
    for t in 0..n {
        if rng.range(0, 2) == 0 {
            let base = v[3 * t].clip;
            for k in 1..3 {
                let d = Vec4::new(
                    (rng.unit() as f32 - 0.5) * 0.1,
                    (rng.unit() as f32 - 0.5) * 0.1,
                    0.0,
                    0.0,
                ) * base.w;
                v[3 * t + k].clip = base + d;
            }
        }
    }
    let idx = (0..3 * n as u32).collect();
    (v, idx)
}

/// The window-space gradient `(dz_w/dx, dz_w/dy)` (per pixel) of triangle
/// `c`'s depth, in f64 from its clip positions (valid for any w).
fn depth_gradient(c: [Vec4; 3], w: u32, h: u32) -> [f64; 2] {
    let m = c.map(|c| {
        let (x, y, ww) = (c.x as f64, c.y as f64, c.w as f64);
        [(x + ww) * w as f64 / 2.0, (ww - y) * h as f64 / 2.0, ww]
    });
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let r = [cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])];
    let det = m[0][0] * r[0][0] + m[0][1] * r[0][1] + m[0][2] * r[0][2];
    let g = |k: usize| {
        (0..3)
            .map(|i| 0.5 * c[i].z as f64 * r[i][k] / det)
            .sum::<f64>()
    };
    [g(0), g(1)]
}

/// How far the rasterizer's depth may be from the f64 reference: the
/// depth plane is set up as llvmpipe sets it up (`f32`, relative to pixel
/// `(0, 0)`, from the window positions), so its error grows with the
/// magnitude of the terms, `M = |z_0| + (|dz/dx| + |dz/dy|) (X + Y)` (`X`,
/// `Y`: the largest window coordinates of the vertices and the target), and
/// with the conditioning of the area, `K = (|e| + |f|) / |e - f|` (`e - f`
/// the doubled area as llvmpipe computes it): `1e-6 + 256 * 2^-24 K M`.
/// (128 held until slivers that snapping turns over were drawn, as
/// llvmpipe draws them, instead of dropped: their pixels lie outside the
/// exact triangle, and one such fragment was 1.07 times that bound.)
/// Triangles crossing the near plane are set up piece by piece from their
/// clipped vertices, whose areas the test does not know: `1e-3` there.
fn depth_tolerance(c: [Vec4; 3], w: u32, h: u32) -> f64 {
    if c.iter().any(|c| c.z < -c.w || c.z > c.w) {
        return 1e-3;
    }
    let p = c.map(|c| {
        let (x, y, z, ww) = (c.x as f64, c.y as f64, c.z as f64, c.w as f64);
        [
            (x / ww + 1.0) * w as f64 / 2.0,
            (1.0 - y / ww) * h as f64 / 2.0,
            (z / ww + 1.0) / 2.0,
        ]
    });
    let (dx01, dy01) = (p[0][0] - p[1][0], p[0][1] - p[1][1]);
    let (dx20, dy20) = (p[2][0] - p[0][0], p[2][1] - p[0][1]);
    let (e, f) = (dx01 * dy20, dy01 * dx20);
    let k = (e.abs() + f.abs()) / (e - f).abs();
    let g = depth_gradient(c, w, h);
    let ext = |i: usize, size: u32| p.iter().map(|v| v[i].abs()).fold(size as f64, f64::max);
    let m = p[0][2].abs() + (g[0].abs() + g[1].abs()) * (ext(0, w) + ext(1, h));
    1e-6 + 256.0 * 2f64.powi(-24) * k * m
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Coverage is identical (the same (triangle, pixel) set) and so are the
    /// statistics and flat lanes. Values are f32 plane equations relative to
    /// the bounding box corner against f64 edge/span interpolation, so they
    /// differ by f32 rounding of terms as large as the gradient times the
    /// distance to the corner: barycentrics and varyings in [0, 1] agree
    /// within 2e-3. Depth is llvmpipe's `f32` plane ([`depth_tolerance`]),
    /// then quantised to 24 bits (`6e-8`, inside the `1e-6`).
    #[test]
    fn scanline_matches_blocks(seed in any::<u64>(), n in 1usize..40, near in any::<bool>(),
                               cull in prop::sample::select(vec![CullMode::None, CullMode::Back])) {
        let (w, h) = (80, 60);
        let (v, idx) = scene(seed, n, near);
        let state = no_depth().with_cull(cull).with_flat_mask(0b1000);
        let a = Recorder::<4>::new();
        let b = Recorder::<4>::new();
        let sa = draw_indexed(&mut target(w, h), &state, &v, &idx, &a);
        let sb = draw_indexed_scanline(&mut target(w, h), &state, &v, &idx, &b);
        // The boxes are the tiled renderer's own count (the fill cap); the
        // reference leaves it 0, and it bounds the fragments.
        prop_assert!(sa.boxed_pixels >= sa.pixels_shaded);
        prop_assert_eq!(DrawStats { boxed_pixels: 0, ..sa }, sb);
        let (fa, fb) = (a.sorted(), b.sorted());
        prop_assert_eq!(fa.len(), fb.len());
        for (p, q) in fa.iter().zip(&fb) {
            prop_assert_eq!((p.primitive, p.x, p.y, p.front_facing), (q.primitive, q.x, q.y, q.front_facing));
            let t = 3 * p.primitive as usize;
            let tol = depth_tolerance([v[t].clip, v[t + 1].clip, v[t + 2].clip], w, h);
            prop_assert!(((p.depth - q.depth).abs() as f64) <= tol, "{:?} {:?} {}", p, q, tol);
            for k in 0..3 {
                prop_assert!((p.barycentric[k] - q.barycentric[k]).abs() <= 2e-3, "{:?} {:?}", p, q);
            }
            for k in 0..4 {
                prop_assert!((p.varyings[k] - q.varyings[k]).abs() <= 2e-3, "{:?} {:?}", p, q);
            }
            prop_assert_eq!(p.varyings[3], q.varyings[3]);
        }
    }

}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// With the depth test on and overlapping triangles, 2, 3 and 4 threads
    /// give the single-threaded colour and depth buffers bit for bit.
    #[test]
    fn threads_match_single_threaded(seed in any::<u64>(), n in 1usize..200,
                                     func in prop::sample::select(vec![DepthFunc::Less, DepthFunc::LessEqual, DepthFunc::Always])) {
        let (w, h) = (150, 130);
        let (v, idx) = scene(seed, n, true);
        let state = RasterState::default().with_depth_func(func);
        let shader = |f: &Fragment<4>| Some(f.varyings);
        let mut t1 = target(w, h);
        let s1 = Renderer::with_threads(1).draw_indexed(&mut t1, &state, &v, &idx, &shader);
        for threads in 2..5 {
            let mut tn = target(w, h);
            let sn = Renderer::with_threads(threads).draw_indexed(&mut tn, &state, &v, &idx, &shader);
            prop_assert_eq!(s1, sn);
            prop_assert!(t1 == tn, "{} threads differ", threads);
        }
    }
}

/// Many triangles (several setup chunks per thread) with equal depths, so
/// the submission order decides every pixel: still bit for bit, and a
/// renderer reused across draws gives the same result.
#[test]
fn many_triangles_and_reuse_match_single_threaded() {
    let (w, h) = (300, 200);
    let (mut v, idx) = scene(7, 40_000, true);
    for x in v.iter_mut() {
        x.clip.z = 0.25 * x.clip.w;
    }
    let state = RasterState::default().with_depth_func(DepthFunc::LessEqual);
    let shader = |f: &Fragment<4>| Some(f.varyings);
    let mut t1 = target(w, h);
    let s1 = Renderer::with_threads(1).draw_indexed(&mut t1, &state, &v, &idx, &shader);
    assert!(s1.drawn > 30_000);
    let mut r = Renderer::with_threads(2);
    for _ in 0..2 {
        let mut t2 = target(w, h);
        let s2 = r.draw_indexed(&mut t2, &state, &v, &idx, &shader);
        assert_eq!(s1, s2);
        assert!(t1 == t2);
    }
    let mut t3 = target(w, h);
    Renderer::new().draw_indexed(&mut t3, &state, &v, &idx, &shader);
    assert!(t1 == t3);
}

/// A shrunk proptest failure, kept: a sliver whose depth changes by about 9
/// per pixel, where the f32 depth plane is off by about 1e-5 (within the
/// stated tolerance, [`depth_tolerance`]).
#[test]
fn regression_steep_depth_sliver() {
    let (v, _) = scene(307168695434380730, 17, false);
    let tri = [v[12], v[13], v[14]];
    let g = depth_gradient(tri.map(|v| v.clip), 80, 60);
    assert!(g[0].abs() + g[1].abs() > 10.0);
    let (a, b) = (Recorder::<4>::new(), Recorder::<4>::new());
    draw_indexed(&mut target(80, 60), &no_depth(), &tri, &[0, 1, 2], &a);
    draw_indexed_scanline(&mut target(80, 60), &no_depth(), &tri, &[0, 1, 2], &b);
    let (fa, fb) = (a.sorted(), b.sorted());
    assert_eq!(fa.len(), fb.len());
    let tol = depth_tolerance(tri.map(|v| v.clip), 80, 60);
    for (p, q) in fa.iter().zip(&fb) {
        assert_eq!((p.x, p.y), (q.x, q.y));
        assert!(((p.depth - q.depth).abs() as f64) <= tol);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Clearing inside the draw (each band its own rows) gives what
    /// `Target::clear` then `draw_indexed` gives, on 1 and 2 threads, from a
    /// dirty target; `Renderer::clear` equals `Target::clear`, including the
    /// depth clamp and NaN.
    #[test]
    fn clear_in_draw_matches_clear_then_draw(seed in any::<u64>(), n in 0usize..80, threads in 1usize..3,
                                             depth in prop::sample::select(vec![1.0f32, 0.5, -2.0, 7.0, f32::NAN]),
                                             rgba in any::<[u8; 4]>()) {
        let (w, h) = (150, 130);
        let (v, idx) = scene(seed, n, true);
        let state = RasterState::default();
        let shader = |f: &Fragment<4>| Some(f.varyings);
        let dirty = || {
            let mut t = target(w, h);
            let (v, idx) = scene(seed ^ 0x55, 30, false);
            draw_indexed(&mut t, &state, &v, &idx, &shader);
            t
        };
        let mut want = dirty();
        want.clear(rgba, depth);
        let s1 = draw_indexed(&mut want, &state, &v, &idx, &shader);
        let mut got = dirty();
        let mut r = Renderer::with_threads(threads);
        let s2 = r.draw_indexed_after_clear(&mut got, Clear { rgba, depth }, &state, &v, &idx, &shader);
        prop_assert_eq!(s1, s2);
        prop_assert!(want == got);
        // The clear is used once: the next draw does not clear again.
        let mut again = got.clone();
        r.draw_indexed(&mut again, &state, &v, &idx, &shader);
        draw_indexed(&mut got, &state, &v, &idx, &shader);
        prop_assert!(again == got);
        let mut a = dirty();
        let mut b = dirty();
        a.clear(rgba, depth);
        r.clear(&mut b, Clear { rgba, depth });
        prop_assert!(a == b);
    }
}
