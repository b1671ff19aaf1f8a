//! The hand computation of `shared/glref/README.md` (PNG pixel (232, 232)
//! of sphere1 in phong mode), and unit tests of OpenGL's special cases.

use lumen_light::{
    Attenuation, Degrees, Facing, Light, LightModel, Material, Materials, PreparedLights, Spot,
    Viewer, shade, shade_terms,
};
use lumen_math::{Color, Vec3, Vec4, quantize};

fn near(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

/// sphere1.scene: light (-1, 1, 1, 0) with ambient 1, white diffuse and
/// specular; material ambient 0.2, diffuse 0.8, white specular, shininess 32;
/// global ambient 0.
fn sphere1() -> (LightModel, Light, Material) {
    let light = Light::from_homogeneous(Vec4::new(-1.0, 1.0, 1.0, 0.0), Color::WHITE)
        .with_ambient(Color::WHITE);
    let material = Material::shiny(Color::splat(0.8), Color::WHITE, 32.0);
    let material = Material {
        ambient: Color::splat(0.2),
        ..material
    };
    (
        LightModel::OPENGL.with_ambient(Color::BLACK),
        light,
        material,
    )
}

#[test]
fn glref_pixel_232_232_phong() {
    let (model, light, material) = sphere1();
    let interpolated = Vec3::new(-0.098_643, 0.098_643, 0.989_624);
    assert!(near(interpolated.length(), 0.999_408, 2e-6));
    let n = interpolated.normalize();
    assert!(near(n.x, -0.098_701, 2e-6) && near(n.y, 0.098_701, 2e-6));
    assert!(near(n.z, 0.990_210, 2e-6));

    let l = Vec3::new(-1.0, 1.0, 1.0).normalize();
    assert!(near(l.x, -0.577_350, 1e-6));
    let h = (l + Vec3::Z).normalize();
    assert!(near(h.x, -0.325_058, 1e-6) && near(h.z, 0.888_074, 1e-6));
    assert!(near(n.dot(h), 0.943_547, 2e-6));

    // The point itself only matters for a local viewer; use one on the sphere.
    let p = Vec3::new(-0.1, 0.1, -4.0);
    let t = shade_terms(&model, &[light], &material, p, n, &Viewer::EYE);
    let lt = t.lights()[0];
    assert!(near(lt.n_dot_l, 0.685_668, 2e-6), "{}", lt.n_dot_l);
    assert!(near(lt.specular.r, 0.155_751, 2e-6), "{}", lt.specular.r);
    assert_eq!(lt.ambient, Color::splat(0.2));
    assert!(near(lt.diffuse.r, 0.8 * 0.685_668, 2e-6));
    assert!(near(t.total.r, 0.904_286, 3e-6), "{}", t.total.r);
    assert_eq!(quantize(t.total.r), 231);
    assert_eq!(t.total.to_rgb8(), [231, 231, 231]);
    assert_eq!(
        shade(&model, &[light], &material, p, n, &Viewer::EYE),
        t.total
    );
}

#[test]
fn shininess_zero_gives_one_even_where_n_dot_h_is_negative() {
    let n = Vec3::Z;
    let l = Vec3::new(1.0, 0.0, 0.1).normalize();
    let viewer = Viewer::new(Vec3::ZERO, Vec3::new(-0.9, 0.0, -0.43));
    assert!(n.dot((l + viewer.direction).normalize()) < 0.0);
    let light = Light::directional(l, Color::WHITE);
    let m = Material::shiny(Color::BLACK, Color::WHITE, 0.0);
    let model = LightModel::OPENGL.with_ambient(Color::BLACK);
    let t = shade_terms(&model, &[light], &m, Vec3::ZERO, n, &viewer);
    assert_eq!(t.lights()[0].specular, Color::WHITE);
    // The other choice: the specular factor is 0 where the cosine is <= 0.
    let other = model.with_shininess_zero_is_one(false);
    let t = shade_terms(&other, &[light], &m, Vec3::ZERO, n, &viewer);
    assert_eq!(t.lights()[0].specular, Color::BLACK);
    // Facing away (n . l < 0): no specular in OpenGL even with shininess 0.
    let t = shade_terms(&model, &[light], &m, Vec3::ZERO, -n, &viewer);
    assert_eq!(t.lights()[0].specular, Color::BLACK);
}

#[test]
fn spot_test_is_strict() {
    // A cutoff of 0: cos = 1, and sd = 1 exactly on the axis is not > 1.
    let light = Light::spot_cutoff(Vec3::ZERO, Vec3::NEG_Z, Degrees(0.0), 0.0, Color::WHITE);
    let m = Material::default();
    let p = Vec3::new(0.0, 0.0, -2.0);
    let t = shade_terms(&LightModel::OPENGL, &[light], &m, p, Vec3::Z, &Viewer::EYE);
    assert_eq!(t.lights()[0].spot, 0.0);
    assert_eq!(t.lights()[0].sum(), Color::BLACK);
    // A 1 degree cutoff lights the axis.
    let light = Light::spot_cutoff(Vec3::ZERO, Vec3::NEG_Z, Degrees(1.0), 2.0, Color::WHITE);
    let t = shade_terms(&LightModel::OPENGL, &[light], &m, p, Vec3::Z, &Viewer::EYE);
    assert_eq!(t.lights()[0].spot, 1.0);
}

#[test]
fn spot_applies_to_directional_lights() {
    // A directional light along +Z with a spot axis -Z: sd = 1, inside any cone.
    let on = Light::directional(Vec3::Z, Color::WHITE).with_spot(Spot::Cutoff {
        direction: Vec3::NEG_Z,
        cutoff_deg: 30.0,
        exponent: 1.0,
    });
    let off = on.with_spot(Spot::Cutoff {
        direction: Vec3::X,
        cutoff_deg: 30.0,
        exponent: 1.0,
    });
    let m = Material::default();
    let model = LightModel::OPENGL;
    let a = shade_terms(&model, &[on], &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    let b = shade_terms(&model, &[off], &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    assert_eq!(a.lights()[0].spot, 1.0);
    assert_eq!(b.lights()[0].spot, 0.0);
    assert_eq!(b.total, Color::splat(0.2 * 0.2));
}

#[test]
fn positional_light_does_not_divide_by_w() {
    let a = Light::from_homogeneous(Vec4::new(1.0, 2.0, 3.0, 2.0), Color::WHITE);
    let b = Light::point(Vec3::new(1.0, 2.0, 3.0), Color::WHITE);
    let m = Material::default();
    let p = Vec3::new(0.1, -0.3, 0.2);
    let n = Vec3::new(0.0, 0.6, 0.8);
    let model = LightModel::OPENGL;
    assert_eq!(
        shade_terms(&model, &[a], &m, p, n, &Viewer::EYE),
        shade_terms(&model, &[b], &m, p, n, &Viewer::EYE)
    );
}

#[test]
fn ambient_is_attenuated_and_spot_scaled_in_opengl_only() {
    let light = Light::point(Vec3::new(0.0, 0.0, 2.0), Color::BLACK)
        .with_ambient(Color::WHITE)
        .with_attenuation(Attenuation::INVERSE_SQUARE);
    let m = Material::default();
    let gl = LightModel::OPENGL.with_ambient(Color::BLACK);
    let t = shade_terms(&gl, &[light], &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    assert_eq!(t.lights()[0].attenuation, 0.25);
    assert_eq!(t.lights()[0].ambient, Color::splat(0.05));
    let tb = LightModel::TEXTBOOK.with_ambient(Color::BLACK);
    let t = shade_terms(&tb, &[light], &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    assert_eq!(t.lights()[0].ambient, Color::splat(0.2));
}

#[test]
fn degenerate_input_is_defined() {
    let m = Material::shiny(Color::splat(0.5), Color::WHITE, 10.0);
    let model = LightModel::OPENGL.with_local_viewer(true);
    // Light exactly at the point, with k0 = 0: the light is switched off.
    let at_p = Light::point(Vec3::ONE, Color::WHITE).with_attenuation(Attenuation::INVERSE_SQUARE);
    let t = shade_terms(&model, &[at_p], &m, Vec3::ONE, Vec3::Z, &Viewer::EYE);
    assert!(t.total.is_finite());
    assert_eq!(t.lights()[0].sum(), Color::BLACK);
    // Light at the point without attenuation: l = 0, only the ambient.
    let t = shade_terms(
        &model,
        &[Light::point(Vec3::ONE, Color::WHITE)],
        &m,
        Vec3::ONE,
        Vec3::Z,
        &Viewer::EYE,
    );
    assert_eq!(t.lights()[0].n_dot_l, 0.0);
    assert_eq!(t.lights()[0].diffuse, Color::BLACK);
    // A zero spot axis lights nothing; a zero directional light only its ambient.
    let s = Light::spot_cutoff(Vec3::Z, Vec3::ZERO, Degrees(45.0), 1.0, Color::WHITE);
    let d = Light::directional(Vec3::ZERO, Color::WHITE);
    let t = shade_terms(&model, &[s, d], &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    assert_eq!(t.lights()[0].spot, 0.0);
    assert_eq!(t.lights()[1].diffuse, Color::BLACK);
    // The viewer at the point itself, and NaN normals: clamped to a defined colour.
    let l = Light::point(Vec3::Z, Color::WHITE);
    let c = shade(&model, &[l], &m, Vec3::ZERO, Vec3::NAN, &Viewer::EYE);
    assert_eq!(c, m.ambient * model.ambient);
    let c = shade(&model, &[l], &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    assert!(c.is_finite());
    // NaN cutoff acts as a cone of at most 90 degrees; NaN cone angles light nothing.
    let nan_cut = Light::spot_cutoff(Vec3::Z, Vec3::NEG_Z, Degrees(f32::NAN), 1.0, Color::WHITE);
    let cone = Light::point(Vec3::Z, Color::WHITE).with_spot(Spot::Cone {
        direction: Vec3::NEG_Z,
        inner_cone_angle: f32::NAN,
        outer_cone_angle: f32::NAN,
    });
    let t = shade_terms(
        &model,
        &[nan_cut, cone],
        &m,
        Vec3::ZERO,
        Vec3::Z,
        &Viewer::EYE,
    );
    assert_eq!(t.lights()[0].spot, 1.0);
    assert_eq!(t.lights()[1].spot, 0.0);
}

#[test]
fn more_than_eight_lights_are_counted_not_lost() {
    let lights = vec![Light::directional(Vec3::Z, Color::splat(0.01)); 11];
    let m = Material::default();
    let model = LightModel::OPENGL;
    let t = shade_terms(&model, &lights, &m, Vec3::ZERO, Vec3::Z, &Viewer::EYE);
    assert_eq!(t.light_count, 8);
    assert_eq!(t.unlisted_lights, 3);
    assert_eq!(t.lights().len(), 8);
    assert!((t.unclamped.r - (0.04 + 11.0 * 0.008)).abs() < 1e-6);
    let p = PreparedLights::new(&model, &lights, &m);
    assert_eq!(p.shade(Vec3::ZERO, Vec3::Z, &Viewer::EYE), t.total);
    assert_eq!(p.shade_terms(Vec3::ZERO, Vec3::Z, &Viewer::EYE), t);
}

#[test]
fn gltf_range_window() {
    let l = Light::point(Vec3::ZERO, Color::WHITE)
        .with_attenuation(Attenuation::INVERSE_SQUARE)
        .with_range(Some(2.0));
    let m = Material::default();
    let model = LightModel::OPENGL.with_ambient(Color::BLACK);
    let at = |d: f32| {
        shade_terms(
            &model,
            &[l],
            &m,
            Vec3::new(0.0, 0.0, -d),
            Vec3::Z,
            &Viewer::EYE,
        )
        .lights()[0]
            .attenuation
    };
    // (1 - (d / r)^4) / d^2
    assert!((at(1.0) - (1.0 - 1.0 / 16.0)).abs() < 1e-6);
    assert_eq!(at(2.0), 0.0);
    assert_eq!(at(3.0), 0.0);
    // Non-positive ranges are ignored.
    let l2 = l.with_range(Some(-1.0));
    let t = shade_terms(
        &model,
        &[l2],
        &m,
        Vec3::new(0.0, 0.0, -3.0),
        Vec3::Z,
        &Viewer::EYE,
    );
    assert!((t.lights()[0].attenuation - 1.0 / 9.0).abs() < 1e-7);
}

#[test]
fn gltf_cone_falloff() {
    let cone = Spot::Cone {
        direction: Vec3::NEG_Z,
        inner_cone_angle: 0.2,
        outer_cone_angle: 0.6,
    };
    let l = Light::point(Vec3::ZERO, Color::WHITE).with_spot(cone);
    let m = Material::default();
    let model = LightModel::OPENGL;
    let spot_at = |angle: f32| {
        let p = Vec3::new(angle.sin(), 0.0, -angle.cos()) * 3.0;
        shade_terms(&model, &[l], &m, p, Vec3::Z, &Viewer::EYE).lights()[0].spot
    };
    assert_eq!(spot_at(0.0), 1.0);
    assert_eq!(spot_at(0.19), 1.0);
    assert_eq!(spot_at(0.61), 0.0);
    let a = 0.4f32;
    let t = (a.cos() - 0.6f32.cos()) / (0.2f32.cos() - 0.6f32.cos());
    assert!((spot_at(a) - t * t).abs() < 1e-5);
}

#[test]
fn two_sided_back_face_uses_back_material_and_flipped_normal() {
    let light = Light::directional(Vec3::Z, Color::WHITE);
    let mut ms = Materials::same(Material::default());
    ms.back.diffuse = Color::new(0.0, 1.0, 0.0);
    let model = LightModel::OPENGL.with_two_sided(true);
    // A back face whose front normal points away from the light.
    let (m, n) = ms.for_facing(&model, Facing::Back, -Vec3::Z);
    let c = shade(&model, &[light], m, Vec3::ZERO, n, &Viewer::EYE);
    let a = 0.2f32 * 0.2; // global ambient k_a I_a
    assert_eq!(c, Color::new(a, 1.0, a));
}

/// glref's fill8 scene in phong mode at 1920x1080, PNG pixel (1115, 932):
/// lumen's interpolated eye-space point there, and light 7 (a spot at
/// `(1.5, -0.5, 1.5)` in world space, `(1.5, -0.5, 0.2)` in eye space after
/// the view's f32 translation by -1.3, axis `(-1, 0.3, -1)`, cutoff 25,
/// exponent 8). The spot cosine lies 0.73 f32 ulp above `cos 25` (exactly,
/// from this point); llvmpipe rounds it to `cos 25` + 1 ulp (measured by
/// moving the cutoff one ulp at a time), so the point is lit (spot factor
/// 0.4552) and the pixel is (102, 107, 104). Summing `|d|^2` in glam's
/// order `(x + y) + z` instead of `DP3`'s `x + (y + z)` made `|d|` 1 ulp
/// long and the cosine exactly `cos 25`, which the strict test rejects.
#[test]
fn fill8_spot_cosine_just_above_the_cutoff() {
    let p = Vec3::new(0.051_578_213, -0.130_189_36, -0.310_234_6);
    let light = Light::spot_cutoff(
        Vec3::new(1.5, -0.5, 1.5f32 + -1.3f32),
        Vec3::new(-1.0, 0.3, -1.0),
        Degrees(25.0),
        8.0,
        Color::new(0.2, 0.15, 0.25),
    )
    .with_specular(Color::splat(0.25))
    .with_attenuation(Attenuation::new(1.0, 0.1, 0.05));
    let material = Material {
        ambient: Color::splat(0.2),
        ..Material::shiny(Color::splat(0.7), Color::splat(0.5), 20.0)
    };
    let n = Vec3::new(0.051_597_696, -0.130_238_55, 0.990_139_25);
    let t = shade_terms(&LightModel::OPENGL, &[light], &material, p, n, &Viewer::EYE);
    let spot = t.lights()[0].spot;
    // sd = 0x3f6803cb, one ulp above Mesa's f32 cos(25 deg) = 0x3f6803ca;
    // sd^8 = 0.455204 (0 when sd is rounded onto the cutoff).
    assert!(near(spot, 0.455_204, 2e-6), "{spot}");
    let c = t.total.to_rgb8();
    assert!(c.iter().all(|&v| v > 0), "{c:?}");
}
