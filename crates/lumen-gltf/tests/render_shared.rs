//! Renders every model of the shared asset set at 256x256 with Phong
//! shading into `target/gltf-renders/<name>.png` (for looking at), and
//! checks that each picture shows something lit. Skipped, with a message,
//! when the asset set is absent.

use std::path::{Path, PathBuf};

use lumen_gltf::{LoadOptions, load};
use lumen_render::shade::{Encoding, FlatSource, Shading};
use lumen_render::{Projection, RenderOptions, render};

fn assets() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/gltf");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: {} is absent", dir.display());
        None
    }
}

/// The first `.gltf` or `.glb` file of a model folder.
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
fn every_shared_model_renders() {
    let Some(dir) = assets() else {
        return;
    };
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/gltf-renders");
    std::fs::create_dir_all(&out).unwrap();
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    names.sort();
    let options = RenderOptions::default()
        .with_size(256, 256)
        .with_shading(Shading::Phong);
    let options = options.with_encoding(Encoding::Srgb);
    let mut rendered = 0;
    for model in names {
        let name = model.file_name().unwrap().to_string_lossy().into_owned();
        let Some(file) = model_file(&model) else {
            continue;
        };
        let Ok(loaded) = load(&file, &LoadOptions::default()) else {
            assert_eq!(name, "IridescenceSuzanne", "{name} does not load");
            continue;
        };
        let mut camera = loaded.default_camera;
        // Square pictures: let the output decide the aspect ratio.
        if let Projection::Perspective { aspect, .. } | Projection::Orthographic { aspect, .. } =
            &mut camera.projection
        {
            *aspect = None;
        }
        let t = std::time::Instant::now();
        let img = render(&loaded.scene, &camera, &options).unwrap();
        eprintln!("{name}: {:?}", t.elapsed());
        img.save(out.join(format!("{name}.png"))).unwrap();
        let background = img.get_pixel(0, 0).0;
        let covered = img.pixels().filter(|p| p.0 != background).count();
        assert!(covered > 256, "{name}: only {covered} pixels drawn");
        // Every other strategy renders too (small, for time).
        for shading in [
            Shading::Gouraud,
            Shading::Flat(FlatSource::LastVertex),
            Shading::Flat(FlatSource::Centroid),
        ] {
            let small = options.with_size(48, 48).with_shading(shading);
            let img = render(&loaded.scene, &camera, &small).unwrap();
            assert!(
                img.pixels().any(|p| p.0 != background),
                "{name} {shading:?}"
            );
        }
        rendered += 1;
    }
    assert!(rendered >= 19, "{rendered} models rendered");
}
