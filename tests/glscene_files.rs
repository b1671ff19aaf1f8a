//! glref's scene and mesh files as `lumen_suite::glscene` reads and writes
//! them: every key of glref's README, OpenGL's defaults, errors naming the
//! line, round trips, never a panic on hostile text, and the conversion of
//! a GL state to lumen's. No glref needed. Moved from
//! `tests/gl_conformance.rs` (over 1700 lines), which compares with Mesa.

use lumen_render::math::{Mesh, Vec3};
use lumen_suite::glscene::{
    GlCull, GlLight, GlMaterial, GlProjection, GlScene, GlShade, GlView, mesh_comment, parse_mesh,
    write_mesh,
};
use proptest::prelude::*;

// ---------------------------------------------------------------------------
// The reader and writer (no glref needed).

#[test]
fn reader_takes_every_key_of_the_readme() {
    let text = "\
# every key
size 320 200
clear 0.1 0.2 0.3 0.5
perspective 50 1.5 0.5 20
lookat 1 2 3  0 0 0  0 1 0
model 2 0 0 0.5  0 1 0 0  0 0 1 0  0 0 0 1
shade flat
lightspace eye
light 2 position 1 2 3 1
light 2 ambient 0.1 0.2 0.3
light 2 diffuse 0.4 0.5 0.6 0.7
light 2 specular 0.7 0.8 0.9
light 2 spot_direction 0 -1 0
light 2 spot_exponent 12
light 2 spot_cutoff 45
light 2 attenuation 1 0.5 0.25
light 5 enable 0
lightmodel_ambient 0.3 0.3 0.3
local_viewer on
two_side true
material front ambient 0.1 0.1 0.1
material back diffuse 1 0 0
material both shininess 64
material front emission 0 0 0.5
material front specular 0.5 0.5 0.5
cull front_and_back
front_face cw
depth_test 0
normalize off
frames 0
";
    let s = GlScene::parse(text, "t").expect("parses");
    assert_eq!(s.size, (320, 200));
    assert_eq!(s.clear, [0.1, 0.2, 0.3, 0.5]);
    assert_eq!(
        s.projection,
        GlProjection::Perspective {
            fovy_deg: 50.0,
            aspect: 1.5,
            near: 0.5,
            far: 20.0
        }
    );
    assert_eq!(
        s.view,
        GlView::LookAt {
            eye: [1.0, 2.0, 3.0],
            center: [0.0; 3],
            up: [0.0, 1.0, 0.0]
        }
    );
    assert_eq!(s.model[3], 0.5);
    assert_eq!(s.model[0], 2.0);
    assert_eq!(s.shade, GlShade::Flat);
    assert!(s.lightspace_eye);
    let l = s.lights[2];
    assert!(l.enabled);
    assert_eq!(l.position, [1.0, 2.0, 3.0, 1.0]);
    assert_eq!(l.ambient, [0.1, 0.2, 0.3, 1.0]);
    assert_eq!(l.diffuse, [0.4, 0.5, 0.6, 0.7]);
    assert_eq!(l.spot_direction, [0.0, -1.0, 0.0]);
    assert_eq!((l.spot_exponent, l.spot_cutoff), (12.0, 45.0));
    assert_eq!(l.attenuation, [1.0, 0.5, 0.25]);
    // `light 5 enable 0` mentions light 5 but disables it; light 0 was never
    // mentioned, so it is off.
    assert!(!s.lights[5].enabled && !s.lights[0].enabled);
    assert_eq!(s.lights[0].diffuse, [1.0; 4]);
    assert_eq!(s.lights[1].diffuse, [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(s.lightmodel_ambient, [0.3, 0.3, 0.3, 1.0]);
    assert!(s.local_viewer && s.two_side);
    assert!(s.back_set);
    assert_eq!(s.front.ambient, [0.1, 0.1, 0.1, 1.0]);
    assert_eq!(s.front.diffuse, [0.8, 0.8, 0.8, 1.0]);
    assert_eq!(s.back.diffuse, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!((s.front.shininess, s.back.shininess), (64.0, 64.0));
    assert_eq!(s.back.emission, [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(s.cull, GlCull::FrontAndBack);
    assert!(s.front_face_cw && !s.depth_test && !s.normalize);
    assert_eq!(s.frames, 0);

    let o = GlScene::parse("ortho -2 2 -1 1 0.5 9\nview 1 0 0 0 0 1 0 0 0 0 1 -5 0 0 0 1\nprojection 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n", "t")
        .expect("parses");
    assert_eq!(o.projection, GlProjection::Matrix(IDENTITY16));
    assert_eq!(o.view_matrix()[11], -5.0);
    let o = GlScene::parse("ortho -2 2 -1 1 0.5 9\ncull 1\nshade gouraud\n", "t").expect("parses");
    assert_eq!(
        o.projection,
        GlProjection::Ortho([-2.0, 2.0, -1.0, 1.0, 0.5, 9.0])
    );
    assert_eq!(o.cull, GlCull::Back);
    assert_eq!(o.shade, GlShade::Smooth);
    assert_eq!(o.projection_matrix()[0], 0.5);
}

const IDENTITY16: [f64; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

#[test]
fn reader_defaults_are_opengl_and_back_follows_front() {
    let s = GlScene::parse("material front diffuse 0.1 0.2 0.3\n", "t").expect("parses");
    assert_eq!(s.back, s.front, "no back line: back = front");
    assert_eq!(s.back_material().diffuse, [0.1, 0.2, 0.3, 1.0]);
    let d = GlScene::default();
    assert_eq!(d.size, (512, 512));
    assert_eq!(d.lightmodel_ambient, [0.2, 0.2, 0.2, 1.0]);
    assert_eq!(d.front, GlMaterial::default());
    assert!(d.depth_test && d.normalize && !d.two_side && !d.local_viewer);
    assert_eq!(d.lights[0], GlLight::gl_default(0));
    assert!(d.lights.iter().all(|l| !l.enabled));
    // The default camera: gluLookAt from (0, 0, 3), gluPerspective 45.
    let v = d.view_matrix();
    assert_eq!(v[11], -3.0);
    let p = d.projection_matrix();
    assert!((p[5] - 1.0 / (22.5f64.to_radians()).tan()).abs() < 1e-12);
    assert_eq!(p[0], p[5], "aspect auto = 512 / 512");
    // -D lines apply after the file and may set the back material.
    let s = GlScene::parse_with_overrides(
        "material front diffuse 0.1 0.2 0.3\n",
        "t",
        &["material back diffuse 1 1 1", "size 10 20"],
    )
    .expect("parses");
    assert_eq!(s.back.diffuse, [1.0; 4]);
    assert_eq!(s.back.ambient, [0.2, 0.2, 0.2, 1.0]);
    assert_eq!(s.size, (10, 20));
}

#[test]
fn reader_errors_name_the_line() {
    let cases: &[(&str, usize, &str)] = &[
        ("size 1 1\nbogus 3\n", 2, "unknown key 'bogus'"),
        ("\n\nsize 0 5", 3, "bad size"),
        ("size 5.5 5", 1, "expected integer, got '5.5'"),
        ("clear 1 2", 1, "'clear' needs r g b [a]"),
        (
            "perspective 45 auto 1",
            1,
            "'perspective' takes 4 value(s), got 3",
        ),
        ("lookat 0 0 x 0 0 0 0 1 0", 1, "bad number 'x'"),
        ("light 8 diffuse 1 1 1", 1, "light index must be 0..7"),
        ("light 0", 1, "light needs an index and a property"),
        ("light 0 colour 1 1 1", 1, "unknown light property 'colour'"),
        (
            "light 0 spot_cutoff 91",
            1,
            "spot_cutoff must be in [0,90] or 180",
        ),
        (
            "light 0 spot_exponent 129",
            1,
            "spot_exponent must be in [0,128]",
        ),
        ("light 0 attenuation 1 -1 0", 1, "attenuation must be >= 0"),
        (
            "light 0 enable maybe",
            1,
            "expected 0/1/on/off, got 'maybe'",
        ),
        (
            "material side diffuse 1 1 1",
            1,
            "material side must be front|back|both",
        ),
        (
            "material front shininess 200",
            1,
            "shininess must be in [0,128]",
        ),
        ("material front", 1, "material needs SIDE PROPERTY values"),
        ("shade toon", 1, "shade must be flat|smooth|phong"),
        ("lightspace object", 1, "lightspace must be world|eye"),
        ("front_face left", 1, "front_face must be ccw|cw"),
        ("cull sideways", 1, "expected 0/1/on/off, got 'sideways'"),
        ("frames -1", 1, "frames must be >= 0"),
        ("model 1 0 0 0", 1, "'model' takes 16 value(s), got 4"),
        ("clear nan 0 0", 1, "bad number 'nan'"),
    ];
    for (text, line, msg) in cases {
        let e = GlScene::parse(text, "f.scene").expect_err(text);
        assert_eq!((e.line, e.message.as_str()), (*line, *msg), "{text:?}");
        assert_eq!(e.to_string(), format!("f.scene:{line}: {msg}"));
    }
    let long = format!("model{}", " 1".repeat(40));
    assert_eq!(
        GlScene::parse(&long, "f").unwrap_err().message,
        "too many values"
    );
    let e = GlScene::parse_with_overrides("", "f", &["size 1 1", "shade x"]).unwrap_err();
    assert_eq!((e.origin.as_str(), e.line), ("-D", 2));
    // Comments and blank lines are ignored, anywhere on a line.
    let s = GlScene::parse("# hello\n\n  size 7 8 # trailing\n\t\n", "f").expect("parses");
    assert_eq!(s.size, (7, 8));
}

#[test]
fn mesh_reader_and_writer() {
    let text = "# a quad\n4 2\n0 0 0 0 0 1\n1 0 0  0 0 1\n1 1 0 0 0 1 # comment\n0 1 0 0 0 2\n0 1 2\n0 2 3\n";
    let m = parse_mesh(text, "q.mesh").expect("parses");
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
    assert_eq!(
        m.normals.as_ref().expect("normals")[3],
        Vec3::new(0.0, 0.0, 2.0)
    );
    let back = parse_mesh(&write_mesh(&m), "w").expect("reads its own output");
    assert_eq!(back.positions, m.positions);
    assert_eq!(back.normals, m.normals);
    assert_eq!(back.indices, m.indices);
    let bad: &[(&str, usize, &str)] = &[
        ("", 1, "expected vertex count"),
        ("0 1\n", 1, "bad vertex count '0'"),
        (
            "1 1\n0 0 0 0 0 x\n0 0 0\n",
            2,
            "bad vertex value 'x' (vertex 0)",
        ),
        (
            "1 1\n0 0 0 0 0 1\n0 0\n1\n",
            4,
            "index 1 out of range (triangle 0)",
        ),
        (
            "1 1\n0 0 0 0 0 1\n0 0 0\n7\n",
            4,
            "trailing data after 1 triangles",
        ),
        ("1 1\n0 0 0 0 0 1\n0 0", 3, "bad index (triangle 0)"),
    ];
    for (text, line, msg) in bad {
        let e = parse_mesh(text, "m").expect_err(text);
        assert_eq!((e.line, e.message.as_str()), (*line, *msg), "{text:?}");
    }
    // A mesh without normals gets area-weighted ones.
    let flat = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    let w = parse_mesh(&write_mesh(&flat), "w").expect("parses");
    assert_eq!(w.normals.expect("normals"), vec![Vec3::Z; 3]);
}

#[test]
fn mesh_comment_names_the_mesh() {
    assert_eq!(
        mesh_comment("size 1 1\n# mesh: bowl.mesh\n"),
        Some("bowl.mesh")
    );
    assert_eq!(mesh_comment("  #mesh:a b.mesh  \n"), Some("a b.mesh"));
    assert_eq!(mesh_comment("# meshes are nice\nsize 1 1\n"), None);
    assert_eq!(mesh_comment("# mesh:\n"), None);
}

fn arb_rgba() -> impl Strategy<Value = [f32; 4]> {
    prop::array::uniform4(-2.0f32..2.0)
}

fn arb_light(i: usize) -> impl Strategy<Value = GlLight> {
    (
        any::<bool>(),
        prop::array::uniform4(-5.0f32..5.0),
        arb_rgba(),
        arb_rgba(),
        arb_rgba(),
        prop::array::uniform3(-1.0f32..1.0),
        0.0f32..128.0,
        prop_oneof![Just(180.0f32), 0.0f32..90.0],
        prop::array::uniform3(0.0f32..3.0),
    )
        .prop_map(
            move |(
                enabled,
                position,
                ambient,
                diffuse,
                specular,
                spot_direction,
                spot_exponent,
                spot_cutoff,
                attenuation,
            )| {
                if enabled || spot_exponent < 64.0 {
                    GlLight {
                        enabled,
                        position,
                        ambient,
                        diffuse,
                        specular,
                        spot_direction,
                        spot_exponent,
                        spot_cutoff,
                        attenuation,
                    }
                } else {
                    GlLight::gl_default(i)
                }
            },
        )
}

fn arb_material() -> impl Strategy<Value = GlMaterial> {
    (
        arb_rgba(),
        arb_rgba(),
        arb_rgba(),
        arb_rgba(),
        0.0f32..128.0,
    )
        .prop_map(
            |(ambient, diffuse, specular, emission, shininess)| GlMaterial {
                ambient,
                diffuse,
                specular,
                emission,
                shininess,
            },
        )
}

fn arb_scene() -> impl Strategy<Value = GlScene> {
    let projection = prop_oneof![
        (
            1.0f64..170.0,
            prop_oneof![Just(0.0f64), 0.1f64..4.0],
            0.01f64..1.0,
            2.0f64..1e4
        )
            .prop_map(|(fovy_deg, aspect, near, far)| GlProjection::Perspective {
                fovy_deg,
                aspect,
                near,
                far
            }),
        prop::array::uniform6(-1e3f64..1e3).prop_map(GlProjection::Ortho),
        prop::array::uniform16(-1e3f64..1e3).prop_map(GlProjection::Matrix),
    ];
    let view = prop_oneof![
        (
            prop::array::uniform3(-10.0f64..10.0),
            prop::array::uniform3(-10.0f64..10.0),
            prop::array::uniform3(-1.0f64..1.0)
        )
            .prop_map(|(eye, center, up)| GlView::LookAt { eye, center, up }),
        prop::array::uniform16(-100.0f64..100.0).prop_map(GlView::Matrix),
    ];
    let lights = (
        arb_light(0),
        arb_light(1),
        arb_light(2),
        arb_light(3),
        arb_light(4),
        arb_light(5),
        arb_light(6),
        arb_light(7),
    )
        .prop_map(|(a, b, c, d, e, f, g, h)| [a, b, c, d, e, f, g, h]);
    let flags = prop::array::uniform8(any::<bool>());
    (
        (1u32..16384, 1u32..16384),
        arb_rgba(),
        projection,
        view,
        prop::array::uniform16(-1e6f64..1e6),
        lights,
        arb_rgba(),
        arb_material(),
        arb_material(),
        flags,
        (0usize..4, 0usize..3, 0u32..1000),
    )
        .prop_map(
            |(
                size,
                clear,
                projection,
                view,
                model,
                lights,
                lma,
                front,
                back,
                f,
                (cull, shade, frames),
            )| {
                let mut s = GlScene {
                    size,
                    clear,
                    projection,
                    view,
                    model,
                    shade: [GlShade::Flat, GlShade::Smooth, GlShade::Phong][shade],
                    lightspace_eye: f[0],
                    lights,
                    lightmodel_ambient: lma,
                    local_viewer: f[1],
                    two_side: f[2],
                    front,
                    back,
                    back_set: f[3],
                    cull: [
                        GlCull::None,
                        GlCull::Back,
                        GlCull::Front,
                        GlCull::FrontAndBack,
                    ][cull],
                    front_face_cw: f[4],
                    depth_test: f[5],
                    normalize: f[6],
                    frames,
                };
                s.finish();
                s
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The writer writes every key: reading its text gives the same scene.
    #[test]
    fn scene_text_round_trips(s in arb_scene()) {
        let text = s.to_text();
        let back = GlScene::parse(&text, "w").map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(back, s);
    }

    /// Mesh files round-trip every finite f32 exactly.
    #[test]
    fn mesh_text_round_trips(
        verts in prop::collection::vec(prop::array::uniform6(any::<f32>().prop_filter("finite", |x| x.is_finite())), 1..20),
        tris in prop::collection::vec(prop::array::uniform3(0u32..1000), 1..20),
    ) {
        let n = verts.len() as u32;
        let mut m = Mesh::new(
            verts.iter().map(|v| Vec3::new(v[0], v[1], v[2])).collect(),
            tris.iter().flat_map(|t| t.map(|i| i % n)).collect(),
        );
        m.normals = Some(verts.iter().map(|v| Vec3::new(v[3], v[4], v[5])).collect());
        let back = parse_mesh(&write_mesh(&m), "w").map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(back.positions, m.positions);
        prop_assert_eq!(back.normals, m.normals);
        prop_assert_eq!(back.indices, m.indices);
    }

    /// Any text gives a scene or an error naming a line of it; never a panic.
    #[test]
    fn scene_reader_never_panics(lines in prop::collection::vec(
        prop::collection::vec(prop_oneof![
            Just("light".to_owned()), Just("material".to_owned()), Just("size".to_owned()),
            Just("both".to_owned()), Just("front".to_owned()), Just("ambient".to_owned()),
            Just("shininess".to_owned()), Just("position".to_owned()), Just("cull".to_owned()),
            Just("#".to_owned()), Just("auto".to_owned()),
            (-3i32..300).prop_map(|i| i.to_string()),
            (-1e3f64..1e3).prop_map(|v| v.to_string()),
            "[a-z_]{1,8}",
        ], 0..20), 0..8)) {
        let text: String = lines.iter().map(|l| l.join(" ") + "\n").collect();
        if let Err(e) = GlScene::parse(&text, "p") {
            prop_assert!(e.line >= 1 && e.line <= lines.len());
        }
    }

    /// Any text gives a mesh or an error; never a panic, and every index of
    /// a mesh read is in range.
    #[test]
    fn mesh_reader_never_panics(tokens in prop::collection::vec(prop_oneof![
        (0u32..6).prop_map(|i| i.to_string()),
        (-2.0f32..2.0).prop_map(|v| v.to_string()),
        Just("#".to_owned()), Just("\n".to_owned()), Just("x".to_owned()),
    ], 0..60)) {
        let text = tokens.join(" ");
        if let Ok(m) = parse_mesh(&text, "p") {
            prop_assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()));
            prop_assert_eq!(m.indices.len() % 3, 0);
        }
    }
}
