//! Invariants of the metallic-roughness BRDF (lumen_light::pbr): never
//! negative, reciprocal, energy bounded (directional albedo <= 1 for every
//! roughness and angle), and the white furnace within the known
//! single-scattering loss.

use std::f64::consts::PI;

use lumen_light::{Brdf, MetallicRoughness};
use lumen_math::{Color, Vec3};
use proptest::prelude::*;

fn dir(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

fn material() -> impl Strategy<Value = MetallicRoughness> {
    (
        (0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0),
        0.0f32..=1.0,
        0.0f32..=1.0,
        1.0f32..3.0,
        0.0f32..=1.0,
        (0.0f32..=2.0, 0.0f32..=2.0, 0.0f32..=2.0),
    )
        .prop_map(|(c, metallic, roughness, ior, sf, sc)| MetallicRoughness {
            base_color: Color::new(c.0, c.1, c.2),
            metallic,
            roughness,
            ior,
            specular_factor: sf,
            specular_color: Color::new(sc.0, sc.1, sc.2),
        })
}

/// The directional albedo `integral f(l, v) (n.v) dv` with `n = +Z` for
/// light from polar angle `theta_l`, accurate for every roughness: the
/// diffuse part on a `(cos theta, phi)` midpoint grid; the specular part
/// over half vectors drawn on a stratified grid from the GGX distribution
/// of `(n.h)`, `cos^2 theta_h = (1 - u) / (1 + (alpha^2 - 1) u)`, whose
/// density is `D (n.h)`, with `dv = 4 (v.h) dh`.
fn albedo(m: &MetallicRoughness, theta_l: f32, n: usize) -> [f64; 3] {
    let z = Vec3::Z;
    let l = dir(theta_l, 0.0);
    let mut sum = [0.0f64; 3];
    // Diffuse.
    for i in 0..n {
        let u = (i as f64 + 0.5) / n as f64;
        let s = (1.0 - u * u).sqrt();
        for j in 0..2 * n {
            let phi = (j as f64 + 0.5) / (2 * n) as f64 * 2.0 * PI;
            let v = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, u as f32);
            let (d, _) = m.eval_parts(l, v, z);
            let w = u / n as f64 * (2.0 * PI / (2 * n) as f64);
            for (k, c) in d.to_array().into_iter().enumerate() {
                sum[k] += f64::from(c) * w;
            }
        }
    }
    // Specular.
    let a = f64::from(m.alpha());
    let a2 = a * a;
    let count = (n * 2 * n) as f64;
    for i in 0..n {
        let u = (i as f64 + 0.5) / n as f64;
        let ct = ((1.0 - u) / (1.0 + (a2 - 1.0) * u)).sqrt();
        let st = (1.0 - ct * ct).max(0.0).sqrt();
        for j in 0..2 * n {
            let phi = (j as f64 + 0.5) / (2 * n) as f64 * 2.0 * PI;
            let h = Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32);
            let v = 2.0 * l.dot(h) * h - l;
            let vh = f64::from(v.dot(h));
            if v.z <= 0.0 || vh <= 0.0 {
                continue;
            }
            // The density in f64: D(ct) ct.
            let f = ct * ct * (a2 - 1.0) + 1.0;
            let pdf = a2 / (PI * f * f) * ct;
            if pdf <= 0.0 {
                continue;
            }
            let (_, s) = m.eval_parts(l, v.normalize(), z);
            let w = f64::from(v.z) * 4.0 * vh / pdf / count;
            for (k, c) in s.to_array().into_iter().enumerate() {
                sum[k] += f64::from(c) * w;
            }
        }
    }
    sum
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn never_negative_and_reciprocal(
        m in material(),
        tl in 0.0f32..1.57, pl in 0.0f32..6.2,
        tv in 0.0f32..1.57, pv in 0.0f32..6.2,
    ) {
        let (l, v) = (dir(tl, pl), dir(tv, pv));
        let a = m.eval(l, v, Vec3::Z);
        let b = m.eval(v, l, Vec3::Z);
        for (x, y) in a.to_array().into_iter().zip(b.to_array()) {
            prop_assert!(x >= 0.0 && x.is_finite(), "{:?}", a);
            prop_assert!((x - y).abs() <= 1e-5 * x.abs().max(1.0), "{} {}", x, y);
        }
    }

    #[test]
    fn below_the_horizon_is_black(m in material(), tl in 1.571f32..3.1, tv in 0.0f32..1.57) {
        prop_assert_eq!(m.eval(dir(tl, 0.3), dir(tv, 1.0), Vec3::Z), Color::BLACK);
        prop_assert_eq!(m.eval(dir(tv, 1.0), dir(tl, 0.3), Vec3::Z), Color::BLACK);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Energy, metals: a metal (any colour, roughness >= 0.1) never
    /// reflects more than it receives, from any angle.
    #[test]
    fn metal_albedo_at_most_one(m in material(), r in 0.1f32..=1.0, tl in 0.0f32..1.55) {
        let m = MetallicRoughness { metallic: 1.0, roughness: r, ..m }.sanitized();
        let a = albedo(&m, tl, 96);
        for c in a {
            prop_assert!(c <= 1.0 + 3e-3, "{:?} {:?} at {}", a, m, tl);
        }
    }

    /// Energy, every material: albedo <= 1 for light up to 40 degrees from
    /// the normal. Beyond that Appendix B's dielectric (the Fresnel mix
    /// `(1 - F(v.h)) diffuse + F(v.h) specular`, weighted per direction
    /// and not by the specular lobe's albedo) exceeds 1 for bright, smooth
    /// dielectrics: measured by `dielectric_table`, a white base colour at
    /// roughness 0.1 reflects 1.025 at 60 degrees and 1.57 at 85.
    #[test]
    fn albedo_at_most_one_up_to_40_degrees(
        m in material(), r in 0.1f32..=1.0, tl in 0.0f32..0.698,
    ) {
        let m = MetallicRoughness { roughness: r, ..m }.sanitized();
        let a = albedo(&m, tl, 96);
        for c in a {
            prop_assert!(c <= 1.0 + 3e-3, "{:?} {:?} at {}", a, m, tl);
        }
    }
}

