//! Golden images of the shared Khronos models (`../shared/assets/gltf`)
//! in both material models: `--material-model pbr` (metallic-roughness per
//! pixel, PBR Neutral tone mapping, the `lumen` command's glTF default) and
//! `--material-model phong` (the Phong mapping), 160 x 120, sRGB, compared
//! with `tests/golden/shared/NAME_{pbr,phong}.png`. Tolerance as the other
//! golden tests: every channel within 2 levels except at most 0.5 % of the
//! pixels. `LUMEN_BLESS=1` rewrites them. Skipped, with a message, when the
//! shared set is absent (an error in CI).

use std::path::Path;

use lumen_gltf::{LoadOptions, load};
use lumen_render::shade::{Encoding, ToneMap};
use lumen_render::{MaterialModel, Projection, RenderOptions, render};

const MODELS: &[(&str, &str)] = &[
    ("Avocado/Avocado.gltf", "avocado"),
    ("Duck/Duck.glb", "duck"),
    (
        "NormalTangentTest/NormalTangentTest.glb",
        "normal_tangent_test",
    ),
    ("SpecularTest/SpecularTest.glb", "specular_test"),
    ("Suzanne/Suzanne.gltf", "suzanne"),
    (
        "MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb",
        "metal_rough_spheres",
    ),
    (
        "LightsPunctualLamp/LightsPunctualLamp.gltf",
        "lights_punctual_lamp",
    ),
    ("BoxVertexColors/BoxVertexColors.glb", "box_vertex_colors"),
    ("Cameras/Cameras.gltf", "cameras"),
    (
        "ShadowsDirectional/shadows-directional.gltf",
        "shadows_directional",
    ),
];

fn compare(img: &image::RgbaImage, path: &Path, name: &str) {
    let bless = std::env::var_os("LUMEN_BLESS").is_some();
    if bless || !path.exists() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        img.save(path).unwrap();
        assert!(bless, "wrote the missing golden image {}", path.display());
        return;
    }
    let want = image::open(path).unwrap().to_rgba8();
    assert_eq!(want.dimensions(), img.dimensions(), "{name}");
    let (mut far, mut worst) = (0, 0);
    for (a, b) in img.pixels().zip(want.pixels()) {
        let d =
            a.0.iter()
                .zip(b.0)
                .map(|(x, y)| x.abs_diff(y))
                .max()
                .unwrap();
        worst = worst.max(d);
        far += usize::from(d > 2);
    }
    let limit = (img.width() * img.height()) as usize / 200;
    if far > limit {
        let out = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../target/gltf-renders")
            .join(format!("golden_actual_{name}.png"));
        std::fs::create_dir_all(out.parent().unwrap()).unwrap();
        img.save(&out).unwrap();
        panic!(
            "{name}: {far} pixels differ by more than 2 (limit {limit}, worst {worst}); actual in {}",
            out.display()
        );
    }
}

#[test]
fn shared_models_in_both_material_models() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/gltf");
    if !root.is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "{} is absent in CI",
            root.display()
        );
        eprintln!("skipping: {} is absent", root.display());
        return;
    }
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/shared");
    for (file, name) in MODELS {
        let loaded = load(&root.join(file), &LoadOptions::default()).unwrap();
        // As the lumen command: the output's aspect ratio, not the file's.
        let mut camera = loaded.default_camera;
        match &mut camera.projection {
            Projection::Perspective { aspect, .. } | Projection::Orthographic { aspect, .. } => {
                *aspect = None;
            }
            _ => {}
        }
        for pbr in [true, false] {
            let mut o = RenderOptions::default().with_size(160, 120);
            o.encoding = Encoding::Srgb;
            if pbr {
                o.material_model = MaterialModel::Pbr;
                o.exposure.tonemap = ToneMap::PbrNeutral;
            }
            let img = render(&loaded.scene, &camera, &o).unwrap();
            let tag = format!("{name}_{}", if pbr { "pbr" } else { "phong" });
            compare(&img, &golden.join(format!("{tag}.png")), &tag);
        }
    }
}
