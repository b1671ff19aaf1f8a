//! Property tests of the lighting invariants (proptest).

use core::f32::consts::{PI, TAU};

use glam::Quat;
use lumen_light::{
    Attenuation, BlinnPhong, Brdf, Degrees, ExactNormalizedBlinnPhong, Facing, Lambert, Light,
    LightModel, LightTerms, Material, Materials, NormalizedBlinnPhong, NormalizedPhong, Phong,
    PreparedLights, ShadeTerms, SpecularModel, Spot, Viewer, directional_albedo, shade,
    shade_terms,
};
use lumen_math::{Color, Mat4, Vec3, Vec4};
use proptest::prelude::*;

// ---------------------------------------------------------------- strategies

fn unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_filter_map("too short", |(x, y, z)| {
        let v = Vec3::new(x, y, z);
        (v.length() > 0.2).then(|| v.normalize())
    })
}

fn vec_in(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn color() -> impl Strategy<Value = Color> {
    (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0).prop_map(|(r, g, b)| Color::new(r, g, b))
}

fn attenuation() -> impl Strategy<Value = Attenuation> {
    (0.2f32..1.5, 0.0f32..1.0, 0.0f32..1.0).prop_map(|(a, b, c)| Attenuation::new(a, b, c))
}

/// Any light: 0 directional, 1 point, 2 GL spot, 3 glTF cone, 4 directional
/// with a GL spot; glTF lights sometimes with a range.
fn light() -> impl Strategy<Value = Light> {
    (
        0u8..5,
        vec_in(5.0),
        unit(),
        (color(), color(), color()),
        attenuation(),
        (5.0f32..90.0, 0.0f32..64.0),
        (0.0f32..0.7, 0.05f32..0.8),
        prop::option::of(1.0f32..20.0),
    )
        .prop_map(
            |(kind, pos, dir, (a, d, s), att, (cut, exp), (inner, extra), range)| {
                let base = match kind {
                    0 | 4 => Light::directional(pos, Color::WHITE),
                    _ => Light::point(pos, Color::WHITE).with_attenuation(att),
                };
                let spot = match kind {
                    2 | 4 => Spot::Cutoff {
                        direction: dir,
                        cutoff_deg: cut,
                        exponent: exp,
                    },
                    3 => Spot::Cone {
                        direction: dir,
                        inner_cone_angle: inner,
                        outer_cone_angle: inner + extra,
                    },
                    _ => Spot::None,
                };
                let range = if kind == 3 { range } else { None };
                base.with_ambient(a)
                    .with_diffuse(d)
                    .with_specular(s)
                    .with_spot(spot)
                    .with_range(range)
            },
        )
        .prop_filter("zero direction", |l| l.position.truncate().length() > 0.1)
}

/// OpenGL lights only (no glTF cone or range).
fn gl_light() -> impl Strategy<Value = Light> {
    light().prop_filter("glTF only", |l| {
        l.range.is_none() && !matches!(l.spot, Spot::Cone { .. })
    })
}

fn material() -> impl Strategy<Value = Material> {
    (color(), color(), color(), color(), 0.0f32..128.0, 0u8..4).prop_map(
        |(ambient, diffuse, specular, emission, s, z)| Material {
            ambient,
            diffuse,
            specular,
            emission,
            // Sometimes exactly 0, OpenGL's default shininess.
            shininess: if z == 0 { 0.0 } else { s },
            alpha: 1.0,
            ..Material::GL_DEFAULT
        },
    )
}

fn model() -> impl Strategy<Value = LightModel> {
    (
        color(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(
            |(ambient, local, phong, amb_att, needs_lit, zero_one, clamp)| {
                LightModel::OPENGL
                    .with_ambient(ambient)
                    .with_local_viewer(local)
                    .with_two_sided(false)
                    .with_specular(if phong {
                        SpecularModel::Phong
                    } else {
                        SpecularModel::BlinnPhong
                    })
                    .with_ambient_attenuated(amb_att)
                    .with_specular_needs_lit(needs_lit)
                    .with_shininess_zero_is_one(zero_one)
                    .with_clamp(clamp)
            },
        )
}

fn viewer() -> impl Strategy<Value = Viewer> {
    (vec_in(6.0), unit()).prop_map(|(p, d)| Viewer::new(p, d))
}

// ------------------------------------------------------------------ helpers

fn colors(t: &ShadeTerms) -> Vec<Color> {
    let mut v = vec![t.emission, t.global_ambient, t.unclamped, t.total];
    for l in t.lights() {
        v.extend([l.ambient, l.diffuse, l.specular]);
    }
    v
}

fn non_negative(c: Color) -> bool {
    c.r >= 0.0 && c.g >= 0.0 && c.b >= 0.0
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * 1f32.max(a.abs()).max(b.abs())
}

fn close_c(a: Color, b: Color, tol: f32) -> bool {
    close(a.r, b.r, tol) && close(a.g, b.g, tol) && close(a.b, b.b, tol)
}

fn close_terms(a: &LightTerms, b: &LightTerms, tol: f32) -> bool {
    close_c(a.ambient, b.ambient, tol)
        && close_c(a.diffuse, b.diffuse, tol)
        && close_c(a.specular, b.specular, tol)
        && close(a.attenuation, b.attenuation, tol)
        && close(a.spot, b.spot, tol)
        && close(a.n_dot_l, b.n_dot_l, tol)
}

/// The unit vector from `p` towards the light, computed independently.
fn to_light(light: &Light, p: Vec3) -> Vec3 {
    if light.position.w == 0.0 {
        light.position.truncate().normalize()
    } else {
        (light.position.truncate() - p).normalize()
    }
}

/// True when `p` is near a discontinuity of the light's terms (the edge of a
/// spot cone, the terminator n . l = 0, or the light itself), where tiny
/// rounding differences legitimately flip a term.
fn near_edge(light: &Light, p: Vec3, n: Vec3) -> bool {
    if light.position.w != 0.0 && (light.position.truncate() - p).length() < 1e-2 {
        return true;
    }
    let l = to_light(light, p);
    if n.dot(l).abs() < 1e-3 {
        return true;
    }
    match light.spot {
        Spot::Cutoff {
            direction,
            cutoff_deg,
            ..
        } if cutoff_deg != 180.0 => {
            let sd = (-l).dot(direction.normalize());
            (sd - cutoff_deg.to_radians().cos().max(0.0)).abs() < 1e-3
        }
        _ => false,
    }
}

/// Rotates every vector of a light (position, spot axis) by `q`.
fn rotate_light(light: &Light, q: Quat) -> Light {
    light.transformed(&Mat4::from_quat(q))
}

// ------------------------------------------ an independent f64 GL reference

type D3 = [f64; 3];

fn d3(v: Vec3) -> D3 {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}
fn dc(c: Color) -> D3 {
    [f64::from(c.r), f64::from(c.g), f64::from(c.b)]
}
fn dot(a: D3, b: D3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub(a: D3, b: D3) -> D3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: D3, b: D3) -> D3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: D3, s: f64) -> D3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn mul(a: D3, b: D3) -> D3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}
fn norm(a: D3) -> D3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}

