//! Helpers shared by the integration tests: pixel-space triangles, counting
//! and recording shaders, exact orientation tests.
#![allow(dead_code)]

use lumen_math::Vec4;
use lumen_raster::{DepthFunc, Fragment, FragmentShader, RasterState, Target, Vertex};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, Ordering};

/// Clip position of a PNG window point given in 1/256 pixel units
/// (`(X, Y) = 256 (x, y)`), with clip `w`. Exact for power-of-two sizes and
/// power-of-two `w` when `|X|, |Y| < 2^22`.
pub fn clip_of_fixed(x: i64, y: i64, w: f32, width: u32, height: u32) -> Vec4 {
    let xn = x as f64 / (128.0 * width as f64) - 1.0;
    let yn = 1.0 - y as f64 / (128.0 * height as f64);
    Vec4::new((xn * w as f64) as f32, (yn * w as f64) as f32, 0.0, w)
}

/// A state that shades every covered fragment: no depth test, no writes.
pub fn no_depth() -> RasterState {
    RasterState::default()
        .with_depth_func(DepthFunc::Always)
        .with_depth_write(false)
}

/// Counts fragments per pixel (atomics are fine in tests).
pub struct Counter {
    pub width: u32,
    pub counts: Vec<AtomicU32>,
}

impl Counter {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            counts: (0..width * height).map(|_| AtomicU32::new(0)).collect(),
        }
    }

    pub fn get(&self, x: u32, y: u32) -> u32 {
        self.counts[(y * self.width + x) as usize].load(Ordering::Relaxed)
    }
}

impl<const N: usize> FragmentShader<N> for Counter {
    fn shade(&self, f: &Fragment<N>) -> Option<[f32; 4]> {
        self.counts[(f.y * self.width + f.x) as usize].fetch_add(1, Ordering::Relaxed);
        Some([1.0; 4])
    }
}

/// Records every fragment.
pub struct Recorder<const N: usize> {
    pub frags: Mutex<Vec<Fragment<N>>>,
}

impl<const N: usize> Recorder<N> {
    pub fn new() -> Self {
        Self {
            frags: Mutex::new(Vec::new()),
        }
    }

    /// The fragments sorted by (primitive, y, x).
    pub fn sorted(self) -> Vec<Fragment<N>> {
        let mut v = self.frags.into_inner().unwrap();
        v.sort_by_key(|f| (f.primitive, f.y, f.x));
        v
    }
}

impl<const N: usize> FragmentShader<N> for Recorder<N> {
    fn shade(&self, f: &Fragment<N>) -> Option<[f32; 4]> {
        self.frags.lock().unwrap().push(*f);
        Some([1.0; 4])
    }
}

/// Twice the signed area of (a, b, c) in fixed-point units (exact).
pub fn orient(a: [i64; 2], b: [i64; 2], c: [i64; 2]) -> i64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Where pixel centre `(x, y)` lies relative to the fixed-point triangle:
/// `Some(true)` strictly inside, `Some(false)` on its boundary, `None` outside
/// (always `None` for a zero-area triangle, which covers nothing).
pub fn classify(t: &[[i64; 2]; 3], x: i64, y: i64) -> Option<bool> {
    let p = [256 * x + 128, 256 * y + 128];
    let s = orient(t[0], t[1], t[2]).signum();
    if s == 0 {
        return None;
    }
    let d = [
        orient(t[0], t[1], p) * s,
        orient(t[1], t[2], p) * s,
        orient(t[2], t[0], p) * s,
    ];
    if d.iter().any(|&v| v < 0) {
        None
    } else {
        Some(d.iter().all(|&v| v > 0))
    }
}

/// A small deterministic RNG (xorshift64*).
pub struct XorShift(pub u64);

impl XorShift {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `lo..hi` (hi exclusive).
    pub fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo) as u64) as i64
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Vertices and indices for fixed-point PNG triangles with `w = 1`.
pub fn mesh_vertices(points: &[[i64; 2]], width: u32, height: u32) -> Vec<Vertex<0>> {
    points
        .iter()
        .map(|p| Vertex::new(clip_of_fixed(p[0], p[1], 1.0, width, height), []))
        .collect()
}

/// A fresh target cleared to black with depth 1.
pub fn target(width: u32, height: u32) -> Target {
    let mut t = Target::new(width, height).unwrap();
    t.clear([0, 0, 0, 255], 1.0);
    t
}

/// The depth functions the property tests draw with.
pub fn funcs() -> impl proptest::strategy::Strategy<Value = DepthFunc> {
    proptest::sample::select(vec![
        DepthFunc::Less,
        DepthFunc::LessEqual,
        DepthFunc::Greater,
        DepthFunc::Always,
    ])
}
