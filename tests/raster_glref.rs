//! lumen-raster's coverage against Mesa's llvmpipe (through glref), exactly:
//! random flat-white triangles (tiny, slivers, vertices on the 1/256 grid,
//! on pixel centres, on half pixels, or arbitrary floats; triangles sharing
//! edges) are drawn by both, and the sets of lit pixels must be equal.
//!
//! Skips with a message when glref (target/glref/glref or $LUMEN_GLREF) or
//! ../shared is absent.

use lumen_math::Vec4;
use lumen_raster::{DepthFunc, Fragment, RasterState, Renderer, Target, Vertex};
use lumen_suite::{glref, shared_dir};

/// xorshift64*: a small seeded generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A triangle soup in PNG pixel coordinates (y down), converted to clip
/// coordinates (w = 1, z = 0) in f32 for both renderers.
struct Soup {
    width: u32,
    height: u32,
    positions: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl Soup {
    fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            positions: Vec::new(),
            triangles: Vec::new(),
        }
    }

    /// Adds a vertex at PNG pixel position `(x, y)`; returns its index.
    fn vertex(&mut self, x: f64, y: f64) -> u32 {
        let xn = 2.0 * x / self.width as f64 - 1.0;
        let yn = 1.0 - 2.0 * y / self.height as f64;
        self.positions.push([xn as f32, yn as f32, 0.0]);
        (self.positions.len() - 1) as u32
    }

    fn triangle(&mut self, a: [f64; 2], b: [f64; 2], c: [f64; 2]) {
        let t = [
            self.vertex(a[0], a[1]),
            self.vertex(b[0], b[1]),
            self.vertex(c[0], c[1]),
        ];
        self.triangles.push(t);
    }
}

/// A coordinate near `v` of one of four kinds: an arbitrary float, a
/// multiple of 1/256, a pixel centre, or a multiple of 1/2.
fn kind(v: f64, k: u64) -> f64 {
    match k {
        0 => v,
        1 => (v * 256.0).round() / 256.0,
        2 => v.floor() + 0.5,
        _ => (v * 2.0).round() / 2.0,
    }
}

/// One triangle per `cell x cell` cell, so no two overlap and every
/// triangle's coverage is compared on its own: general, tiny and sliver
/// shapes, coordinates of all kinds, random winding.
fn cells(seed: u64, width: u32, height: u32, cell: u32) -> Soup {
    let mut rng = Rng(seed | 1);
    let mut soup = Soup::new(width, height);
    let c = cell as f64;
    for cy in 0..height / cell {
        for cx in 0..width / cell {
            let (ox, oy) = (cx as f64 * c + 1.0, cy as f64 * c + 1.0);
            let span = c - 2.0;
            let k = rng.below(4);
            let p = |_: &mut Rng, x: f64, y: f64| {
                let x = ox + x.clamp(0.0, span);
                let y = oy + y.clamp(0.0, span);
                [kind(x, k), kind(y, k)]
            };
            let shape = rng.below(4);
            let (a, b, cc) = match shape {
                // General.
                0 | 1 => {
                    let v: Vec<f64> = (0..6).map(|_| rng.unit() * span).collect();
                    (
                        p(&mut rng, v[0], v[1]),
                        p(&mut rng, v[2], v[3]),
                        p(&mut rng, v[4], v[5]),
                    )
                }
                // Tiny: within a 2-pixel box.
                2 => {
                    let (x, y) = (rng.unit() * (span - 2.0), rng.unit() * (span - 2.0));
                    let v: Vec<f64> = (0..6).map(|_| rng.unit() * 2.0).collect();
                    (
                        p(&mut rng, x + v[0], y + v[1]),
                        p(&mut rng, x + v[2], y + v[3]),
                        p(&mut rng, x + v[4], y + v[5]),
                    )
                }
                // Sliver: long and thin.
                _ => {
                    let (x0, y0) = (rng.unit() * span, rng.unit() * span);
                    let (x1, y1) = (rng.unit() * span, rng.unit() * span);
                    let t = rng.unit();
                    let off = (rng.unit() - 0.5) * 0.8;
                    let (mx, my) = (x0 + t * (x1 - x0) + off, y0 + t * (y1 - y0) - off);
                    (
                        p(&mut rng, x0, y0),
                        p(&mut rng, x1, y1),
                        p(&mut rng, mx, my),
                    )
                }
            };
            if rng.below(2) == 0 {
                soup.triangle(a, b, cc);
            } else {
                soup.triangle(a, cc, b);
            }
        }
    }
    soup
}

