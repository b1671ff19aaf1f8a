//! Interpolation and the fragment stage: perspective-correct varyings, flat
//! lanes and the provoking vertex, depth, depth functions, discard, blending.

mod common;

use common::*;
use glam::{DMat4, DVec3, DVec4};
use lumen_math::Vec4;
use lumen_raster::{
    BlendMode, DepthFunc, Fragment, ProvokingVertex, RasterState, Renderer, Vertex, draw_indexed,
};
use proptest::prelude::*;

/// OpenGL's perspective matrix (gluPerspective), in f64.
fn perspective(fovy: f64, aspect: f64, near: f64, far: f64) -> DMat4 {
    let f = 1.0 / (fovy / 2.0).tan();
    DMat4::from_cols(
        DVec4::new(f / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, f, 0.0, 0.0),
        DVec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        DVec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    )
}

fn v3(p: (f64, f64, f64)) -> DVec3 {
    DVec3::new(p.0, p.1, p.2)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// A varying that is a linear function of the object-space position is
    /// reproduced at every covered pixel within 1e-4 (relative to
    /// max(1, |value|)) under random perspective projections: the pixel's
    /// ray is intersected with the triangle's plane in f64 and the function
    /// evaluated there. Barycentrics and depth are checked the same way.
    #[test]
    fn linear_object_space_varyings_are_perspective_correct(
        p in prop::array::uniform3((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)),
        k in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        fovy in 0.3f64..2.0,
        dist in 1.6f64..6.0,
        yaw in -1.5f64..1.5,
        pitch in -1.0f64..1.0,
    ) {
        let (w, h) = (96u32, 64u32);
        let proj = perspective(fovy, w as f64 / h as f64, 0.5, 20.0);
        let view = DMat4::from_translation(DVec3::new(0.0, 0.0, -dist))
            * DMat4::from_rotation_x(pitch)
            * DMat4::from_rotation_y(yaw);
        let m = proj * view;
        let pts = p.map(v3);
        let lin = |q: DVec3| k.0 * q.x + k.1 * q.y + k.2 * q.z + k.3;
        let vertices: Vec<Vertex<2>> = pts
            .iter()
            .map(|&q| {
                let c = m * q.extend(1.0);
                Vertex::new(c.as_vec4(), [lin(q) as f32, 2.0 * lin(q) as f32 - 1.0])
            })
            .collect();
        let rec = Recorder::<2>::new();
        let mut t = target(w, h);
        draw_indexed(&mut t, &no_depth(), &vertices, &[0, 1, 2], &rec);
        let frags = rec.sorted();
        let inv = m.inverse();
        let n = (pts[1] - pts[0]).cross(pts[2] - pts[0]);
        prop_assume!(n.length() > 1e-3);
        for f in &frags {
            // The pixel centre's ray in object space.
            let xn = 2.0 * (f.x as f64 + 0.5) / w as f64 - 1.0;
            let yn = 1.0 - 2.0 * (f.y as f64 + 0.5) / h as f64;
            let a = inv * DVec4::new(xn, yn, -1.0, 1.0);
            let b = inv * DVec4::new(xn, yn, 1.0, 1.0);
            let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
            let denom = n.dot(b - a);
            if denom.abs() < 1e-9 {
                continue;
            }
            let q = a + (b - a) * (n.dot(pts[0] - a) / denom);
            let want = lin(q);
            let tol = 1e-4 * want.abs().max(1.0);
            prop_assert!((f.varyings[0] as f64 - want).abs() <= tol,
                "pixel ({}, {}): {} vs {}", f.x, f.y, f.varyings[0], want);
            prop_assert!((f.varyings[1] as f64 - (2.0 * want - 1.0)).abs() <= 2.0 * tol);
            // Barycentrics of q in the object-space triangle.
            let area = n.length_squared();
            let bary = [
                (pts[1] - q).cross(pts[2] - q).dot(n) / area,
                (pts[2] - q).cross(pts[0] - q).dot(n) / area,
                (pts[0] - q).cross(pts[1] - q).dot(n) / area,
            ];
            for (got, want) in f.barycentric.iter().zip(bary) {
                prop_assert!((*got as f64 - want).abs() <= 1e-4);
            }
            // Window depth of q.
            let c = m * q.extend(1.0);
            let zw = ((c.z / c.w + 1.0) / 2.0).clamp(0.0, 1.0);
            prop_assert!((f.depth as f64 - zw).abs() <= 1e-5, "{} vs {}", f.depth, zw);
        }
    }
}

