//! Tests of `simd`.

use super::*;
use crate::{Attenuation, Light, LightModel, Material, Spot};
use lumen_math::Color;
use proptest::prelude::*;

fn fill8() -> Vec<Light> {
    let d = |p: Vec3, c: f32| Light::directional(p, Color::splat(c));
    vec![
        d(Vec3::new(-1.0, 1.0, 1.0), 0.15),
        d(Vec3::new(1.0, 1.0, 1.0), 0.1),
        d(Vec3::new(0.0, -1.0, 1.0), 0.1),
        d(Vec3::new(0.3, 0.2, 1.0), 0.1),
        Light::point(Vec3::new(-0.5, -0.5, 2.0), Color::splat(0.15))
            .with_attenuation(Attenuation::new(0.5, 0.3, 0.2)),
        Light::point(Vec3::new(0.7, 0.4, 1.8), Color::splat(0.15))
            .with_attenuation(Attenuation::new(0.5, 0.3, 0.2)),
        Light::spot_cutoff(
            Vec3::new(0.0, 1.5, 1.5),
            Vec3::new(0.0, -1.0, -1.0),
            crate::Degrees(30.0),
            4.0,
            Color::splat(0.25),
        )
        .with_attenuation(Attenuation::new(1.0, 0.1, 0.05)),
        Light::spot_cutoff(
            Vec3::new(1.5, -0.5, 1.5),
            Vec3::new(-1.0, 0.3, -1.0),
            crate::Degrees(25.0),
            8.0,
            Color::splat(0.25),
        )
        .with_attenuation(Attenuation::new(1.0, 0.1, 0.05)),
    ]
}

/// Points on a unit sphere seen from `(0, 0, 1.3)`, as the fill8 scene.
fn sphere_points(count: usize, seed: f32) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    (0..count)
        .map(|i| {
            let t = i as f32 * 0.618_034 + seed;
            let (a, b) = (t * 2.399_963, (t * 0.377).sin() * 1.2);
            let n =
                Vec3::new(a.cos() * b.cos(), b.sin(), a.sin().abs() * b.cos() + 0.2).normalize();
            (n.to_array(), n.to_array())
        })
        .unzip()
}

fn run(
    prep: &PreparedLights,
    viewer: &Viewer,
    path: Path,
    p: &[[f32; 3]],
    n: &[[f32; 3]],
) -> Vec<[f32; 3]> {
    let col = |v: &[[f32; 3]], k: usize| v.iter().map(|a| a[k]).collect::<Vec<f32>>();
    let (px, py, pz) = (col(p, 0), col(p, 1), col(p, 2));
    let (nx, ny, nz) = (col(n, 0), col(n, 1), col(n, 2));
    let len = p.len();
    let (mut r, mut g, mut b) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    prep.shade_soa_on(
        path,
        viewer,
        len,
        [&px, &py, &pz],
        [&nx, &ny, &nz],
        [&mut r, &mut g, &mut b],
    );
    (0..len).map(|i| [r[i], g[i], b[i]]).collect()
}

fn scalar(prep: &PreparedLights, viewer: &Viewer, p: &[[f32; 3]], n: &[[f32; 3]]) -> Vec<[f32; 3]> {
    p.iter()
        .zip(n)
        .map(|(p, n)| {
            let c = prep.shade(Vec3::from(*p), Vec3::from(*n), viewer);
            [c.r, c.g, c.b]
        })
        .collect()
}

/// Asserts that both the plain and the detected (AVX2 where present)
/// paths give exactly the scalar code's bits for the points `p`, `n`.
fn assert_paths_match_scalar(
    prep: &PreparedLights,
    viewer: &Viewer,
    p: &[[f32; 3]],
    n: &[[f32; 3]],
) -> Vec<[f32; 3]> {
    let want = scalar(prep, viewer, p, n);
    for path in [Path::Plain, Path::detect()] {
        assert_eq!(
            bits(&run(prep, viewer, path, p, n)),
            bits(&want),
            "{path:?}"
        );
    }
    want
}

fn bits(v: &[[f32; 3]]) -> Vec<[u32; 3]> {
    v.iter().map(|c| c.map(f32::to_bits)).collect()
}

#[test]
fn fill8_lights_match_the_scalar_code_bit_for_bit() {
    let m = Material {
        ambient: Color::splat(0.2),
        diffuse: Color::splat(0.7),
        specular: Color::splat(0.5),
        shininess: 20.0,
        ..Material::GL_DEFAULT
    };
    let model = LightModel::OPENGL.with_ambient(Color::splat(0.05));
    let prep = PreparedLights::new(&model, &fill8(), &m);
    let viewer = Viewer::EYE;
    // 61 points: 7 full groups and a tail done by the scalar code.
    let (p, n) = sphere_points(61, 0.5);
    let want = assert_paths_match_scalar(&prep, &viewer, &p, &n);
    // The spots light some of the points and not others.
    assert!(want.iter().any(|c| c[0] > 0.3) && want.iter().any(|c| c[0] < 0.3));
}

