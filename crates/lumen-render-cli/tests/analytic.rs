//! Analytic checks of the shading strategies through the facade: values
//! computed by hand from the lecture's formulas, and the relations between
//! flat, Gouraud and Phong shading that the gallery's figures show.

use image::RgbaImage;
use lumen_render::light::{Degrees, Light, LightModel, Material, Materials};
use lumen_render::math::{Color, Mat4, Mesh, Vec3, plane_grid, uv_sphere};
use lumen_render::shade::{DebugView, FlatSource, Shading, Term};
use lumen_render::{Camera, Culling, Object, Projection, RenderOptions, Scene, render};

fn options(w: u32, h: u32, shading: Shading) -> RenderOptions {
    RenderOptions::default()
        .with_size(w, h)
        .with_shading(shading)
        .with_culling(Culling::Back)
}

fn px(img: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

fn max_diff(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// `floor(255 v + 0.5)` of the clamped value, as lumen and OpenGL quantise.
fn quantize(v: f64) -> u8 {
    (255.0 * v.clamp(0.0, 1.0) + 0.5).floor() as u8
}

/// The sphere of the centre-pixel test: a vertex of `uv_sphere(64, 32)` sits
/// at `(0, 0, 1)` (stack 16, slice 48), and with an odd output size the
/// centre pixel's centre is exactly on the view axis, so the pixel is lit
/// with the normal `n = (0, 0, 1)` at `p = (0, 0, 1)`.
fn centre_scene(model: LightModel) -> (Scene, Camera, RenderOptions) {
    let material = Material {
        ambient: Color::new(0.3, 0.2, 0.1),
        diffuse: Color::new(0.5, 0.4, 0.3),
        specular: Color::splat(0.4),
        shininess: 10.0,
        ..Material::default()
    };
    let mut scene = Scene::new();
    scene.add(Object::new(
        "sphere",
        uv_sphere(64, 32),
        Materials::same(material),
    ));
    // l = (1, 2, 2) / 3 exactly.
    scene.add_light(
        Light::directional(Vec3::new(1.0, 2.0, 2.0), Color::WHITE)
            .with_ambient(Color::splat(0.1))
            .with_diffuse(Color::splat(0.8))
            .with_specular(Color::splat(0.6)),
    );
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 30.0);
    let opts = options(65, 65, Shading::Phong).with_light_model(model);
    (scene, camera, opts)
}

/// The lecture's formula at the centre pixel, by hand:
/// `I = k_a I_a + k_a L_a + k_d L_d (l.n) + k_s L_s s` with `n = v = (0, 0, 1)`,
/// `l = (1, 2, 2) / 3`, so `l.n = 2/3`, and the specular factor
/// `s = (n.h)^10` with `h = (l + v) / |l + v|`, `n.h = 5 / sqrt(30)`
/// (Blinn-Phong), or `s = (r.v)^10` with `r = 2 (n.l) n - l = (-1, -2, 2) / 3`,
/// `r.v = 2/3` (Phong).
fn hand_computed(blinn: bool) -> [u8; 3] {
    let (ka, kd, ks) = ([0.3, 0.2, 0.1], [0.5, 0.4, 0.3], 0.4);
    let (global, la, ld, ls) = (0.2, 0.1, 0.8, 0.6);
    let n_dot_l: f64 = 2.0 / 3.0;
    let cos = if blinn { 5.0 / 30f64.sqrt() } else { 2.0 / 3.0 };
    let spec = cos.powf(10.0);
    let mut out = [0u8; 3];
    for k in 0..3 {
        let i = ka[k] * global + ka[k] * la + kd[k] * ld * n_dot_l + ks * ls * spec;
        out[k] = quantize(i);
    }
    out
}

#[test]
fn phong_centre_pixel_matches_the_formula_by_hand() {
    for (model, blinn) in [(LightModel::OPENGL, true), (LightModel::TEXTBOOK, false)] {
        let (scene, camera, opts) = centre_scene(model);
        let img = render(&scene, &camera, &opts).unwrap();
        let got = px(&img, 32, 32);
        let want = hand_computed(blinn);
        assert!(
            max_diff(got, want) <= 1,
            "blinn = {blinn}: rendered {got:?}, by hand {want:?}"
        );
    }
    // The two specular terms differ here, so the test tells them apart.
    assert_ne!(hand_computed(true), hand_computed(false));
}

/// A dome-like grid facing the camera: 8 x 8 vertices 8 pixels apart, each
/// exactly on a pixel centre of a 64 x 64 orthographic view of [-1, 1]^2
/// (vertex `(i, j)` at `x = -1 + (1 + 16 i) / 64` lands on pixel
/// `(8 i, 63 - 8 j)`), with normals `normalize(0.8 x, 0.8 y, 1)`, and the
/// pixels of its 36 interior vertices.
fn vertex_grid() -> (Mesh, Vec<(u32, u32)>) {
    let n = 8u32;
    let coord = |k: u32| -1.0 + (1.0 + 16.0 * k as f32) / 64.0;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut pixels = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (coord(i), coord(j));
            positions.push(Vec3::new(x, y, 0.0));
            normals.push(Vec3::new(0.8 * x, 0.8 * y, 1.0).normalize());
            // Interior vertices only: the fill rule leaves pixels on the
            // mesh's bottom and right edges to a neighbour that is not there.
            if (1..n - 1).contains(&i) && (1..n - 1).contains(&j) {
                pixels.push((8 * i, 63 - 8 * j));
            }
        }
    }
    let mut indices = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i;
            let (b, c, d) = (a + 1, a + n, a + n + 1);
            // Counter-clockwise seen from +z.
            indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    let mesh = Mesh {
        positions,
        normals: Some(normals),
        colors: None,
        uvs: None,
        indices,
    };
    (mesh, pixels)
}

