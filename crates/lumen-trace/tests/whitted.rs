//! The Whitted integrator: shadows, mirrors, glass, threads and bad input.

use lumen_light::{Light, LightModel, Material, Materials, PreparedLights, Spot, Viewer};
use lumen_math::{Color, Mat4, Vec3};
use lumen_trace::whitted::{PixelCamera, TraceOptions, TraceScene, Tracer};
use lumen_trace::{BuildOptions, Ray};
use proptest::prelude::*;

fn quad(scene: &mut TraceScene, c: Vec3, u: Vec3, v: Vec3, surface: u32) {
    let n = u.cross(v).normalize();
    let (a, b, cc, d) = (c - u - v, c + u - v, c + u + v, c - u + v);
    scene.add_triangle([a, b, cc], [n; 3], surface);
    scene.add_triangle([a, cc, d], [n; 3], surface);
}

fn floor_scene(light: Light) -> TraceScene {
    let mut s = TraceScene::default();
    let m = Material::shiny(Color::new(0.6, 0.5, 0.4), Color::splat(0.5), 20.0);
    let floor = s.add_surface(Materials::same(m), false);
    quad(
        &mut s,
        Vec3::new(0.0, -1.0, -10.0),
        Vec3::new(10.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, -10.0),
        floor,
    );
    s.lights.push(light.with_ambient(Color::splat(0.1)));
    s.model = LightModel::OPENGL.with_ambient(Color::splat(0.05));
    s
}

