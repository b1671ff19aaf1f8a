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
use lumen_raster::{Clear, Renderer, Target};
use std::hint::black_box;

#[path = "../crates/lumen-raster/examples/common/cases.rs"]
mod cases;
use cases::{H, W, cases, shader};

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
