//! Deferred shading (`Renderer::with_deferred_shading`: in every tile with
//! `Deferral::Always`, in overdrawn ones by default) gives the pixels,
//! depths and statistics of shading every fragment, bit for bit, and shades
//! each pixel at most once: on random scenes with much overdraw
//! (tiny, medium and large triangles of both facings in perspective, many
//! overlapping), for several depth functions, with and without depth
//! writes, on 1 and 2 threads, with the portable, AVX2 and AVX-512 builds,
//! also when some triangles' colour is written by the rasterizer itself
//! (`BlockColor::Constant`) between deferred ones (and batching without
//! deferral gives them too).

mod common;

use common::*;
use lumen_math::Vec4;
use lumen_raster::{
    BATCH, BlockColor, BlockOutput, Deferral, DepthFunc, DrawStats, Fragment, FragmentBlock,
    FragmentShader, RasterState, Renderer, Target, Vertex,
};
use proptest::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// A colour of every value a fragment carries (varyings, depth, weights,
/// facing, position), so that a fragment re-interpolated differently would
/// show.
fn colour(v: [f32; 4], depth: f32, b: [f32; 3], front: bool, x: u32, y: u32) -> [f32; 4] {
    let s = if front { 1.0 } else { 0.3 };
    let p = ((x * 7 + y * 13) % 17) as f32 / 17.0;
    [
        v[0] * s + p * 0.1,
        v[1] * depth + b[1] * 0.5,
        b[0] + v[3] * b[2],
        1.0,
    ]
}

/// A shader counting the fragments it shades per pixel, batching (and so
/// deferred) with `batch`; with `direct`, every third triangle is flat (its
/// colour written by the rasterizer, never deferred).
struct Counting {
    width: u32,
    counts: Vec<AtomicU32>,
    direct: bool,
    batch: bool,
}

impl Counting {
    fn new(width: u32, height: u32, direct: bool, batch: bool) -> Self {
        Self {
            width,
            counts: (0..width * height).map(|_| AtomicU32::new(0)).collect(),
            direct,
            batch,
        }
    }

    fn count(&self, x: u32, y: u32) {
        self.counts[(y * self.width + x) as usize].fetch_add(1, Ordering::Relaxed);
    }

    fn counts(&self) -> Vec<u32> {
        self.counts
            .iter()
            .map(|c| c.load(Ordering::Relaxed))
            .collect()
    }
}

impl FragmentShader<4> for Counting {
    fn shade(&self, f: &Fragment<4>) -> Option<[f32; 4]> {
        self.count(f.x, f.y);
        Some(colour(
            f.varyings,
            f.depth,
            f.barycentric,
            f.front_facing,
            f.x,
            f.y,
        ))
    }

    fn shade_block(&self, blk: &FragmentBlock<4>, out: &mut BlockOutput) {
        for i in 0..blk.len.min(BATCH) {
            self.count(blk.x[i], blk.y[i]);
            let v = std::array::from_fn(|k| blk.varyings[k][i]);
            let b = std::array::from_fn(|k| blk.barycentric[k][i]);
            let c = colour(v, blk.depth[i], b, blk.front_facing, blk.x[i], blk.y[i]);
            for (ch, c) in out.rgba.iter_mut().zip(c) {
                ch[i] = c;
            }
            out.keep[i] = true;
        }
    }

    fn block_color(&self, front: bool, prim: u32) -> BlockColor {
        if self.direct && prim.is_multiple_of(3) {
            BlockColor::Constant([
                (prim % 7) as f32 / 7.0,
                if front { 0.9 } else { 0.2 },
                0.5,
                1.0,
            ])
        } else {
            BlockColor::Shader
        }
    }

    fn batches_triangles(&self) -> bool {
        self.batch
    }
}

/// Random overlapping triangles: mostly tiny (1-4 pixels), some of a few
/// dozen pixels, a few covering much of the target; both facings, random
/// depths, in perspective.
fn scene(seed: u64, n: usize, w: u32, h: u32) -> (Vec<Vertex<4>>, Vec<u32>) {
    let mut rng = XorShift(seed | 1);
    let mut v = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let size = match rng.range(0, 10) {
            0 => 0.9,
            1..=3 => 12.0 / w as f64,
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
            v.push(Vertex::new(
                c,
                std::array::from_fn(|_| rng.unit() as f32 * 1.2 - 0.1),
            ));
        }
    }
    (v, (0..3 * n as u32).collect())
}

/// How [`draw`] shades.
#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// A shader that does not batch: every fragment shaded in its own
    /// triangle's blocks.
    Reference,
    /// A batching shader with deferred shading off.
    Batched,
    /// A batching shader with deferred shading in every tile.
    Deferred,
    /// A batching shader with deferred shading where tiles are overdrawn
    /// (the default).
    Overdrawn,
}

