//! Tests of triangle setup.

use super::*;

fn covered(e: &[Edge; 3], x: i64, y: i64) -> bool {
    e.iter().all(|e| e.eval(x, y) > 0)
}

/// Fixed-point PNG position of a pixel-space point.
fn fx(x: f64, y: f64) -> [i32; 2] {
    [(x * 256.0) as i32, (y * 256.0) as i32]
}

#[test]
fn edge_function_matches_the_real_test() {
    // The integer form agrees with E(P) > 0 / E(P) >= 0 at every centre.
    let v = [fx(0.3, 0.7), fx(7.9, 2.25), fx(2.5, 6.5)];
    for (p, q) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
        let e = Edge::new(p, q);
        let (dx, dy) = ((q[0] - p[0]) as i64, (q[1] - p[1]) as i64);
        let owned = -dy > 0 || (dy == 0 && dx < 0);
        for y in -3..12 {
            for x in -3..12 {
                let (px, py) = (256 * x + 128, 256 * y + 128);
                let big = dx * (py - p[1] as i64) - dy * (px - p[0] as i64);
                let want = if owned { big >= 0 } else { big > 0 };
                assert_eq!(e.eval(x, y) > 0, want, "edge {p:?}->{q:?} at {x},{y}");
            }
        }
    }
}

#[test]
fn left_and_bottom_edges_own_their_centres() {
    // Axis-aligned square from centre (1.5,1.5) to (4.5,4.5) in PNG
    // coordinates, as two triangles sharing the diagonal.
    let (a, b, c, d) = (fx(1.5, 1.5), fx(4.5, 1.5), fx(4.5, 4.5), fx(1.5, 4.5));
    let t1 = [a, b, c];
    let t2 = [a, c, d];
    for t in [t1, t2] {
        let area = (t[1][0] - t[0][0]) as i64 * (t[2][1] - t[0][1]) as i64
            - (t[1][1] - t[0][1]) as i64 * (t[2][0] - t[0][0]) as i64;
        assert!(area > 0);
    }
    let e1 = Edge::triangle(&t1);
    let e2 = Edge::triangle(&t2);
    let mut cols = vec![];
    let mut rows = vec![];
    for y in 0..7 {
        for x in 0..7 {
            let n = covered(&e1, x, y) as u32 + covered(&e2, x, y) as u32;
            assert!(n <= 1, "double hit at {x},{y}");
            if n == 1 {
                cols.push(x);
                rows.push(y);
            }
        }
    }
    // Left column x = 1 (centre on the left edge) is in, right column 4
    // out; the bottom row in the image (PNG y = 4, GL bottom edge) is in,
    // the top row (PNG y = 1) out.
    assert_eq!(*cols.iter().min().unwrap(), 1);
    assert_eq!(*cols.iter().max().unwrap(), 3);
    assert_eq!(*rows.iter().min().unwrap(), 2);
    assert_eq!(*rows.iter().max().unwrap(), 4);
    assert_eq!(cols.len(), 9);
}

proptest::proptest! {
    /// The viewport transform rounds once, as a fused multiply-add.
    #[test]
    fn fused_viewport_is_mul_add(
        bits in proptest::prelude::any::<u32>(),
        w in 1u32..=16384,
        neg in proptest::prelude::any::<bool>(),
        tiny in proptest::prelude::any::<bool>(),
    ) {
        // Half the cases near the viewport centre (|a| ~ 2^-24), where
        // an f64 sum without the rounding to odd rounds twice.
        let a = if tiny {
            (bits as i32 >> 8) as f32 * 2f32.powi(-24) * (1.0 + (bits & 0xff) as f32 * 2f32.powi(-23))
        } else {
            f32::from_bits(bits)
        };
        proptest::prop_assume!(a.is_finite());
        let s = if neg { -(w as f32) * 0.5 } else { w as f32 * 0.5 };
        proptest::prop_assert_eq!(fused_viewport(a, s).to_bits(), a.mul_add(s, s.abs()).to_bits());
    }
}

