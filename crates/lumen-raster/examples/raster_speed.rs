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

use lumen_math::{Mat4, Vec3, Vec4, uv_sphere};
use lumen_raster::{
    BlockOutput, Clear, CullMode, Fragment, FragmentBlock, FragmentShader, RasterState, Renderer,
    Target, Vertex,
};
use std::time::Instant;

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
