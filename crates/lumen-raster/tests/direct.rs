//! The rasterizer's specialised colour paths give the pixels of the shader
//! they stand for: `BlockColor::Constant` (flat: one colour per triangle)
//! and `batches_triangles` (fragments of several small triangles shaded in
//! one block) bit for bit; `BlockColor::Varyings` (Gouraud: the colour is
//! the interpolated varyings, by llvmpipe's planes, see lumen-raster's
//! `interp` module, where the shader gets lumen's weights) the same depths
//! and statistics and colours within one level, and the same pixels at
//! every SIMD level and thread count. On 1 and 2 threads, with the
//! portable, AVX2 and AVX-512 builds, for several depth functions, with and
//! without depth writes.

mod common;

use common::*;
use lumen_math::Vec4;
use lumen_raster::{
    BATCH, BlendMode, BlockColor, BlockOutput, DrawStats, Fragment, FragmentBlock, FragmentShader,
    RasterState, Renderer, Target, Vertex,
};
use proptest::prelude::*;

/// The colour of a triangle of the flat shaders (distinct per index).
fn tri_color(prim: u32) -> [f32; 4] {
    let p = prim as f32;
    [
        (p * 0.37).fract(),
        (p * 0.61).fract(),
        (p * 0.13).fract(),
        1.0,
    ]
}

/// Gouraud-like: the colour is varyings 0..3 (out of range too: the
/// quantiser clamps), alpha 1; `direct` says so with `block_color`.
struct Interp {
    direct: bool,
}

impl FragmentShader<4> for Interp {
    fn shade(&self, f: &Fragment<4>) -> Option<[f32; 4]> {
        Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0])
    }

    fn block_color(&self, _front: bool, _prim: u32) -> BlockColor {
        if self.direct {
            BlockColor::Varyings(0)
        } else {
            BlockColor::Shader
        }
    }
}

/// Like [`Interp`] on lanes 1..4 of 4 (`k + 3 > N`: must fall back to the
/// shader and still be right).
struct Misfit;

impl FragmentShader<4> for Misfit {
    fn shade(&self, f: &Fragment<4>) -> Option<[f32; 4]> {
        Some([f.varyings[1], f.varyings[2], f.varyings[3], 1.0])
    }

    fn block_color(&self, _front: bool, _prim: u32) -> BlockColor {
        BlockColor::Varyings(2)
    }
}

/// Flat: one colour per triangle (back faces darker); `direct` declares it.
struct Flat {
    direct: bool,
}

fn flat_color(front: bool, prim: u32) -> [f32; 4] {
    let c = tri_color(prim);
    if front {
        c
    } else {
        [c[0] * 0.5, c[1] * 0.5, c[2] * 0.5, 1.0]
    }
}

impl FragmentShader<4> for Flat {
    fn shade(&self, f: &Fragment<4>) -> Option<[f32; 4]> {
        Some(flat_color(f.front_facing, f.primitive))
    }

    fn block_color(&self, front: bool, prim: u32) -> BlockColor {
        if self.direct {
            BlockColor::Constant(flat_color(front, prim))
        } else {
            BlockColor::Shader
        }
    }
}

/// A shader that keeps every fragment and reads only per-fragment values
/// and the facing, with an SoA `shade_block`; `batch` lets the rasterizer
/// gather small triangles.
struct Lit {
    batch: bool,
}

fn lit(v: [f32; 4], depth: f32, b: [f32; 3], front: bool) -> [f32; 4] {
    let s = if front { 1.0 } else { 0.25 };
    [v[0] * s, v[1] * depth, b[0] + v[3] * b[2], 1.0]
}

impl FragmentShader<4> for Lit {
    fn shade(&self, f: &Fragment<4>) -> Option<[f32; 4]> {
        Some(lit(f.varyings, f.depth, f.barycentric, f.front_facing))
    }

    fn shade_block(&self, blk: &FragmentBlock<4>, out: &mut BlockOutput) {
        for i in 0..blk.len.min(BATCH) {
            let v = std::array::from_fn(|k| blk.varyings[k][i]);
            let b = std::array::from_fn(|k| blk.barycentric[k][i]);
            let c = lit(v, blk.depth[i], b, blk.front_facing);
            for (ch, c) in out.rgba.iter_mut().zip(c) {
                ch[i] = c;
            }
            out.keep[i] = true;
        }
    }

    fn batches_triangles(&self) -> bool {
        self.batch
    }
}

