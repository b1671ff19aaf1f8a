//! The structure-of-arrays block interface: a shader that overrides
//! `shade_block` gives the image of the same shader's `shade`, the default
//! `shade_block` hands over exactly the fragments `shade` would see, and
//! blocks hold at most 64 distinct pixels of one 8x8 rectangle of one triangle.

mod common;

use common::*;
use lumen_math::Vec4;
use lumen_raster::{
    BATCH, BlockOutput, DepthFunc, Fragment, FragmentBlock, FragmentShader, RasterState, Renderer,
    Vertex,
};
use proptest::prelude::*;
use std::sync::Mutex;

/// Colour from the varyings; discards where lane 2 is above 0.8.
fn color_of(v: [f32; 3], depth: f32) -> Option<[f32; 4]> {
    (v[2] <= 0.8).then_some([v[0], v[1] * depth, 1.0 - v[0], 0.5 + 0.5 * v[2]])
}

/// The same shader with a block override written lane by lane.
struct Soa;

impl FragmentShader<3> for Soa {
    fn shade(&self, f: &Fragment<3>) -> Option<[f32; 4]> {
        color_of(f.varyings, f.depth)
    }

    fn shade_block(&self, b: &FragmentBlock<3>, out: &mut BlockOutput) {
        // Whole groups of 8, tail included (it must be harmless).
        for i in 0..BATCH {
            let v = [b.varyings[0][i], b.varyings[1][i], b.varyings[2][i]];
            out.keep[i] = v[2] <= 0.8;
            out.rgba[0][i] = v[0];
            out.rgba[1][i] = v[1] * b.depth[i];
            out.rgba[2][i] = 1.0 - v[0];
            out.rgba[3][i] = 0.5 + 0.5 * v[2];
        }
    }
}

/// Records the blocks it is given (as fragments) and checks their shape.
struct BlockRecorder {
    frags: Mutex<Vec<Fragment<3>>>,
    bad: Mutex<Vec<String>>,
}

impl FragmentShader<3> for BlockRecorder {
    fn shade(&self, f: &Fragment<3>) -> Option<[f32; 4]> {
        color_of(f.varyings, f.depth)
    }

    fn shade_block(&self, b: &FragmentBlock<3>, out: &mut BlockOutput) {
        let mut bad = vec![];
        if b.len == 0 || b.len > BATCH {
            bad.push(format!("len {}", b.len));
        }
        let n = b.len.min(BATCH);
        let (x0, y0) = (b.x[..n].iter().min(), b.y[..n].iter().min());
        let (x1, y1) = (b.x[..n].iter().max(), b.y[..n].iter().max());
        if let (Some(x0), Some(y0), Some(x1), Some(y1)) = (x0, y0, x1, y1)
            && (x1 - x0 >= 8 || y1 - y0 >= 8)
        {
            bad.push(format!("block spans {x0}..={x1} x {y0}..={y1}"));
        }
        for i in 0..n {
            for j in 0..i {
                if (b.x[i], b.y[i]) == (b.x[j], b.y[j]) {
                    bad.push("pixel twice in a block".to_string());
                }
            }
            let f = b.fragment(i);
            assert_eq!(f.primitive, b.primitive);
            self.frags.lock().unwrap().push(f);
            let c = color_of(f.varyings, f.depth);
            out.keep[i] = c.is_some();
            for (ch, v) in out.rgba.iter_mut().zip(c.unwrap_or([0.0; 4])) {
                ch[i] = v;
            }
        }
        self.bad.lock().unwrap().extend(bad);
    }
}