#[test]
fn viewport_transform_is_fused() {
    // Vertex 4828 of glref's fill8 scene (1920x1080, uvsphere 100 101):
    // x / w = a. Rounding a * 960 first gives x_w = 1870.9551 and the
    // snap 478964; llvmpipe's fused multiply-add gives 1870.9552 and
    // 478965, which decides the owner of PNG pixel (1866, 242).
    let a = f32::from_bits(0x3f72_ebdf);
    let vp = Viewport::new(1920, 1080);
    assert_eq!(a * 960.0 + 960.0, 1870.9551);
    assert_eq!(fused_viewport(a, 960.0), a.mul_add(960.0, 960.0));
    assert_eq!(vp.snap([a, 0.0, 0.0, 1.0])[0], 478_965);
}

#[test]
fn snapping_rounds_to_nearest_256th_ties_even() {
    let vp = Viewport::new(4, 4);
    // x_w = (x/w + 1) * 2: choose x so that x_w = 1 + 0.5/256 (a tie).
    let x = (1.0 + 0.5 / 256.0) / 2.0 - 1.0;
    let s = vp.snap([x, 0.0, 0.0, 1.0]);
    assert_eq!(s[0], 256); // 256.5 -> 256 (even)
    let s = vp.snap([(1.0 + 1.5 / 256.0) / 2.0 - 1.0, 0.0, 0.0, 1.0]);
    assert_eq!(s[0], 258); // 257.5 -> 258 (even)
    // y: NDC 0 is PNG row position 2; NDC 0.5 (up) is 1.
    assert_eq!(vp.snap([0.0, 0.0, 0.0, 1.0])[1], 512);
    assert_eq!(vp.snap([0.0, 0.5, 0.0, 1.0])[1], 256);
    // A y that rounds differently in PNG space than in GL space (from
    // the glref comparison): y_png = 508.6074... in f32 is a tie.
    let y = -0.9867477f32;
    let s = Viewport::new(512, 512).snap([0.0, y, 0.0, 1.0]);
    assert_eq!(s[1], 130204);
    // Huge values are clamped to the guard band.
    assert_eq!(vp.snap([1e30, 0.0, 0.0, 1.0])[0], FIXED_LIMIT);
}

#[test]
fn planes_interpolate_one_over_w_and_barycentrics() {
    let vp = Viewport::new(100, 100);
    let c = [
        Vec4::new(-0.5, -0.5, 0.0, 1.0),
        Vec4::new(1.0, -1.0, 1.0, 2.0),
        Vec4::new(0.0, 2.0, 2.0, 4.0),
    ];
    let p = Planes::new(&vp, &c).unwrap();
    // At vertex i's pixel position f_j = delta_ij / w_i.
    for (i, v) in c.iter().enumerate() {
        let [x, y] = vp.window_png(v.to_array());
        let (f, z) = p.at(x, y);
        for (j, fj) in f.iter().enumerate() {
            let want = if i == j { 1.0 / v.w } else { 0.0 };
            assert!((fj[0] - want).abs() < 1e-6, "{i} {j} {}", fj[0]);
        }
        assert!((z[0] - (v.z / v.w + 1.0) / 2.0).abs() < 1e-6);
    }
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `[lo, hi)`.
    fn f(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 * 2f64.powi(-53)
    }
}

/// Whether the AVX2 + FMA builds can run here.
fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && fma_detected()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A clip position at window position `(px, py)` (PNG pixels) of `vp`,
/// depth `z` (NDC) and `w`.
fn at_pixel(vp: &Viewport, px: f64, py: f64, z: f64, w: f64) -> Vec4 {
    let nx = px / vp.half_w as f64 - 1.0;
    let ny = 1.0 - py / vp.half_h as f64;
    Vec4::new((nx * w) as f32, (ny * w) as f32, (z * w) as f32, w as f32)
}