/// Random triangles: mostly tiny ones (1-4 pixels, many overlapping, both
/// facings), some medium and a few large, in perspective.
fn scene(seed: u64, n: usize, w: u32, h: u32) -> (Vec<Vertex<4>>, Vec<u32>) {
    let mut rng = XorShift(seed | 1);
    let mut v = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let kind = rng.range(0, 10);
        let size = match kind {
            0 => 0.9,
            1..=2 => 12.0 / w as f64,
            _ => 2.5 / w as f64,
        };
        let (cx, cy) = (rng.unit() * 2.0 - 1.0, rng.unit() * 2.0 - 1.0);
        for _ in 0..3 {
            let wc = 0.5 + rng.unit() as f32 * 2.0;
            let x = cx + (rng.unit() * 2.0 - 1.0) * size;
            let y = cy + (rng.unit() * 2.0 - 1.0) * size * w as f64 / h as f64;
            let c = Vec4::new(
                x as f32 * wc,
                y as f32 * wc,
                (rng.unit() as f32 * 1.8 - 0.9) * wc,
                wc,
            );
            let a = std::array::from_fn(|_| rng.unit() as f32 * 1.2 - 0.1);
            v.push(Vertex::new(c, a));
        }
    }
    (v, (0..3 * n as u32).collect())
}

/// The same depths and colours at most one level apart (`Varyings`
/// interpolates by llvmpipe's planes, the shader by lumen's weights).
fn within_one(a: &Target, b: &Target) -> bool {
    a.depth() == b.depth()
        && a.color()
            .iter()
            .zip(b.color())
            .all(|(p, q)| p.iter().zip(q).all(|(x, y)| x.abs_diff(*y) <= 1))
}

/// Draws with `threads` threads and SIMD level `simd`: 0 the portable
/// build, 1 AVX2 only, 2 AVX2 and AVX-512 (each where the CPU has it).
fn draw<S: FragmentShader<4>>(
    threads: usize,
    simd: u8,
    state: &RasterState,
    v: &[Vertex<4>],
    idx: &[u32],
    shader: &S,
    (w, h): (u32, u32),
) -> (Target, DrawStats) {
    let mut t = target(w, h);
    let mut r = Renderer::with_threads(threads)
        .with_simd(simd > 0)
        .with_avx512(simd > 1);
    let s = r.draw_indexed(&mut t, state, v, idx, shader);
    (t, s)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `BlockColor::Varyings` and `BlockColor::Constant` give the shader's
    /// colour and depth buffers and statistics; so does a `Varyings` lane
    /// past `N` (ignored) and either form under blending (ignored).
    #[test]
    fn direct_colour_is_the_shader(seed in any::<u64>(), n in 1usize..300, func in funcs(),
                                   depth_write in any::<bool>(), blend in any::<bool>(),
                                   threads in 1usize..3) {
        let size = (83, 61);
        let (v, idx) = scene(seed, n, size.0, size.1);
        let state = RasterState::default().with_depth_func(func).with_depth_write(depth_write).with_blend(if blend { BlendMode::SrcAlphaOver } else { BlendMode::Replace });
        let (a, sa) = draw(1, 0, &state, &v, &idx, &Interp { direct: false }, size);
        let misfit = |f: &Fragment<4>| Misfit.shade(f);
        let (d, sd) = draw(1, 0, &state, &v, &idx, &misfit, size);
        let (e, se) = draw(1, 0, &state, &v, &idx, &Flat { direct: false }, size);
        let (b0, _) = draw(1, 0, &state, &v, &idx, &Interp { direct: true }, size);
        prop_assert!(within_one(&a, &b0), "Varyings is more than a level from the shader");
        for simd in 0..3 {
            let (b, sb) = draw(threads, simd, &state, &v, &idx, &Interp { direct: true }, size);
            prop_assert_eq!(sa, sb);
            prop_assert!(b0 == b, "Varyings differs at SIMD level {}", simd);
            let (c, sc) = draw(threads, simd, &state, &v, &idx, &Misfit, size);
            prop_assert_eq!(sc, sd);
            prop_assert!(c == d, "Misfit differs at SIMD level {}", simd);
            let (f, sf) = draw(threads, simd, &state, &v, &idx, &Flat { direct: true }, size);
            prop_assert_eq!(se, sf);
            prop_assert!(e == f, "Constant differs at SIMD level {}", simd);
        }
    }

    /// Gathering small triangles into shared blocks gives the pixels,
    /// depths and statistics of shading each triangle on its own, also
    /// where tiny triangles overlap (the same pixel twice in a block).
    #[test]
    fn batching_triangles_is_invisible(seed in any::<u64>(), n in 1usize..400, func in funcs(),
                                       depth_write in any::<bool>(), blend in any::<bool>(),
                                       threads in 1usize..3, simd in 0u8..3) {
        let size = (71, 53);
        let (v, idx) = scene(seed, n, size.0, size.1);
        let state = RasterState::default().with_depth_func(func).with_depth_write(depth_write).with_blend(if blend { BlendMode::SrcAlphaOver } else { BlendMode::Replace });
        let (a, sa) = draw(1, 0, &state, &v, &idx, &Lit { batch: false }, size);
        let (b, sb) = draw(threads, simd, &state, &v, &idx, &Lit { batch: true }, size);
        prop_assert_eq!(sa, sb);
        prop_assert!(a == b);
    }
}

