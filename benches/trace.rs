//! lumen-trace: BVH build over a 100k- and a 1M-triangle sphere, closest-hit and
//! any-hit traversal of a 256 x 256 grid of camera rays into it (single
//! rays at the detected SIMD level and portable, 8-ray packets, and the
//! binary reference tree), and a full
//! traced frame of a scene with shadows, a mirror and glass (the gallery's
//! surface-classes scene shape) through the facade.
//!
//! `benches/vs-embree.sh` compares the same traversal with Embree.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use lumen_math::{Color, Mat4, Mesh, Vec3, uv_sphere};
use lumen_render::light::{Light, Material, Materials};
use lumen_render::{Camera, Object, RenderMethod, RenderOptions, Scene, render};
use lumen_trace::{BinaryBvh, Bvh, Ray, Simd};
use std::hint::black_box;

fn soup(mesh: &Mesh) -> Vec<[Vec3; 3]> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| mesh.positions[t[k] as usize]))
        .collect()
}

fn rays(n: u32) -> Vec<Ray> {
    let mut v = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let u = (2.0 * x as f32 + 1.0) / n as f32 - 1.0;
            let w = (2.0 * y as f32 + 1.0) / n as f32 - 1.0;
            v.push(Ray::new(
                Vec3::new(0.0, 0.0, 3.0),
                Vec3::new(u * 0.45, w * 0.45, -1.0),
            ));
        }
    }
    v
}

fn bvh(c: &mut Criterion) {
    let tris = soup(&uv_sphere(316, 159));
    let mut g = c.benchmark_group("bvh");
    g.sample_size(10);
    g.throughput(Throughput::Elements(tris.len() as u64));
    g.bench_function("build_100k", |b| {
        b.iter(|| black_box(Bvh::build(&tris).unwrap()))
    });
    // bench1m's size (the 1M-triangle sphere of benches/vs-embree.sh).
    let big = soup(&uv_sphere(1000, 501));
    g.throughput(Throughput::Elements(big.len() as u64));
    g.bench_function("build_1m", |b| {
        b.iter(|| black_box(Bvh::build(&big).unwrap()))
    });
    drop(big);
    let bvh = Bvh::build(&tris).unwrap();
    let rays = rays(256);
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function("closest_hit_65k_rays", |b| {
        b.iter(|| rays.iter().filter(|r| bvh.closest_hit(r).is_some()).count())
    });
    g.bench_function("any_hit_65k_rays", |b| {
        b.iter(|| rays.iter().filter(|r| bvh.any_hit(r)).count())
    });
    // The same rays as 8-ray packets of 8 neighbours in a row (AVX2 packets
    // when the CPU has them).
    let packets: Vec<[Ray; 8]> = rays
        .chunks_exact(8)
        .map(|c| core::array::from_fn(|k| c[k]))
        .collect();
    g.bench_function("closest_hit8_65k_rays", |b| {
        b.iter(|| {
            packets
                .iter()
                .map(|p| bvh.closest_hit8(p).iter().flatten().count())
                .sum::<usize>()
        })
    });
    g.bench_function("any_hit8_65k_rays", |b| {
        b.iter(|| {
            packets
                .iter()
                .map(|p| bvh.any_hit8(p).count_ones())
                .sum::<u32>()
        })
    });
    let portable = bvh.clone().with_simd(Simd::Portable);
    g.bench_function("closest_hit_65k_rays_portable", |b| {
        b.iter(|| {
            rays.iter()
                .filter(|r| portable.closest_hit(r).is_some())
                .count()
        })
    });
    // The binary tree the wide one is collapsed from (the reference).
    let binary = BinaryBvh::build(&tris).unwrap();
    g.bench_function("closest_hit_65k_rays_binary", |b| {
        b.iter(|| {
            rays.iter()
                .filter(|r| binary.closest_hit(r).is_some())
                .count()
        })
    });
    g.finish();
}

fn frame(c: &mut Criterion) {
    let mut scene = Scene::new();
    let floor = lumen_math::plane_grid(8, 12.0);
    scene.add(Object::new(
        "floor",
        floor,
        Materials::same(Material::matte(Color::splat(0.7))),
    ));
    let mut mirror = Material::shiny(Color::splat(0.03), Color::WHITE, 100.0);
    mirror.mirror = Color::splat(0.9);
    let mut glass = Material::shiny(Color::BLACK, Color::WHITE, 120.0);
    glass.transmission = 1.0;
    glass.ior = 1.5;
    for (x, m) in [
        (-1.9, Material::matte(Color::new(0.8, 0.4, 0.2))),
        (0.0, mirror),
        (1.9, glass),
    ] {
        let t = Mat4::from_translation(Vec3::new(x, 0.8, 0.0)) * Mat4::from_scale(Vec3::splat(0.8));
        scene.add(Object::new("ball", uv_sphere(48, 24), Materials::same(m)).with_transform(t));
    }
    scene.add_light(Light::point(Vec3::new(-3.0, 5.0, 4.0), Color::WHITE));
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.8, 10.5),
        Vec3::new(0.0, 0.6, 0.0),
        Vec3::Y,
        34.0,
    );
    let mut options = RenderOptions::default().with_size(320, 240);
    options.renderer = RenderMethod::Trace;
    options.depth = 8;
    options.shadows = true;
    let mut g = c.benchmark_group("traced_frame");
    g.sample_size(10);
    g.throughput(Throughput::Elements(320 * 240));
    g.bench_function("spheres_320x240_depth8_shadows", |b| {
        b.iter(|| black_box(render(&scene, &camera, &options).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bvh, frame);
criterion_main!(benches);