/// A triangle of one of several kinds: small on-screen ones, slivers
/// (a vertex within a tiny distance of the opposite edge's line),
/// large ones, and ones off screen, crossing the near plane or behind
/// the eye.
fn triangle(rng: &mut Rng, vp: &Viewport) -> [Vec4; 3] {
    let (wf, hf) = (vp.width as f64, vp.height as f64);
    let kind = rng.next() % 8;
    let size = match kind {
        0..=3 => rng.f(0.05, 4.0),
        4 => rng.f(4.0, 40.0),
        _ => rng.f(0.5, 3000.0),
    };
    let (cx, cy) = match kind {
        6 => (rng.f(-3.0 * wf, 4.0 * wf), rng.f(-3.0 * hf, 4.0 * hf)),
        _ => (rng.f(-0.1 * wf, 1.1 * wf), rng.f(-0.1 * hf, 1.1 * hf)),
    };
    let mut p: [[f64; 2]; 3] =
        std::array::from_fn(|_| [cx + rng.f(-size, size), cy + rng.f(-size, size)]);
    if kind == 3 || kind == 5 {
        // A sliver: the third vertex near the line through the others.
        let t = rng.f(-0.5, 1.5);
        let off = rng.f(-1.0, 1.0) * 2f64.powi(-((rng.next() % 30) as i32));
        let (dx, dy) = (p[1][0] - p[0][0], p[1][1] - p[0][1]);
        let len = (dx * dx + dy * dy).sqrt().max(1e-9);
        p[2] = [
            p[0][0] + t * dx - off * dy / len,
            p[0][1] + t * dy + off * dx / len,
        ];
    }
    std::array::from_fn(|i| {
        let w = if kind == 7 && i == 0 {
            rng.f(-2.0, 0.2)
        } else {
            rng.f(0.1, 20.0)
        };
        let z = rng.f(-1.2, 1.0);
        at_pixel(vp, p[i][0], p[i][1], z, w)
    })
}

/// What the exact setup gives: the outcome and the emitted records.
fn exact(vp: &Viewport, cull: CullMode, c: [Vec4; 3]) -> (Outcome, Vec<Setup>) {
    let pre = c.map(|c| PreVertex::new(vp, c));
    let mut out = vec![];
    let (o, _) = setup_triangle(vp, cull, false, 7, [3, 4, 5], c, pre, false, &mut |s, _| {
        out.push(*s)
    });
    (o, out)
}

#[test]
fn fast_path_agrees_with_the_exact_setup() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut fast = 0;
    let mut records = 0;
    for (w, h) in [(1920, 1080), (64, 48), (16384, 16384), (3, 1)] {
        let vp = Viewport::new(w, h);
        for n in 0..60_000 {
            let c = triangle(&mut rng, &vp);
            let cull = [CullMode::None, CullMode::Back, CullMode::Front][n % 3];
            let (o, want) = exact(&vp, cull, c);
            let pre = c.map(|c| PreVertex::new(&vp, c));
            for simd in [false, true] {
                let got = if simd {
                    if !avx2() {
                        continue;
                    }
                    setup_fast::<true>(&vp, cull, false, 7, [3, 4, 5], || c, pre)
                } else {
                    setup_fast::<false>(&vp, cull, false, 7, [3, 4, 5], || c, pre)
                };
                match got {
                    Fast::General => {}
                    Fast::Done(g) => {
                        fast += 1;
                        assert_eq!((g, 0), (o, want.len()), "{c:?}");
                    }
                    Fast::Record(s) => {
                        fast += 1;
                        records += 1;
                        assert_eq!(o, Outcome::Drawn, "{c:?}");
                        // Bit for bit (Debug tells -0.0 from 0.0).
                        assert_eq!(format!("{want:?}"), format!("{:?}", [s]), "{c:?}");
                    }
                }
            }
        }
    }
    // Most triangles take the fast path, many of them with pixels (the
    // rest, many of this generator's, cross a side of the view volume
    // and are clipped).
    assert!(fast > 80_000 && records > 20_000, "{fast} {records}");
}

