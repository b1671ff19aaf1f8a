//! Real glTF scenes (issue 5): loading with [`lumen_gltf::load`] and
//! rendering with [`lumen_render::render`] at 1920x1080 (Phong shading, the
//! default options, the file's first camera or the framing one, the file's
//! lights or the default rig), for two untextured models of
//! `shared/assets/gltf`:
//!
//! - `2CylinderEngine` (121,496 triangles, 82 nodes);
//! - `MetalRoughSpheresNoTextures` (1,040,409 triangles, 119 nodes).
//!
//! Group `gltf_load` times reading and converting the `.glb` file, group
//! `gltf_render` one [`lumen_render::render`] call (allocation of the buffers, clear,
//! transform, lighting, rasterization and the copy to an image; no PNG
//! encoding), and group `gltf_load_render` both, from the file to the
//! image. When `../shared` is absent the bench says so and does nothing.

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use lumen_gltf::{LoadOptions, Loaded, load};
use lumen_render::RenderOptions;
use lumen_suite::shared_dir;

/// The models, by folder and file name under `shared/assets/gltf`.
const MODELS: [(&str, &str); 2] = [
    ("2CylinderEngine", "2CylinderEngine.glb"),
    (
        "MetalRoughSpheresNoTextures",
        "MetalRoughSpheresNoTextures.glb",
    ),
];

fn options() -> RenderOptions {
    RenderOptions::default().with_size(1920, 1080)
}

fn bench_gltf(c: &mut Criterion) {
    let Some(shared) = shared_dir() else {
        eprintln!("gltf bench: ../shared is absent (set LUMEN_SHARED); skipping");
        return;
    };
    let mut models: Vec<(&str, std::path::PathBuf, Loaded)> = Vec::new();
    for (name, file) in MODELS {
        let path = shared.join("assets").join("gltf").join(name).join(file);
        match load(&path, &LoadOptions::default()) {
            Ok(loaded) => models.push((name, path, loaded)),
            Err(e) => eprintln!("gltf bench: {e}; skipping {name}"),
        }
    }

    let mut group = c.benchmark_group("gltf_load");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    for (name, path, loaded) in &models {
        group.throughput(Throughput::Elements(loaded.scene.triangle_count() as u64));
        let path: &Path = path;
        group.bench_function(*name, |b| {
            b.iter(|| std::hint::black_box(load(path, &LoadOptions::default()).is_ok()));
        });
    }
    group.finish();

    let mut group = c.benchmark_group("gltf_render");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    let opts = options();
    for (name, _, loaded) in &models {
        if let Err(e) = lumen_render::render(&loaded.scene, &loaded.default_camera, &opts) {
            eprintln!("gltf bench: {name}: {e}; skipping");
            continue;
        }
        group.throughput(Throughput::Elements(loaded.scene.triangle_count() as u64));
        group.bench_function(*name, |b| {
            b.iter(|| {
                let image = lumen_render::render(&loaded.scene, &loaded.default_camera, &opts);
                std::hint::black_box(image.map(|i| i.as_raw()[0]).ok())
            });
        });
    }
    group.finish();

    let mut group = c.benchmark_group("gltf_load_render");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    for (name, path, loaded) in &models {
        group.throughput(Throughput::Elements(loaded.scene.triangle_count() as u64));
        let path: &Path = path;
        group.bench_function(*name, |b| {
            b.iter(|| {
                let pixel = load(path, &LoadOptions::default()).ok().and_then(|l| {
                    let image = lumen_render::render(&l.scene, &l.default_camera, &opts).ok()?;
                    Some(image.as_raw()[0])
                });
                std::hint::black_box(pixel)
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench_gltf);
criterion_main!(benches);
