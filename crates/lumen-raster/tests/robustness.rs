//! Bad and extreme input: near-plane crossings, vertices behind the eye, huge
//! coordinates, NaN and infinities, out-of-range indices. Nothing panics,
//! nothing is written outside the target, and the results are defined.

mod common;

use common::*;
use lumen_math::Vec4;
use lumen_raster::{
    CullMode, DrawStats, Fragment, RasterState, Renderer, Vertex, draw, draw_indexed,
};
use proptest::prelude::*;

fn check_sum(s: &DrawStats) {
    assert_eq!(
        s.skipped_invalid + s.outside + s.culled + s.empty + s.drawn,
        s.triangles_in,
        "{s:?}"
    );
}

/// A floor `y = -1` from `z = +10` (behind the eye) to `z = -50`, seen by a
/// camera at the origin looking down -z with near 0.5 and far 100.
#[test]
fn a_floor_crossing_the_near_plane_fills_the_lower_half() {
    let f = 1.0f32; // fovy 90 degrees
    let (n, fa) = (0.5f32, 100.0f32);
    let proj = |x: f32, y: f32, z: f32| {
        Vec4::new(
            f * x,
            f * y,
            (fa + n) / (n - fa) * z + 2.0 * fa * n / (n - fa),
            -z,
        )
    };
    let v = [
        (-50.0, -1.0, 10.0),
        (50.0, -1.0, 10.0),
        (50.0, -1.0, -50.0),
        (-50.0, -1.0, -50.0),
    ]
    .map(|(x, y, z)| Vertex::new(proj(x, y, z), []));
    let (w, h) = (64, 64);
    let counter = Counter::new(w, h);
    let mut t = target(w, h);
    let s = draw_indexed(&mut t, &no_depth(), &v, &[0, 1, 2, 0, 2, 3], &counter);
    check_sum(&s);
    assert_eq!(s.clipped, 2);
    assert_eq!(s.drawn, 2);
    // Rows in the lower half whose view ray hits the floor within 50 units
    // are covered once; the upper half is empty.
    for y in 0..h {
        for x in 0..w {
            let n = counter.get(x, y);
            assert!(n <= 1, "double write at ({x},{y})");
            if y < h / 2 {
                assert_eq!(n, 0, "({x},{y})");
            }
            // y_ndc = 1 - 2 (y + 0.5) / h; the ray hits the floor at
            // distance 1 / -y_ndc; the floor is 100 wide at 50 away.
            let yn = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
            let xn = 2.0 * (x as f32 + 0.5) / w as f32 - 1.0;
            if yn < -0.05 && (xn / -yn).abs() < 49.0 {
                assert_eq!(n, 1, "({x},{y})");
            }
        }
    }
}

#[test]
fn triangles_behind_the_eye_are_rejected() {
    // All w < 0 and z > w: outside the far side; mirrored images must not appear.
    let v = [
        Vertex::new(Vec4::new(-0.5, -0.5, 0.5, -1.0), []),
        Vertex::new(Vec4::new(0.5, -0.5, 0.5, -1.0), []),
        Vertex::new(Vec4::new(0.0, 0.5, 0.5, -1.0), []),
    ];
    let mut t = target(16, 16);
    let counter = Counter::new(16, 16);
    let s = draw_indexed(&mut t, &no_depth(), &v, &[0, 1, 2], &counter);
    check_sum(&s);
    assert_eq!(s.drawn, 0);
    assert!(
        counter
            .counts
            .iter()
            .all(|c| c.load(std::sync::atomic::Ordering::Relaxed) == 0)
    );
}

#[test]
fn huge_coordinates_are_clipped_to_the_guard_band() {
    // In NDC: (0, 0), (1e30, 0), (0, 1e30): the upper-right quadrant (GL) of
    // the screen, which is the upper right of the image.
    let v = [
        Vertex::new(Vec4::new(0.0, 0.0, 0.0, 1.0), []),
        Vertex::new(Vec4::new(1e30, 0.0, 0.0, 1.0), []),
        Vertex::new(Vec4::new(0.0, 1e30, 0.0, 1.0), []),
    ];
    let (w, h) = (32, 32);
    let counter = Counter::new(w, h);
    let mut t = target(w, h);
    let s = draw_indexed(&mut t, &no_depth(), &v, &[0, 1, 2], &counter);
    check_sum(&s);
    assert_eq!(s.clipped, 1);
    for y in 0..h {
        for x in 0..w {
            // The edges x_w = 16 and y_w = 16 pass between pixel centres;
            // the far edge is clipped to the guard band, far off screen.
            let want = (x >= 16 && y < 16) as u32;
            assert_eq!(counter.get(x, y), want, "({x},{y})");
        }
    }
}

