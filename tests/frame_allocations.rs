//! What a frame allocates once the buffers exist (issue 17): a
//! `FrameRenderer` rendering the same scene again with Gouraud or Phong
//! shading allocates only a few small blocks per draw call (the lights
//! prepared for each side and the lights in lighting space), nothing that
//! grows with the image or the mesh. (Flat shading by the centroid still
//! allocates its per-triangle colours per draw: printed, not asserted.)
//!
//! The count comes from a counting global allocator over every thread of
//! this test binary (the renderer's pool threads included), which is why
//! this file holds one test only.

use lumen_render::light::{Light, Material, Materials};
use lumen_render::math::{Color, Vec3, uv_sphere};
use lumen_render::shade::Shading;
use lumen_render::{Camera, FrameRenderer, Object, RenderOptions, Scene};
use lumen_suite::alloc_count::{Counting, counters};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn frames_after_the_first_allocate_only_the_prepared_lights() {
    let mut scene = Scene::new();
    for (i, x) in [-1.2f32, 1.2].into_iter().enumerate() {
        let mut o = Object::new(
            format!("ball {i}"),
            uv_sphere(64, 32),
            Materials::same(Material::matte(Color::new(0.8, 0.4, 0.1))),
        );
        o.transform = lumen_render::math::Mat4::from_translation(Vec3::new(x, 0.0, 0.0));
        scene.add(o);
    }
    for k in 0..8 {
        let a = k as f32 * 0.7;
        scene.add_light(Light::directional(
            Vec3::new(a.cos(), a.sin(), 1.0),
            Color::new(0.1, 0.1, 0.1),
        ));
    }
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 40.0);
    let draws = scene.objects.len() as u64;
    // Flat shading by the centroid is left out: it still makes its
    // per-triangle colours and the transformed positions anew per draw
    // (in proportion to the triangles; printed, not asserted).
    let flat = Shading::Flat(Default::default());
    for shading in [flat, Shading::Gouraud, Shading::Phong] {
        for threads in [1, 2] {
            let options = RenderOptions::default()
                .with_size(640, 360)
                .with_shading(shading)
                .with_threads(Some(threads));
            let mut frame = FrameRenderer::new();
            // The first two frames make the buffers and fill the pools
            // (each pool thread keeps its own band buffers).
            for _ in 0..2 {
                frame.render(&scene, &camera, &options).expect("renders");
            }
            let before = counters();
            frame.render(&scene, &camera, &options).expect("renders");
            let after = counters();
            let (n, bytes) = (after.0 - before.0, after.1 - before.1);
            eprintln!("{shading:?}, {threads} thread(s): {n} allocations, {bytes} bytes");
            if shading == flat {
                continue;
            }
            assert!(
                n <= 3 * draws,
                "{shading:?}, {threads} threads: {n} allocations for {draws} draws"
            );
            // 8 lights: three lists of 8 lights per draw, far below one
            // row of the image (640 * 8 bytes of colour and depth).
            assert!(
                bytes <= 4096 * draws,
                "{shading:?}, {threads} threads: {bytes} bytes for {draws} draws"
            );
        }
    }
}
