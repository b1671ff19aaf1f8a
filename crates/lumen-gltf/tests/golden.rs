//! Golden images: three small copied models rendered at 128x128 with Phong
//! shading and sRGB output, compared with this crate's
//! `tests/golden/gltf_*.png`.
//!
//! Tolerance: every channel of every pixel within 2 (of 255) of the golden
//! image, except at most 0.5% of the pixels (edge pixels, where a change
//! in rasterization rounding moves coverage), which may differ by any
//! amount. Set `LUMEN_BLESS=1` to rewrite the golden images (a missing one
//! is written and the test fails, so that a golden image is never
//! silently created).

mod common;

use std::path::Path;

use common::local_assets;
use lumen_gltf::{LoadOptions, load};
use lumen_render::shade::{Encoding, Shading};
use lumen_render::{RenderOptions, render};

fn golden(model: &str, name: &str) {
    let loaded = load(&local_assets().join(model), &LoadOptions::default()).unwrap();
    let options = RenderOptions::default()
        .with_size(128, 128)
        .with_shading(Shading::Phong)
        .with_encoding(Encoding::Srgb);
    let img = render(&loaded.scene, &loaded.default_camera, &options).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("gltf_{name}.png"));
    let bless = std::env::var_os("LUMEN_BLESS").is_some();
    if bless || !path.exists() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        img.save(&path).unwrap();
        assert!(bless, "wrote the missing golden image {}", path.display());
        return;
    }
    let want = image::open(&path).unwrap().to_rgba8();
    assert_eq!(want.dimensions(), img.dimensions());
    let mut far = 0;
    let mut worst = 0;
    for (a, b) in img.pixels().zip(want.pixels()) {
        let d =
            a.0.iter()
                .zip(b.0)
                .map(|(x, y)| x.abs_diff(y))
                .max()
                .unwrap();
        worst = worst.max(d);
        if d > 2 {
            far += 1;
        }
    }
    let limit = (128 * 128) / 200;
    if far > limit {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("gltf-renders")
            .join(format!("golden_actual_{name}.png"));
        std::fs::create_dir_all(out.parent().unwrap()).unwrap();
        img.save(&out).unwrap();
        panic!(
            "{name}: {far} pixels differ by more than 2 (limit {limit}, worst {worst}); actual image in {}",
            out.display()
        );
    }
}

#[test]
fn golden_box() {
    golden("Box/Box.glb", "box");
}

#[test]
fn golden_box_vertex_colors() {
    golden("BoxVertexColors/BoxVertexColors.glb", "box_vertex_colors");
}

#[test]
fn golden_orientation_test() {
    golden("OrientationTest/OrientationTest.glb", "orientation_test");
}