#[test]
fn non_finite_vertices_drop_the_triangle() {
    let good = Vertex::new(Vec4::new(-1.0, -1.0, 0.0, 1.0), [0.5]);
    let good2 = Vertex::new(Vec4::new(1.0, -1.0, 0.0, 1.0), [0.5]);
    let good3 = Vertex::new(Vec4::new(0.0, 1.0, 0.0, 1.0), [0.5]);
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        for lane in 0..4 {
            let mut c = Vec4::new(0.0, 1.0, 0.0, 1.0);
            c[lane] = bad;
            let v = [good, good2, Vertex::new(c, [0.5])];
            let mut t = target(8, 8);
            let before = t.clone();
            let s = draw(&mut t, &RasterState::default(), &v, &|_: &Fragment<1>| {
                Some([1.0; 4])
            });
            check_sum(&s);
            assert_eq!(s.skipped_invalid, 1);
            assert_eq!(t, before);
        }
    }
    // A NaN varying does not stop the triangle; the shader sees it.
    let v = [good, good2, Vertex::new(good3.clip, [f32::NAN])];
    let mut t = target(8, 8);
    let s = draw(&mut t, &no_depth(), &v, &|_: &Fragment<1>| Some([1.0; 4]));
    assert_eq!(s.drawn, 1);
}

#[test]
fn out_of_range_indices_are_skipped_and_counted() {
    let v = mesh_vertices(&[[0, 0], [256 * 8, 0], [0, 256 * 8]], 8, 8);
    let mut t = target(8, 8);
    let shader = |_: &Fragment<0>| Some([1.0; 4]);
    let s = draw_indexed(
        &mut t,
        &no_depth(),
        &v,
        &[0, 1, 2, 0, 1, 3, u32::MAX, 0, 1, 2, 2],
        &shader,
    );
    check_sum(&s);
    assert_eq!(s.triangles_in, 3);
    assert_eq!(s.skipped_invalid, 2);
    assert_eq!(s.drawn, 1);
    // Empty input.
    let s = draw_indexed(&mut t, &no_depth(), &v, &[], &shader);
    assert_eq!(s, DrawStats::default());
    let s = draw(&mut t, &no_depth(), &v[..2], &shader);
    assert_eq!(s.triangles_in, 0);
}

#[test]
fn degenerate_and_tiny_triangles_are_empty() {
    let (w, h) = (16, 16);
    let v = mesh_vertices(
        &[
            [256, 256],
            [256 * 9, 256 * 9],
            [256 * 5, 256 * 5], // collinear
            [300, 300],
            [310, 300],
            [300, 310], // between centres
        ],
        w,
        h,
    );
    let mut t = target(w, h);
    let s = draw_indexed(
        &mut t,
        &no_depth(),
        &v,
        &[0, 1, 2, 3, 4, 5, 0, 0, 0],
        &|_: &Fragment<0>| Some([1.0; 4]),
    );
    check_sum(&s);
    assert_eq!(s.empty, 3);
    assert_eq!(s.pixels_shaded, 0);
}

/// Clip coordinates from a few interesting magnitudes and signs.
fn wild() -> impl Strategy<Value = f32> {
    prop_oneof![
        -3.0f32..3.0,
        -1e6f32..1e6,
        prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e30,
            -1e30,
            1e-30,
            -1e-30,
            1e38,
            -1e38,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Arbitrary clip coordinates, including w <= 0, huge values and
    /// non-finite ones: no panic, every fragment inside the target with
    /// finite depth in [0, 1], stats that add up, and the same result on
    /// two threads.
    #[test]
    fn wild_clip_coordinates_are_safe(
        c in prop::collection::vec((wild(), wild(), wild(), wild()), 3..13),
        cull in prop::sample::select(vec![CullMode::None, CullMode::Back, CullMode::Front]),
    ) {
        let (w, h) = (40, 24);
        let v: Vec<Vertex<1>> = c
            .iter()
            .map(|&(x, y, z, ww)| Vertex::new(Vec4::new(x, y, z, ww), [1.0]))
            .collect();
        let idx: Vec<u32> = (0..v.len() as u32).collect();
        let shader = |f: &Fragment<1>| {
            assert!(f.x < w && f.y < h);
            assert!((0.0..=1.0).contains(&f.depth));
            Some([1.0; 4])
        };
        let state = RasterState::default().with_cull(cull);
        let mut t1 = target(w, h);
        let s1 = draw_indexed(&mut t1, &state, &v, &idx, &shader);
        check_sum(&s1);
        let mut t2 = target(w, h);
        let s2 = Renderer::with_threads(2).draw_indexed(&mut t2, &state, &v, &idx, &shader);
        prop_assert_eq!(s1, s2);
        prop_assert_eq!(t1, t2);
    }
}
