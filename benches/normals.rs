//! Vertex normal generation for a 1M-triangle mesh: glref's bench sphere
//! (`mkmesh.py uvsphere 1000 501`, 1,000,000 triangles, 502,502 vertices),
//! for each weighting, by index and welded across the seam; plus the
//! crease-angle path and face normals alone.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lumen_math::{Mesh, NormalOptions, NormalWeighting, uv_sphere};
use std::hint::black_box;

fn normals(c: &mut Criterion) {
    let mut mesh: Mesh = uv_sphere(1000, 501);
    assert_eq!(mesh.triangle_count(), 1_000_000);
    mesh.normals = None;
    let mut g = c.benchmark_group("vertex_normals_1M");
    g.throughput(Throughput::Elements(mesh.triangle_count() as u64));
    g.sample_size(10);
    for w in [
        NormalWeighting::Uniform,
        NormalWeighting::Area,
        NormalWeighting::Angle,
    ] {
        let name = format!("{w:?}");
        g.bench_with_input(BenchmarkId::new("by_index", &name), &w, |b, &w| {
            let mut m = mesh.clone();
            b.iter(|| {
                m.compute_vertex_normals(w);
                black_box(&m.normals);
            });
        });
        g.bench_with_input(BenchmarkId::new("welded", &name), &w, |b, &w| {
            let mut m = mesh.clone();
            let opts = NormalOptions::new(w).welded(1e-6);
            b.iter(|| {
                m.compute_normals(&opts);
                black_box(&m.normals);
            });
        });
    }
    g.bench_function("creased_welded/Angle", |b| {
        let opts = NormalOptions::new(NormalWeighting::Angle)
            .welded(1e-6)
            .with_crease_angle(0.5);
        b.iter(|| {
            let mut m = mesh.clone();
            m.compute_normals(&opts);
            black_box(m.normals);
        });
    });
    g.bench_function("face_normals", |b| {
        b.iter(|| black_box(mesh.face_normals()))
    });
    g.finish();
}

criterion_group!(benches, normals);
criterion_main!(benches);