#[test]
fn gouraud_equals_phong_at_the_vertices() {
    let (mesh, vertex_pixels) = vertex_grid();
    assert!(mesh.validate().is_ok());
    let material = Material::shiny(Color::new(0.6, 0.3, 0.2), Color::splat(0.8), 30.0);
    let mut scene = Scene::new();
    scene.add(Object::new("grid", mesh, Materials::same(material)));
    scene.add_light(Light::directional(Vec3::new(-0.3, 0.4, 1.0), Color::WHITE));
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 2.0), Vec3::ZERO, Vec3::Y, 40.0)
        .with_projection(Projection::Orthographic {
            half_height: 1.0,
            aspect: None,
            near: 0.1,
            far: 10.0,
        });
    let gouraud = render(&scene, &camera, &options(64, 64, Shading::Gouraud)).unwrap();
    let phong = render(&scene, &camera, &options(64, 64, Shading::Phong)).unwrap();
    assert_eq!(vertex_pixels.len(), 36);
    for &(x, y) in &vertex_pixels {
        let (g, p) = (px(&gouraud, x, y), px(&phong, x, y));
        assert!(
            max_diff(g, p) <= 1,
            "vertex pixel ({x}, {y}): {g:?} vs {p:?}"
        );
        assert!(p[0] > 20, "the vertex pixel ({x}, {y}) is covered");
    }
    // Between the vertices the two differ (the highlight), so the check
    // above is not vacuous.
    let most = (0..64)
        .flat_map(|y| (0..64).map(move |x| (x, y)))
        .map(|(x, y)| max_diff(px(&gouraud, x, y), px(&phong, x, y)))
        .max()
        .unwrap();
    assert!(most >= 5, "Gouraud and Phong differ by at most {most}");
}

/// A low-poly sphere, each triangle drawn as its own object whose only
/// colour is a unique emission: pixel values are triangle ids (0 is the
/// background).
fn id_scene(mesh: &Mesh, transform: Mat4) -> Scene {
    let normals = mesh.normals.clone().unwrap();
    let mut scene = Scene::new();
    for (t, tri) in mesh.triangles().enumerate() {
        let id = t as u32 + 1;
        assert!(id < 256);
        let part = Mesh {
            positions: tri.iter().map(|&i| mesh.positions[i as usize]).collect(),
            normals: Some(tri.iter().map(|&i| normals[i as usize]).collect()),
            colors: None,
            uvs: None,
            indices: vec![0, 1, 2],
        };
        let m = Material {
            ambient: Color::BLACK,
            diffuse: Color::BLACK,
            specular: Color::BLACK,
            emission: Color::new(id as f32 / 255.0, 0.0, 0.0),
            ..Material::default()
        };
        scene.add(Object::new(format!("t{t}"), part, Materials::same(m)).with_transform(transform));
    }
    scene
}

