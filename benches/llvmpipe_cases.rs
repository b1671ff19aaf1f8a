//! The four speed cases of the llvmpipe comparison (issue 7), one criterion
//! bench each, at 1920x1080 with 2 rasterizer threads:
//!
//! - `bench1m_smooth`, `bench1m_phong`: `shared/glref/scenes/bench1m.scene`
//!   on the 1,000,000-triangle UV sphere (`mkmesh.py uvsphere 1000 501`),
//!   back faces culled, one directional light, Gouraud or per-pixel Phong;
//! - `fill8_smooth`, `fill8_phong`: `fill8.scene` on the 20,000-triangle
//!   sphere (`uvsphere 100 101`) covering every pixel, 8 lights.
//!
//! The meshes come from `lumen_math::uv_sphere`, which builds exactly the
//! meshes `mkmesh.py` writes (same `f32` positions, normals and indices), so
//! neither Python nor glref is needed; the scene files are read from
//! `../shared` (the bench says so and does nothing when it is absent).
//! Each iteration is one [`FrameRenderer::render`] call reusing the buffers
//! and thread pool: clear, transform, lighting and rasterization, as
//! `benches/vs-llvmpipe.sh` times it; no PNG encoding.
//!
//! `cargo bench -p lumen-suite --bench llvmpipe_cases` takes about a minute
//! and a half (10 samples; 1 s of warm-up and 8 s of measurement per case).

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use lumen_render::FrameRenderer;
use lumen_render::math::{Mesh, uv_sphere};
use lumen_suite::glscene::GlScene;
use lumen_suite::shared_dir;

/// Rasterizer threads, as llvmpipe's `LP_NUM_THREADS=2` in the comparison.
const THREADS: usize = 2;

/// `uv_sphere(slices, stacks)` as `mkmesh.py` writes it: positions,
/// normals and indices, no texture coordinates.
fn glref_sphere(slices: u32, stacks: u32) -> Mesh {
    let mut mesh = uv_sphere(slices, stacks);
    mesh.uvs = None;
    mesh
}

fn bench_cases(c: &mut Criterion) {
    let Some(shared) = shared_dir() else {
        eprintln!("llvmpipe_cases: ../shared is absent (set LUMEN_SHARED); skipping");
        return;
    };
    let scenes = shared.join("glref").join("scenes");
    let sphere_1m = glref_sphere(1000, 501);
    let sphere_20k = glref_sphere(100, 101);
    let cases: [(&str, &str, &Mesh, &str); 4] = [
        (
            "bench1m_smooth",
            "bench1m.scene",
            &sphere_1m,
            "shade smooth",
        ),
        ("bench1m_phong", "bench1m.scene", &sphere_1m, "shade phong"),
        ("fill8_smooth", "fill8.scene", &sphere_20k, "shade smooth"),
        ("fill8_phong", "fill8.scene", &sphere_20k, "shade phong"),
    ];
    let mut group = c.benchmark_group("llvmpipe_cases");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    for (name, file, mesh, shade) in cases {
        let path = scenes.join(file);
        let gl = match GlScene::load(&path, &[shade]) {
            Ok(gl) => gl,
            Err(e) => {
                eprintln!("llvmpipe_cases: {e}; skipping {name}");
                continue;
            }
        };
        let mut setup = gl.to_lumen(mesh);
        setup.options.threads = Some(THREADS);
        group.throughput(Throughput::Elements(u64::from(
            setup.options.width * setup.options.height,
        )));
        let mut frame = FrameRenderer::new();
        if let Err(e) = frame.render(&setup.scene, &setup.camera, &setup.options) {
            eprintln!("llvmpipe_cases: {name}: {e}; skipping");
            continue;
        }
        group.bench_function(name, |b| {
            b.iter(|| {
                let target = frame.render(&setup.scene, &setup.camera, &setup.options);
                std::hint::black_box(target.map(|t| t.color_bytes()[0]).ok())
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench_cases);
criterion_main!(benches);
