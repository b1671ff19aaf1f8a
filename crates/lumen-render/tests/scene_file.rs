//! Tests of the native scene file: every feature reads into the right
//! lumen value, every kind of bad input is an error naming its key and line,
//! the documentation's examples and the example scenes parse, and no input
//! panics.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use lumen_render::light::{Attenuation, LightModel, Material, SpecularModel, Spot};
use lumen_render::math::{Color, Mat4, Mesh, Vec3, Vec4};
use lumen_render::scene_file::{self, ErrorKind, SceneFile, SceneFileError, refuse_models};
use lumen_render::shade::{
    AlphaMode, DebugView, Encoding, FlatSource, LightingSpace, Shading, Term,
};
use lumen_render::{Culling, Object, Projection};
use proptest::prelude::*;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// False (with a message) when the workspace's `docs/` and `scenes/` are
/// absent: they are outside this package, so a packaged lumen-render skips
/// the tests that read them. In CI (`CI` set) that is a failure.
fn have_workspace_files() -> bool {
    let ok =
        workspace().join("docs/scene-format.md").is_file() && workspace().join("scenes").is_dir();
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "docs/ and scenes/ are missing"
        );
        eprintln!("skipping: the workspace's docs/ and scenes/ are absent (outside this package)");
    }
    ok
}

fn ok(text: &str) -> SceneFile {
    match scene_file::parse(text, Path::new("."), &mut refuse_models) {
        Ok(f) => f,
        Err(e) => panic!("expected to parse, got: {e}\n--- text ---\n{text}"),
    }
}

fn bad(text: &str) -> SceneFileError {
    match scene_file::parse(text, Path::new("."), &mut refuse_models) {
        Ok(_) => panic!("expected an error\n--- text ---\n{text}"),
        Err(e) => e,
    }
}

/// Asserts the error is at `key` on `line`, of `kind`, and that its message
/// contains `needle`.
fn assert_err(text: &str, kind: ErrorKind, key: &str, line: usize, needle: &str) {
    let e = bad(text);
    assert_eq!(e.kind, kind, "kind of: {e}");
    assert_eq!(e.key.as_deref(), Some(key), "key of: {e}");
    assert_eq!(e.line, Some(line), "line of: {e}");
    assert!(
        e.message.contains(needle),
        "message of `{e}` lacks `{needle}`"
    );
    let shown = e.to_string();
    assert!(
        shown.contains(key) && shown.contains(&format!("line {line}")),
        "{shown}"
    );
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-5 * (1.0 + a.abs().max(b.abs()))
}

fn close_mat(a: Mat4, b: Mat4) -> bool {
    a.to_cols_array()
        .iter()
        .zip(b.to_cols_array())
        .all(|(x, y)| close(*x, y))
}

// ---------------------------------------------------------------- features

#[test]
fn an_empty_file_is_an_empty_scene_with_the_documented_defaults() {
    let f = ok("");
    assert!(f.scene.objects.is_empty() && f.scene.lights.is_empty());
    assert_eq!(f.scene.background, Color::BLACK);
    assert_eq!(f.options.light_model, LightModel::OPENGL);
    assert_eq!(
        (f.options.width, f.options.height, f.options.ssaa),
        (512, 512, 1)
    );
    assert_eq!(f.options.shading, Shading::Phong);
    assert_eq!(f.camera.position(), Vec3::new(0.0, 0.0, 5.0));
    assert_eq!(
        f.camera.projection,
        Projection::Perspective {
            fovy_deg: 45.0,
            aspect: None,
            near: 0.1,
            far: Some(100.0)
        }
    );
}

#[test]
fn camera_look_at_and_perspective() {
    let f = ok(
        "[camera]\neye = [1, 2, 3]\ntarget = [1, 2, 0]\nup = [0, 1, 0]\nfovy = 30\nnear = 0.5\nfar = inf\naspect = 2\n",
    );
    assert!(close_mat(
        f.camera.view,
        lumen_render::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, 0.0), Vec3::Y)
    ));
    assert_eq!(
        f.camera.projection,
        Projection::Perspective {
            fovy_deg: 30.0,
            aspect: Some(2.0),
            near: 0.5,
            far: None
        }
    );
}

#[test]
fn camera_orthographic_and_raw_matrices() {
    let f = ok("[camera]\nhalf_height = 2\nnear = -1\nfar = 10\n");
    assert_eq!(
        f.camera.projection,
        Projection::Orthographic {
            half_height: 2.0,
            aspect: None,
            near: -1.0,
            far: 10.0
        }
    );
    let f = ok("[camera]\nprojection = \"orthographic\"\n");
    assert!(matches!(
        f.camera.projection,
        Projection::Orthographic { half_height, .. } if half_height == 1.0
    ));
    // Rows as written: the translation is in the last column.
    let f = ok(
        "[camera]\nview_matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,-7],[0,0,0,1]]\nprojection_matrix = [[2,0,0,0],[0,2,0,0],[0,0,-1,0],[0,0,0,1]]\n",
    );
    assert_eq!(
        f.camera.view,
        Mat4::from_translation(Vec3::new(0.0, 0.0, -7.0))
    );
    let Projection::Matrix(m) = f.camera.projection else {
        panic!("expected a raw projection")
    };
    assert_eq!(m.x_axis.x, 2.0);
    assert_eq!(m.z_axis.z, -1.0);
}

