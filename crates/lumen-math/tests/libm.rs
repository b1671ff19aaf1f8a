//! Without `std` (feature `libm`) lumen-math takes its float functions from
//! the libm crate instead of the platform's (glibc here). This file compares
//! the two, function by function, on the inputs through which they reach
//! the pixels of the lecture's figures, in the default (std) build:
//!
//! - `sqrt` (`try_normalize`, `face_normal`, glam's `normalize`/`length`):
//!   both correctly rounded, so the same bits (checked on a sweep);
//! - `sin`/`cos` in `f64` (the UV sphere, cylinder and torus generators,
//!   whose vertices are rounded to `f32`): the same `f32` vertices for
//!   every tessellation up to 256 x 256 (the glref fixtures of
//!   `tests/glref_meshes.rs` also pass with `--no-default-features
//!   --features libm`, which CI runs);
//! - `powf` of the sRGB transfer functions (`linear_to_srgb`, the encoding
//!   of sRGB output): libm's and glibc's `powf` are both faithfully but not
//!   always correctly rounded, so a result may differ in its last bit; what
//!   must not differ is the 8-bit pixel, checked exhaustively around every
//!   one of the 255 rounding thresholds (only inputs within a few ulps of a
//!   threshold can round differently); `srgb_to_linear` of the 256 codes;
//! - `atan2` in `f32` (angle-weighted vertex normals): may differ in the
//!   last bit; the normals are compared on generated meshes.
//!
//! The lighting's own `pow` (specular and spot exponents) is lumen-light's
//! polynomial `exp2(y log2 x)`, plain arithmetic, the same with and
//! without std.

use lumen_math::{Color, Vec3, quantize};

/// The `powf` this build of lumen-math uses: std's, or libm's without std
/// (so these tests, run with `--no-default-features --features libm`, also
/// check that such a build really calls libm: the two differ on the sweep).
fn build_powf(x: f32, y: f32) -> f32 {
    if cfg!(feature = "std") {
        x.powf(y)
    } else {
        libm::powf(x, y)
    }
}

/// `linear_to_srgb` with a given `powf` (the formula of
/// `lumen_math::linear_to_srgb`, which this checks it matches).
fn srgb_with(v: f32, powf: impl Fn(f32, f32) -> f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * powf(v, 1.0 / 2.4) - 0.055
    }
}

#[test]
fn sqrt_is_the_same_bits() {
    // Every 64th f32 bit pattern from 0 to +inf (33 million values).
    let mut differ = 0u32;
    let mut n = 0u32;
    for bits in (0..0x7F80_0000u32).step_by(64) {
        let x = f32::from_bits(bits);
        n += 1;
        if libm::sqrtf(x).to_bits() != x.sqrt().to_bits() {
            differ += 1;
        }
    }
    assert_eq!(differ, 0, "{differ} of {n} square roots differ");
    for bits in (0..0x7FF0_0000_0000_0000u64).step_by(1 << 36) {
        let x = f64::from_bits(bits);
        assert_eq!(libm::sqrt(x).to_bits(), x.sqrt().to_bits(), "sqrt({x:e})");
    }
}

#[test]
fn sphere_cylinder_torus_angles_give_the_same_f32_vertices() {
    use std::f64::consts::PI;
    let mut bit_diffs = 0u32;
    for n in 1..=256u32 {
        for k in 0..=n {
            for angle in [
                PI * f64::from(k) / f64::from(n),
                2.0 * PI * f64::from(k) / f64::from(n),
            ] {
                let (s, c) = (angle.sin(), angle.cos());
                let (ls, lc) = (libm::sin(angle), libm::cos(angle));
                bit_diffs += u32::from(s != ls) + u32::from(c != lc);
                // The generators multiply sin and cos (st * phi.cos()) and
                // scale by the radius, then round to f32.
                for r in [1.0, 0.7, 1.3] {
                    assert_eq!((s * r) as f32, (ls * r) as f32, "sin({angle}) * {r}");
                    assert_eq!((c * r) as f32, (lc * r) as f32, "cos({angle}) * {r}");
                }
            }
        }
    }
    // Products of two angles' sines and cosines (the sphere's x and z).
    for stacks in [4u32, 5, 6, 8, 12, 16, 32, 64] {
        for slices in [3u32, 7, 8, 12, 16, 24, 32, 64, 128] {
            for i in 1..stacks {
                let theta = PI * f64::from(i) / f64::from(stacks);
                for j in 0..=slices {
                    let phi = 2.0 * PI * f64::from(j) / f64::from(slices);
                    let std_x = theta.sin() * phi.cos();
                    let libm_x = libm::sin(theta) * libm::cos(phi);
                    let std_z = -theta.sin() * phi.sin();
                    let libm_z = -libm::sin(theta) * libm::sin(phi);
                    assert_eq!(
                        std_x as f32, libm_x as f32,
                        "x of {slices}x{stacks} ({i}, {j})"
                    );
                    assert_eq!(
                        std_z as f32, libm_z as f32,
                        "z of {slices}x{stacks} ({i}, {j})"
                    );
                }
            }
        }
    }
    eprintln!("f64 sin/cos results that differ in some bit: {bit_diffs}");
}

#[test]
fn linear_to_srgb_matches_the_formula() {
    for bits in (0..=1.0f32.to_bits()).step_by(4099) {
        let v = f32::from_bits(bits);
        assert_eq!(
            lumen_math::linear_to_srgb(v).to_bits(),
            srgb_with(v, build_powf).to_bits(),
            "{v:e}"
        );
    }
}