fn light() -> impl Strategy<Value = Light> {
    (
        0u8..3,
        -5.0f32..5.0,
        0.5f32..6.0,
        -15.0f32..-2.0,
        10.0f32..60.0,
    )
        .prop_map(|(kind, x, y, z, cutoff)| {
            let p = Vec3::new(x, y, z);
            match kind {
                0 => Light::point(p, Color::WHITE),
                1 => Light::spot_cutoff(
                    p,
                    Vec3::new(0.0, -1.0, 0.0),
                    lumen_math::Degrees(cutoff),
                    2.0,
                    Color::WHITE,
                ),
                _ => Light::directional(Vec3::new(x, y, z + 8.0), Color::WHITE),
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// 256 lights (point, spot, distant) and floor points: with nothing in
    /// between, the traced colour is exactly lumen-light's local term; with
    /// an occluder between the point and the light, the light adds only its
    /// ambient term (its diffuse and specular are gone), bit for bit.
    #[test]
    fn blocked_lights_add_nothing_unblocked_ones_the_local_term(
        light in light(), qx in -4.0f32..4.0, qz in -12.0f32..-3.0,
    ) {
        let q = Vec3::new(qx, -1.0, qz);
        let ray = Ray::new(Vec3::ZERO, q);
        let options = TraceOptions { max_depth: 0, shadows: true, ..TraceOptions::default() };
        let open = floor_scene(light);
        let tracer = Tracer::new(&open, options, &BuildOptions::default()).unwrap();
        let hit = tracer.bvh().closest_hit(&ray).unwrap();
        let [v0, v1, v2] = open.triangles[hit.prim as usize];
        let p = (1.0 - hit.b1 - hit.b2) * v0 + hit.b1 * v1 + hit.b2 * v2;
        let material = open.surfaces[0].materials.front;
        let local = PreparedLights::new(&open.model, &open.lights, &material).shade(p, Vec3::Y, &Viewer::EYE);
        prop_assert_eq!(tracer.primary(&ray), Some(local));

        // An occluder halfway to the light, facing it.
        let l = if light.position.w == 0.0 {
            light.position.truncate().normalize()
        } else {
            (light.position.truncate() - p).normalize()
        };
        let dist = if light.position.w == 0.0 { 4.0 } else { (light.position.truncate() - p).length() };
        let mid = p + l * (dist * 0.5);
        let (a, b) = (l.any_orthonormal_vector(), l.cross(l.any_orthonormal_vector()));
        let mut blocked = floor_scene(light);
        let occ = blocked.add_surface(Materials::same(Material::default()), false);
        quad(&mut blocked, mid, a * 0.05, b * 0.05, occ);
        let tracer = Tracer::new(&blocked, options, &BuildOptions::default()).unwrap();
        let first = tracer.bvh().closest_hit(&ray).unwrap();
        prop_assume!(first.prim < 2); // the occluder may hide the point itself
        let mut dark = blocked.lights.clone();
        dark[0].diffuse = Color::BLACK;
        dark[0].specular = Color::BLACK;
        let ambient_only = PreparedLights::new(&blocked.model, &dark, &material).shade(p, Vec3::Y, &Viewer::EYE);
        prop_assert_eq!(tracer.primary(&ray), Some(ambient_only));
        // Without shadows the occluder changes nothing.
        let no_shadows = TraceOptions { shadows: false, ..options };
        let tracer = Tracer::new(&blocked, no_shadows, &BuildOptions::default()).unwrap();
        prop_assert_eq!(tracer.primary(&ray), Some(local));
    }
}

/// A perfect mirror floor reflects an emissive wall: the colour is the
/// wall's, and at depth 0 the mirror's own (black) local term.
#[test]
fn a_mirror_shows_what_is_in_the_reflected_direction() {
    let mut s = TraceScene::default();
    let mirror = Material {
        mirror: Color::WHITE,
        ..Material::matte(Color::BLACK)
    };
    let emissive = Material {
        emission: Color::new(0.2, 0.4, 0.8),
        ..Material::matte(Color::BLACK)
    };
    let m = s.add_surface(Materials::same(mirror), false);
    let w = s.add_surface(Materials::same(emissive), false);
    s.model = LightModel::OPENGL.with_ambient(Color::BLACK);
    quad(
        &mut s,
        Vec3::new(0.0, -1.0, -5.0),
        Vec3::new(5.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, -5.0),
        m,
    );
    // A wall above the floor, facing down, that the camera ray cannot see
    // directly (it only goes down).
    quad(
        &mut s,
        Vec3::new(0.0, 3.0, -5.0),
        Vec3::new(0.0, 0.0, -5.0),
        Vec3::new(5.0, 0.0, 0.0),
        w,
    );
    let ray = Ray::new(Vec3::ZERO, Vec3::new(0.0, -1.0, -2.0));
    let opts = |d| TraceOptions {
        max_depth: d,
        ..TraceOptions::default()
    };
    let t = Tracer::new(&s, opts(1), &BuildOptions::default()).unwrap();
    assert_eq!(t.primary(&ray), Some(Color::new(0.2, 0.4, 0.8)));
    let t = Tracer::new(&s, opts(0), &BuildOptions::default()).unwrap();
    assert_eq!(t.primary(&ray), Some(Color::BLACK));
}

/// A slab of clear glass in front of a white background passes (by
/// reflection and transmission) all the light but what the depth and
/// weight limits cut off; with absorption, the transmitted part is
/// Beer-Lambert's `c^(d / D)` times the two Fresnel transmissions.
#[test]
fn glass_conserves_energy_and_absorbs_by_beer_lambert() {
    let glass = |absorb: Color| {
        let mut s = TraceScene::default();
        let m = Material {
            transmission: 1.0,
            ior: 1.5,
            absorption: absorb,
            absorption_distance: 1.0,
            ..Material::matte(Color::BLACK)
        };
        let g = s.add_surface(Materials::same(m), false);
        s.model = LightModel::OPENGL.with_ambient(Color::BLACK);
        s.background = Color::WHITE;
        // A slab 1 thick between z = -3 and z = -4: front face towards +z.
        quad(
            &mut s,
            Vec3::new(0.0, 0.0, -3.0),
            Vec3::X * 50.0,
            Vec3::Y * 50.0,
            g,
        );
        quad(
            &mut s,
            Vec3::new(0.0, 0.0, -4.0),
            Vec3::Y * 50.0,
            Vec3::X * 50.0,
            g,
        );
        s
    };
    let ray = Ray::new(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0));
    let opts = TraceOptions {
        max_depth: 30,
        min_weight: 1e-7,
        shadows: false,
    };
    let clear = glass(Color::WHITE);
    let c = Tracer::new(&clear, opts, &BuildOptions::default())
        .unwrap()
        .primary(&ray)
        .unwrap();
    assert!((c.r - 1.0).abs() < 1e-4 && c.r <= 1.0 + 1e-6, "{c:?}");
    let tinted = glass(Color::new(0.5, 0.5, 0.5));
    let opts = TraceOptions {
        max_depth: 30,
        min_weight: 1e-7,
        shadows: false,
    };
    let c = Tracer::new(&tinted, opts, &BuildOptions::default())
        .unwrap()
        .primary(&ray)
        .unwrap();
    // Paths, with R = 0.04, T = 0.96 at normal incidence and a = 0.5 per
    // crossing: R (front reflection), T a T (straight through), T a R a T
    // (back, then out of the front), and each further pair of internal
    // reflections another (R a)^2.
    let (r, t, a) = (0.04f32, 0.96f32, 0.5f32);
    let want = r + (t * a * t + t * a * r * a * t) / (1.0 - r * r * a * a);
    assert!((c.r - want).abs() < 1e-4, "{} vs {}", c.r, want);
}

fn spheres_scene() -> TraceScene {
    let mut s = TraceScene::default();
    let floor = s.add_surface(
        Materials::same(Material::matte(Color::new(0.7, 0.7, 0.6))),
        false,
    );
    let mirror = s.add_surface(
        Materials::same(Material {
            mirror: Color::splat(0.8),
            ..Material::shiny(Color::splat(0.1), Color::WHITE, 50.0)
        }),
        true,
    );
    let glass = s.add_surface(
        Materials::same(Material {
            transmission: 0.9,
            ior: 1.5,
            ..Material::shiny(Color::splat(0.05), Color::WHITE, 80.0)
        }),
        true,
    );
    quad(
        &mut s,
        Vec3::new(0.0, -1.0, -6.0),
        Vec3::X * 8.0,
        Vec3::new(0.0, 0.0, -8.0),
        floor,
    );
    for (centre, surface) in [
        (Vec3::new(-1.2, 0.0, -6.0), mirror),
        (Vec3::new(1.2, 0.0, -6.0), glass),
    ] {
        let mesh = lumen_math::uv_sphere(24, 12);
        let n = mesh.normals.clone().unwrap();
        for t in mesh.indices.chunks_exact(3) {
            let c = [0, 1, 2].map(|k| mesh.positions[t[k] as usize] + centre);
            s.add_triangle(c, [0, 1, 2].map(|k| n[t[k] as usize]), surface);
        }
    }
    s.lights
        .push(Light::point(Vec3::new(2.0, 4.0, -2.0), Color::WHITE));
    s.lights.push(Light::spot_cutoff(
        Vec3::new(-3.0, 3.0, -5.0),
        Vec3::new(1.0, -1.0, 0.0),
        lumen_math::Degrees(30.0),
        4.0,
        Color::splat(0.5),
    ));
    s.lights.push(Light::directional(
        Vec3::new(-1.0, 2.0, 1.0),
        Color::splat(0.3),
    ));
    s
}

fn render(scene: &TraceScene, threads: usize, opts: TraceOptions) -> Vec<Color> {
    let (w, h) = (48u32, 32u32);
    let cam = PixelCamera::new(
        lumen_math::glam::camera::rh::proj::opengl::perspective(
            50f32.to_radians(),
            1.5,
            0.1,
            100.0,
        ),
        w,
        h,
    );
    let tracer = Tracer::new(scene, opts, &BuildOptions::default()).unwrap();
    let mut out = vec![Color::BLACK; (w * h) as usize];
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| tracer.render(&cam, w, &mut out, &|_| {}));
    out
}

/// A scene with a mirror and a glass sphere, shadows of three light types:
/// 1, 2 and 3 threads give the same image, bit for bit, and it is not
/// blank.
#[test]
fn one_thread_traces_the_same_image_as_many() {
    let s = spheres_scene();
    let opts = TraceOptions {
        max_depth: 6,
        ..TraceOptions::default()
    };
    let one = render(&s, 1, opts);
    assert!(one.iter().filter(|c| **c != Color::BLACK).count() > 500);
    assert_eq!(one, render(&s, 2, opts));
    assert_eq!(one, render(&s, 3, opts));
}

/// NaN and infinite triangles, normals and lights, a degenerate projection
/// and an absurd depth: the tracer returns an image, never panics, and the
/// depth is clamped.
#[test]
fn bad_scenes_give_defined_results() {
    let mut s = spheres_scene();
    s.add_triangle([Vec3::NAN, Vec3::X, Vec3::Y], [Vec3::NAN; 3], 0);
    s.add_triangle([Vec3::ZERO, Vec3::X, Vec3::X * 2.0], [Vec3::ZERO; 3], 1);
    s.add_triangle(
        [
            Vec3::new(0.0, 0.0, -3.0),
            Vec3::new(1.0, 0.0, -3.0),
            Vec3::new(0.0, 1.0, -3.0),
        ],
        [Vec3::ZERO; 3],
        99,
    );
    s.lights.push(Light::point(Vec3::NAN, Color::WHITE));
    s.lights
        .push(Light::point(Vec3::splat(f32::INFINITY), Color::WHITE).with_spot(Spot::None));
    let opts = TraceOptions {
        max_depth: u32::MAX,
        min_weight: 0.0,
        shadows: true,
    };
    let img = render(&s, 2, opts);
    assert_eq!(img.len(), 48 * 32);
    let cam = PixelCamera::new(Mat4::ZERO, 4, 4);
    let t = Tracer::new(&s, opts, &BuildOptions::default()).unwrap();
    let mut out = vec![Color::BLACK; 16];
    t.render(&cam, 4, &mut out, &|_| {});
    assert!(out.iter().all(|c| *c == s.background));
    // A scene too large for the limit is refused.
    assert!(Tracer::new(&s, opts, &BuildOptions { max_bytes: 1000 }).is_err());
}