/// The scenes above do exercise what they claim: tiny triangles that
/// overlap, so that a gathered block holds a pixel twice.
#[test]
fn scenes_have_overlapping_small_triangles() {
    // (And the SIMD levels are what they say where the CPU has them.)
    #[cfg(target_arch = "x86_64")]
    {
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        let avx512 = avx2 && std::arch::is_x86_feature_detected!("avx512f");
        assert_eq!(Renderer::new().avx512(), avx512);
        assert!(!Renderer::new().with_avx512(false).avx512());
        assert!(!Renderer::new().with_simd(false).avx512());
    }
    let size = (71, 53);
    let (v, idx) = scene(7, 400, size.0, size.1);
    let counter = Counter::new(size.0, size.1);
    lumen_raster::draw_indexed(&mut target(size.0, size.1), &no_depth(), &v, &idx, &counter);
    let mut twice = 0;
    for y in 0..size.1 {
        for x in 0..size.0 {
            twice += (counter.get(x, y) >= 2) as u32;
        }
    }
    assert!(twice > 100, "only {twice} pixels covered twice");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Triangles much larger than the target (edge functions beyond i32
    /// over the whole rectangle: the per-block kernel and the i64 path take
    /// them) give the shader's pixels too.
    #[test]
    fn large_triangles_direct_is_the_shader(seed in any::<u64>(), n in 1usize..6, func in funcs(),
                                            threads in 1usize..3) {
        let size = (403, 297);
        let mut rng = XorShift(seed | 1);
        let v: Vec<Vertex<4>> = (0..3 * n)
            .map(|_| {
                let s = [1.5, 6.0, 400.0][rng.range(0, 3) as usize];
                let wc = 0.5 + rng.unit() as f32;
                let c = Vec4::new(
                    (rng.unit() as f32 * 2.0 - 1.0) * s * wc,
                    (rng.unit() as f32 * 2.0 - 1.0) * s * wc,
                    (rng.unit() as f32 * 1.8 - 0.9) * wc,
                    wc,
                );
                Vertex::new(c, std::array::from_fn(|_| rng.unit() as f32))
            })
            .collect();
        let idx: Vec<u32> = (0..3 * n as u32).collect();
        let state = RasterState::default().with_depth_func(func);
        let (a, sa) = draw(1, 0, &state, &v, &idx, &Interp { direct: false }, size);
        let (b0, _) = draw(1, 0, &state, &v, &idx, &Interp { direct: true }, size);
        prop_assert!(within_one(&a, &b0), "more than a level from the shader");
        for simd in 1..3 {
            let (b, sb) = draw(threads, simd, &state, &v, &idx, &Interp { direct: true }, size);
            prop_assert_eq!(sa, sb);
            prop_assert!(b0 == b, "SIMD level {}", simd);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Targets narrower than a chunk (the 16- and 8-lane walkers decline
    /// them, the block kernel or the portable path take over) give the
    /// shader's pixels at every SIMD level.
    #[test]
    fn narrow_targets_direct_is_the_shader(seed in any::<u64>(), n in 1usize..120, func in funcs(),
                                           size in prop::sample::select(vec![(5u32, 9u32), (13, 37), (15, 4), (1, 20)])) {
        let (v, idx) = scene(seed, n, size.0, size.1);
        let state = RasterState::default().with_depth_func(func);
        let (a, sa) = draw(1, 0, &state, &v, &idx, &Interp { direct: false }, size);
        let (b0, _) = draw(1, 0, &state, &v, &idx, &Interp { direct: true }, size);
        prop_assert!(within_one(&a, &b0), "more than a level from the shader");
        for simd in 0..3 {
            let (b, sb) = draw(2, simd, &state, &v, &idx, &Interp { direct: true }, size);
            prop_assert_eq!(sa, sb);
            prop_assert!(b0 == b, "SIMD level {}", simd);
        }
    }
}
