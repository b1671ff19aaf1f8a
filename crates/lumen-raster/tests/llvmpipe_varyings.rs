//! `FragmentShader::llvmpipe_varyings`: a shader's varyings interpolated
//! as llvmpipe interpolates them. Gouraud colours (`BlockColor::Varyings`)
//! have always been written by the rasterizer from llvmpipe's colour planes
//! (`ColorPlanes`, through separate code: the direct kernels); a shader that
//! asks for llvmpipe's varyings and returns the same three lanes as its
//! colour must therefore give the very same bytes, on every traversal
//! (8x8 blocks, small triangles gathered across triangles, the deferred
//! pass) and for pieces of triangles cut by the clipper.

use lumen_math::Vec4;
use lumen_raster::{BlockColor, Fragment, FragmentShader, RasterState, Renderer, Target, Vertex};

/// The rasterizer writes the colour itself, from llvmpipe's colour planes.
struct Gouraud;

impl FragmentShader<3> for Gouraud {
    fn shade(&self, f: &Fragment<3>) -> Option<[f32; 4]> {
        Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0])
    }

    fn block_color(&self, _front_facing: bool, _primitive: u32) -> BlockColor {
        BlockColor::Varyings(0)
    }
}

/// The same colour computed by the shader from its varyings, interpolated
/// as llvmpipe does (`planes`) or by lumen's weights; gathering small
/// triangles (and so deferring) when `batch`.
struct Lanes {
    planes: bool,
    batch: bool,
}

impl FragmentShader<3> for Lanes {
    fn shade(&self, f: &Fragment<3>) -> Option<[f32; 4]> {
        Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0])
    }

    fn batches_triangles(&self) -> bool {
        self.batch
    }

    fn llvmpipe_varyings(&self) -> bool {
        self.planes
    }
}

mod common;
use common::XorShift;

/// Uniform in `[lo, hi)`.
fn f(rng: &mut XorShift, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * rng.unit() as f32
}

/// A soup of `n` triangles: large and small, on screen and through the
/// near plane and the sides (clipped), with different `w` at each vertex.
fn soup(rng: &mut XorShift, n: usize, spread: f32) -> (Vec<Vertex<3>>, Vec<u32>) {
    let mut v = Vec::new();
    for _ in 0..n {
        let (cx, cy) = (f(rng, -1.3, 1.3), f(rng, -1.3, 1.3));
        let size = spread * f(rng, 0.02, 1.0);
        for _ in 0..3 {
            let w = f(rng, 0.3, 3.0);
            let c = Vec4::new(
                (cx + f(rng, -size, size)) * w,
                (cy + f(rng, -size, size)) * w,
                f(rng, -1.2, 0.95) * w,
                w,
            );
            v.push(Vertex::new(
                c,
                [f(rng, 0.0, 1.0), f(rng, 0.0, 1.0), f(rng, 0.0, 1.0)],
            ));
        }
    }
    let idx = (0..v.len() as u32).collect();
    (v, idx)
}

fn render<S: FragmentShader<3>>(
    renderer: &mut Renderer,
    v: &[Vertex<3>],
    idx: &[u32],
    shader: &S,
) -> Vec<u8> {
    let mut t = Target::new(173, 119).unwrap();
    t.clear([0, 0, 0, 0], 1.0);
    renderer.draw_indexed(&mut t, &RasterState::default(), v, idx, shader);
    t.color_bytes().to_vec()
}

#[test]
fn shader_varyings_on_llvmpipes_planes_equal_the_gouraud_planes() {
    let mut rng = XorShift(0x1a7e5);
    let (mut covered, mut lumen_differs) = (0usize, 0usize);
    for case in 0..60 {
        let spread = if case % 3 == 0 { 0.05 } else { 0.6 };
        let (v, idx) = soup(&mut rng, 40, spread);
        for threads in [1, 2] {
            let mut r = Renderer::with_threads(threads);
            let want = render(&mut r, &v, &idx, &Gouraud);
            for batch in [false, true] {
                let got = render(
                    &mut r,
                    &v,
                    &idx,
                    &Lanes {
                        planes: true,
                        batch,
                    },
                );
                assert_eq!(got, want, "case {case}, {threads} threads, batch {batch}");
            }
            let own = render(
                &mut r,
                &v,
                &idx,
                &Lanes {
                    planes: false,
                    batch: true,
                },
            );
            lumen_differs += own
                .chunks(4)
                .zip(want.chunks(4))
                .filter(|(a, b)| a != b)
                .count();
            covered += want.chunks(4).filter(|p| p[3] != 0).count();
        }
    }
    // Something was drawn (the comparison is not of empty images), and
    // the comparison is sharp enough to see the other interpolation (56
    // pixels of this seed one level apart).
    assert!(covered > 100_000, "{covered} pixels covered");
    assert!(
        lumen_differs > 0,
        "lumen's weights gave the planes' bytes everywhere"
    );
    eprintln!(
        "{covered} pixels covered; lumen's own weights differ from llvmpipe's planes on {lumen_differs}"
    );
}
