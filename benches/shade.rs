//! Throughput of the lighting equation (`lumen_light::shade`, its prepared
//! form, and the eight-at-a-time `PreparedLights::shade_soa`) for 1, 4 and 8
//! lights of each kind: directional, attenuated point and attenuated spot
//! lights, OpenGL preset, Blinn-Phong with shininess 32, points and unit
//! normals on a sphere in eye space; and glref's fill8 scene (its eight
//! lights of all kinds, grey material, shininess 20) on the visible cap of
//! its sphere, as the Phong shader lights it.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lumen_light::{
    Attenuation, Degrees, Light, LightModel, Material, PreparedLights, Spot, Viewer, shade,
};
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
                _ => {
                    Light::spot_cutoff(pos, Vec3::new(0.0, 0.0, -4.0) - pos, Degrees(30.0), 8.0, c)
                        .with_attenuation(att)
                }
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

/// glref's `scenes/fill8.scene`: 4 directional lights, 2 attenuated point
/// lights and 2 attenuated spot lights (exponents 4 and 8), world space.
fn fill8_lights() -> Vec<Light> {
    let rgb = Color::new;
    let grey = Color::splat;
    let positional = |p: Vec3, d: Color, s: Color, att: Attenuation| {
        Light::point(p, d).with_specular(s).with_attenuation(att)
    };
    let near = Attenuation::new(0.5, 0.3, 0.2);
    let far = Attenuation::new(1.0, 0.1, 0.05);
    let spot = |light: Light, direction: Vec3, cutoff_deg: f32, exponent: f32| {
        light.with_spot(Spot::Cutoff {
            direction,
            cutoff_deg,
            exponent,
        })
    };
    [
        (Vec3::new(-1.0, 1.0, 1.0), grey(0.15), grey(0.15)),
        (Vec3::new(1.0, 1.0, 1.0), rgb(0.1, 0.05, 0.05), grey(0.1)),
        (Vec3::new(0.0, -1.0, 1.0), rgb(0.05, 0.1, 0.05), grey(0.1)),
        (Vec3::new(0.3, 0.2, 1.0), rgb(0.05, 0.05, 0.1), grey(0.1)),
    ]
    .into_iter()
    .map(|(p, d, s)| Light::directional(p, d).with_specular(s))
    .chain([
        positional(
            Vec3::new(-0.5, -0.5, 2.0),
            rgb(0.15, 0.15, 0.1),
            grey(0.15),
            near,
        ),
        positional(
            Vec3::new(0.7, 0.4, 1.8),
            rgb(0.1, 0.15, 0.15),
            grey(0.15),
            near,
        ),
        spot(
            positional(
                Vec3::new(0.0, 1.5, 1.5),
                rgb(0.25, 0.2, 0.15),
                grey(0.25),
                far,
            ),
            Vec3::new(0.0, -1.0, -1.0),
            30.0,
            4.0,
        ),
        spot(
            positional(
                Vec3::new(1.5, -0.5, 1.5),
                rgb(0.2, 0.15, 0.25),
                grey(0.25),
                far,
            ),
            Vec3::new(-1.0, 0.3, -1.0),
            25.0,
            8.0,
        ),
    ])
    .collect()
}

/// `shade_soa` on fill8's lights, material and viewer (at `(0, 0, 1.3)`,
/// infinite), over the cap of the unit sphere that viewer sees, in blocks
/// of 64 points.
fn bench_fill8(c: &mut Criterion) {
    let model = LightModel::OPENGL.with_ambient(Color::splat(0.05));
    let material = Material {
        ambient: Color::splat(0.2),
        diffuse: Color::splat(0.7),
        specular: Color::splat(0.5),
        shininess: 20.0,
        ..Material::GL_DEFAULT
    };
    let viewer = Viewer::new(Vec3::new(0.0, 0.0, 1.3), Vec3::Z);
    let prepared = PreparedLights::new(&model, &fill8_lights(), &material);
    // A spiral over the cap z >= 1 / 1.3; p = n on the unit sphere.
    let normals: Vec<Vec3> = (0..POINTS)
        .map(|i| {
            let t = (i as f32 + 0.5) / POINTS as f32;
            let z = 1.0 / 1.3 + t * (1.0 - 1.0 / 1.3);
            let r = (1.0 - z * z).sqrt();
            let a = i as f32 * 2.399_963;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect();
    let col = |k: usize| normals.iter().map(|n| n[k]).collect::<Vec<f32>>();
    let (x, y, z) = (col(0), col(1), col(2));
    let mut group = c.benchmark_group("shade/fill8");
    group.throughput(Throughput::Elements(POINTS as u64));
    group.bench_function("soa", |b| {
        let (mut r, mut g, mut bl) = (vec![0.0f32; 64], vec![0.0f32; 64], vec![0.0f32; 64]);
        b.iter(|| {
            let mut acc = 0.0f32;
            for s in (0..POINTS).step_by(64) {
                let e = s + 64;
                let xyz = [&x[s..e], &y[s..e], &z[s..e]];
                black_box(&prepared).shade_soa(&viewer, 64, xyz, xyz, [&mut r, &mut g, &mut bl]);
                acc += r[7] + g[21] + bl[63];
            }
            black_box(acc)
        });
    });
    group.bench_function("prepared", |b| {
        b.iter(|| {
            let mut acc = Color::BLACK;
            for n in &normals {
                acc += black_box(&prepared).shade(*n, *n, &viewer);
            }
            black_box(acc)
        });
    });
    group.finish();
}

criterion_group!(benches, bench_shade, bench_fill8);
criterion_main!(benches);