#[test]
fn fast_path_falls_back_only_near_zero_area() {
    // Slivers whose snapped area is within the error bound go to the
    // exact test; a clear triangle never does.
    let vp = Viewport::new(1920, 1080);
    assert_eq!((vp.snap_err, vp.det_margin), (1, 1));
    let c = [
        at_pixel(&vp, 10.0, 10.0, 0.0, 1.0),
        at_pixel(&vp, 20.0, 10.0, 0.0, 2.0),
        at_pixel(&vp, 10.0, 20.0, 0.0, 3.0),
    ];
    let pre = c.map(|c| PreVertex::new(&vp, c));
    assert!(matches!(
        setup_fast::<false>(&vp, CullMode::None, false, 0, [0, 1, 2], || c, pre),
        Fast::Record(_)
    ));
    let sliver = [
        c[0],
        c[1],
        at_pixel(&vp, 30.0, 10.0 + 1.0 / 1024.0, 0.0, 1.0),
    ];
    let pre = sliver.map(|c| PreVertex::new(&vp, c));
    assert!(matches!(
        setup_fast::<false>(&vp, CullMode::None, false, 0, [0, 1, 2], || sliver, pre),
        Fast::General
    ));
    // Far from the screen (|x| > 4 w) is left to the exact test too.
    let far = [c[0], c[1], Vec4::new(4.5, 0.0, 0.0, 1.0)];
    let pre = far.map(|c| PreVertex::new(&vp, c));
    assert_ne!(pre[2].code & NOT_NEAR, 0);
    assert!(matches!(
        setup_fast::<false>(&vp, CullMode::None, false, 0, [0, 1, 2], || far, pre),
        Fast::General
    ));
}

/// Clip positions of every kind: random bits (NaN, infinities,
/// subnormals), near the screen, on the guard band and the `w` limits.
fn clip_positions() -> Vec<Vec4> {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let vp = Viewport::new(1920, 1080);
    let mut v = vec![];
    for _ in 0..100_000 {
        let b = |rng: &mut Rng| f32::from_bits(rng.next() as u32);
        v.push(Vec4::new(
            b(&mut rng),
            b(&mut rng),
            b(&mut rng),
            b(&mut rng),
        ));
        let w = rng.f(1e-3, 1e3);
        v.push(at_pixel(
            &vp,
            rng.f(-50.0, 2000.0),
            rng.f(-50.0, 1100.0),
            rng.f(-1.0, 1.0),
            w,
        ));
        // Exactly representable window positions: ties of the rounding.
        let t = (rng.next() % (1 << 20)) as f64 / 512.0;
        v.push(at_pixel(&vp, t, 1080.0 - t / 2.0, 0.0, 1.0));
    }
    let g = GUARD_BAND;
    for w in [
        1e-30f32,
        1.0000001e-30,
        1e-20,
        1.0,
        1e20,
        1.8446743e19,
        1.8446744e19,
        1.8446746e19,
        3e38,
        f32::MAX,
    ] {
        for x in [
            0.0, -0.0, 1.0, -1.0, 4.0, -4.0, 4.0000005, 546.0, 1092.0, g, -g, 1e-40, -1e-45,
        ] {
            v.push(Vec4::new(x * w, x * w * 0.5, 0.0, w));
            v.push(Vec4::new(x * w, -x * w, w, w));
        }
    }
    v
}

#[test]
fn vertex_pass_builds_agree() {
    let clips = clip_positions();
    let verts: Vec<Vertex<0>> = clips.iter().map(|&c| Vertex::new(c, [])).collect();
    for (w, h) in [(1920, 1080), (1, 1), (16384, 9), (333, 16384)] {
        let vp = Viewport::new(w, h);
        let mut a = vec![PreVertex::default(); verts.len()];
        let mut b = a.clone();
        prepare_vertices(&vp, &mut a, &verts, false);
        prepare_vertices(&vp, &mut b, &verts, true);
        for (i, c) in clips.iter().enumerate() {
            assert_eq!(a[i], PreVertex::new(&vp, *c), "{c:?}");
            assert_eq!(a[i], b[i], "{c:?}");
        }
    }
}