#[test]
fn lights_homogeneous_position_direction_and_colours() {
    let f = ok(r#"
[[light]]
position = [2, 4, 6, 2]
ambient = 0.1
diffuse = [1, 0.5, 0.25]

[[light]]
direction = [0, -1, 0]
color = [0.3, 0.4, 0.5]
specular = 0

[[light]]
position = [0, 0, 1, 0]
intensity = 2
color = 0.5
space = "eye"
"#);
    assert_eq!(f.scene.lights.len(), 2);
    assert_eq!(f.scene.camera_lights.len(), 1);
    let a = f.scene.lights[0];
    // Not divided by w, as Mesa does.
    assert_eq!(a.position, Vec4::new(2.0, 4.0, 6.0, 2.0));
    assert_eq!(a.ambient, Color::splat(0.1));
    assert_eq!(a.diffuse, Color::new(1.0, 0.5, 0.25));
    assert_eq!(a.specular, Color::WHITE);
    assert_eq!(a.spot, Spot::None);
    let d = f.scene.lights[1];
    // `direction` is where the light travels: the position points back.
    assert_eq!(d.position, Vec4::new(0.0, 1.0, 0.0, 0.0));
    assert_eq!(d.diffuse, Color::new(0.3, 0.4, 0.5));
    assert_eq!(d.specular, Color::BLACK);
    let e = f.scene.camera_lights[0];
    assert!(e.is_directional());
    assert_eq!(e.diffuse, Color::splat(1.0));
    assert_eq!(e.ambient, Color::BLACK);
}

#[test]
fn spot_lights_attenuation_and_range() {
    let f = ok(r#"
[[light]]
position = [0, 3, 0]
direction = [0, -1, 0]
cutoff = 30
exponent = 8
attenuation = [1, 0.5, 0.25]

[[light]]
position = [0, 3, 0]
direction = [0, -2, 0]
inner_cone = 10
outer_cone = 40
range = 12

[[light]]
position = [0, 3, 0]
cutoff = 180
"#);
    let l = &f.scene.lights;
    assert_eq!(l[0].position.w, 1.0);
    assert_eq!(
        l[0].spot,
        Spot::Cutoff {
            direction: Vec3::NEG_Y,
            cutoff_deg: 30.0,
            exponent: 8.0
        }
    );
    assert_eq!(l[0].attenuation, Attenuation::new(1.0, 0.5, 0.25));
    let Spot::Cone {
        direction,
        inner_cone_angle,
        outer_cone_angle,
    } = l[1].spot
    else {
        panic!("expected a cone: {:?}", l[1].spot)
    };
    // Directions are normalised.
    assert_eq!(direction, Vec3::NEG_Y);
    assert!(close(inner_cone_angle, 10f32.to_radians()));
    assert!(close(outer_cone_angle, 40f32.to_radians()));
    assert_eq!(l[1].range, Some(12.0));
    // A spot with no direction points down -z, as OpenGL's default.
    assert_eq!(l[2].spot.direction(), Some(Vec3::NEG_Z));
    assert!(!l[2].spot.is_cone());
}

#[test]
fn light_model_presets_and_overrides() {
    let f = ok("[light_model]\npreset = \"textbook\"\n");
    assert_eq!(f.options.light_model, LightModel::TEXTBOOK);
    let f = ok(r#"
[light_model]
preset = "opengl"
ambient = [0.1, 0.2, 0.3]
local_viewer = true
two_sided = true
specular = "phong"
ambient_attenuated = false
specular_needs_lit = false
shininess_zero_is_one = false
clamp = false
"#);
    let m = f.options.light_model;
    assert_eq!(m.ambient, Color::new(0.1, 0.2, 0.3));
    assert!(m.local_viewer && m.two_sided);
    assert_eq!(m.specular, SpecularModel::Phong);
    assert!(!m.ambient_attenuated && !m.specular_needs_lit && !m.shininess_zero_is_one && !m.clamp);
    let f = ok("[light_model]\nspecular = \"blinn-phong\"\n");
    assert_eq!(f.options.light_model.specular, SpecularModel::BlinnPhong);
}

#[test]
fn materials_default_to_opengl_and_the_back_inherits_the_front() {
    let f = ok(r#"
[materials.plain]

[materials.gold]
color = [0.8, 0.6, 0.2]
ambient = [0.2, 0.15, 0.05]
specular = 0.9
emission = [0, 0, 0.1]
shininess = 64
alpha = 0.5
back = { diffuse = [0, 0, 1] }

[[object]]
mesh = "cube"
material = "plain"

[[object]]
mesh = "cube"
material = "gold"

[[object]]
mesh = "cube"

[[object]]
mesh = "cube"
material = { diffuse = [1, 0, 0], back = { diffuse = [0, 1, 0] } }
"#);
    let o = &f.scene.objects;
    assert_eq!(o[0].materials.front, Material::GL_DEFAULT);
    assert_eq!(o[0].materials.back, Material::GL_DEFAULT);
    assert_eq!(o[2].materials.front, Material::GL_DEFAULT);
    let g = o[1].materials;
    assert_eq!(g.front.diffuse, Color::new(0.8, 0.6, 0.2));
    assert_eq!(g.front.ambient, Color::new(0.2, 0.15, 0.05));
    assert_eq!(g.front.specular, Color::splat(0.9));
    assert_eq!(g.front.emission, Color::new(0.0, 0.0, 0.1));
    assert_eq!((g.front.shininess, g.front.alpha), (64.0, 0.5));
    assert_eq!(g.back.diffuse, Color::new(0.0, 0.0, 1.0));
    assert_eq!(g.back.shininess, 64.0);
    assert_eq!(g.back.ambient, g.front.ambient);
    let i = o[3].materials;
    assert_eq!(i.front.diffuse, Color::new(1.0, 0.0, 0.0));
    assert_eq!(i.front.ambient, Color::splat(0.2));
    assert_eq!(i.back.diffuse, Color::new(0.0, 1.0, 0.0));
}

#[test]
fn procedural_meshes_have_the_documented_triangle_counts() {
    let f = ok(r#"
[[object]]
mesh = "sphere"
slices = 8
stacks = 4
radius = 2

[[object]]
mesh = "icosphere"
level = 2

[[object]]
mesh = "plane"
n = 5
size = 10

[[object]]
mesh = "cube"

[[object]]
mesh = "cylinder"
slices = 7

[[object]]
mesh = "torus"
major_segments = 6
minor_segments = 5
major_radius = 2
minor_radius = 0.5

[[object]]
mesh = "sphere"
"#);
    let counts: Vec<usize> = f
        .scene
        .objects
        .iter()
        .map(|o| o.mesh.triangle_count())
        .collect();
    assert_eq!(counts, [8 * 6, 20 * 16, 50, 12, 28, 60, 32 * 30]);
    let (lo, hi) = f.scene.objects[0].world_bounds().unwrap();
    assert!(close(hi.y, 2.0) && close(lo.y, -2.0));
    let (lo, hi) = f.scene.objects[2].world_bounds().unwrap();
    assert!(close(lo.x, -5.0) && close(hi.z, 5.0));
    for o in &f.scene.objects {
        assert!(o.mesh.validate().is_ok(), "{}", o.name);
        assert!(o.double_sided);
        assert_eq!(o.alpha_mode, AlphaMode::Opaque);
    }
}

#[test]
fn transforms_compose_as_translate_rotate_scale() {
    let f = ok(r#"
[[object]]
mesh = "cube"
translate = [1, 2, 3]
rotate = { axis = [0, 2, 0], angle = 90 }
scale = [2, 3, 4]

[[object]]
mesh = "cube"
euler = [90, 0, 90]
scale = 2

[[object]]
mesh = "cube"
matrix = [[1, 0, 0, 5], [0, 1, 0, 6], [0, 0, 1, 7], [0, 0, 0, 1]]
"#);
    let o = &f.scene.objects;
    let want = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0))
        * Mat4::from_rotation_y(90f32.to_radians())
        * Mat4::from_scale(Vec3::new(2.0, 3.0, 4.0));
    assert!(close_mat(o[0].transform, want));
    // Euler: x first, then y, then z, about the fixed axes.
    let p = o[1].transform.transform_point3(Vec3::Y);
    // Rx(90) takes +y to +z, Rz(90) leaves it; scale 2.
    assert!((p - Vec3::new(0.0, 0.0, 2.0)).length() < 1e-5, "{p}");
    let p = o[1].transform.transform_point3(Vec3::X);
    // Rx leaves +x, Rz(90) takes it to +y.
    assert!((p - Vec3::new(0.0, 2.0, 0.0)).length() < 1e-5, "{p}");
    assert_eq!(
        o[2].transform.transform_point3(Vec3::ZERO),
        Vec3::new(5.0, 6.0, 7.0)
    );
}

#[test]
fn normals_flat_and_averaged() {
    let f = ok(r#"
[[object]]
mesh = "cube"
normals = "flat"

[[object]]
mesh = "cube"
normals = "averaged"
weighting = "angle"

[[object]]
mesh = "cube"
normals = "averaged"
crease_angle = 60

[[object]]
mesh = "cube"
normals = "averaged"
"#);
    let o = &f.scene.objects;
    assert_eq!(o[0].mesh.positions.len(), 36);
    // Averaged across the welded corners, each face weighted by its angle
    // (90 degrees at every corner): every normal is a diagonal.
    let n = o[1].mesh.normals.as_ref().unwrap();
    let d = 1.0 / 3f32.sqrt();
    assert!(
        n.iter()
            .all(|v| close(v.x.abs(), d) && close(v.y.abs(), d) && close(v.z.abs(), d))
    );
    // With a crease angle below 90 degrees the faces stay flat.
    let n = o[2].mesh.normals.as_ref().unwrap();
    assert!(n.iter().all(|v| close(v.abs().max_element(), 1.0)));
    // The lecture's uniform average: every corner normal leans on all three
    // faces, none is a face normal.
    let n = o[3].mesh.normals.as_ref().unwrap();
    assert!(n.iter().all(|v| v.abs().min_element() > 0.2));
}

#[test]
fn object_flags() {
    let f = ok(r#"
[[object]]
name = "glass"
mesh = "cube"
double_sided = false
alpha_mode = "mask"
alpha_cutoff = 0.25

[[object]]
mesh = "cube"
alpha_mode = "blend"
"#);
    let o = &f.scene.objects;
    assert_eq!(o[0].name, "glass");
    assert!(!o[0].double_sided);
    assert_eq!(o[0].alpha_mode, AlphaMode::Mask(0.25));
    assert_eq!(o[1].alpha_mode, AlphaMode::Blend);
}

#[test]
fn render_options() {
    let cases = [
        ("flat", Shading::Flat(FlatSource::Centroid)),
        ("flat-provoking", Shading::Flat(FlatSource::LastVertex)),
        ("flat-first", Shading::Flat(FlatSource::FirstVertex)),
        ("gouraud", Shading::Gouraud),
        ("phong", Shading::Phong),
        ("normals", Shading::Debug(DebugView::Normals)),
        ("depth", Shading::Debug(DebugView::Depth)),
        ("ambient", Shading::Debug(DebugView::Term(Term::Ambient))),
        ("diffuse", Shading::Debug(DebugView::Term(Term::Diffuse))),
        ("specular", Shading::Debug(DebugView::Term(Term::Specular))),
        ("emission", Shading::Debug(DebugView::Term(Term::Emission))),
    ];
    for (name, want) in cases {
        let f = ok(&format!("[render]\nshading = \"{name}\"\n"));
        assert_eq!(f.options.shading, want, "{name}");
    }
    let f = ok(r#"
[render]
size = [320, 200]
encoding = "srgb"
ssaa = 3
background = [0.1, 0.2, 0.3]
culling = "back"
lighting_space = "world"
"#);
    let o = f.options;
    assert_eq!((o.width, o.height, o.ssaa), (320, 200, 3));
    assert_eq!(o.encoding, Encoding::Srgb);
    assert_eq!(o.culling, Culling::Back);
    assert_eq!(o.lighting_space, LightingSpace::World);
    assert_eq!(f.scene.background, Color::new(0.1, 0.2, 0.3));
    for (name, want) in [
        ("per-object", Culling::PerObject),
        ("none", Culling::None),
        ("front", Culling::Front),
    ] {
        let f = ok(&format!("[render]\nculling = \"{name}\"\n"));
        assert_eq!(f.options.culling, want);
    }
}

// ---------------------------------------------------------------- model files

fn unit_triangle() -> Object {
    let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    Object::new("tri", mesh, Default::default()).with_transform(Mat4::from_scale(Vec3::splat(2.0)))
}

#[test]
fn model_files_go_through_the_callback_resolved_against_the_base_dir() {
    let text = r#"
[materials.m]
diffuse = [0, 1, 0]

[[object]]
name = "model"
file = "models/thing.glb"
translate = [0, 0, -1]
material = "m"
double_sided = false
"#;
    let mut seen = Vec::new();
    let mut loader = |p: &Path| -> Result<Vec<Object>, String> {
        seen.push(p.to_path_buf());
        Ok(vec![unit_triangle(), unit_triangle()])
    };
    let f = scene_file::parse(text, Path::new("/scenes/here"), &mut loader).unwrap();
    assert_eq!(seen, [PathBuf::from("/scenes/here/models/thing.glb")]);
    assert_eq!(f.scene.objects.len(), 2);
    let o = &f.scene.objects[0];
    assert_eq!(o.name, "model/tri");
    assert!(!o.double_sided);
    assert_eq!(o.materials.front.diffuse, Color::new(0.0, 1.0, 0.0));
    // The file's transform applies after the model's own.
    assert_eq!(
        o.transform.transform_point3(Vec3::X),
        Vec3::new(2.0, 0.0, -1.0)
    );
    // A mesh without normals gets vertex normals.
    assert!(o.mesh.normals.is_some());
    // Without overrides the model's materials stay.
    let mut loader = |_: &Path| -> Result<Vec<Object>, String> { Ok(vec![unit_triangle()]) };
    let f = scene_file::parse(
        "[[object]]\nfile = \"a.glb\"\n",
        Path::new("."),
        &mut loader,
    )
    .unwrap();
    assert_eq!(f.scene.objects[0].materials.front, Material::GL_DEFAULT);
    assert!(f.scene.objects[0].double_sided);
    assert!(Arc::strong_count(&f.scene.objects[0].mesh) >= 1);
}

#[test]
fn a_refused_or_failed_model_is_an_error_at_its_file_key() {
    let e = bad("[camera]\nfovy = 40\n\n[[object]]\nfile = \"duck.glb\"\n");
    assert_eq!(e.kind, ErrorKind::Model);
    assert_eq!(e.key.as_deref(), Some("object[0].file"));
    assert_eq!(e.line, Some(5));
    assert!(
        e.message.contains("duck.glb") && e.message.contains("not supported"),
        "{e}"
    );
    let mut failing = |_: &Path| -> Result<Vec<Object>, String> { Err("no such file".into()) };
    let e = scene_file::parse(
        "[[object]]\nfile = \"x.gltf\"\n",
        Path::new("."),
        &mut failing,
    )
    .unwrap_err();
    assert!(e.to_string().contains("no such file"), "{e}");
    assert_err(
        "[[object]]\nfile = \"x.glb\"\nslices = 3\n",
        ErrorKind::Value,
        "object[0].slices",
        3,
        "model file",
    );
}

#[test]
fn load_reads_a_file_and_names_it_in_errors() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scene_file_load");
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.toml");
    std::fs::write(&good, "[[object]]\nmesh = \"cube\"\nfile = \"m.glb\"\n").unwrap();
    let e = scene_file::load(&good, &mut refuse_models).unwrap_err();
    assert_eq!(e.file.as_deref(), Some(good.as_path()));
    assert!(
        e.to_string().starts_with(&format!("{}:3:", good.display())),
        "{e}"
    );

    std::fs::write(&good, "[[object]]\nfile = \"m.glb\"\n").unwrap();
    let mut seen = Vec::new();
    let mut loader = |p: &Path| -> Result<Vec<Object>, String> {
        seen.push(p.to_path_buf());
        Ok(vec![unit_triangle()])
    };
    scene_file::load(&good, &mut loader).unwrap();
    assert_eq!(seen, [dir.join("m.glb")]);

    let e = scene_file::load(dir.join("missing.toml"), &mut refuse_models).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(e.to_string().contains("missing.toml"), "{e}");
    let bin = dir.join("binary.toml");
    std::fs::write(&bin, [0x5b, 0xff, 0xfe, 0x5d]).unwrap();
    let e = scene_file::load(&bin, &mut refuse_models).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(e.message.contains("UTF-8"), "{e}");
}

// ---------------------------------------------------------------- errors

#[test]
fn unknown_keys_name_the_key_and_line() {
    assert_err(
        "[camera]\nfovy = 40\nfov = 3\n",
        ErrorKind::UnknownKey,
        "camera.fov",
        3,
        "unknown field `fov`",
    );
    assert_err(
        "[[light]]\nposition = [0, 0, 1]\n\n[[light]]\nposition = [0, 0, 1]\ncolour = 1\n",
        ErrorKind::UnknownKey,
        "light[1].colour",
        6,
        "unknown field",
    );
    assert_err(
        "[materials.red]\ndiffuse = 1\nback = { shine = 3 }\n",
        ErrorKind::UnknownKey,
        "materials.red.back.shine",
        3,
        "unknown field",
    );
    assert_err(
        "[[object]]\nmesh = \"cube\"\nmaterial = { difuse = 1 }\n",
        ErrorKind::UnknownKey,
        "object[0].material.difuse",
        3,
        "unknown field",
    );
    assert_err(
        "lights = []\n",
        ErrorKind::UnknownKey,
        "lights",
        1,
        "unknown field",
    );
}

#[test]
fn wrong_types_name_the_key_and_line() {
    assert_err(
        "[camera]\nfovy = \"wide\"\n",
        ErrorKind::WrongType,
        "camera.fovy",
        2,
        "expected a number",
    );
    assert_err(
        "[render]\nshading = \"phnog\"\n",
        ErrorKind::WrongType,
        "render.shading",
        2,
        "unknown variant",
    );
    assert_err(
        "[render]\nssaa = 2.0\n",
        ErrorKind::WrongType,
        "render.ssaa",
        2,
        "expected an integer",
    );
    assert_err(
        "[materials.a]\ndiffuse = [1, 2]\n",
        ErrorKind::WrongType,
        "materials.a.diffuse",
        2,
        "three numbers",
    );
    assert_err(
        "[[object]]\nmesh = \"cube\"\nmaterial = 3\n",
        ErrorKind::WrongType,
        "object[0].material",
        3,
        "material name",
    );
    assert_err(
        "[[object]]\nmesh = \"cube\"\nrotate = { axis = [0, 1, 0] }\n",
        ErrorKind::WrongType,
        "object[0].rotate",
        3,
        "missing field `angle`",
    );
    assert_err(
        "[light_model]\ntwo_sided = 1\n",
        ErrorKind::WrongType,
        "light_model.two_sided",
        2,
        "invalid type",
    );
}

#[test]
fn out_of_range_values_name_the_key_and_line() {
    let cases: &[(&str, &str, usize)] = &[
        (
            "[materials.a]\nshininess = 129\n",
            "materials.a.shininess",
            2,
        ),
        (
            "[materials.a]\nshininess = -1\n",
            "materials.a.shininess",
            2,
        ),
        ("[materials.a]\nalpha = 1.5\n", "materials.a.alpha", 2),
        (
            "[materials.a]\nback = { shininess = 200 }\n",
            "materials.a.back.shininess",
            2,
        ),
        (
            "[materials.a]\ndiffuse = [1, -1, 0]\n",
            "materials.a.diffuse[1]",
            2,
        ),
        (
            "[materials.a]\nspecular = nan\n",
            "materials.a.specular[0]",
            2,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\ncutoff = 95\n",
            "light[0].cutoff",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\ncutoff = -5\n",
            "light[0].cutoff",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\ncutoff = 30\nexponent = 129\n",
            "light[0].exponent",
            4,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\nouter_cone = 100\n",
            "light[0].outer_cone",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\ninner_cone = 50\nouter_cone = 40\n",
            "light[0].inner_cone",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\nattenuation = [1, -1, 0]\n",
            "light[0].attenuation[1]",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\nattenuation = [0, 0, 0]\n",
            "light[0].attenuation",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\nrange = 0\n",
            "light[0].range",
            3,
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\nintensity = -2\n",
            "light[0].intensity",
            3,
        ),
        (
            "[[light]]\nposition = [0, inf, 0]\n",
            "light[0].position[1]",
            2,
        ),
        (
            "[[light]]\nposition = [0, 1, 0, 1, 5]\n",
            "light[0].position",
            2,
        ),
        (
            "[[light]]\ndirection = [0, 0, 0]\n",
            "light[0].direction",
            2,
        ),
        ("[camera]\nfovy = 180\n", "camera.fovy", 2),
        ("[camera]\nnear = 0\n", "camera.near", 2),
        ("[camera]\nnear = 2\nfar = 1\n", "camera.far", 3),
        ("[camera]\nhalf_height = -1\n", "camera.half_height", 2),
        ("[camera]\naspect = 0\n", "camera.aspect", 2),
        (
            "[camera]\neye = [1, 1, 1]\ntarget = [1, 1, 1]\n",
            "camera.target",
            3,
        ),
        ("[camera]\nup = [0, 0, -1]\n", "camera.up", 2),
        (
            "[camera]\nview_matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,nan],[0,0,0,1]]\n",
            "camera.view_matrix[2][3]",
            2,
        ),
        (
            "[light_model]\nambient = -0.5\n",
            "light_model.ambient[0]",
            2,
        ),
        ("[render]\nssaa = 5\n", "render.ssaa", 2),
        ("[render]\nssaa = 0\n", "render.ssaa", 2),
        ("[render]\nsize = [0, 10]\n", "render.size[0]", 2),
        ("[render]\nsize = [10, 16385]\n", "render.size[1]", 2),
        (
            "[render]\nbackground = [0, 0, 1e39]\n",
            "render.background[2]",
            2,
        ),
        (
            "[[object]]\nmesh = \"sphere\"\nslices = 1000000\n",
            "object[0].slices",
            3,
        ),
        (
            "[[object]]\nmesh = \"sphere\"\nstacks = 1\n",
            "object[0].stacks",
            3,
        ),
        (
            "[[object]]\nmesh = \"sphere\"\nradius = 0\n",
            "object[0].radius",
            3,
        ),
        (
            "[[object]]\nmesh = \"icosphere\"\nlevel = 8\n",
            "object[0].level",
            3,
        ),
        ("[[object]]\nmesh = \"plane\"\nn = -3\n", "object[0].n", 3),
        (
            "[[object]]\nmesh = \"plane\"\nsize = -2\n",
            "object[0].size",
            3,
        ),
        (
            "[[object]]\nmesh = \"cylinder\"\nslices = 2\n",
            "object[0].slices",
            3,
        ),
        (
            "[[object]]\nmesh = \"torus\"\nmajor_segments = 5000\n",
            "object[0].major_segments",
            3,
        ),
        (
            "[[object]]\nmesh = \"torus\"\nminor_radius = nan\n",
            "object[0].minor_radius",
            3,
        ),
        (
            "[[object]]\nmesh = \"cube\"\nscale = [1, 0, 1]\n",
            "object[0].scale[1]",
            3,
        ),
        (
            "[[object]]\nmesh = \"cube\"\ntranslate = [1, 0, -inf]\n",
            "object[0].translate[2]",
            3,
        ),
        (
            "[[object]]\nmesh = \"cube\"\nrotate = { axis = [0, 0, 0], angle = 3 }\n",
            "object[0].rotate.axis",
            3,
        ),
        (
            "[[object]]\nmesh = \"cube\"\nnormals = \"averaged\"\ncrease_angle = 190\n",
            "object[0].crease_angle",
            4,
        ),
        (
            "[[object]]\nmesh = \"cube\"\nalpha_mode = \"mask\"\nalpha_cutoff = 2\n",
            "object[0].alpha_cutoff",
            4,
        ),
    ];
    for &(text, key, line) in cases {
        let e = bad(text);
        assert_eq!(e.kind, ErrorKind::Value, "{text}: {e}");
        assert_eq!(e.key.as_deref(), Some(key), "{text}: {e}");
        assert_eq!(e.line, Some(line), "{text}: {e}");
        assert!(
            e.message.contains("out of range")
                || e.message.contains("zero")
                || e.message.contains("are 0")
                || e.message.contains("found 5")
                || e.message.contains("at the eye")
                || e.message.contains("parallel"),
            "{text}: {e}"
        );
    }
}

#[test]
fn contradictions_and_missing_pieces_are_errors() {
    let cases: &[(&str, &str, usize, &str)] = &[
        (
            "[[light]]\ncolor = 1\n",
            "light[0]",
            1,
            "needs a `position`",
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\n",
            "light[0].direction",
            3,
            "spot axis",
        ),
        (
            "[[light]]\ndirection = [0, -1, 0]\ncutoff = 20\n",
            "light[0].cutoff",
            3,
            "positional",
        ),
        (
            "[[light]]\nposition = [0, 1, 0, 0]\nattenuation = [1, 1, 0]\n",
            "light[0].attenuation",
            3,
            "directional",
        ),
        (
            "[[light]]\nposition = [0, 1, 0, 0]\ndirection = [0, 1, 0]\n",
            "light[0].direction",
            3,
            "not both",
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\nexponent = 3\n",
            "light[0].exponent",
            3,
            "needs a `cutoff`",
        ),
        (
            "[[light]]\nposition = [0, 1, 0]\ncutoff = 20\nouter_cone = 30\n",
            "light[0].outer_cone",
            4,
            "not both",
        ),
        (
            "[camera]\nview_matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\neye = [0, 0, 1]\n",
            "camera.eye",
            3,
            "view_matrix",
        ),
        (
            "[camera]\nprojection_matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\nfovy = 3\n",
            "camera.fovy",
            3,
            "projection_matrix",
        ),
        (
            "[camera]\nfovy = 30\nhalf_height = 3\n",
            "camera.fovy",
            2,
            "perspective",
        ),
        (
            "[camera]\nprojection = \"perspective\"\nhalf_height = 3\n",
            "camera.half_height",
            3,
            "orthographic",
        ),
        ("[[object]]\nslices = 3\n", "object[0]", 1, "needs `mesh"),
        (
            "[[object]]\nmesh = \"cube\"\nfile = \"a.glb\"\n",
            "object[0].file",
            3,
            "not both",
        ),
        (
            "[[object]]\nmesh = \"cube\"\nslices = 3\n",
            "object[0].slices",
            3,
            "no parameters",
        ),
        (
            "[[object]]\nmesh = \"sphere\"\nlevel = 3\n",
            "object[0].level",
            3,
            "slices, stacks, radius",
        ),
        (
            "[[object]]\nmesh = \"cube\"\nmatrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\nscale = 2\n",
            "object[0].scale",
            4,
            "matrix",
        ),
        (
            "[[object]]\nmesh = \"cube\"\nrotate = { axis = [0, 1, 0], angle = 3 }\neuler = [1, 2, 3]\n",
            "object[0].euler",
            4,
            "not both",
        ),
        (
            "[[object]]\nmesh = \"cube\"\nmaterial = \"nope\"\n",
            "object[0].material",
            3,
            "no material named \"nope\"",
        ),
        (
            "[materials.a]\n[[object]]\nmesh = \"cube\"\nmaterial = \"b\"\n",
            "object[0].material",
            4,
            "defined: a",
        ),
        (
            "[[object]]\nmesh = \"cube\"\nweighting = \"area\"\n",
            "object[0].weighting",
            3,
            "averaged",
        ),
        (
            "[[object]]\nmesh = \"cube\"\nalpha_cutoff = 0.5\n",
            "object[0].alpha_cutoff",
            3,
            "mask",
        ),
        (
            "[materials.a]\nback = { back = { alpha = 1 } }\n",
            "materials.a.back.back",
            2,
            "no back",
        ),
    ];
    for &(text, key, line, needle) in cases {
        assert_err(text, ErrorKind::Value, key, line, needle);
    }
}

#[test]
fn syntax_errors_give_the_line() {
    let e = bad("[camera]\nfovy = = 3\n");
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!(e.line, Some(2));
    let e = bad("[camera]\nfovy = 3\n[camera]\n");
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!(e.line, Some(3));
}

#[test]
fn too_many_triangles_are_refused_before_they_are_built() {
    let one = "[[object]]\nmesh = \"sphere\"\nslices = 1024\nstacks = 1024\n";
    // 1024 * 2046 triangles each: the third sphere passes 2^22.
    let e = bad(&one.repeat(3));
    assert_eq!(e.key.as_deref(), Some("object[2]"));
    assert_eq!(e.line, Some(9));
    assert!(e.message.contains("triangles"), "{e}");
    // Model files are counted once loaded.
    let mut big = |_: &Path| -> Result<Vec<Object>, String> {
        let n = scene_file::MAX_TRIANGLES / 2 + 1;
        let mesh = Mesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], [0, 1, 2].repeat(n));
        Ok(vec![Object::new("big", mesh, Default::default())])
    };
    let text = "[[object]]\nfile = \"a.glb\"\n[[object]]\nfile = \"b.glb\"\n";
    let e = scene_file::parse(text, Path::new("."), &mut big).unwrap_err();
    assert_eq!(e.key.as_deref(), Some("object[1]"));
    assert!(e.message.contains("triangles"), "{e}");
}

// ---------------------------------------------------------------- docs and scenes

/// The ```toml blocks of docs/scene-format.md, with their line numbers.
fn doc_blocks() -> Vec<(usize, String)> {
    if !have_workspace_files() {
        return Vec::new();
    }
    let doc = std::fs::read_to_string(workspace().join("docs/scene-format.md"))
        .expect("docs/scene-format.md exists");
    let mut blocks = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in doc.lines().enumerate() {
        match &mut current {
            None if line.trim_start().starts_with("```toml") => {
                current = Some((i + 1, String::new()));
            }
            Some((_, text)) if line.trim_start().starts_with("```") => {
                let text = std::mem::take(text);
                blocks.push((current.take().map_or(0, |c| c.0), text));
            }
            Some((_, text)) => {
                text.push_str(line);
                text.push('\n');
            }
            None => {}
        }
    }
    assert!(current.is_none(), "unterminated ```toml block");
    blocks
}

/// A loader that gives one triangle for any file.
fn fake_loader(_: &Path) -> Result<Vec<Object>, String> {
    Ok(vec![unit_triangle()])
}

#[test]
fn every_example_in_the_format_documentation_parses() {
    if !have_workspace_files() {
        return;
    }
    let blocks = doc_blocks();
    assert!(blocks.len() >= 20, "only {} examples", blocks.len());
    for (line, text) in &blocks {
        let uses_file = text.lines().any(|l| l.trim_start().starts_with("file"));
        let result = if uses_file {
            scene_file::parse(text, Path::new("."), &mut fake_loader)
        } else {
            scene_file::parse(text, Path::new("."), &mut refuse_models)
        };
        if let Err(e) = result {
            panic!("docs/scene-format.md line {line}: {e}\n{text}");
        }
    }
}

fn example_scenes() -> Vec<PathBuf> {
    if !have_workspace_files() {
        return Vec::new();
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(workspace().join("scenes"))
        .expect("scenes/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_example_scene_parses() {
    if !have_workspace_files() {
        return;
    }
    let scenes = example_scenes();
    assert!(scenes.len() >= 3, "{scenes:?}");
    for p in scenes {
        let f = scene_file::load(&p, &mut fake_loader).unwrap_or_else(|e| panic!("{e}"));
        assert!(!f.scene.objects.is_empty(), "{}", p.display());
        assert!(
            !f.scene.lights.is_empty() || !f.scene.camera_lights.is_empty(),
            "{}",
            p.display()
        );
    }
}

#[test]
fn spheres_scene_has_three_lights_and_several_materials() {
    if !have_workspace_files() {
        return;
    }
    let f = scene_file::load(workspace().join("scenes/spheres.toml"), &mut refuse_models).unwrap();
    assert_eq!(f.scene.lights.len() + f.scene.camera_lights.len(), 3);
    let mut diffuse: Vec<[u32; 3]> = f
        .scene
        .objects
        .iter()
        .map(|o| {
            let c = o.materials.front.diffuse;
            [c.r.to_bits(), c.g.to_bits(), c.b.to_bits()]
        })
        .collect();
    diffuse.sort_unstable();
    diffuse.dedup();
    assert!(diffuse.len() >= 3);
}

/// Renders `path` at `width` x `height` with `shading` (or its own).
fn render_small(
    path: &Path,
    width: u32,
    height: u32,
    shading: Option<Shading>,
) -> image::RgbaImage {
    let f = scene_file::load(path, &mut refuse_models).unwrap();
    let mut o = f.options.with_size(width, height);
    o.ssaa = 1;
    if let Some(s) = shading {
        o.shading = s;
    }
    lumen_render::render(&f.scene, &f.camera, &o).unwrap()
}

#[test]
fn example_scenes_render_with_their_objects_in_view() {
    if !have_workspace_files() {
        return;
    }
    for p in example_scenes() {
        let img = render_small(&p, 64, 36, None);
        let bg = *img.get_pixel(0, 0);
        let covered = img.pixels().filter(|&&px| px != bg).count();
        let share = covered as f64 / f64::from(img.width() * img.height());
        assert!(
            share > 0.2,
            "{}: only {share:.2} of the image is not background",
            p.display()
        );
    }
}

#[test]
fn spot_floor_shows_the_spot_that_gouraud_misses() {
    if !have_workspace_files() {
        return;
    }
    let p = workspace().join("scenes/spot-floor.toml");
    let brightest = |img: &image::RgbaImage| img.pixels().map(|px| px.0[0]).max().unwrap_or(0);
    let phong = brightest(&render_small(&p, 80, 60, Some(Shading::Phong)));
    let gouraud = brightest(&render_small(&p, 80, 60, Some(Shading::Gouraud)));
    // Phong lights the spot's disc (a cos^10 falloff from 1 at its centre);
    // Gouraud sees only the ambient 0.1 * 0.7 at the vertices around it.
    assert!(phong > 180, "phong {phong}");
    assert!(gouraud < 40, "gouraud {gouraud}");
}

// ---------------------------------------------------------------- never panic

/// Tokens that mutations splice into the example files: numbers at and
/// beyond every range's edge, wrong types, TOML syntax.
const TOKENS: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "3",
    "4",
    "5",
    "90",
    "91",
    "128",
    "129",
    "180",
    "1e39",
    "-1e39",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "1024",
    "1025",
    "16384",
    "16385",
    "99999999999",
    "-99999999999",
    "\"sphere\"",
    "\"torus\"",
    "\"plane\"",
    "\"file.glb\"",
    "\"x\"",
    "true",
    "false",
    "[",
    "]",
    "[0, 0, 0]",
    "[1, 2, 3, 4]",
    "[[",
    "]]",
    "{",
    "}",
    "=",
    ",",
    ".",
    "\n",
    "#",
    "\"",
    "'",
    "[[object]]",
    "[[light]]",
    "[camera]",
    "[render]",
    "[materials.a]",
    "back",
    "material",
    "mesh",
    "slices",
    "level",
    "cutoff",
    "position",
    "direction",
    "matrix",
    "scale",
    "1979-05-27",
    "{ a = 1 }",
    "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]",
];

fn corpus() -> Vec<String> {
    let mut texts: Vec<String> = example_scenes()
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    texts.extend(doc_blocks().into_iter().map(|b| b.1));
    if texts.is_empty() {
        // Packaged alone: a small scene of every section instead.
        texts.push(
            "[camera]\neye = [0, 0, 4]\n[[light]]\nposition = [1, 1, 1, 0]\n\
             [materials.m]\ndiffuse = [0.8, 0.2, 0.2]\n[[object]]\nmesh = \"sphere\"\n\
             material = \"m\"\n[render]\nsize = [8, 8]\n"
                .into(),
        );
    }
    texts
}

fn check_no_panic(text: &str) {
    let lines = text.lines().count().max(1);
    let mut loader = |_: &Path| -> Result<Vec<Object>, String> { Ok(vec![unit_triangle()]) };
    match scene_file::parse(text, Path::new("."), &mut loader) {
        Ok(f) => {
            assert!(f.options.width >= 1 && f.options.width <= lumen_render::MAX_SIZE);
            assert!(f.scene.triangle_count() <= scene_file::MAX_TRIANGLES);
        }
        Err(e) => {
            assert!(!e.message.is_empty());
            if let Some(l) = e.line {
                // A span may point one past the last line.
                assert!(l >= 1 && l <= lines + 1, "line {l} of {lines}: {e}");
            }
            let _ = e.to_string();
        }
    }
}

#[test]
fn regressions_do_not_panic() {
    for text in [
        "a = [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[",
        "[camera\n",
        "\u{feff}[render]\nsize = [1, 1]\n",
        "[render]\nsize = [1, 1, 1]\n",
        "[[object]]\nmesh = \"sphere\"\nslices = -9223372036854775808\n",
        "light = 3\n",
        "materials = []\n",
        "[materials]\n\"\" = {}\n[[object]]\nmesh=\"cube\"\nmaterial=\"\"\n",
        "[[object]]\nfile = \"\"\n",
        "[[light]]\nposition = []\n",
        "[camera]\nfar = -inf\nnear = 1\n",
        "[camera]\nnear = 1e30\n",
        "[camera]\neye = [1e38, 1e38, 1e38]\ntarget = [-1e38, -1e38, -1e38]\n",
        "[[object]]\nmesh = \"cube\"\nmatrix = [[1e38,1e38,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n",
        "[[object]]\nmesh = \"cube\"\nrotate = { axis = [1e-45, 0, 0], angle = 1 }\n",
        "[[object]]\nmesh = \"cube\"\nrotate = { axis = [1e38, 1e38, 1e38], angle = 1 }\n",
    ] {
        check_no_panic(text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Arbitrary text never makes the parser panic.
    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        check_no_panic(&text);
    }

    /// Arbitrary TOML-shaped text (keys of the format, values at the edges)
    /// never panics.
    #[test]
    fn random_token_soup_never_panics(tokens in prop::collection::vec(0..TOKENS.len(), 0..60)) {
        let text: String = tokens.iter().map(|&i| TOKENS[i]).collect::<Vec<_>>().join(" ");
        check_no_panic(&text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    /// Random edits of the example scenes and documentation examples (a
    /// span replaced by a token) never panic.
    #[test]
    fn mutated_examples_never_panic(
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec(
            (any::<prop::sample::Index>(), 0usize..12, 0..TOKENS.len()),
            1..4,
        ),
    ) {
        let corpus = corpus();
        let mut text = corpus[which.index(corpus.len())].clone();
        for (at, len, tok) in edits {
            let mut start = at.index(text.len() + 1);
            while !text.is_char_boundary(start) {
                start -= 1;
            }
            let mut end = (start + len).min(text.len());
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text.replace_range(start..end, TOKENS[tok]);
        }
        check_no_panic(&text);
    }

    /// Shininess is accepted exactly on [0, 128].
    #[test]
    fn shininess_range_is_exactly_0_to_128(s in -1000.0f64..1000.0) {
        let text = format!("[materials.a]\nshininess = {s:?}\n[[object]]\nmesh = \"cube\"\nmaterial = \"a\"\n");
        let r = scene_file::parse(&text, Path::new("."), &mut refuse_models);
        if (0.0..=128.0).contains(&s) {
            let f = r.unwrap();
            prop_assert_eq!(f.scene.objects[0].materials.front.shininess, s as f32);
        } else {
            let e = r.unwrap_err();
            prop_assert_eq!(e.key.as_deref(), Some("materials.a.shininess"));
            prop_assert_eq!(e.line, Some(2));
        }
    }

    /// A spot cutoff is accepted exactly on [0, 90] and at 180.
    #[test]
    fn cutoff_range_is_0_to_90_or_180(c in prop_oneof![-200.0f64..200.0, Just(180.0), Just(90.0), Just(0.0)]) {
        let text = format!("[[light]]\nposition = [0, 1, 0]\ncutoff = {c:?}\n");
        let r = scene_file::parse(&text, Path::new("."), &mut refuse_models);
        prop_assert_eq!(r.is_ok(), (0.0..=90.0).contains(&c) || c == 180.0);
    }

    /// The light's colour keys: `color` sets diffuse and specular unless
    /// they are given.
    #[test]
    fn color_shorthand(c in 0.0f64..4.0, d in prop::option::of(0.0f64..4.0), s in prop::option::of(0.0f64..4.0)) {
        let mut text = format!("[[light]]\nposition = [1, 2, 3]\ncolor = {c:?}\n");
        if let Some(d) = d { text += &format!("diffuse = {d:?}\n"); }
        if let Some(s) = s { text += &format!("specular = {s:?}\n"); }
        let l = ok(&text).scene.lights[0];
        prop_assert_eq!(l.diffuse, Color::splat(d.unwrap_or(c) as f32));
        prop_assert_eq!(l.specular, Color::splat(s.unwrap_or(c) as f32));
        prop_assert_eq!(l.ambient, Color::BLACK);
    }
}
