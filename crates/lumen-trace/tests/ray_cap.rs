//! The per-pixel ray cap (`whitted::MAX_RAYS`): a ray tree that the path
//! weight does not prune (a material that is a perfect mirror and glass at
//! once, seen from inside a closed box of it, at the deepest recursion) is
//! cut after `MAX_RAYS` secondary rays a pixel, the same cut on every run
//! and thread count. Without the cap a pixel's tree has about `2^64` rays:
//! this test would not end.

use lumen_light::{Material, Materials};
use lumen_math::{Color, Vec3};
use lumen_trace::whitted::{
    MAX_DEPTH, MAX_RAYS, PixelCamera, TooManyRays, TraceOptions, TraceScene, Tracer,
};
use lumen_trace::{BuildOptions, Ray};

/// The inside of a cube of side 2 around the origin (faces seen from
/// inside are front faces), every face a mirror (`k_r = 1`) of glass of
/// index 10 (Fresnel `F` about 0.67 at normal incidence): a hit casts a
/// mirror ray of weight 1 and a reflected ray of weight `F`, both inside
/// the box, and a refracted one out of it.
fn mirror_glass_box() -> TraceScene {
    let mut s = TraceScene::default();
    let mut m = Material::shiny(Color::splat(0.1), Color::splat(0.5), 20.0);
    m.mirror = Color::WHITE;
    m.transmission = 1.0;
    m.ior = 10.0;
    let surface = s.add_surface(Materials::same(m), false);
    // (axis, u, v) with u x v = axis.
    for (axis, u, v) in [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::Z, Vec3::X, Vec3::Y),
    ] {
        for sign in [1.0f32, -1.0] {
            let c = axis * sign;
            let n = -c;
            let (a, b, cc, d) = (c - u - v, c + u - v, c + u + v, c - u + v);
            // Counter-clockwise seen from the origin.
            if sign > 0.0 {
                s.add_triangle([a, cc, b], [n; 3], surface);
                s.add_triangle([a, d, cc], [n; 3], surface);
            } else {
                s.add_triangle([a, b, cc], [n; 3], surface);
                s.add_triangle([a, cc, d], [n; 3], surface);
            }
        }
    }
    s.lights
        .push(lumen_light::Light::point(Vec3::ZERO, Color::WHITE));
    s.background = Color::new(0.2, 0.3, 0.4);
    s
}

fn opts() -> TraceOptions {
    TraceOptions {
        max_depth: MAX_DEPTH,
        shadows: false,
        ..TraceOptions::default()
    }
}

fn camera(w: u32, h: u32) -> PixelCamera {
    PixelCamera::new(
        lumen_math::glam::camera::rh::proj::opengl::perspective(
            70f32.to_radians(),
            1.5,
            0.01,
            100.0,
        ),
        w,
        h,
    )
}

fn render(scene: &TraceScene, threads: usize) -> Vec<Color> {
    let (w, h) = (6u32, 4u32);
    let cam = camera(w, h);
    let tracer = Tracer::new(scene, opts(), &BuildOptions::default()).unwrap();
    let mut out = vec![Color::BLACK; (w * h) as usize];
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| tracer.render(&cam, w, &mut out, &|_| {}));
    out
}

#[test]
fn an_unpruned_ray_tree_is_cut_the_same_way_on_any_thread_count() {
    let scene = mirror_glass_box();
    let one = render(&scene, 1);
    let three = render(&scene, 3);
    assert_eq!(one, three);
    assert!(
        one.iter()
            .all(|c| c.r.is_finite() && c.g.is_finite() && c.b.is_finite())
    );
    // Every pixel sees the box and its mirrored light: brighter than the
    // local term alone (depth 0).
    let mut local = opts();
    local.max_depth = 0;
    let tracer = Tracer::new(&scene, local, &BuildOptions::default()).unwrap();
    let ray = Ray::new(Vec3::ZERO, Vec3::new(0.1, 0.2, -1.0));
    let flat = tracer.primary(&ray).unwrap();
    let deep = Tracer::new(&scene, opts(), &BuildOptions::default())
        .unwrap()
        .primary(&ray)
        .unwrap();
    assert!(deep.r > flat.r, "{deep:?} vs {flat:?}");
    // `radiance` from a hit inside the box is cut too, and agrees with
    // `primary` for the same ray (every face is front-facing from inside).
    let again = Tracer::new(&scene, opts(), &BuildOptions::default())
        .unwrap()
        .radiance(&ray, 0, Color::WHITE);
    assert_eq!(again, deep);
}

/// The frame's ray budget: the box's frame needs some `n` rays (at most
/// `MAX_RAYS + 1` a pixel, found here by bisection on one thread); a budget
/// of `n` gives the image of the unbounded render, one of `n - 1` is
/// refused, on 1 and 3 threads alike (the count does not depend on the
/// order in which pixels are traced).
#[test]
fn a_frame_over_its_ray_budget_is_an_error_not_a_cut_image() {
    let scene = mirror_glass_box();
    let (w, h) = (6u32, 4u32);
    let cam = camera(w, h);
    let tracer = Tracer::new(&scene, opts(), &BuildOptions::default()).unwrap();
    let pool = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    };
    let fits = |max: u64, threads: usize| {
        let mut out = vec![Color::BLACK; (w * h) as usize];
        let r = pool(threads).install(|| tracer.render_bounded(&cam, w, &mut out, &|_| {}, max));
        (r, out)
    };
    let pixels = u64::from(w * h);
    let (mut lo, mut hi) = (pixels, pixels * (u64::from(MAX_RAYS) + 1));
    assert!(fits(hi, 1).0.is_ok());
    // The least budget that fits is in (lo, hi].
    assert!(fits(lo, 1).0.is_err(), "every pixel casts secondary rays");
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if fits(mid, 1).0.is_ok() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let n = hi;
    // Far more than the local term and far less than the uncut trees.
    assert!(n > pixels * 100, "{n}");
    for threads in [1, 3] {
        let (ok, out) = fits(n, threads);
        assert_eq!(ok, Ok(()));
        assert_eq!(out, render(&scene, threads));
        let (e, _) = fits(n - 1, threads);
        assert_eq!(e, Err(TooManyRays { max: n - 1 }));
        assert!(e.unwrap_err().to_string().contains("more than"));
    }
}