#[test]
fn snapping_error_is_within_the_fast_path_bound() {
    // Near vertices snap within 0.5 + 256 * 13.01 s 2^-24 units of the
    // exact position (the bound `D` of `facing_from_area` rounds it up).
    let mut rng = Rng(5);
    let mut clips = clip_positions();
    for _ in 0..200_000 {
        let w = 2f64.powf(rng.f(-60.0, 63.0));
        let (a, b) = (rng.f(-4.0, 4.0), rng.f(-4.0, 4.0));
        clips.push(Vec4::new((a * w) as f32, (b * w) as f32, 0.0, w as f32));
    }
    let mut near = 0;
    for (w, h) in [(1920, 1080), (16384, 16384), (1, 7)] {
        let vp = Viewport::new(w, h);
        for c in &clips {
            let pre = PreVertex::new(&vp, *c);
            if pre.code & (NON_FINITE | NEEDS_CLIP | NOT_NEAR) != 0 {
                continue;
            }
            near += 1;
            let (x, y, cw) = (c.x as f64, c.y as f64, c.w as f64);
            let (hw, hh) = (vp.half_w as f64, vp.half_h as f64);
            let exact = [256.0 * (x / cw + 1.0) * hw, 256.0 * (1.0 - y / cw) * hh];
            for (k, s) in [hw, hh].into_iter().enumerate() {
                let err = (pre.fixed[k] as f64 - exact[k]).abs();
                let bound = 0.5 + 256.0 * 13.01 * s * 2f64.powi(-24);
                assert!(
                    err <= bound && bound <= vp.snap_err as f64,
                    "{c:?} {k} {err}"
                );
            }
        }
    }
    assert!(near > 300_000, "{near}");
}

#[cfg(target_arch = "x86_64")]
/// `fma(a, s, |s|)` with the hardware instruction.
#[target_feature(enable = "fma")]
fn hardware_fma(a: f32, s: f32) -> f32 {
    a.mul_add(s, s.abs())
}

#[cfg(target_arch = "x86_64")]
#[test]
fn hardware_fma_is_the_emulation() {
    if !fma_detected() {
        return;
    }
    let mut rng = Rng(42);
    let edge = [
        0.0f32,
        -0.0,
        1.0,
        -1.0,
        2f32.powi(-24),
        -2f32.powi(-24),
        2f32.powi(-149),
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        1.0 - 2f32.powi(-24),
        0.99999994,
    ];
    let mut cases: Vec<f32> = edge.to_vec();
    for _ in 0..400_000 {
        let bits = rng.next();
        cases.push(f32::from_bits(bits as u32));
        // Near the viewport centre and near ties of the sum.
        cases.push(
            (bits as i32 >> 8) as f32
                * 2f32.powi(-24)
                * (1.0 + (bits >> 40 & 0xff) as f32 * 2f32.powi(-23)),
        );
        cases.push(f32::from_bits(
            0x3f00_0000 + (bits >> 40) as u32 % 0x0100_0000,
        ));
    }
    for s in [0.5f32, 960.0, -540.0, 8192.0, -8192.0, 0.5 * 16383.0, -1.5] {
        for &a in &cases {
            #[allow(unsafe_code)]
            // SAFETY: FMA was detected above.
            let hw = unsafe { hardware_fma(a, s) };
            let em = fused_viewport(a, s);
            assert!(
                hw.to_bits() == em.to_bits() || (hw.is_nan() && em.is_nan()),
                "{a:e} {s}"
            );
        }
    }
}

