//! The per-pixel ray cap (`whitted::MAX_RAYS`): a ray tree that the path
//! weight does not prune (a material that is a perfect mirror and glass at
//! once, seen from inside a closed box of it, at the deepest recursion) is
//! cut after `MAX_RAYS` secondary rays a pixel, the same cut on every run
//! and thread count. Without the cap a pixel's tree has about `2^64` rays:
//! this test would not end.

use lumen_light::{Material, Materials};
use lumen_math::{Color, Vec3};
use lumen_trace::whitted::{MAX_DEPTH, PixelCamera, TraceOptions, TraceScene, Tracer};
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
    let mut o = TraceOptions::default();
    o.max_depth = MAX_DEPTH;
    o.shadows = false;
    o
}

fn render(scene: &TraceScene, threads: usize) -> Vec<Color> {
    let (w, h) = (6u32, 4u32);
    let cam = PixelCamera::new(
        lumen_math::glam::camera::rh::proj::opengl::perspective(
            70f32.to_radians(),
            1.5,
            0.01,
            100.0,
        ),
        w,
        h,
    );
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