fn scene(seed: u64, n: usize) -> (Vec<Vertex<3>>, Vec<u32>) {
    let mut rng = XorShift(seed | 1);
    let v = (0..3 * n)
        .map(|_| {
            let w = 0.5 + rng.unit() as f32 * 2.0;
            let big = rng.range(0, 3) == 0;
            let s = if big { 1.3 } else { 0.3 };
            let c = Vec4::new(
                (rng.unit() as f32 * 2.0 - 1.0) * s * w,
                (rng.unit() as f32 * 2.0 - 1.0) * s * w,
                (rng.unit() as f32 * 1.8 - 0.9) * w,
                w,
            );
            Vertex::new(c, [rng.unit() as f32, rng.unit() as f32, rng.unit() as f32])
        })
        .collect();
    (v, (0..3 * n as u32).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Overriding `shade_block` with the same maths gives the image and
    /// depth buffer of `shade` alone, bit for bit, on 1 and 2 threads.
    #[test]
    fn block_override_matches_shade(seed in any::<u64>(), n in 1usize..60,
                                    func in prop::sample::select(vec![DepthFunc::Less, DepthFunc::Always])) {
        let (w, h) = (97, 71);
        let (v, idx) = scene(seed, n);
        let state = RasterState::default().with_depth_func(func);
        let plain = |f: &Fragment<3>| color_of(f.varyings, f.depth);
        let mut ta = target(w, h);
        let sa = Renderer::with_threads(1).draw_indexed(&mut ta, &state, &v, &idx, &plain);
        for threads in [1, 2] {
            let mut tb = target(w, h);
            let sb = Renderer::with_threads(threads).draw_indexed(&mut tb, &state, &v, &idx, &Soa);
            prop_assert_eq!(sa, sb);
            prop_assert!(ta == tb);
        }
    }

    /// Blocks hold 1..=64 distinct pixels within 8x8, and their
    /// fragments are exactly those the per-fragment path shades.
    #[test]
    fn blocks_are_well_formed(seed in any::<u64>(), n in 1usize..30) {
        let (w, h) = (64, 48);
        let (v, idx) = scene(seed, n);
        let state = no_depth();
        let rec = BlockRecorder { frags: Mutex::new(vec![]), bad: Mutex::new(vec![]) };
        let reference = Recorder::<3>::new();
        lumen_raster::draw_indexed(&mut target(w, h), &state, &v, &idx, &rec);
        lumen_raster::draw_indexed(&mut target(w, h), &state, &v, &idx, &reference);
        let bad = rec.bad.into_inner().unwrap();
        prop_assert!(bad.is_empty(), "{:?}", bad);
        let mut got = rec.frags.into_inner().unwrap();
        got.sort_by_key(|f| (f.primitive, f.y, f.x));
        prop_assert_eq!(got, reference.sorted());
    }
}

/// The default `shade_block` calls `shade` for entries `0..len` only and
/// reports discards as `keep = false`.
#[test]
fn default_shade_block_uses_shade() {
    let mut b = FragmentBlock::<3> {
        len: 3,
        ..FragmentBlock::default()
    };
    for i in 0..3 {
        b.x[i] = i as u32;
        b.varyings[0][i] = 0.25 * i as f32;
        b.varyings[2][i] = if i == 1 { 0.9 } else { 0.1 };
    }
    let shader = |f: &Fragment<3>| color_of(f.varyings, f.depth);
    let mut out = BlockOutput::default();
    out.keep[5] = true;
    shader.shade_block(&b, &mut out);
    assert_eq!(out.keep[..6], [true, false, true, false, false, true]);
    assert_eq!(out.rgba[0][2], 0.5);
    assert_eq!(out.rgba[2][2], 0.5);
    assert_eq!(b.fragment(2).x, 2);
    assert_eq!(b.fragment(2).varyings, [0.5, 0.0, 0.1]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The AVX2 build of the traversal (used when the CPU has it) and the
    /// portable build give the same colour and depth buffers, bit for bit,
    /// with overlapping triangles, perspective, clipping, every depth
    /// function and both blend modes.
    #[test]
    fn simd_build_matches_portable_build(seed in any::<u64>(), n in 1usize..120,
                                         func in prop::sample::select(vec![DepthFunc::Less, DepthFunc::LessEqual, DepthFunc::Greater, DepthFunc::Always]),
                                         blend in any::<bool>(), depth_write in any::<bool>()) {
        let (w, h) = (131, 77);
        let (v, idx) = scene(seed, n);
        let state = RasterState::default().with_depth_func(func).with_depth_write(depth_write).with_blend(if blend { lumen_raster::BlendMode::SrcAlphaOver } else { lumen_raster::BlendMode::Replace });
        let mut ta = target(w, h);
        let mut tb = target(w, h);
        let mut simd = Renderer::with_threads(1);
        let sa = simd.draw_indexed(&mut ta, &state, &v, &idx, &Soa);
        let sb = Renderer::with_threads(1).with_simd(false).draw_indexed(&mut tb, &state, &v, &idx, &Soa);
        prop_assert!(!Renderer::with_threads(1).with_simd(false).simd());
        prop_assert_eq!(sa, sb);
        prop_assert!(ta == tb);
    }
}

/// Where the CPU has AVX2 (as the machines this project runs on do), the
/// renderer uses it by default.
#[test]
fn simd_is_used_where_detected() {
    #[cfg(target_arch = "x86_64")]
    assert_eq!(
        Renderer::new().simd(),
        std::arch::is_x86_feature_detected!("avx2")
    );
    #[cfg(not(target_arch = "x86_64"))]
    assert!(!Renderer::new().simd());
}