fn light() -> impl Strategy<Value = Light> {
    (
        0u8..6,
        (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0),
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
        (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
        (5.0f32..90.0, 0.0f32..64.0),
        prop::option::of(0.5f32..10.0),
    )
        .prop_map(
            |(kind, pos, dir, (a, s, d), (k0, k1, k2), (cut, exp), range)| {
                let pos = Vec3::from(pos);
                let dir = Vec3::from(dir);
                let base = if kind % 2 == 0 {
                    Light::directional(pos, Color::new(d, s, a))
                } else {
                    Light::point(pos, Color::new(d, s, a))
                        .with_attenuation(Attenuation::new(k0 + 0.1, k1, k2))
                        .with_range(range)
                };
                let base = base
                    .with_ambient(Color::new(a, d, s))
                    .with_specular(Color::new(s, a, d));
                match kind {
                    2 | 3 => base.with_spot(Spot::Cutoff {
                        direction: dir,
                        cutoff_deg: cut,
                        exponent: exp,
                    }),
                    5 => base.with_spot(Spot::Cone {
                        direction: dir,
                        inner_cone_angle: cut.to_radians() * 0.5,
                        outer_cone_angle: cut.to_radians(),
                    }),
                    _ => base,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Any mix of lights, any of the light model's options, with and
    /// without the vertex program's order, both paths: the same bits as
    /// `PreparedLights::shade`.
    #[test]
    fn shade_soa_equals_shade_bit_for_bit(
        lights in prop::collection::vec(light(), 0..9),
        flags in 0u8..=255,
        shininess in prop::sample::select(vec![0.0f32, 1.0, 5.0, 20.0, 128.0]),
        seed in 0.0f32..10.0,
        count in 0usize..40,
        spread in 0.1f32..4.0,
    ) {
        let model = LightModel {
            local_viewer: flags & 1 != 0,
            ambient_attenuated: flags & 2 != 0,
            specular_needs_lit: flags & 4 != 0,
            shininess_zero_is_one: flags & 8 != 0,
            clamp: flags & 16 != 0,
            specular: if flags & 32 != 0 { SpecularModel::Phong } else { SpecularModel::BlinnPhong },
            llvmpipe_arithmetic: flags & 64 != 0,
            ..LightModel::OPENGL
        };
        let m = Material {
            emission: Color::splat(0.01),
            specular: Color::new(0.5, 0.4, 0.3),
            shininess,
            ..Material::GL_DEFAULT
        };
        let mut prep = PreparedLights::new(&model, &lights, &m);
        if flags & 128 != 0 {
            prep = prep.with_vertex_program_lit();
        }
        let viewer = Viewer::new(Vec3::new(0.2, 0.1, 3.0), Vec3::new(0.0, 0.6, 0.8));
        let (mut p, n) = sphere_points(count, seed);
        for q in &mut p {
            *q = (Vec3::from(*q) * spread).to_array();
        }
        let want = bits(&scalar(&prep, &viewer, &p, &n));
        prop_assert_eq!(bits(&run(&prep, &viewer, Path::Plain, &p, &n)), want.clone());
        prop_assert_eq!(bits(&run(&prep, &viewer, Path::detect(), &p, &n)), want);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Normals not unit yet (lengths 0 to 3, zeros and a NaN among them),
    /// either facing, both paths: `shade_raw_normals` gives the bits of
    /// `PreparedLights::shade` with each normal made unit by GLSL's
    /// `normalize` (`+z` where that fails) and negated for the back.
    #[test]
    fn raw_normals_are_normalised_as_glsl_does(
        lights in prop::collection::vec(light(), 0..9),
        local in any::<bool>(),
        flip in any::<bool>(),
        seed in 0.0f32..10.0,
        count in 0usize..40,
    ) {
        let model = LightModel { local_viewer: local, ..LightModel::OPENGL };
        let m = Material::shiny(Color::splat(0.5), Color::new(0.5, 0.4, 0.3), 20.0);
        let prep = PreparedLights::new(&model, &lights, &m);
        let viewer = Viewer::EYE;
        let (p, mut n) = sphere_points(count, seed);
        for (i, q) in n.iter_mut().enumerate() {
            let len = (i % 7) as f32 * 0.5;
            *q = (Vec3::from(*q) * len).to_array();
        }
        if count > 5 {
            n[5] = [f32::NAN, 0.0, 1.0];
        }
        let unit: Vec<[f32; 3]> = n.iter().map(|v| super::unit_normal(Vec3::from(*v), flip).to_array()).collect();
        let want = bits(&scalar(&prep, &viewer, &p, &unit));
        let col = |v: &[[f32; 3]], k: usize| v.iter().map(|a| a[k]).collect::<Vec<f32>>();
        let (px, py, pz) = (col(&p, 0), col(&p, 1), col(&p, 2));
        let (nx, ny, nz) = (col(&n, 0), col(&n, 1), col(&n, 2));
        for path in [Path::Plain, Path::detect()] {
            let (mut r, mut g, mut b) = (vec![0.0; count], vec![0.0; count], vec![0.0; count]);
            prep.for_viewer_on(path, &viewer).shade_raw_normals(
                count,
                [&px, &py, &pz],
                [&nx, &ny, &nz],
                flip,
                [&mut r, &mut g, &mut b],
            );
            let got: Vec<[f32; 3]> = (0..count).map(|i| [r[i], g[i], b[i]]).collect();
            prop_assert_eq!(bits(&got), want.clone());
        }
    }
}

/// Spots that miss whole groups take the shortcut of
/// `Kernel::Positional`; unattenuated ambient (the textbook model) keeps
/// its ambient term there. Both as the scalar code, bit for bit.
#[test]
fn groups_outside_every_cone_match_the_scalar_code() {
    let away = Light::spot_cutoff(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::Z,
        crate::Degrees(10.0),
        2.0,
        Color::WHITE,
    )
    .with_ambient(Color::splat(0.3));
    let cone = Light::point(Vec3::new(0.0, 0.0, 3.0), Color::WHITE).with_spot(Spot::Cone {
        direction: Vec3::Z,
        inner_cone_angle: 0.1,
        outer_cone_angle: 0.2,
    });
    let m = Material::shiny(Color::splat(0.5), Color::WHITE, 16.0);
    let (p, n) = sphere_points(32, 1.0);
    for model in [
        LightModel::OPENGL,
        LightModel::TEXTBOOK.with_specular(SpecularModel::BlinnPhong),
    ] {
        let prep = PreparedLights::new(&model, &[away, cone], &m);
        assert_paths_match_scalar(&prep, &Viewer::EYE, &p, &n);
    }
}

#[test]
fn degenerate_points_take_the_scalar_code() {
    // A point light exactly at a point and l = -v: zero vectors, the
    // scalar code's defined results.
    let lights = [
        Light::point(Vec3::ZERO, Color::WHITE),
        Light::directional(Vec3::NEG_Z, Color::WHITE),
    ];
    let m = Material::shiny(Color::splat(0.5), Color::WHITE, 10.0);
    let prep = PreparedLights::new(&LightModel::OPENGL, &lights, &m);
    let mut p = vec![[0.0f32; 3]; 8];
    p[3] = [f32::NAN, 0.0, 0.0];
    p[5] = [1e20, 0.0, 0.0];
    let n = vec![[0.0f32, 0.0, 1.0]; 8];
    assert_paths_match_scalar(&prep, &Viewer::EYE, &p, &n);
}

/// The AVX2 path shades pairs of groups and a last odd group: degenerate
/// points in either half of a pair and in the odd group take the scalar
/// code there too.
#[test]
fn degenerate_points_in_pairs_of_groups_take_the_scalar_code() {
    let lights = [
        Light::point(Vec3::ZERO, Color::WHITE),
        Light::directional(Vec3::NEG_Z, Color::WHITE),
        Light::spot_cutoff(
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::NEG_Z,
            crate::Degrees(40.0),
            3.0,
            Color::WHITE,
        ),
    ];
    let m = Material::shiny(Color::splat(0.5), Color::WHITE, 10.0);
    let (mut p, n) = sphere_points(40, 2.0);
    for i in [2, 11, 19, 37] {
        p[i] = [0.0; 3];
    }
    p[13] = [f32::NAN, 0.0, 0.0];
    for model in [
        LightModel::OPENGL,
        LightModel::OPENGL.with_local_viewer(true),
    ] {
        let prep = PreparedLights::new(&model, &lights, &m);
        assert_paths_match_scalar(&prep, &Viewer::EYE, &p, &n);
    }
}

#[test]
fn short_slices_are_not_overrun() {
    let prep = PreparedLights::new(&LightModel::OPENGL, &fill8(), &Material::default());
    let a = [0.5f32; 5];
    let z = [1.0f32; 5];
    let (mut r, mut g, mut b) = ([9.0f32; 5], [9.0f32; 5], [9.0f32; 5]);
    prep.shade_soa(
        &Viewer::EYE,
        100,
        [&a, &a, &a],
        [&a, &a, &z],
        [&mut r, &mut g, &mut b],
    );
    let c = prep.shade(Vec3::splat(0.5), Vec3::new(0.5, 0.5, 1.0), &Viewer::EYE);
    assert_eq!(r, [c.r; 5]);
    assert_eq!(b, [c.b; 5]);
}