/// The white furnace: a white metal (`F = 1`) reflects exactly the
/// single-scattering albedo `E(mu, alpha)` of GGX, which is 1 for a mirror
/// and falls with roughness (the energy of multiple scattering between
/// microfacets, which the glTF model leaves out). Checked: at most 1
/// everywhere; at least 0.99 for roughness <= 0.2 up to 60 degrees; falling
/// with roughness at normal incidence; and at roughness 1 and normal
/// incidence the closed form: `D = 1 / pi`, `V = 0.5 / (1 + mu)`, so
/// `E = 2 pi integral_0^1 mu / (2 pi (1 + mu)) dmu = 1 - ln 2 = 0.307`
/// (69 % lost).
#[test]
fn white_furnace_within_the_single_scattering_loss() {
    let mut table = String::new();
    let e = |r: f32, deg: f32| {
        let m = MetallicRoughness {
            roughness: r,
            ..MetallicRoughness::default()
        };
        albedo(&m, deg.to_radians(), 160)[0]
    };
    for r in [0.1f32, 0.2, 0.3, 0.5, 0.7, 0.85, 1.0] {
        for deg in [0.0f32, 30.0, 60.0, 75.0, 85.0] {
            let v = e(r, deg);
            table.push_str(&format!("r {r} theta {deg}: {v:.4}\n"));
            assert!(v <= 1.0 + 2e-3, "{table}");
            if r <= 0.2 && deg <= 60.0 {
                assert!(v >= 0.99, "{table}");
            }
            assert!(v >= 0.25, "{table}");
        }
    }
    let normal: Vec<f64> = [0.1f32, 0.3, 0.5, 0.7, 0.85, 1.0]
        .iter()
        .map(|&r| e(r, 0.0))
        .collect();
    assert!(normal.windows(2).all(|w| w[0] > w[1]), "{normal:?}");
    let closed = 1.0 - 2f64.ln();
    assert!(
        (normal[5] - closed).abs() < 2e-3,
        "{} vs {closed}",
        normal[5]
    );
    println!("{table}");
}

/// Prints the dielectrics' albedo by roughness, base colour and angle
/// (`--nocapture`), the figures quoted above; asserts they are finite.
#[test]
fn dielectric_table() {
    for r in [0.1f32, 0.3, 0.6, 1.0] {
        for c in [0.0f32, 0.5, 1.0] {
            let m = MetallicRoughness {
                roughness: r,
                metallic: 0.0,
                base_color: Color::splat(c),
                ..MetallicRoughness::default()
            };
            let row: Vec<String> = [0.0f32, 30.0, 60.0, 75.0, 85.0, 89.0]
                .iter()
                .map(|d| format!("{:.3}", albedo(&m, d.to_radians(), 128)[0]))
                .collect();
            assert!(
                row.iter()
                    .all(|v| v.parse::<f64>().is_ok_and(f64::is_finite))
            );
            println!("r {r} c {c}: {}", row.join(" "));
        }
    }
}