#[test]
fn small_masks_agree_with_the_edge_functions() {
    let mut rng = Rng(7);
    let vp = Viewport::new(40, 30);
    let mut covered = 0;
    for _ in 0..200_000 {
        let big = rng.next().is_multiple_of(4);
        let r = if big { 40.0 * 256.0 } else { 6.0 * 256.0 };
        let (cx, cy) = (rng.f(-256.0, 41.0 * 256.0), rng.f(-256.0, 31.0 * 256.0));
        let s: [[i32; 2]; 3] =
            std::array::from_fn(|_| [(cx + rng.f(-r, r)) as i32, (cy + rng.f(-r, r)) as i32]);
        let area = (s[1][0] as i64 - s[0][0] as i64) * (s[2][1] as i64 - s[0][1] as i64)
            - (s[1][1] as i64 - s[0][1] as i64) * (s[2][0] as i64 - s[0][0] as i64);
        if area == 0 {
            continue;
        }
        let mask = |c: Cover| match c {
            Cover::Empty => None,
            Cover::Nothing => Some((0, [0; 4], [[0; 2]; 3])),
            Cover::Pixels { v, bbox, mask, .. } => Some((mask, bbox, v)),
        };
        let a = mask(piece_cover::<false>(&vp, area, s));
        if avx2() {
            assert_eq!(a, mask(piece_cover::<true>(&vp, area, s)), "{s:?}");
        }
        let Some((m, [x0, y0, x1, y1], v)) = a else {
            continue;
        };
        if m == 0 {
            continue;
        }
        covered += 1;
        let e = Edge::triangle(&v);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let bit = m >> (8 * (y - y0) + (x - x0)) & 1 == 1;
                assert_eq!(bit, e.iter().all(|e| e.eval(x, y) > 0), "{s:?} {x} {y}");
            }
        }
        // No bits outside the box.
        assert_eq!(m.checked_shr(8 * (y1 - y0 + 1) as u32).unwrap_or(0), 0);
        for dy in 0..=y1 - y0 {
            assert_eq!((m >> (8 * dy) & 0xff) >> (x1 - x0 + 1), 0);
        }
    }
    assert!(covered > 20_000, "{covered}");
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_planes_are_the_scalar_planes() {
    if !avx2() {
        return;
    }
    let mut rng = Rng(99);
    let clips = clip_positions();
    let vp = Viewport::new(1920, 1080);
    let mut some = 0;
    for n in 0..300_000 {
        let c: [Vec4; 3] = if n % 2 == 0 {
            triangle(&mut rng, &vp)
        } else {
            std::array::from_fn(|_| clips[(rng.next() % clips.len() as u64) as usize])
        };
        let (x, y) = (
            rng.f(0.0, 1920.0).floor() + 0.5,
            rng.f(0.0, 1080.0).floor() + 0.5,
        );
        let want = Planes::new(&vp, &c).map(|p| p.at(x, y));
        #[allow(unsafe_code)]
        // SAFETY: AVX2 was detected above.
        let got = unsafe { planes_at_avx2(&vp, c, x, y) };
        some += want.is_some() as u32;
        let bits = |p: Option<([[f32; 3]; 3], [f32; 3])>| {
            p.map(|(f, z)| (f.map(|r| r.map(f32::to_bits)), z.map(f32::to_bits)))
        };
        assert_eq!(bits(got), bits(want), "{c:?}");
    }
    assert!(some > 100_000, "{some}");
}

#[test]
fn clipping_never_divides_by_non_positive_w() {
    let vp = Viewport::new(64, 64);
    // One vertex behind the eye.
    let c = [
        Vec4::new(0.0, 0.0, 0.5, 1.0),
        Vec4::new(1.0, 0.0, 0.5, 1.0),
        Vec4::new(0.0, 1.0, -3.0, -2.0),
    ];
    let mut pieces = vec![];
    let pre = c.map(|c| PreVertex::new(&vp, c));
    let (o, clipped) = setup_triangle(
        &vp,
        CullMode::None,
        false,
        0,
        [0, 1, 2],
        c,
        pre,
        false,
        &mut |s, p| pieces.push((*s, *p)),
    );
    assert!(clipped);
    assert_eq!(o, Outcome::Drawn);
    for (_, p) in &pieces {
        for v in p.clip {
            assert!(v[3] > 0.0 && v[2] >= -v[3] * 1.000001, "{v:?}");
        }
        for b in p.bary {
            assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }
}
