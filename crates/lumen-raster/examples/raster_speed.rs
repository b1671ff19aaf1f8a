//! A quick timing study of the rasterizer (median of 15 frames, clear plus
//! draw, 1920x1080, depth test on) for the cases of `benches/raster.rs`:
//! `cargo run --release -p lumen-raster --example raster_speed [threads [case [frames [shader]]]]`,
//! with `shader` = `block` (the default: a Gouraud shader overriding
//! `shade_block`, as lumen-shade's are) or `frag` (a closure, shaded through
//! the default `shade_block`). Each line ends with a hash of the colour and
//! depth buffers, to check that a change keeps the output bit for bit.
//! `NO_SIMD=1` in the environment selects the portable (non-AVX2) build;
//! `CLEAR=target` clears with `Target::clear` before the draw, `CLEAR=renderer`
//! with `Renderer::clear`, and the default (`CLEAR=band`) draws with
//! `Renderer::draw_indexed_after_clear`.
//! Handy under `perf record` and `valgrind --tool=callgrind`, where
//! criterion's harness gets in the way.

use lumen_raster::{BlockOutput, Clear, Fragment, FragmentBlock, FragmentShader, Renderer, Target};
use std::time::Instant;

#[path = "common/cases.rs"]
mod cases;
use cases::{H, W, cases, shader};

/// [`shader`] with a structure-of-arrays block override.
struct Gouraud;

impl FragmentShader<3> for Gouraud {
    fn shade(&self, f: &Fragment<3>) -> Option<[f32; 4]> {
        shader(f)
    }

    fn shade_block(&self, b: &FragmentBlock<3>, out: &mut BlockOutput) {
        out.rgba[0] = b.varyings[0];
        out.rgba[1] = b.varyings[1];
        out.rgba[2] = b.varyings[2];
        out.rgba[3] = [1.0; lumen_raster::BATCH];
        out.keep = [true; lumen_raster::BATCH];
    }
}

/// FNV-1a over the colour bytes and the depth bits.
fn hash(t: &Target) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let depth = t.depth().iter().flat_map(|d| d.to_bits().to_le_bytes());
    for b in t.color_bytes().iter().copied().chain(depth) {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn main() {
    let threads: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0);
    let only = std::env::args().nth(2).filter(|c| c != "all");
    let frames: usize = std::env::args()
        .nth(3)
        .and_then(|a| a.parse().ok())
        .unwrap_or(15)
        .max(1);
    let frag = std::env::args().nth(4).is_some_and(|s| s == "frag");
    let clear_mode = std::env::var("CLEAR").unwrap_or_else(|_| "band".into());
    let clear = Clear {
        rgba: [0, 0, 0, 255],
        depth: 1.0,
    };
    let mut target = Target::new(W, H).unwrap();
    let mut r = Renderer::with_threads(threads).with_simd(std::env::var_os("NO_SIMD").is_none());
    for case in cases() {
        if only.as_deref().is_some_and(|o| o != case.name) {
            continue;
        }
        let mut times = Vec::new();
        let mut stats = None;
        for _ in 0..frames {
            let t = Instant::now();
            let (v, i) = (&case.vertices, &case.indices);
            stats = Some(match (clear_mode.as_str(), frag) {
                ("band", true) => {
                    r.draw_indexed_after_clear(&mut target, clear, &case.state, v, i, &shader)
                }
                ("band", false) => {
                    r.draw_indexed_after_clear(&mut target, clear, &case.state, v, i, &Gouraud)
                }
                (mode, frag) => {
                    if mode == "renderer" {
                        r.clear(&mut target, clear);
                    } else {
                        target.clear(clear.rgba, clear.depth);
                    }
                    if frag {
                        r.draw_indexed(&mut target, &case.state, v, i, &shader)
                    } else {
                        r.draw_indexed(&mut target, &case.state, v, i, &Gouraud)
                    }
                }
            });
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let s = stats.unwrap();
        println!(
            "{:<11} {} threads{}: {:7.2} ms median ({:7.2} min)  tris {} drawn {} culled {} pixels {} hash {:016x}",
            case.name,
            r.threads(),
            if r.simd() { " avx2" } else { "" },
            times[frames / 2],
            times[0],
            s.triangles_in,
            s.drawn,
            s.culled,
            s.pixels_shaded,
            hash(&target)
        );
    }
}
