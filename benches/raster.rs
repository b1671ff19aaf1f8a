//! lumen-raster throughput at 1920x1080 with the depth test (`Less`, depth
//! writes) and three varying lanes (a Gouraud colour), for 1 thread and all
//! threads. Each iteration clears colour and depth and draws, with
//! `Renderer::draw_indexed_after_clear` (each band clears its own rows just
//! before drawing them).
//!
//! - `tiny_1M`: 1,000,000 triangles of about 1 pixel (a 1000x500-quad grid
//!   over 1000x1000 pixels);
//! - `medium_10k`: 9,984 triangles of 200 pixels (96x52 quads of 20x20);
//! - `fill`: two triangles covering all 2,073,600 pixels;
//! - `sphere_1M`: glref's bench sphere (`uvsphere 1000 501`) as in
//!   `bench1m.scene` (45 degree perspective from z = 3, back faces culled),
//!   post-transform vertices precomputed: rasterization only.
//!
//! Throughput is reported twice: triangles/s (group `raster_tris`) and
//! shaded pixels/s (group `raster_pixels`).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use lumen_math::{Mat4, Vec3, Vec4, uv_sphere};
use lumen_raster::{Clear, CullMode, Fragment, RasterState, Renderer, Target, Vertex};
use std::hint::black_box;

const W: u32 = 1920;
const H: u32 = 1080;

struct Case {
    name: &'static str,
    vertices: Vec<Vertex<3>>,
    indices: Vec<u32>,
    state: RasterState,
}

/// A grid of `nx x ny` quads over the pixel rectangle `(x0, y0)..(x0 + sx,
/// y0 + sy)`, depth tilted, colours varying.
fn grid(nx: u32, ny: u32, x0: f32, y0: f32, sx: f32, sy: f32) -> (Vec<Vertex<3>>, Vec<u32>) {
    let mut v = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let (u, t) = (i as f32 / nx as f32, j as f32 / ny as f32);
            let x = (x0 + u * sx) / W as f32 * 2.0 - 1.0;
            let y = 1.0 - (y0 + t * sy) / H as f32 * 2.0;
            v.push(Vertex::new(Vec4::new(x, y, u - 0.5, 1.0), [u, t, 0.5]));
        }
    }
    let mut idx = Vec::new();
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    for j in 0..ny {
        for i in 0..nx {
            // Counter-clockwise in GL window coordinates.
            idx.extend([id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)]);
            idx.extend([id(i, j + 1), id(i + 1, j), id(i, j)]);
        }
    }
    (v, idx)
}

fn sphere() -> (Vec<Vertex<3>>, Vec<u32>) {
    let mesh = uv_sphere(1000, 501);
    let f = 1.0 / (45f32.to_radians() / 2.0).tan();
    let (n, fa) = (1.0f32, 10.0f32);
    let aspect = W as f32 / H as f32;
    let proj = Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (fa + n) / (n - fa), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * fa * n / (n - fa), 0.0),
    );
    let m = proj * Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0));
    let v = mesh
        .positions
        .iter()
        .map(|&p| {
            let c = 0.5 + 0.5 * p;
            Vertex::new(m * p.extend(1.0), [c.x, c.y, c.z])
        })
        .collect();
    (v, mesh.indices)
}

fn cases() -> Vec<Case> {
    let state = RasterState::default();
    let (v1, i1) = grid(1000, 500, 460.0, 40.0, 1000.0, 1000.0);
    let (v2, i2) = grid(96, 52, 0.0, 20.0, 1920.0, 1040.0);
    let (v3, i3) = grid(1, 1, 0.0, 0.0, W as f32, H as f32);
    let (v4, i4) = sphere();
    vec![
        Case {
            name: "tiny_1M",
            vertices: v1,
            indices: i1,
            state,
        },
        Case {
            name: "medium_10k",
            vertices: v2,
            indices: i2,
            state,
        },
        Case {
            name: "fill",
            vertices: v3,
            indices: i3,
            state,
        },
        Case {
            name: "sphere_1M",
            vertices: v4,
            indices: i4,
            state: RasterState {
                cull: CullMode::Back,
                ..state
            },
        },
    ]
}

fn shader(f: &Fragment<3>) -> Option<[f32; 4]> {
    Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0])
}

fn raster(c: &mut Criterion) {
    let cases = cases();
    let all = rayon::current_num_threads();
    let mut target = Target::new(W, H).unwrap();
    for (group, per_pixel) in [("raster_tris", false), ("raster_pixels", true)] {
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        g.measurement_time(std::time::Duration::from_secs(3));
        for case in &cases {
            for threads in [1, all] {
                let mut r = Renderer::with_threads(threads);
                target.clear([0, 0, 0, 255], 1.0);
                let s = r.draw_indexed(
                    &mut target,
                    &case.state,
                    &case.vertices,
                    &case.indices,
                    &shader,
                );
                let n = if per_pixel {
                    s.pixels_shaded
                } else {
                    s.triangles_in
                };
                if case.name == "fill" && !per_pixel {
                    continue; // two triangles: triangles/s is meaningless
                }
                g.throughput(Throughput::Elements(n));
                g.bench_function(BenchmarkId::new(case.name, format!("{threads}t")), |b| {
                    b.iter(|| {
                        black_box(r.draw_indexed_after_clear(
                            &mut target,
                            Clear {
                                rgba: [0, 0, 0, 255],
                                depth: 1.0,
                            },
                            &case.state,
                            &case.vertices,
                            &case.indices,
                            &shader,
                        ))
                    })
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, raster);
criterion_main!(benches);