#[test]
fn flat_shading_is_constant_per_triangle() {
    let mesh = uv_sphere(10, 6);
    let transform = Mat4::from_rotation_y(0.4) * Mat4::from_rotation_x(0.3);
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y, 45.0);
    let mut ids = id_scene(&mesh, transform);
    ids.lights.clear();
    let id_img = render(
        &ids,
        &camera,
        &options(96, 96, Shading::Flat(FlatSource::Centroid))
            .with_light_model(LightModel::OPENGL.with_ambient(Color::BLACK)),
    )
    .unwrap();
    let mut scene = Scene::new();
    scene.add(
        Object::new(
            "sphere",
            mesh.clone(),
            Materials::same(Material::shiny(
                Color::new(0.7, 0.4, 0.2),
                Color::splat(0.8),
                20.0,
            )),
        )
        .with_transform(transform),
    );
    scene.add_light(Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE));
    for source in [
        FlatSource::Centroid,
        FlatSource::LastVertex,
        FlatSource::FirstVertex,
    ] {
        let img = render(&scene, &camera, &options(96, 96, Shading::Flat(source))).unwrap();
        let mut colour_of: std::collections::HashMap<u8, [u8; 3]> = Default::default();
        let mut distinct = std::collections::HashSet::new();
        for y in 0..96 {
            for x in 0..96 {
                let id = id_img.get_pixel(x, y).0[0];
                if id == 0 {
                    continue;
                }
                let c = px(&img, x, y);
                distinct.insert(c);
                let first = *colour_of.entry(id).or_insert(c);
                assert_eq!(first, c, "{source:?}: triangle {id} at ({x}, {y})");
            }
        }
        assert!(colour_of.len() >= 20, "{} triangles seen", colour_of.len());
        assert!(distinct.len() >= 10, "{} colours", distinct.len());
    }
}

/// The mean absolute difference (per channel, over all pixels) of two
/// images of the same size.
fn mean_abs(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let sum: u64 = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| {
            (0..3)
                .map(|k| u64::from(p.0[k].abs_diff(q.0[k])))
                .sum::<u64>()
        })
        .sum();
    sum as f64 / (3 * a.width() * a.height()) as f64
}

#[test]
fn gouraud_converges_to_phong_as_the_tessellation_gets_finer() {
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, Vec3::Y, 40.0);
    let mut errors = Vec::new();
    for slices in [8, 16, 32, 64] {
        let mut scene = Scene::new();
        scene.add(Object::new(
            "sphere",
            uv_sphere(slices, slices / 2),
            Materials::same(Material::shiny(
                Color::new(0.7, 0.35, 0.2),
                Color::splat(0.7),
                40.0,
            )),
        ));
        scene.add_light(Light::directional(Vec3::new(-1.0, 0.5, 0.8), Color::WHITE));
        let g = render(&scene, &camera, &options(128, 128, Shading::Gouraud)).unwrap();
        let p = render(&scene, &camera, &options(128, 128, Shading::Phong)).unwrap();
        errors.push(mean_abs(&g, &p));
    }
    for w in errors.windows(2) {
        assert!(w[1] < w[0], "the error does not fall: {errors:?}");
    }
    assert!(errors[3] < errors[0] / 4.0, "{errors:?}");
}

