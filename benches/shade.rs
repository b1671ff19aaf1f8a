//! Throughput of the lighting equation (`lumen_light::shade`, its prepared
//! form, and the eight-at-a-time `PreparedLights::shade_soa`) for 1, 4 and 8
//! lights of each kind: directional, attenuated point and attenuated spot
//! lights, OpenGL preset, Blinn-Phong with shininess 32, points and unit
//! normals on a sphere in eye space.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lumen_light::{Attenuation, Light, LightModel, Material, PreparedLights, Viewer, shade};
use lumen_math::{Color, Vec3};

/// Surface points per iteration.
const POINTS: usize = 4096;

/// Points and normals on a unit sphere centred at (0, 0, -4), facing the eye.
fn surface() -> Vec<(Vec3, Vec3)> {
    (0..POINTS)
        .map(|i| {
            // A spiral over the front hemisphere.
            let t = (i as f32 + 0.5) / POINTS as f32;
            let z = t;
            let r = (1.0 - z * z).sqrt();
            let a = i as f32 * 2.399_963; // golden angle
            let n = Vec3::new(r * a.cos(), r * a.sin(), z);
            (Vec3::new(0.0, 0.0, -4.0) + n, n)
        })
        .collect()
}

fn lights(kind: &str, count: usize) -> Vec<Light> {
    (0..count)
        .map(|i| {
            let a = i as f32 * 0.8;
            let pos = Vec3::new(2.0 * a.cos(), 2.0 * a.sin(), 1.0);
            let c = Color::splat(0.3);
            let att = Attenuation::new(1.0, 0.05, 0.01);
            match kind {
                "directional" => Light::directional(pos, c),
                "point" => Light::point(pos, c).with_attenuation(att),
                _ => Light::spot(pos, Vec3::new(0.0, 0.0, -4.0) - pos, 30.0, 8.0, c)
                    .with_attenuation(att),
            }
            .with_ambient(Color::splat(0.05))
        })
        .collect()
}

fn bench_shade(c: &mut Criterion) {
    let points = surface();
    let model = LightModel::OPENGL;
    let material = Material::shiny(Color::new(0.8, 0.5, 0.3), Color::WHITE, 32.0);
    let viewer = Viewer::EYE;
    for kind in ["directional", "point", "spot"] {
        let mut group = c.benchmark_group(format!("shade/{kind}"));
        group.throughput(Throughput::Elements(POINTS as u64));
        for count in [1usize, 4, 8] {
            let ls = lights(kind, count);
            group.bench_with_input(BenchmarkId::new("shade", count), &ls, |b, ls| {
                b.iter(|| {
                    let mut acc = Color::BLACK;
                    for &(p, n) in &points {
                        acc += shade(&model, black_box(ls), &material, p, n, &viewer);
                    }
                    black_box(acc)
                });
            });
            let prepared = PreparedLights::new(&model, &ls, &material);
            group.bench_with_input(
                BenchmarkId::new("prepared", count),
                &prepared,
                |b, prepared| {
                    b.iter(|| {
                        let mut acc = Color::BLACK;
                        for &(p, n) in &points {
                            acc += black_box(prepared).shade(p, n, &viewer);
                        }
                        black_box(acc)
                    });
                },
            );
            // The same points in structure-of-arrays layout, in blocks of
            // 64 as the rasterizer hands them to the Phong shader.
            let col = |f: &dyn Fn(&(Vec3, Vec3)) -> f32| points.iter().map(f).collect::<Vec<f32>>();
            let (px, py, pz) = (col(&|q| q.0.x), col(&|q| q.0.y), col(&|q| q.0.z));
            let (nx, ny, nz) = (col(&|q| q.1.x), col(&|q| q.1.y), col(&|q| q.1.z));
            group.bench_with_input(BenchmarkId::new("soa", count), &prepared, |b, prepared| {
                let (mut r, mut g, mut bl) = (vec![0.0f32; 64], vec![0.0f32; 64], vec![0.0f32; 64]);
                b.iter(|| {
                    let mut acc = 0.0f32;
                    for s in (0..POINTS).step_by(64) {
                        let e = s + 64;
                        black_box(prepared).shade_soa(
                            &viewer,
                            64,
                            [&px[s..e], &py[s..e], &pz[s..e]],
                            [&nx[s..e], &ny[s..e], &nz[s..e]],
                            [&mut r, &mut g, &mut bl],
                        );
                        acc += r[7] + g[21] + bl[63];
                    }
                    black_box(acc)
                });
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_shade);
criterion_main!(benches);
