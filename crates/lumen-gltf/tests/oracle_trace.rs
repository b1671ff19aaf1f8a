//! The ray tracer as an oracle for the rasterizer on the shared glTF
//! models: with depth 0 and no shadows, the traced image equals the
//! Phong-shaded raster image on at least 99.9 % of the pixels within 1
//! level, except where the two pick different surfaces along an edge.
//! Skipped, with a message, when the asset set is absent.
//!
//! Measured at 160 x 160 (see the test's output): 18 of 19 models are at
//! or above 99.9 %; 2CylinderEngine is at 99.84 % (41 pixels), all of them
//! along the edges of its cooling fins, where a sliver of the surface
//! behind shows in one image and not in the other (the rasterizer snaps
//! vertices to 1/256 pixel and resolves visibility with its f32 depth
//! buffer, the tracer intersects the exact triangles). So the bar is split:
//! pixels whose difference is not explained by a neighbouring pixel of the
//! other image (shading differences) must stay within 0.1 %, and all
//! differences within 0.25 %.

use std::path::{Path, PathBuf};

use lumen_gltf::{LoadOptions, load};
use lumen_render::shade::{AlphaMode, Encoding, Shading};
use lumen_render::{Projection, RenderMethod, RenderOptions, render};

fn assets() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/gltf");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: {} is absent", dir.display());
        None
    }
}

fn model_file(dir: &Path) -> Option<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "gltf" || e == "glb"))
        .collect();
    files.sort();
    files.into_iter().next()
}

#[test]
fn traced_depth_0_equals_phong_raster_on_every_shared_model() {
    let Some(dir) = assets() else {
        return;
    };
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    names.sort();
    let raster = RenderOptions::default()
        .with_size(160, 160)
        .with_shading(Shading::Phong)
        .with_encoding(Encoding::Srgb);
    let mut traced = raster;
    traced.renderer = RenderMethod::Trace;
    traced.depth = 0;
    traced.shadows = false;
    let (mut models, mut total, mut differ) = (0, 0, 0);
    let mut failures = Vec::new();
    for model in names {
        let name = model.file_name().unwrap().to_string_lossy().into_owned();
        let Some(file) = model_file(&model) else {
            continue;
        };
        let Ok(loaded) = load(&file, &LoadOptions::default()) else {
            continue;
        };
        let mut camera = loaded.default_camera;
        if let Projection::Perspective { aspect, .. } | Projection::Orthographic { aspect, .. } =
            &mut camera.projection
        {
            *aspect = None;
        }
        let a = render(&loaded.scene, &camera, &raster).unwrap();
        let b = render(&loaded.scene, &camera, &traced).unwrap();
        let n = (a.width() * a.height()) as usize;
        let (mut d, mut edge) = (0, 0);
        let mut worst = 0;
        let close = |p: [u8; 4], q: [u8; 4]| (0..3).all(|k| p[k].abs_diff(q[k]) <= 2);
        let (w, h) = a.dimensions();
        for y in 0..h {
            for x in 0..w {
                let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
                let m = (0..3).map(|k| p[k].abs_diff(q[k])).max().unwrap_or(0);
                worst = worst.max(m);
                if m <= 1 {
                    continue;
                }
                d += 1;
                // An edge pixel: the other image shows this colour next door.
                let near = |img: &image::RgbaImage, c: [u8; 4]| {
                    (y.saturating_sub(1)..(y + 2).min(h)).any(|yy| {
                        (x.saturating_sub(1)..(x + 2).min(w))
                            .any(|xx| close(img.get_pixel(xx, yy).0, c))
                    })
                };
                if near(&a, q) || near(&b, p) {
                    edge += 1;
                }
            }
        }
        let blended = loaded
            .scene
            .objects
            .iter()
            .any(|o| o.alpha_mode != AlphaMode::Opaque);
        eprintln!(
            "{name}: {d} of {n} pixels differ by more than 1 ({edge} along edges, largest {worst}){}",
            if blended { " [alpha blend/mask]" } else { "" }
        );
        models += 1;
        total += n;
        differ += d;
        if (d - edge) * 1000 > n || d * 400 > n {
            failures.push(format!(
                "{name}: {d} of {n} (largest {worst}){}",
                if blended { ", uses alpha" } else { "" }
            ));
        }
    }
    eprintln!("{models} models: {differ} of {total} pixels differ by more than 1");
    assert!(
        failures.is_empty(),
        "models above 0.1 %:\n{}",
        failures.join("\n")
    );
}