fn quad(z: f32, colour: [f32; 3]) -> [Vertex<3>; 4] {
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(x, y)| Vertex::new(Vec4::new(x, y, z, 1.0), colour))
}

const QUAD: [u32; 6] = [0, 1, 2, 0, 2, 3];

/// Depth `z` as the 24-bit depth buffer holds it:
/// `round(z (2^24 - 1)) / (2^24 - 1)` (0.5 is not one of its steps).
fn d24(z: f32) -> f32 {
    (z * 16_777_215.0).round_ties_even() / 16_777_215.0
}

fn colour_shader(f: &Fragment<3>) -> Option<[f32; 4]> {
    Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0])
}

#[test]
fn depth_funcs_compare_incoming_with_stored() {
    use DepthFunc::*;
    // The first quad (red) at z_w = 0.5 writes depth 0.5; the second (green)
    // at z_w = z2 is tested against it.
    let red = [255, 0, 0, 255];
    let green = [0, 255, 0, 255];
    for (func, z2, want) in [
        (Never, 0.0, red),
        (Less, -0.5, green),
        (Less, 0.0, red),
        (Equal, 0.0, green),
        (Equal, 0.5, red),
        (LessEqual, 0.0, green),
        (LessEqual, 0.5, red),
        (Greater, 0.5, green),
        (Greater, 0.0, red),
        (NotEqual, 0.5, green),
        (NotEqual, 0.0, red),
        (GreaterEqual, 0.0, green),
        (GreaterEqual, -0.5, red),
        (Always, 0.9, green),
    ] {
        let mut t = target(8, 8);
        let always = RasterState::default().with_depth_func(Always);
        draw_indexed(
            &mut t,
            &always,
            &quad(0.0, [1.0, 0.0, 0.0]),
            &QUAD,
            &colour_shader,
        );
        assert!(t.depth().iter().all(|&d| d == d24(0.5)));
        let state = RasterState::default().with_depth_func(func);
        let s = draw_indexed(
            &mut t,
            &state,
            &quad(z2, [0.0, 1.0, 0.0]),
            &QUAD,
            &colour_shader,
        );
        assert!(t.color().iter().all(|&c| c == want), "{func:?} z2={z2}");
        let passed = want == green;
        assert_eq!(s.pixels_shaded, if passed { 64 } else { 0 }, "{func:?}");
        let zw = (z2 + 1.0) / 2.0;
        assert!(
            t.depth()
                .iter()
                .all(|&d| d == d24(if passed { zw } else { 0.5 }))
        );
    }
}

#[test]
fn depth_write_off_keeps_the_depth_buffer() {
    let mut t = target(8, 8);
    let state = RasterState::default().with_depth_write(false);
    draw_indexed(
        &mut t,
        &state,
        &quad(0.0, [1.0, 1.0, 1.0]),
        &QUAD,
        &colour_shader,
    );
    assert!(t.color().iter().all(|&c| c == [255; 4]));
    assert!(t.depth().iter().all(|&d| d == 1.0));
}

#[test]
fn discarded_fragments_write_neither_colour_nor_depth() {
    let mut t = target(8, 8);
    let shader = |f: &Fragment<3>| f.x.is_multiple_of(2).then_some([1.0; 4]);
    let s = draw_indexed(
        &mut t,
        &RasterState::default(),
        &quad(0.0, [1.0; 3]),
        &QUAD,
        &shader,
    );
    assert_eq!(s.pixels_shaded, 64);
    for y in 0..8 {
        for x in 0..8u32 {
            let written = x.is_multiple_of(2);
            assert_eq!(t.pixel(x, y).unwrap()[0] == 255, written);
            assert_eq!(t.depth_at(x, y).unwrap() == d24(0.5), written);
        }
    }
}

#[test]
fn depth_is_clamped_and_linear_in_window_space() {
    // A quad tilted in depth, orthographic (w = 1): z_w is an affine function
    // of the pixel position.
    let v = [
        (-1.0, -1.0, -1.0),
        (1.0, -1.0, 1.0),
        (1.0, 1.0, 1.0),
        (-1.0, 1.0, -1.0),
    ]
    .map(|(x, y, z)| Vertex::new(Vec4::new(x, y, z, 1.0), [0.0; 3]));
    let rec = Recorder::<3>::new();
    let mut t = target(16, 4);
    draw_indexed(&mut t, &no_depth(), &v, &QUAD, &rec);
    let frags = rec.sorted();
    assert_eq!(frags.len(), 64);
    for f in frags {
        let want = (f.x as f32 + 0.5) / 16.0;
        assert!((f.depth - want).abs() < 1e-6, "{} {}", f.depth, want);
    }
}

