//! Depth read back from the z-buffer and the object-ID mask.

use lumen_render::light::{Light, Material, Materials};
use lumen_render::math::{Color, Mat4, Vec3, uv_sphere};
use lumen_render::passes::{linear_depth, object_ids};
use lumen_render::views::turntable;
use lumen_render::{Camera, FrameRenderer, Object, RenderOptions, Scene};

fn two_balls(n_extra: usize) -> Scene {
    let mut scene = Scene::new();
    let m = Materials::same(Material::matte(Color::new(0.8, 0.4, 0.1)));
    for (i, x) in [-1.2f32, 1.2].iter().enumerate() {
        scene.add(
            Object::new(format!("ball{i}"), uv_sphere(32, 16), m)
                .with_transform(Mat4::from_translation(Vec3::new(*x, 0.0, 0.0))),
        );
    }
    // Tiny far-away objects, only to push the IDs past one byte.
    for i in 0..n_extra {
        scene.add(
            Object::new(format!("dust{i}"), uv_sphere(4, 2), m).with_transform(
                Mat4::from_translation(Vec3::new(0.0, 0.0, -50.0))
                    * Mat4::from_scale(Vec3::splat(1e-3)),
            ),
        );
    }
    scene.add_light(Light::directional(Vec3::Z, Color::WHITE));
    scene
}

#[test]
fn depth_is_the_eye_distance_to_the_surface() {
    let scene = two_balls(0);
    let camera = Camera::look_at(
        Vec3::new(-1.2, 0.0, 5.0),
        Vec3::new(-1.2, 0.0, 0.0),
        Vec3::Y,
        40.0,
    );
    for ssaa in [1, 2] {
        let mut options = RenderOptions::default().with_size(64, 64);
        options.ssaa = ssaa;
        let mut frame = FrameRenderer::new();
        let target = frame.render(&scene, &camera, &options).unwrap();
        let depth = linear_depth(target, &camera, &options);
        assert_eq!(depth.len(), 64 * 64);
        // The front of the unit ball under the centre pixel is 4 units away
        // (the tessellated sphere is a little inside the true one).
        let c = depth[32 * 64 + 32];
        assert!((c - 4.0).abs() < 0.02, "centre depth {c}");
        // The corner shows nothing: 0.
        assert_eq!(depth[0], 0.0);
        // Every covered depth lies between the nearest and farthest point.
        for &d in &depth {
            assert!(d == 0.0 || (3.9..=7.0).contains(&d), "{d}");
        }
    }
}

#[test]
fn ids_name_the_nearest_object_and_cover_what_depth_covers() {
    let scene = two_balls(300);
    let options = RenderOptions::default().with_size(96, 48);
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, Vec3::Y, 45.0);
    let ids = object_ids(&scene, &camera, &options).unwrap();
    assert_eq!(ids.len(), 96 * 48);
    let at = |x: usize, y: usize| ids[y * 96 + x];
    assert_eq!(at(0, 0), 0);
    // The left ball is object 0 (ID 1), the right one object 1 (ID 2).
    let left = (48.0 - 1.2 / (6.0 * (22.5f32).to_radians().tan()) * 24.0) as usize;
    assert_eq!(at(left, 24), 1);
    assert_eq!(at(95 - left, 24), 2);
    let mut frame = FrameRenderer::new();
    let target = frame.render(&scene, &camera, &options).unwrap();
    let depth = linear_depth(target, &camera, &options);
    let mut seen = std::collections::BTreeSet::new();
    for (d, id) in depth.iter().zip(&ids) {
        assert_eq!(*d > 0.0, *id > 0, "coverage differs");
        assert!((*id as usize) <= scene.objects.len());
        seen.insert(*id);
    }
    assert!(seen.contains(&1) && seen.contains(&2));
}

#[test]
fn ids_above_one_byte_are_exact() {
    // 300 objects in a row, each its own column of pixels.
    let mut scene = Scene::new();
    let m = Materials::same(Material::matte(Color::WHITE));
    let n = 300;
    for i in 0..n {
        let x = (i as f32 + 0.5) / n as f32 * 2.0 - 1.0;
        scene.add(
            Object::new(format!("bar{i}"), uv_sphere(8, 4), m).with_transform(
                Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
                    * Mat4::from_scale(Vec3::new(0.4 / n as f32, 0.5, 0.1)),
            ),
        );
    }
    let options = RenderOptions::default().with_size(n as u32 * 4, 8);
    let camera = Camera::look_at(Vec3::Z * 3.0, Vec3::ZERO, Vec3::Y, 45.0).with_projection(
        lumen_render::Projection::Orthographic {
            half_height: 1.0 / (n as f32 * 4.0 / 8.0),
            aspect: None,
            near: 0.1,
            far: 10.0,
        },
    );
    let ids = object_ids(&scene, &camera, &options).unwrap();
    let row = &ids[4 * n * 4..5 * n * 4];
    for i in 0..n {
        assert_eq!(row[i * 4 + 2], i as u32 + 1, "column of object {i}");
    }
}

#[test]
fn a_turntable_frames_the_model_in_every_view() {
    let scene = two_balls(0);
    let options = RenderOptions::default().with_size(64, 48);
    for i in 0..6 {
        let camera = turntable(scene.bounds(), i, 6, 20.0, 64.0 / 48.0);
        let ids = object_ids(&scene, &camera, &options).unwrap();
        // Something is drawn, and the border rows and columns are empty.
        assert!(ids.iter().any(|&id| id > 0));
        for x in 0..64 {
            assert_eq!(ids[x], 0);
            assert_eq!(ids[47 * 64 + x], 0);
        }
        for y in 0..48 {
            assert_eq!(ids[y * 64], 0);
            assert_eq!(ids[y * 64 + 63], 0);
        }
    }
}