#[test]
fn ambient_plus_diffuse_plus_specular_is_the_phong_image() {
    // Unsaturated material and light, so that the sum is not clamped.
    let material = Material::shiny(Color::new(0.5, 0.3, 0.2), Color::splat(0.4), 30.0);
    let mut scene = Scene::new();
    scene.add(Object::new(
        "sphere",
        uv_sphere(48, 24),
        Materials::same(material),
    ));
    scene.add_light(
        Light::directional(Vec3::new(-1.0, 0.35, 0.6), Color::splat(0.9))
            .with_ambient(Color::splat(0.2)),
    );
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 3.4), Vec3::ZERO, Vec3::Y, 40.0);
    let shot = |s| render(&scene, &camera, &options(96, 96, s)).unwrap();
    let terms: Vec<RgbaImage> = [Term::Ambient, Term::Diffuse, Term::Specular]
        .into_iter()
        .map(|t| shot(Shading::Debug(DebugView::Term(t))))
        .collect();
    let full = shot(Shading::Phong);
    let mut covered = 0;
    for (x, y, p) in full.enumerate_pixels() {
        for k in 0..3 {
            let sum: u32 = terms
                .iter()
                .map(|t| u32::from(t.get_pixel(x, y).0[k]))
                .sum();
            // Each term is rounded on its own: the sum is within 2 levels.
            assert!(
                sum.abs_diff(u32::from(p.0[k])) <= 2,
                "({x}, {y}) channel {k}: {sum} vs {}",
                p.0[k]
            );
        }
        covered += usize::from(p.0[0] > 0);
    }
    assert!(covered > 96 * 96 / 3);
    // Each term contributes somewhere.
    for t in &terms {
        assert!(t.pixels().any(|p| p.0[0] > 30));
    }
}

#[test]
fn coloured_lights_sum_channel_by_channel() {
    let material = Material::shiny(Color::splat(0.9), Color::splat(0.4), 30.0);
    let lights = [
        Light::directional(Vec3::new(-1.0, -0.3, 1.2), Color::new(1.0, 0.0, 0.0)),
        Light::directional(Vec3::new(0.0, 1.0, 1.2), Color::new(0.0, 1.0, 0.0)),
        Light::directional(Vec3::new(1.0, -0.3, 1.2), Color::new(0.0, 0.0, 1.0)),
    ];
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 3.4), Vec3::ZERO, Vec3::Y, 40.0);
    let model = LightModel::OPENGL.with_ambient(Color::BLACK);
    let shot = |ls: &[Light]| {
        let mut scene = Scene::new();
        scene.add(Object::new(
            "sphere",
            uv_sphere(32, 16),
            Materials::same(material),
        ));
        scene.lights = ls.to_vec();
        render(
            &scene,
            &camera,
            &options(64, 64, Shading::Phong).with_light_model(model),
        )
        .unwrap()
    };
    let all = shot(&lights);
    for (k, light) in lights.iter().enumerate() {
        let one = shot(std::slice::from_ref(light));
        let mut lit = 0;
        for (p, q) in one.pixels().zip(all.pixels()) {
            // Light k adds only to channel k, and nothing else adds there.
            assert!(p.0[k].abs_diff(q.0[k]) <= 1);
            for other in (0..3).filter(|&c| c != k) {
                assert_eq!(p.0[other], 0);
            }
            lit += usize::from(p.0[k] > 100);
        }
        assert!(lit > 100, "light {k} lights {lit} pixels");
    }
}

#[test]
fn a_coarse_floor_misses_the_spot_in_gouraud_but_not_in_phong() {
    let floor = Material::shiny(Color::new(0.7, 0.7, 0.75), Color::splat(0.5), 30.0);
    let mut scene = Scene::new();
    scene.add(Object::new(
        "floor",
        plane_grid(4, 8.0),
        Materials::same(floor),
    ));
    scene.add_light(Light::spot_cutoff(
        Vec3::new(1.0, 3.0, 1.0),
        Vec3::NEG_Y,
        Degrees(20.0),
        10.0,
        Color::WHITE,
    ));
    let camera = Camera::look_at(Vec3::new(0.0, 5.0, 6.0), Vec3::ZERO, Vec3::Y, 45.0);
    let model = LightModel::OPENGL.with_ambient(Color::splat(0.25));
    let brightest = |s| {
        let img = render(&scene, &camera, &options(96, 96, s).with_light_model(model)).unwrap();
        img.pixels().map(|p| p.0[0]).max().unwrap()
    };
    // Every vertex is outside the 20-degree cone: Gouraud shows the ambient
    // floor, 0.25 * 0.7 = 0.175 (45), and nothing brighter.
    assert!(brightest(Shading::Gouraud) <= 46);
    assert!(brightest(Shading::Phong) > 150);
}
