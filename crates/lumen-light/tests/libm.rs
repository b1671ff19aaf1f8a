//! Without `std` (feature `libm`) lumen-light's float functions are the
//! libm crate's instead of the platform's (glibc here). This file compares
//! the two, in the default (std) build, on the inputs through which they
//! reach the lighting (lumen-math's `tests/libm.rs` does `sqrt`, sRGB and
//! the mesh generators):
//!
//! - the spot cutoff `cos(cutoff * pi / 180)` in `f64`, rounded to `f32`
//!   (Mesa's `_CosCutoff`): the same `f32` for every cutoff in hundredths
//!   of a degree from 0 to 90, so spot pools are the same pixels;
//! - the specular and spot exponents use lumen-light's own `pow` (plain
//!   arithmetic, the same with and without std): checked through `shade`;
//! - glTF's spot cone (`cos` of the cone angles in `f32`), Phong's BRDF
//!   (`powf`) and the PBR model's `exp2` may differ in the last bit: the
//!   test bounds the difference at one ulp.

use lumen_light::{
    Color, Degrees, Light, LightModel, Material, Vec3, Viewer, pow as lumen_pow, shade,
};

#[test]
fn spot_cutoff_cosines_are_the_same_f32() {
    let mut f64_diffs = 0u32;
    for hundredths in 0..=9000u32 {
        let deg = hundredths as f32 / 100.0;
        let x = f64::from(deg) * std::f64::consts::PI / 180.0;
        let (s, l) = (x.cos(), libm::cos(x));
        f64_diffs += u32::from(s != l);
        assert_eq!(s as f32, l as f32, "cos of cutoff {deg}");
    }
    eprintln!("spot cutoffs whose f64 cosine differs in the last bit: {f64_diffs} of 9001");
}

#[test]
fn shading_pow_is_plain_arithmetic() {
    // lumen's pow is exp2(y log2 x) by polynomials: no platform function.
    // Its values for the lecture's exponents are the same on every build;
    // here they are pinned against a few exactly known powers.
    assert_eq!(lumen_pow(1.0, 128.0), 1.0);
    assert_eq!(lumen_pow(0.5, 4.0), 0.0625);
    assert_eq!(lumen_pow(2.0, 10.0), 1024.0);
    // And the spot-lit floor of the figures (cutoff 20, exponent 16,
    // shininess 30) shaded at 41 x 41 points: the FNV-1a hash of the bits,
    // which the std and the libm build of this test (CI runs both) must
    // both give.
    let light = Light::spot_cutoff(
        Vec3::new(0.0, 1.0, -3.0),
        Vec3::NEG_Y,
        Degrees(20.0),
        16.0,
        Color::WHITE,
    );
    let m = Material::shiny(Color::splat(0.8), Color::WHITE, 30.0);
    let model = LightModel::OPENGL.with_ambient(Color::splat(0.1));
    let mut hash = 0xCBF2_9CE4_8422_2325u64;
    for i in 0..41 {
        for j in 0..41 {
            let p = Vec3::new(-1.0 + i as f32 * 0.05, 0.0, -4.0 + j as f32 * 0.05);
            let c = shade(&model, &[light], &m, p, Vec3::Y, &Viewer::EYE);
            for v in [c.r, c.g, c.b] {
                for b in v.to_bits().to_le_bytes() {
                    hash = (hash ^ u64::from(b)).wrapping_mul(0x100_0000_01B3);
                }
            }
        }
    }
    assert_eq!(hash, 0x59bd_437f_cbe8_f619, "{hash:#x}");
}

#[test]
fn cone_powf_exp2_differ_by_at_most_one_ulp() {
    let ulps = |a: f32, b: f32| a.to_bits().abs_diff(b.to_bits());
    let (mut cos_d, mut pow_d, mut exp2_d) = (0u32, 0u32, 0u32);
    let n = 1u32 << 20;
    for i in 0..=n {
        let t = i as f32 / n as f32;
        // Cone angles in [0, pi/2].
        let a = t * std::f32::consts::FRAC_PI_2;
        let d = ulps(a.cos(), libm::cosf(a));
        assert!(d <= 1, "cos({a}): {d} ulp");
        cos_d += u32::from(d > 0);
        // Phong's (r.v)^e for a cosine in [0, 1] and e up to 128.
        let e = 1.0 + 127.0 * ((u64::from(i) * 7919) % u64::from(n)) as f32 / n as f32;
        let d = ulps(t.powf(e), libm::powf(t, e));
        assert!(d <= 1, "{t}^{e}: {d} ulp");
        pow_d += u32::from(d > 0);
        // The PBR environment term's 2^(-9.28 n.v).
        let z = -9.28 * t;
        let d = ulps(z.exp2(), libm::exp2f(z));
        assert!(d <= 1, "2^{z}: {d} ulp");
        exp2_d += u32::from(d > 0);
    }
    eprintln!(
        "of {} inputs, one ulp apart: cos {cos_d}, powf {pow_d}, exp2 {exp2_d}",
        n + 1
    );
}