/// A jittered grid of shared-edge quads over most of the image plus random
/// overlapping large triangles and a fan: holes or overhangs along shared
/// edges and outlines would show.
fn meshes(seed: u64, width: u32, height: u32) -> Soup {
    let mut rng = Rng(seed | 1);
    let mut soup = Soup::new(width, height);
    let (nx, ny) = (13, 9);
    let (cw, ch) = (
        width as f64 * 0.5 / nx as f64,
        height as f64 * 0.8 / ny as f64,
    );
    let k = rng.below(4);
    let mut ids = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let x = 3.0 + i as f64 * cw + (rng.unit() - 0.5) * cw * 0.4;
            let y = 3.0 + j as f64 * ch + (rng.unit() - 0.5) * ch * 0.4;
            ids.push(soup.vertex(kind(x, k), kind(y, k)));
        }
    }
    let id = |i: usize, j: usize| ids[j * (nx + 1) + i];
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if rng.below(2) == 0 {
                soup.triangles.push([a, b, c]);
                soup.triangles.push([a, c, d]);
            } else {
                soup.triangles.push([a, b, d]);
                soup.triangles.push([b, c, d]);
            }
        }
    }
    // A fan on the right.
    let (fx, fy) = (width as f64 * 0.78, height as f64 * 0.3);
    let centre = soup.vertex(fx.floor() + 0.5, fy.floor() + 0.5);
    let n = 17;
    let ring: Vec<u32> = (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            let r = height as f64 * (0.12 + 0.1 * rng.unit());
            soup.vertex(fx + r * a.cos(), fy + r * a.sin())
        })
        .collect();
    for i in 0..n {
        soup.triangles.push([centre, ring[i], ring[(i + 1) % n]]);
    }
    // A few large triangles reaching off screen, and tiny ones everywhere.
    for _ in 0..6 {
        let v: Vec<f64> = (0..6).map(|_| rng.unit() * 1.4 - 0.2).collect();
        soup.triangle(
            [
                v[0] * width as f64,
                v[1] * height as f64 * 0.3 + height as f64 * 0.72,
            ],
            [
                v[2] * width as f64,
                v[3] * height as f64 * 0.3 + height as f64 * 0.72,
            ],
            [
                v[4] * width as f64,
                v[5] * height as f64 * 0.3 + height as f64 * 0.72,
            ],
        );
    }
    soup
}

/// Renders `soup` with lumen (white on black) and returns the lit mask.
fn lumen_mask(soup: &Soup) -> Vec<bool> {
    let mut t = Target::new(soup.width, soup.height).unwrap();
    t.clear([0, 0, 0, 255], 1.0);
    let v: Vec<Vertex<0>> = soup
        .positions
        .iter()
        .map(|p| Vertex::new(Vec4::new(p[0], p[1], p[2], 1.0), []))
        .collect();
    let idx: Vec<u32> = soup.triangles.iter().flatten().copied().collect();
    let state = RasterState::default()
        .with_depth_func(DepthFunc::Always)
        .with_depth_write(false);
    let stats =
        Renderer::with_threads(2)
            .draw_indexed(&mut t, &state, &v, &idx, &|_: &Fragment<0>| Some([1.0; 4]));
    assert_eq!(stats.skipped_invalid, 0);
    t.color().iter().map(|c| c[0] != 0).collect()
}

fn compare(name: &str, glref: &std::path::Path, dir: &std::path::Path, soup: &Soup) -> usize {
    let mesh = dir.join(format!("{name}.mesh"));
    let scene = dir.join(format!("{name}.scene"));
    let png = dir.join(format!("{name}.png"));
    glref::write_mesh(&mesh, &soup.positions, &soup.triangles).unwrap();
    std::fs::write(&scene, glref::flat_white_scene(soup.width, soup.height)).unwrap();
    let gl = glref::render(glref, &scene, &mesh, &png).unwrap();
    assert_eq!(gl.dimensions(), (soup.width, soup.height));
    let ours = lumen_mask(soup);
    let mut diff = Vec::new();
    let mut lit = 0;
    for (i, p) in gl.pixels().enumerate() {
        assert!(
            p[0] == 0 || p[0] == 255,
            "{name}: glref pixel {i} is {p:?}, not flat white"
        );
        let theirs = p[0] != 0;
        lit += theirs as usize;
        if theirs != ours[i] {
            diff.push((i as u32 % soup.width, i as u32 / soup.width, theirs));
        }
    }
    println!(
        "{name}: {}x{}, {} triangles, {lit} pixels lit by llvmpipe, {} differ",
        soup.width,
        soup.height,
        soup.triangles.len(),
        diff.len()
    );
    for (x, y, theirs) in diff.iter().take(20) {
        println!(
            "  pixel ({x}, {y}) (PNG row): llvmpipe {theirs}, lumen {}",
            !theirs
        );
    }
    assert!(lit > 0, "{name}: glref drew nothing");
    diff.len()
}

#[test]
fn coverage_matches_llvmpipe_exactly() {
    let glref = match glref::binary() {
        Ok(p) => p,
        Err(why) => {
            return lumen_suite::glcompare::skip("coverage_matches_llvmpipe_exactly", &why);
        }
    };
    if shared_dir().is_none() {
        return lumen_suite::glcompare::skip(
            "coverage_matches_llvmpipe_exactly",
            "../shared is absent",
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let mut bad = 0;
    let sizes = [
        (256, 256, 16),
        (256, 128, 8),
        (200, 150, 10),
        (97, 61, 12),
        (512, 512, 6),
    ];
    for (i, (w, h, cell)) in sizes.into_iter().cycle().take(30).enumerate() {
        let soup = cells(0x5EED + i as u64, w, h, cell);
        bad += compare(&format!("cells{i}"), &glref, dir.path(), &soup);
    }
    for (i, (w, h)) in [(256, 256), (320, 180), (128, 100), (300, 300)]
        .into_iter()
        .enumerate()
    {
        let soup = meshes(0xC0FFEE + i as u64, w, h);
        bad += compare(&format!("meshes{i}"), &glref, dir.path(), &soup);
    }
    assert_eq!(
        bad, 0,
        "lumen's coverage differs from llvmpipe's in {bad} pixels"
    );
}