/// GL 2.1 section 2.14.1 in double precision, written from the
/// specification (eye space, viewer at the origin), returning the unclamped
/// colour.
/// The GL state and vertex the reference evaluates.
struct GlInput<'a> {
    local_viewer: bool,
    two_side: bool,
    global_ambient: Color,
    lights: &'a [Light],
    front: Material,
    back: Material,
    back_facing: bool,
    v_eye: Vec3,
    normal: Vec3,
}

fn gl_reference(input: &GlInput<'_>) -> D3 {
    let GlInput {
        local_viewer,
        two_side,
        global_ambient,
        lights,
        ref front,
        ref back,
        back_facing,
        v_eye,
        normal,
    } = *input;
    let (m, n) = if two_side && back_facing {
        (back, scale(d3(normal), -1.0))
    } else {
        (front, d3(normal))
    };
    let vpos = d3(v_eye);
    let eye = if local_viewer {
        scale(norm(vpos), -1.0)
    } else {
        [0.0, 0.0, 1.0]
    };
    let mut c = add(dc(m.emission), mul(dc(m.ambient), dc(global_ambient)));
    for light in lights {
        let pos = light.position;
        let (l, mut att) = if pos.w == 0.0 {
            (norm(d3(pos.truncate())), 1.0)
        } else {
            let d = sub(d3(pos.truncate()), vpos);
            let dist = dot(d, d).sqrt();
            let k = light.attenuation;
            let den = f64::from(k.constant)
                + f64::from(k.linear) * dist
                + f64::from(k.quadratic) * dist * dist;
            (scale(d, 1.0 / dist), 1.0 / den)
        };
        if let Spot::Cutoff {
            direction,
            cutoff_deg,
            exponent,
        } = light.spot
            && cutoff_deg != 180.0
        {
            let sd = dot(scale(l, -1.0), norm(d3(direction)));
            let cos_cut = f64::from(cutoff_deg).to_radians().cos().max(0.0);
            att *= if sd > cos_cut {
                sd.powf(f64::from(exponent))
            } else {
                0.0
            };
        }
        let nl = dot(n, l);
        let lit = if nl > 0.0 { 1.0 } else { 0.0 };
        let h = norm(add(l, eye));
        let shin = f64::from(m.shininess);
        let spec = lit
            * if shin == 0.0 {
                1.0
            } else {
                dot(n, h).max(0.0).powf(shin)
            };
        let ambient = mul(dc(light.ambient), dc(m.ambient));
        let diffuse = scale(mul(dc(light.diffuse), dc(m.diffuse)), nl.max(0.0));
        let specular = scale(mul(dc(light.specular), dc(m.specular)), spec);
        c = add(c, scale(add(add(ambient, diffuse), specular), att));
    }
    c
}

