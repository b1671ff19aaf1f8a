//! The bodies of lumen's fuzz targets, shared by the cargo-fuzz binaries
//! (`fuzz_targets/`) and by the plain test that replays every corpus and
//! regression file (`tests/corpora.rs`), so that the targets also run on
//! stable Rust and in CI without libFuzzer.
//!
//! Each body panics when an invariant breaks; a loader's error is fine,
//! a panic, an abort or a broken budget is a finding.

use std::path::Path;

use lumen_math::budget::Budget;
use lumen_math::Vec4;
use lumen_raster::{Fragment, RasterState, Renderer, Target, Vertex};

/// The budget every target loads under: small, so that a file that asks
/// for much is refused instead of slowing the fuzzer down.
pub const BUDGET: u64 = 256 << 20;

fn one_line(e: &str, name: &str) {
    assert!(e.starts_with(name), "error does not name the file: {e}");
    assert!(!e.contains('\n'), "error is not one line: {e}");
}

/// glTF or GLB bytes through [`lumen_gltf::load_slice`] (no folder: only
/// data URIs and the GLB chunk are read).
pub fn gltf(data: &[u8]) {
    let mut opts = lumen_gltf::LoadOptions::default();
    opts.max_memory = BUDGET;
    if let Err(e) = lumen_gltf::load_slice(data, None, "fuzz.gltf", &opts) {
        one_line(&e.to_string(), "fuzz.gltf");
    }
}

/// A scene file's text through [`lumen_render::scene_file::parse_with_budget`]
/// (its procedural meshes counted against [`BUDGET`]).
pub fn scene_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let budget = Budget::new(BUDGET);
    let _ = lumen_render::scene_file::parse_with_budget(
        text,
        Path::new("."),
        &mut lumen_render::scene_file::refuse_models,
        &budget,
    );
    assert!(budget.used() <= BUDGET);
}

fn mesh(data: &[u8], format: lumen_meshio::Format, name: &str) {
    let budget = Budget::new(BUDGET);
    let opts = lumen_meshio::LoadOptions::default();
    match lumen_meshio::load_slice(data, format, None, name, &opts, &budget) {
        Ok(l) => assert!(l.scene.objects.iter().all(|o| o.mesh.validate().is_ok())),
        Err(e) => one_line(&e.to_string(), name),
    }
    assert!(budget.used() <= BUDGET);
}

/// OBJ bytes through [`lumen_meshio::load_slice`].
pub fn obj(data: &[u8]) {
    mesh(data, lumen_meshio::Format::Obj, "fuzz.obj");
}

/// PLY bytes through [`lumen_meshio::load_slice`].
pub fn ply(data: &[u8]) {
    mesh(data, lumen_meshio::Format::Ply, "fuzz.ply");
}

/// STL bytes through [`lumen_meshio::load_slice`].
pub fn stl(data: &[u8]) {
    mesh(data, lumen_meshio::Format::Stl, "fuzz.stl");
}

/// The rasterizer, differentially: triangles with arbitrary clip
/// coordinates (every 16 bytes one vertex: x, y, z, w as f32, NaN and
/// infinities included) drawn portable and with SIMD (AVX2, AVX-512 where
/// the CPU has them), on 1 and 3 threads: every combination must give the
/// same colour and depth, bit for bit.
pub fn raster(data: &[u8]) {
    let (w, h) = (37, 29);
    let vertices: Vec<Vertex<4>> = data
        .chunks_exact(16)
        .take(3 * 64)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
            let clip = Vec4::new(f(0), f(4), f(8), f(12));
            Vertex::new(clip, [c[0] as f32 / 255.0, c[5] as f32 / 255.0, 0.5, 1.0])
        })
        .collect();
    let indices: Vec<u32> = (0..vertices.len() as u32 / 3 * 3).collect();
    let shader = |f: &Fragment<4>| Some(f.varyings);
    let state = RasterState::default();
    let mut reference: Option<(Vec<[u8; 4]>, Vec<u32>)> = None;
    for (simd, avx512, threads) in [
        (false, false, 1),
        (true, false, 1),
        (true, true, 1),
        (false, false, 3),
        (true, true, 3),
    ] {
        let mut target = Target::new(w, h).expect("a small target");
        let mut r = Renderer::with_threads(threads)
            .with_simd(simd)
            .with_avx512(avx512);
        r.draw_indexed(&mut target, &state, &vertices, &indices, &shader);
        let got = (
            target.color().to_vec(),
            target.depth().iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
        );
        match &reference {
            None => reference = Some(got),
            Some(want) => assert!(
                *want == got,
                "simd {simd}, avx512 {avx512}, {threads} threads differ from portable, 1 thread"
            ),
        }
    }
}