#[test]
fn srgb_encoding_gives_the_same_8_bit_pixels() {
    let std_q = |v: f32| quantize(srgb_with(v, f32::powf));
    let libm_q = |v: f32| quantize(srgb_with(v, libm::powf));
    let mut bit_diffs = 0u32;
    let mut checked = 0u32;
    let mut code_diffs = 0u32;
    let mut examples = Vec::new();
    // For each code k >= 1 the smallest input that quantises to k (a
    // binary search over the bits: quantisation is monotonic in v), and
    // every input within 4096 ulps of it.
    for k in 1..=255u8 {
        let (mut lo, mut hi) = (0u32, 1.0f32.to_bits());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if std_q(f32::from_bits(mid)) >= k {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        for bits in lo.saturating_sub(4096)..=(lo + 4096).min(1.0f32.to_bits()) {
            let v = f32::from_bits(bits);
            checked += 1;
            let (s, l) = (srgb_with(v, f32::powf), srgb_with(v, libm::powf));
            bit_diffs += u32::from(s.to_bits() != l.to_bits());
            let (a, b) = (std_q(v), libm_q(v));
            if a != b {
                code_diffs += 1;
                // The two powf differ by an ulp: at a threshold the code
                // may round the other way, never by more than one.
                let ulps = v
                    .powf(1.0 / 2.4)
                    .to_bits()
                    .abs_diff(libm::powf(v, 1.0 / 2.4).to_bits());
                assert!(
                    a.abs_diff(b) == 1 && ulps <= 1,
                    "{v:e}: std {s:e} ({a}), libm {l:e} ({b}), powf {ulps} ulp apart"
                );
                if examples.len() < 3 {
                    examples.push(format!("{v:e} (std {s:e} -> {a}, libm {l:e} -> {b})"));
                }
            }
        }
    }
    // Away from the thresholds the codes agree: a sweep of the whole [0, 1].
    let mut sweep_diffs = 0u32;
    for bits in (0..=1.0f32.to_bits()).step_by(997) {
        let v = f32::from_bits(bits);
        sweep_diffs += u32::from(std_q(v) != libm_q(v));
        let c = Color::new(v, v, v);
        assert_eq!(
            c.to_srgb8()[0],
            quantize(srgb_with(v, build_powf)),
            "Color::to_srgb8 of {v:e}"
        );
    }
    eprintln!(
        "sRGB encoding near the 255 thresholds ({checked} inputs): {bit_diffs} results differ in the \
         last bits, {code_diffs} 8-bit codes differ (by one), e.g. {examples:?}; \
         sweep of [0, 1]: {sweep_diffs} codes differ"
    );
    // Measured with glibc 2.36's powf and libm 0.2.16: 51 of the 2.1 million
    // inputs next to a threshold (of the 1.07e9 f32 in [0, 1]) round to the
    // neighbouring code; a sweep of a million inputs meets none.
    assert!(code_diffs <= 64, "{code_diffs} codes differ");
}

#[test]
fn srgb_decoding_of_the_256_codes() {
    let mut bit_diffs = 0u32;
    for code in 0..=255u8 {
        let v = f32::from(code) / 255.0;
        let (s, l) = if v <= 0.040_45 {
            (v / 12.92, v / 12.92)
        } else {
            let x = (v + 0.055) / 1.055;
            (x.powf(2.4), libm::powf(x, 2.4))
        };
        let build = if cfg!(feature = "std") { s } else { l };
        assert_eq!(lumen_math::srgb_to_linear(v).to_bits(), build.to_bits());
        bit_diffs += u32::from(s.to_bits() != l.to_bits());
        // Re-encoded, both give the code back.
        assert_eq!(quantize(srgb_with(s, f32::powf)), code);
        assert_eq!(quantize(srgb_with(l, libm::powf)), code);
    }
    eprintln!("sRGB codes whose linear value differs in the last bit: {bit_diffs} of 256");
}

#[test]
fn atan2_of_triangle_corners_gives_the_same_normals() {
    // Angle weighting: w = atan2(|a x b|, a.b) per corner; the normal is the
    // normalised weighted sum. Generated corners of many shapes.
    let mut weight_diffs = 0u32;
    let mut normal_diffs = 0u32;
    let mut n = 0u32;
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    for _ in 0..100_000 {
        let e = [
            Vec3::new(next(), next(), next()),
            Vec3::new(next(), next(), next()),
        ];
        let f = [
            Vec3::new(next(), next(), next()),
            Vec3::new(next(), next(), next()),
        ];
        let (a, b) = (e[0], e[1]);
        let (c, d) = (f[0], f[1]);
        let (la, lb) = (a.cross(b).length(), c.cross(d).length());
        let (ws, wl) = (
            [la.atan2(a.dot(b)), lb.atan2(c.dot(d))],
            [libm::atan2f(la, a.dot(b)), libm::atan2f(lb, c.dot(d))],
        );
        n += 1;
        weight_diffs += u32::from(ws != wl);
        let (na, nc) = (a.cross(b).normalize(), c.cross(d).normalize());
        let s = (na * ws[0] + nc * ws[1]).normalize();
        let l = (na * wl[0] + nc * wl[1]).normalize();
        if s != l {
            normal_diffs += 1;
            // A last-bit difference of a weight moves the normal by at most
            // a few ulps: no visible change (8-bit shading of n.l).
            assert!((s - l).length() < 1e-6, "{s} {l}");
        }
    }
    eprintln!(
        "atan2 weights that differ: {weight_diffs} of {n}; normals that differ: {normal_diffs}"
    );
}