/// Draws in `mode`, `threads` threads and SIMD level
/// `simd` (0 portable, 1 AVX2, 2 AVX-512, each where the CPU has it);
/// returns the target, the statistics and the per-pixel shading counts.
#[allow(clippy::too_many_arguments)]
fn draw(
    mode: Mode,
    threads: usize,
    simd: u8,
    direct: bool,
    state: &RasterState,
    v: &[Vertex<4>],
    idx: &[u32],
    (w, h): (u32, u32),
) -> (Target, DrawStats, Vec<u32>) {
    let mut t = target(w, h);
    let shader = Counting::new(w, h, direct, mode != Mode::Reference);
    let mut r = Renderer::with_threads(threads)
        .with_simd(simd > 0)
        .with_avx512(simd > 1)
        .with_deferred_shading(match mode {
            Mode::Reference | Mode::Batched => Deferral::Never,
            Mode::Deferred => Deferral::Always,
            Mode::Overdrawn => Deferral::Overdrawn,
        });
    let s = r.draw_indexed(&mut t, state, v, idx, &shader);
    (t, s, shader.counts())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The same target and statistics as shading every fragment, and one
    /// shading per pixel where any fragment passed the depth test (without
    /// direct-colour triangles, and with at most 256 triangles).
    #[test]
    fn deferred_shading_is_invisible(seed in any::<u64>(), n in 1usize..400, func in funcs(),
                                     depth_write in any::<bool>(), direct in any::<bool>(),
                                     threads in 1usize..3, simd in 0u8..3,
                                     size in prop::sample::select(vec![(71u32, 53u32), (150, 97), (13, 37)])) {
        let (v, idx) = scene(seed, n, size.0, size.1);
        let state = RasterState::default().with_depth_func(func).with_depth_write(depth_write);
        let (a, sa, every) = draw(Mode::Reference, 1, 0, direct, &state, &v, &idx, size);
        let (b, sb, once) = draw(Mode::Deferred, threads, simd, direct, &state, &v, &idx, size);
        prop_assert_eq!(sa, sb);
        prop_assert!(a == b);
        // (Batching alone, with direct-colour triangles between batched
        // ones: the gathered fragments are written before a direct colour.)
        let (c, sc, _) = draw(Mode::Batched, threads, simd, direct, &state, &v, &idx, size);
        prop_assert_eq!(sa, sc);
        prop_assert!(a == c);
        // (And the default, deferring some tiles.)
        let (d, sd, _) = draw(Mode::Overdrawn, threads, simd, direct, &state, &v, &idx, size);
        prop_assert_eq!(sa, sd);
        prop_assert!(a == d);
        if !direct && n <= 256 {
            // Shaded once where shading every fragment shaded any, else not
            // (with at most 256 triangles in a tile: beyond, the deferred
            // pixels so far are shaded, and some pixels may be shaded again).
            for (e, o) in every.iter().zip(&once) {
                prop_assert_eq!(*o, u32::from(*e > 0));
            }
        }
    }
}

/// The scenes above have overdraw that deferred shading saves: shading every
/// fragment shades many pixels more than once, deferred shading none, and
/// both give the same image.
#[test]
fn deferred_shading_shades_each_pixel_once() {
    let size = (71, 53);
    let (v, idx) = scene(11, 250, size.0, size.1);
    let state = RasterState::default().with_depth_func(DepthFunc::Always);
    let (a, sa, every) = draw(Mode::Reference, 1, 1, false, &state, &v, &idx, size);
    let (b, sb, once) = draw(Mode::Deferred, 1, 1, false, &state, &v, &idx, size);
    assert!(a == b);
    assert_eq!(sa, sb);
    let twice = every.iter().filter(|&&c| c >= 2).count();
    assert!(twice > 100, "only {twice} pixels shaded twice");
    assert_eq!(once.iter().copied().max(), Some(1));
    let (fragments, shaded) = (
        every.iter().map(|&c| u64::from(c)).sum::<u64>(),
        once.iter().map(|&c| u64::from(c)).sum::<u64>(),
    );
    assert_eq!(sb.pixels_shaded, fragments);
    assert_eq!(shaded, every.iter().filter(|&&c| c > 0).count() as u64);
    assert!(shaded + 1000 < fragments, "{shaded} of {fragments}");
}

/// `layers` quads covering the whole target, nearer and nearer, each of two
/// triangles.
fn layers(layers: usize) -> (Vec<Vertex<4>>, Vec<u32>) {
    let mut v = Vec::new();
    for l in 0..layers {
        let z = 0.5 - l as f32 * 0.1;
        for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            v.push(Vertex::new(
                Vec4::new(x, y, z, 1.0),
                [l as f32 * 0.2, x, y, 0.5],
            ));
        }
    }
    let idx = (0..layers as u32)
        .flat_map(|l| [0, 1, 2, 0, 2, 3].map(|k| 4 * l + k))
        .collect();
    (v, idx)
}

/// The default defers the tiles covered more than twice (3 and 5 layers:
/// each pixel shaded once) and not most others (2 layers: most pixels shaded
/// for each layer; the estimate counts half the bounding box of a triangle
/// that covers part of a tile, so some tiles along the quads' diagonal and
/// the last band are deferred too), with the pixels of shading every
/// fragment.
#[test]
fn overdrawn_tiles_are_deferred() {
    let size = (150, 97);
    let state = RasterState::default().with_depth_func(DepthFunc::Always);
    for n in [2, 3, 5] {
        let (v, idx) = layers(n);
        let (a, sa, _) = draw(Mode::Reference, 1, 1, false, &state, &v, &idx, size);
        let (b, sb, counts) = draw(Mode::Overdrawn, 2, 1, false, &state, &v, &idx, size);
        assert!(a == b, "{n} layers");
        assert_eq!(sa, sb);
        assert_eq!(sb.pixels_shaded, (n * 150 * 97) as u64);
        if n == 2 {
            let twice = counts.iter().filter(|&&c| c == 2).count();
            assert!(counts.iter().all(|&c| c == 1 || c == 2));
            assert!(4 * twice > 3 * counts.len(), "{twice} of {}", counts.len());
        } else {
            assert!(counts.iter().all(|&c| c == 1), "{n} layers");
        }
    }
}
