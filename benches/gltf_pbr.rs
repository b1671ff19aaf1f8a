//! Render time of each shared glTF model in both material models (issue
//! 15): one [`lumen_render::render`] at 960x540 with the Phong mapping
//! (`MaterialModel::Phong`, the renderer before metallic-roughness) and with
//! the per-pixel metallic-roughness path (`MaterialModel::Pbr`, PBR
//! Neutral), the file's first camera or the framing one, the file's lights
//! or the default rig. Loading is not timed. When `../shared` is absent the
//! bench says so and does nothing.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use lumen_gltf::{LoadOptions, load};
use lumen_render::shade::{Encoding, ToneMap};
use lumen_render::{MaterialModel, RenderOptions};
use lumen_suite::shared_dir;

const MODELS: [(&str, &str); 10] = [
    ("Avocado", "Avocado.gltf"),
    ("Duck", "Duck.glb"),
    ("NormalTangentTest", "NormalTangentTest.glb"),
    ("SpecularTest", "SpecularTest.glb"),
    ("Suzanne", "Suzanne.gltf"),
    (
        "MetalRoughSpheresNoTextures",
        "MetalRoughSpheresNoTextures.glb",
    ),
    ("LightsPunctualLamp", "LightsPunctualLamp.gltf"),
    ("BoxVertexColors", "BoxVertexColors.glb"),
    ("Cameras", "Cameras.gltf"),
    ("ShadowsDirectional", "shadows-directional.gltf"),
];

fn bench(c: &mut Criterion) {
    let Some(shared) = shared_dir() else {
        eprintln!("gltf_pbr bench: ../shared is absent (set LUMEN_SHARED); skipping");
        return;
    };
    let mut group = c.benchmark_group("gltf_material_model");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for (name, file) in MODELS {
        let path = shared.join("assets/gltf").join(name).join(file);
        let loaded = match load(&path, &LoadOptions::default()) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("gltf_pbr bench: {e}; skipping {name}");
                continue;
            }
        };
        for (label, model) in [("phong", MaterialModel::Phong), ("pbr", MaterialModel::Pbr)] {
            let mut o = RenderOptions::default().with_size(960, 540);
            o.encoding = Encoding::Srgb;
            o.material_model = model;
            if model == MaterialModel::Pbr {
                o.exposure.tonemap = ToneMap::PbrNeutral;
            }
            group.bench_function(format!("{name}/{label}"), |b| {
                b.iter(|| {
                    let image = lumen_render::render(&loaded.scene, &loaded.default_camera, &o);
                    std::hint::black_box(image.map(|i| i.as_raw()[0]).ok())
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
