//! `charge_render` counts what a traced render holds: the tracer's copy of
//! every triangle, its BVH at the building peak and a colour a pixel; the
//! rasterizer's render does not.

// Options are built as the workspace asks for other crates' structs: the
// default, then fields assigned (no struct literals).
#![allow(clippy::field_reassign_with_default)]

use lumen_render::math::budget::Budget;
use lumen_render::math::uv_sphere;
use lumen_render::trace::Bvh;
use lumen_render::{
    Object, RenderMethod, RenderOptions, Scene, TRACED_BYTES_PER_TRIANGLE, charge_render,
};

fn charged(scene: &Scene, options: &RenderOptions) -> u64 {
    let b = Budget::unlimited();
    charge_render(scene, options, &b).unwrap();
    b.used()
}

#[test]
fn a_traced_render_charges_its_triangles_bvh_and_colours() {
    let mut scene = Scene::default();
    for _ in 0..3 {
        scene.objects.push(Object::new(
            "s",
            uv_sphere(64, 32),
            lumen_render::light::Materials::default(),
        ));
    }
    let n = scene.triangle_count();
    let mut options = RenderOptions::default();
    options.width = 40;
    options.height = 30;
    options.ssaa = 2;
    let raster = charged(&scene, &options);
    options.renderer = RenderMethod::Trace;
    let traced = charged(&scene, &options);
    let colour = std::mem::size_of::<lumen_render::math::Color>() as u64;
    assert_eq!(
        traced - raster,
        n as u64 * TRACED_BYTES_PER_TRIANGLE + Bvh::estimate_bytes(n) + 80 * 60 * colour
    );
    // A budget that holds the raster render but not the BVH refuses it.
    let small = Budget::new(raster + n as u64 * TRACED_BYTES_PER_TRIANGLE + 1);
    let e = charge_render(&scene, &options, &small).unwrap_err();
    assert!(
        e.to_string()
            .contains(&format!("the BVH over {n} triangles")),
        "{e}"
    );
}