// ------------------------------------------------------------------ properties

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    /// Every term is non-negative, in every light model.
    #[test]
    fn every_term_is_non_negative(
        model in model(), lights in prop::collection::vec(light(), 0..10),
        m in material(), p in vec_in(2.0), n in unit(), viewer in viewer(),
    ) {
        let t = shade_terms(&model, &lights, &m, p, n, &viewer);
        for c in colors(&t) {
            prop_assert!(non_negative(c), "{c:?}");
        }
        for l in t.lights() {
            prop_assert!(l.attenuation >= 0.0 && l.spot >= 0.0);
        }
    }

    /// The prepared form gives the same colour and terms as `shade`, bit for
    /// bit, and `shade_terms(..).total == shade(..)`.
    #[test]
    fn prepared_is_bit_identical(
        model in model(), lights in prop::collection::vec(light(), 0..10),
        m in material(), p in vec_in(2.0), n in unit(), viewer in viewer(),
    ) {
        let c = shade(&model, &lights, &m, p, n, &viewer);
        let t = shade_terms(&model, &lights, &m, p, n, &viewer);
        let prep = PreparedLights::new(&model, &lights, &m);
        prop_assert_eq!(t.total, c);
        prop_assert_eq!(prep.shade(p, n, &viewer), c);
        prop_assert_eq!(prep.shade_terms(p, n, &viewer), t);
        if model.clamp {
            prop_assert_eq!(t.unclamped.clamp01(), c);
        } else {
            prop_assert_eq!(t.unclamped, c);
        }
    }

    /// The ambient terms do not depend on the normal or the viewer; without
    /// attenuation of the ambient (the lecture's formula) not on the light's
    /// position either. The global ambient depends on nothing but `k_a I_a`.
    #[test]
    fn ambient_is_independent_of_normal_light_position_and_viewer(
        model in model(), light in light(), m in material(),
        p in vec_in(2.0), n1 in unit(), n2 in unit(), v1 in viewer(), v2 in viewer(),
        moved in vec_in(5.0),
    ) {
        let a = shade_terms(&model, &[light], &m, p, n1, &v1);
        let b = shade_terms(&model, &[light], &m, p, n2, &v2);
        prop_assert_eq!(a.lights()[0].ambient, b.lights()[0].ambient);
        prop_assert_eq!(a.global_ambient, m.ambient * model.ambient);
        prop_assert_eq!(a.global_ambient, b.global_ambient);
        let mut elsewhere = light;
        elsewhere.position = moved.extend(light.position.w);
        let unattenuated = model.with_ambient_attenuated(false);
        let a = shade_terms(&unattenuated, &[light], &m, p, n1, &v1);
        let c = shade_terms(&unattenuated, &[elsewhere], &m, p, n1, &v1);
        prop_assert_eq!(a.lights()[0].ambient, light.ambient * m.ambient);
        prop_assert_eq!(a.lights()[0].ambient, c.lights()[0].ambient);
    }

    /// The diffuse term is independent of the viewer and follows Lambert's
    /// cosine law: `att spot k_d L_d max(n . l, 0)`, so tilting the normal
    /// by theta away from `l` scales it by `cos theta`.
    #[test]
    fn diffuse_follows_lamberts_law_and_ignores_the_viewer(
        model in model(), light in light(), m in material(),
        p in vec_in(2.0), n in unit(), v1 in viewer(), v2 in viewer(),
        theta in 0.0f32..3.1, axis in unit(),
    ) {
        let a = shade_terms(&model, &[light], &m, p, n, &v1);
        let b = shade_terms(&model, &[light], &m, p, n, &v2);
        prop_assert_eq!(a.lights()[0].diffuse, b.lights()[0].diffuse);
        let t = a.lights()[0];
        let l = to_light(&light, p);
        let expect = light.diffuse * m.diffuse * (t.attenuation * t.spot * n.dot(l).max(0.0));
        prop_assert!(close_c(t.diffuse, expect, 1e-5), "{:?} {:?}", t.diffuse, expect);

        // Cosine law: n0 = l, n_theta = l rotated by theta.
        let perp = axis.cross(l);
        prop_assume!(perp.length() > 0.1);
        let n_theta = Quat::from_axis_angle(perp.normalize(), theta) * l;
        let d0 = shade_terms(&model, &[light], &m, p, l, &v1).lights()[0].diffuse;
        let dt = shade_terms(&model, &[light], &m, p, n_theta, &v1).lights()[0].diffuse;
        let expect = d0 * theta.cos().max(0.0);
        prop_assert!(
            (dt.r - expect.r).abs() < 1e-5 && (dt.g - expect.g).abs() < 1e-5
                && (dt.b - expect.b).abs() < 1e-5,
            "{dt:?} {expect:?}"
        );
    }

    /// A surface facing away from a light gets no diffuse and (when the
    /// model requires `n . l > 0` for specular, as OpenGL) no specular light.
    #[test]
    fn facing_away_gets_no_diffuse_or_specular(
        model in model(), light in light(), m in material(),
        p in vec_in(2.0), n in unit(), viewer in viewer(),
    ) {
        let l = to_light(&light, p);
        let n = if n.dot(l) > 0.0 { -n } else { n };
        prop_assume!(n.dot(l) < -1e-4);
        let t = shade_terms(&model, &[light], &m, p, n, &viewer).lights()[0];
        prop_assert_eq!(t.diffuse, Color::BLACK);
        let gl = model.with_specular_needs_lit(true);
        let t = shade_terms(&gl, &[light], &m, p, n, &viewer).lights()[0];
        prop_assert_eq!(t.specular, Color::BLACK);
        prop_assert_eq!(t.diffuse, Color::BLACK);
    }

    /// With attenuation (0, 0, 1) a point light follows the inverse square
    /// law: the light received at distance d, times d^2, is constant.
    #[test]
    fn inverse_square_law(
        pos in vec_in(3.0), dir in unit(), d1 in 0.1f32..10.0, d2 in 0.1f32..10.0,
        c in color(), m in material(), model in model(),
    ) {
        let light = Light::point(pos, c)
            .with_ambient(c)
            .with_attenuation(Attenuation::INVERSE_SQUARE);
        let viewer = Viewer::EYE;
        let at = |d: f32| shade_terms(&model, &[light], &m, pos + dir * d, -dir, &viewer);
        let (a, b) = (at(d1), at(d2));
        let (ta, tb) = (a.lights()[0], b.lights()[0]);
        prop_assert!(close(ta.attenuation * d1 * d1, 1.0, 1e-5));
        prop_assert!(close(ta.attenuation * d1 * d1, tb.attenuation * d2 * d2, 1e-5));
        prop_assert!(close_c(ta.diffuse * (d1 * d1), tb.diffuse * (d2 * d2), 1e-5));
        prop_assert!(close_c(ta.diffuse * (d1 * d1), c * m.diffuse, 1e-5));
    }

    /// A spot light gives nothing outside its cone (OpenGL's and glTF's),
    /// and a spot with a 180-degree cutoff equals the point light.
    #[test]
    fn spot_is_zero_outside_its_cone_and_180_is_a_point_light(
        pos in vec_in(3.0), axis in unit(), off in unit(), cutoff in 1.0f32..89.0,
        exponent in 0.0f32..64.0, dist in 0.5f32..5.0, c in color(), m in material(),
        model in model(), n in unit(), viewer in viewer(),
    ) {
        // The angle between the axis and the direction from the light to p.
        let angle = axis.angle_between(off).to_degrees();
        prop_assume!(angle > cutoff + 0.01);
        let p = pos + off * dist;
        let spot = Light::spot_cutoff(pos, axis, Degrees(cutoff), exponent, c).with_ambient(c);
        let gl = model.with_ambient_attenuated(true);
        let t = shade_terms(&gl, &[spot], &m, p, n, &viewer);
        prop_assert_eq!(t.lights()[0].spot, 0.0);
        prop_assert_eq!(t.lights()[0].sum(), Color::BLACK);
        let cone = spot.with_spot(Spot::Cone {
            direction: axis,
            inner_cone_angle: 0.5 * (cutoff - 0.01).to_radians(),
            outer_cone_angle: (cutoff - 0.01).to_radians(),
        });
        let t = shade_terms(&gl, &[cone], &m, p, n, &viewer);
        prop_assert_eq!(t.lights()[0].spot, 0.0);
        prop_assert_eq!(t.lights()[0].sum(), Color::BLACK);

        let s180 = Light::spot_cutoff(pos, axis, Degrees(180.0), exponent, c).with_ambient(c);
        let point = Light::point(pos, c).with_ambient(c);
        prop_assert_eq!(
            shade_terms(&model, &[s180], &m, p, n, &viewer),
            shade_terms(&model, &[point], &m, p, n, &viewer)
        );
    }

    /// A light with w = 0 is the directional light, and the limit of point
    /// lights moved far away along its direction; any w != 0 is the point
    /// at xyz (Mesa does not divide by w).
    #[test]
    fn w_zero_is_a_directional_light(
        dir in unit(), c in color(), m in material(), model in model(),
        p in vec_in(1.0), n in unit(), viewer in viewer(), w in 0.5f32..4.0,
    ) {
        let h = Light::from_homogeneous(dir.extend(0.0), c);
        let d = Light::directional(dir, c);
        prop_assert!(h.is_directional());
        let th = shade_terms(&model, &[h], &m, p, n, &viewer);
        prop_assert_eq!(th, shade_terms(&model, &[d], &m, p, n, &viewer));
        prop_assert_eq!(th.lights()[0].attenuation, 1.0);
        let far = Light::point(dir * 1.0e5, c);
        prop_assume!(!near_edge(&d, p, n) && n.dot(dir).abs() > 1e-2);
        let tf = shade_terms(&model, &[far], &m, p, n, &viewer);
        prop_assert!(close_c(th.lights()[0].diffuse, tf.lights()[0].diffuse, 1e-3));
        let pw = Light::from_homogeneous(Vec4::new(dir.x, dir.y, dir.z, w), c);
        prop_assert_eq!(
            shade_terms(&model, &[pw], &m, p, n, &viewer),
            shade_terms(&model, &[Light::point(dir, c)], &m, p, n, &viewer)
        );
    }

    /// The result is linear in the light's colour: scaling the colours
    /// scales the light's terms, and two lights of colours c1 and c2 at one
    /// place add up to one light of colour c1 + c2.
    #[test]
    fn linear_in_light_colour(
        light in light(), s in 0.0f32..4.0, c2 in color(), m in material(),
        model in model(), p in vec_in(2.0), n in unit(), viewer in viewer(),
    ) {
        let a = shade_terms(&model, &[light], &m, p, n, &viewer).lights()[0];
        let b = shade_terms(&model, &[light.scaled(s)], &m, p, n, &viewer).lights()[0];
        prop_assert!(close_c(b.ambient, a.ambient * s, 1e-5));
        prop_assert!(close_c(b.diffuse, a.diffuse * s, 1e-5));
        prop_assert!(close_c(b.specular, a.specular * s, 1e-5));
        let other = light.with_ambient(c2).with_diffuse(c2).with_specular(c2);
        let sum = light
            .with_ambient(light.ambient + c2)
            .with_diffuse(light.diffuse + c2)
            .with_specular(light.specular + c2);
        let u = model.with_clamp(false);
        let both = shade_terms(&u, &[light, other], &m, p, n, &viewer).unclamped;
        let one = shade_terms(&u, &[sum], &m, p, n, &viewer).unclamped;
        prop_assert!(close_c(both, one, 1e-5), "{both:?} {one:?}");
    }

    /// Before clamping, the colour lit by many lights is the scene colour
    /// plus the sum of what each light adds on its own.
    #[test]
    fn sum_over_lights_is_sum_of_single_lights(
        model in model(), lights in prop::collection::vec(light(), 1..9),
        m in material(), p in vec_in(2.0), n in unit(), viewer in viewer(),
    ) {
        let u = model.with_clamp(false);
        let all = shade_terms(&u, &lights, &m, p, n, &viewer);
        let scene = m.emission + m.ambient * u.ambient;
        let mut sum = scene;
        for (i, l) in lights.iter().enumerate() {
            let one = shade_terms(&u, std::slice::from_ref(l), &m, p, n, &viewer);
            prop_assert_eq!(one.lights()[0], all.lights()[i]);
            let contrib = Color::new(
                one.unclamped.r - scene.r,
                one.unclamped.g - scene.g,
                one.unclamped.b - scene.b,
            );
            sum += contrib;
        }
        prop_assert!(close_c(all.unclamped, sum, 1e-5), "{:?} {:?}", all.unclamped, sum);
        prop_assert_eq!(shade(&u, &lights, &m, p, n, &viewer), all.unclamped);
    }

    /// Lambert, Blinn-Phong and Phong BRDFs (plain and normalised) are
    /// reciprocal: f(l, v, n) = f(v, l, n).
    #[test]
    fn brdfs_are_reciprocal(
        l in unit(), v in unit(), n in unit(), k in color(), s in 0.0f32..128.0,
    ) {
        let lam = Lambert { diffuse: k };
        prop_assert_eq!(lam.eval(l, v, n), lam.eval(v, l, n));
        let bp = BlinnPhong { specular: k, shininess: s };
        prop_assert_eq!(bp.eval(l, v, n), bp.eval(v, l, n));
        let nbp = NormalizedBlinnPhong { specular: k, shininess: s };
        prop_assert_eq!(nbp.eval(l, v, n), nbp.eval(v, l, n));
        let ebp = ExactNormalizedBlinnPhong { specular: k, shininess: s };
        prop_assert_eq!(ebp.eval(l, v, n), ebp.eval(v, l, n));
        // Phong's r . v = 2 (n . l)(n . v) - l . v is symmetric up to rounding.
        let ph = NormalizedPhong { specular: k, shininess: s };
        let (a, b) = (ph.eval(l, v, n), ph.eval(v, l, n));
        prop_assert!(close_c(a, b, 1e-3) || (a.max_channel() - b.max_channel()).abs() < 1e-3,
            "{a:?} {b:?}");
        let p = Phong { specular: k, shininess: s };
        prop_assert!(close_c(p.eval(l, v, n), p.eval(v, l, n), 1e-3));
    }

    /// Rotating the whole scene (points, normals, lights, viewer) leaves
    /// every term unchanged.
    #[test]
    fn rotating_the_scene_changes_nothing(
        model in model(), lights in prop::collection::vec(light(), 1..5),
        m in material(), p in vec_in(2.0), n in unit(), viewer in viewer(),
        axis in unit(), angle in -PI..PI,
    ) {
        prop_assume!(lights.iter().all(|l| !near_edge(l, p, n)));
        let q = Quat::from_axis_angle(axis, angle);
        let rl: Vec<Light> = lights.iter().map(|l| rotate_light(l, q)).collect();
        let rv = Viewer { position: q * viewer.position, direction: q * viewer.direction };
        let a = shade_terms(&model, &lights, &m, p, n, &viewer);
        let b = shade_terms(&model, &rl, &m, q * p, q * n, &rv);
        // Exponents up to 128 amplify rounding: allow 1e-4 relative.
        for (x, y) in a.lights().iter().zip(b.lights()) {
            prop_assert!(close_terms(x, y, 1e-4), "{x:?} {y:?}");
        }
        prop_assert!(close_c(a.unclamped, b.unclamped, 1e-4));
        prop_assert_eq!(a.global_ambient, b.global_ambient);
    }

    /// The OPENGL preset agrees with an independent double-precision
    /// evaluation of the GL 2.1 equation (eye space, any local viewer and
    /// two-sided setting, front or back faces).
    #[test]
    fn opengl_agrees_with_f64_reference(
        lights in prop::collection::vec(gl_light(), 0..9), front in material(),
        back in material(), global in color(), local in any::<bool>(),
        two_side in any::<bool>(), back_facing in any::<bool>(),
        v in vec_in(3.0), n in unit(),
    ) {
        let v = v + Vec3::new(0.0, 0.0, -5.0); // in front of the eye
        let model = LightModel::OPENGL.with_ambient(global).with_local_viewer(local).with_two_sided(two_side).with_clamp(false);
        let materials = Materials { front, back };
        let (m, nn) = materials.for_facing(&model, Facing::from_front(!back_facing), n);
        prop_assume!(lights.iter().all(|l| !near_edge(l, v, nn)));
        let got = shade(&model, &lights, m, v, nn, &Viewer::EYE);
        let want = gl_reference(&GlInput {
            local_viewer: local,
            two_side,
            global_ambient: global,
            lights: &lights,
            front,
            back,
            back_facing,
            v_eye: v,
            normal: n,
        });
        for (g, w) in got.to_array().into_iter().zip(want) {
            let tol = 1e-5 * w.abs().max(1.0);
            prop_assert!((f64::from(g) - w).abs() <= tol, "got {got:?} want {want:?}");
        }
        let clamped = shade(&model.with_clamp(true), &lights, m, v, nn, &Viewer::EYE);
        for (g, w) in clamped.to_array().into_iter().zip(want) {
            prop_assert!((f64::from(g) - w.clamp(0.0, 1.0)).abs() <= 1e-5);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Energy conservation: the directional albedo (numeric integration over
    /// the hemisphere, with the cosine) of Lambert, normalised Phong and the
    /// exactly normalised Blinn-Phong is at most 1 for unit reflectance;
    /// the approximate (b + 8) / (8 pi) Blinn-Phong stays within its
    /// documented 7.5 %.
    #[test]
    fn normalised_brdfs_conserve_energy(
        s in 0.0f32..128.0, theta in 0.0f32..1.55, phi in 0.0f32..TAU,
    ) {
        let n = Vec3::Z;
        let l = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
        let w = Color::WHITE;
        let steps = 256;
        let lam = directional_albedo(&Lambert { diffuse: w }, l, n, steps).max_channel();
        prop_assert!((1.0 - 1e-3..=1.0 + 1e-3).contains(&lam), "{lam}");
        let ph = directional_albedo(&NormalizedPhong { specular: w, shininess: s }, l, n, steps);
        prop_assert!(ph.max_channel() <= 1.0 + 2e-3, "phong {s} {theta}: {ph:?}");
        let e = ExactNormalizedBlinnPhong { specular: w, shininess: s };
        let eb = directional_albedo(&e, l, n, steps);
        prop_assert!(eb.max_channel() <= 1.0 + 2e-3, "exact blinn {s} {theta}: {eb:?}");
        let a = NormalizedBlinnPhong { specular: w, shininess: s };
        let ab = directional_albedo(&a, l, n, steps);
        prop_assert!(ab.max_channel() <= 1.076, "blinn {s} {theta}: {ab:?}");
        // Diffuse plus specular with k_d + k_s = 1 conserves energy too.
        let combo = (
            Lambert { diffuse: Color::splat(0.5) },
            NormalizedPhong { specular: Color::splat(0.5), shininess: s },
        );
        prop_assert!(directional_albedo(&combo, l, n, steps).max_channel() <= 1.0 + 2e-3);
    }
}