#[test]
fn flat_lanes_come_from_the_provoking_vertex() {
    let v = [
        Vertex::new(Vec4::new(-1.0, -1.0, 0.0, 1.0), [0.1, 0.1]),
        Vertex::new(Vec4::new(1.0, -1.0, 0.0, 1.0), [0.2, 0.2]),
        Vertex::new(Vec4::new(-1.0, 1.0, 0.0, 1.0), [0.3, 0.3]),
    ];
    for (pv, want) in [(ProvokingVertex::Last, 0.3), (ProvokingVertex::First, 0.1)] {
        let state = no_depth().with_flat_mask(0b01).with_provoking_vertex(pv);
        let rec = Recorder::<2>::new();
        let mut t = target(8, 8);
        draw_indexed(&mut t, &state, &v, &[0, 1, 2], &rec);
        let frags = rec.sorted();
        assert!(!frags.is_empty());
        // Lane 0 is flat; lane 1 is interpolated and varies.
        assert!(frags.iter().all(|f| f.varyings[0] == want), "{pv:?}");
        assert!(frags.iter().any(|f| (f.varyings[1] - want).abs() > 0.01));
    }
}

#[test]
fn constant_varyings_are_exact() {
    // a = a0 + b1 (a1 - a0) + b2 (a2 - a0) with equal values gives a0 exactly.
    let rec = Recorder::<3>::new();
    let mut t = target(32, 32);
    let v = [
        Vertex::new(Vec4::new(-1.0, -1.0, 0.0, 1.0), [0.7, 0.3, 0.1]),
        Vertex::new(Vec4::new(3.0, -2.0, 0.0, 4.0), [0.7, 0.3, 0.1]),
        Vertex::new(Vec4::new(-0.5, 0.9, 0.0, 1.5), [0.7, 0.3, 0.1]),
    ];
    draw_indexed(&mut t, &no_depth(), &v, &[0, 1, 2], &rec);
    let frags = rec.sorted();
    assert!(frags.len() > 100);
    assert!(frags.iter().all(|f| f.varyings == [0.7, 0.3, 0.1]));
    for f in frags {
        assert!((f.barycentric.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}

#[test]
fn colours_are_quantised_like_gl() {
    // floor(255 v + 0.5), clamped.
    for (v, want) in [
        (0.5f32, 128u8),
        (-1.0, 0),
        (2.0, 255),
        (f32::NAN, 0),
        (1.0 / 255.0, 1),
    ] {
        let mut t = target(2, 2);
        draw_indexed(
            &mut t,
            &no_depth(),
            &quad(0.0, [v, 0.0, 1.0]),
            &QUAD,
            &colour_shader,
        );
        assert_eq!(t.pixel(0, 0).unwrap(), [want, 0, 255, 255], "{v}");
    }
}

#[test]
fn src_alpha_over_blends_with_the_target() {
    let mut t = target(4, 4);
    t.clear([200, 100, 0, 255], 1.0);
    let state = no_depth().with_blend(BlendMode::SrcAlphaOver);
    let shader = |_: &Fragment<3>| Some([1.0, 0.0, 0.0, 0.25]);
    draw_indexed(&mut t, &state, &quad(0.0, [0.0; 3]), &QUAD, &shader);
    // r = 1 * 0.25 + 200/255 * 0.75 = 0.838 -> 214; g = 100/255 * 0.75 -> 75;
    // b = 0; a = 0.25 * 0.25 + 1 * 0.75 = 0.8125 -> 207.
    assert_eq!(t.pixel(1, 1), Some([214, 75, 0, 207]));
}

#[test]
fn later_triangles_win_equal_depth_only_with_lequal() {
    for (func, want) in [
        (DepthFunc::Less, [255, 0, 0, 255]),
        (DepthFunc::LessEqual, [0, 255, 0, 255]),
    ] {
        let mut vs = quad(0.25, [1.0, 0.0, 0.0]).to_vec();
        vs.extend(quad(0.25, [0.0, 1.0, 0.0]));
        let idx: Vec<u32> = QUAD
            .iter()
            .chain(QUAD.iter())
            .enumerate()
            .map(|(i, &k)| k + if i >= 6 { 4 } else { 0 })
            .collect();
        for threads in [1, 2] {
            let mut t = target(130, 70);
            let state = RasterState::default().with_depth_func(func);
            Renderer::with_threads(threads).draw_indexed(&mut t, &state, &vs, &idx, &colour_shader);
            assert!(t.color().iter().all(|&c| c == want), "{func:?}");
        }
    }
}
