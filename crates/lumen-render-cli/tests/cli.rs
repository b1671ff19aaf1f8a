//! The `lumen` binary on good and bad inputs: what it writes, what it
//! prints, its exit status, and what it refuses to do.

use std::path::Path;
use std::process::{Command, Output};

const LUMEN: &str = env!("CARGO_BIN_EXE_lumen");

fn lumen(cwd: &Path, args: &[&str]) -> Output {
    Command::new(LUMEN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the lumen binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure: non-zero exit, a one-line-per-problem message starting with
/// `lumen: error:`, and never a panic trace.
fn assert_fails(o: &Output) -> String {
    let err = stderr(o);
    assert!(!o.status.success(), "expected failure, stderr: {err}");
    assert!(err.contains("lumen: error:"), "stderr: {err}");
    assert!(!err.contains("panicked"), "stderr: {err}");
    assert!(!err.contains("RUST_BACKTRACE"), "stderr: {err}");
    err
}

fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "status {:?}\nstdout: {}\nstderr: {}",
        o.status,
        stdout(o),
        stderr(o)
    );
}

const SCENE: &str = r#"
[camera]
eye = [0, 0, 4]
fovy = 40

[[light]]
position = [-3, 3, 3, 1]
color = [1, 1, 1]

[materials.red]
diffuse = [0.8, 0.1, 0.1]
specular = 1
shininess = 50

[[object]]
mesh = "sphere"
slices = 24
stacks = 12
material = "red"

[render]
size = [64, 48]
shading = "gouraud"
"#;

/// One triangle (no normals, materials or lights), as a glTF with a data URI.
const TRIANGLE_GLTF: &str = r#"{
  "asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "buffers": [{"byteLength": 36,
    "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
}"#;

fn dir_with_scene() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), SCENE).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn no_arguments_writes_the_demo_in_the_current_directory() {
    let dir = tempfile::tempdir().unwrap();
    let o = lumen(dir.path(), &[]);
    assert_ok(&o);
    let path = dir.path().join("lumen-demo.png");
    let img = image::open(&path).expect("a PNG").to_rgba8();
    assert!(
        img.width() >= 600 && img.height() >= 600,
        "{:?}",
        img.dimensions()
    );
    // It says where it wrote it.
    assert!(stdout(&o).contains("lumen-demo.png"), "{}", stdout(&o));
    assert_eq!(entries(dir.path()), ["lumen-demo.png"]);
}

#[test]
fn quiet_prints_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = lumen(dir.path(), &["--quiet"]);
    assert_ok(&o);
    assert!(stdout(&o).is_empty() && stderr(&o).is_empty());
    assert!(dir.path().join("lumen-demo.png").is_file());
}

#[test]
fn render_a_scene_file_at_its_size() {
    let dir = dir_with_scene();
    let o = lumen(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert_ok(&o);
    let img = image::open(dir.path().join("out.png")).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (64, 48));
    // The red sphere is in the middle, lit.
    let c = img.get_pixel(32, 24).0;
    assert!(c[0] > 60 && c[0] > c[1], "{c:?}");
    assert!(stdout(&o).contains("out.png"));
}

#[test]
fn command_line_flags_override_the_scene_file() {
    let dir = dir_with_scene();
    let render = |extra: &[&str], out: &str| {
        let mut args = vec!["render", "scene.toml", "-o", out, "--quiet"];
        args.extend_from_slice(extra);
        let o = lumen(dir.path(), &args);
        assert_ok(&o);
        image::open(dir.path().join(out)).unwrap().to_rgba8()
    };
    let img = render(
        &[
            "--size",
            "40x30",
            "--shading",
            "flat",
            "--ssaa",
            "2",
            "--light-model",
            "textbook",
            "--threads",
            "1",
        ],
        "a.png",
    );
    assert_eq!(img.dimensions(), (40, 30));
    let linear = render(&["--size", "40x30", "--linear"], "lin.png");
    let srgb = render(&["--size", "40x30", "--srgb"], "srgb.png");
    // sRGB encoding brightens mid-tones.
    let (l, s) = (linear.get_pixel(20, 15).0[0], srgb.get_pixel(20, 15).0[0]);
    assert!(s > l, "sRGB {s} vs linear {l}");
    let normals = render(&["--size", "40x30", "--shading", "normals"], "n.png");
    // The normal at the sphere's centre faces the camera: blue 0.5 + 0.5 z.
    assert!(normals.get_pixel(20, 15).0[2] > 200);
}

#[test]
fn bad_toml_names_the_file_and_the_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[render]\nsize = [64, 48\n").unwrap();
    let err = assert_fails(&lumen(dir.path(), &["render", "bad.toml", "-o", "out.png"]));
    assert!(err.contains("bad.toml:"), "{err}");
    assert!(
        err.contains("bad.toml:2:") || err.contains("bad.toml:3:"),
        "{err}"
    );
    std::fs::write(
        dir.path().join("typo.toml"),
        "[render]\nshadng = \"phong\"\n",
    )
    .unwrap();
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "typo.toml", "-o", "out.png"],
    ));
    assert!(err.contains("typo.toml:2:"), "{err}");
    assert!(err.contains("shadng"), "{err}");
    assert!(!dir.path().join("out.png").exists());
}

#[test]
fn a_missing_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    for input in ["nope.toml", "nope.glb"] {
        let err = assert_fails(&lumen(dir.path(), &["render", input, "-o", "out.png"]));
        assert!(err.contains(input), "{err}");
        let err = assert_fails(&lumen(dir.path(), &["info", input]));
        assert!(err.contains(input), "{err}");
    }
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "model.xyz", "-o", "out.png"],
    ));
    assert!(err.contains("model.xyz") && err.contains(".toml"), "{err}");
    // Outputs are PNG files, named so.
    std::fs::write(dir.path().join("scene.toml"), SCENE).unwrap();
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "scene.toml", "-o", "out.jpg"],
    ));
    assert!(err.contains("out.jpg") && err.contains("PNG"), "{err}");
    assert!(!dir.path().join("out.jpg").exists());
}

#[test]
fn absurd_sizes_are_refused_before_allocating() {
    let dir = dir_with_scene();
    for size in ["100000x10", "0x10", "10x16385"] {
        let o = lumen(
            dir.path(),
            &["render", "scene.toml", "-o", "out.png", "--size", size],
        );
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(
            err.contains("16384") || err.contains("out of range"),
            "{err}"
        );
        assert!(!err.contains("panicked"));
    }
    // In range, but the supersampled buffer would be 65536 pixels a side:
    // refused at once, with the reason.
    let start = std::time::Instant::now();
    let err = assert_fails(&lumen(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--size",
            "16384x16384",
            "--ssaa",
            "4",
        ],
    ));
    assert!(
        err.contains("scene.toml") && err.contains("65536x65536"),
        "{err}"
    );
    assert!(start.elapsed().as_secs() < 20);
    assert!(!dir.path().join("out.png").exists());
    // A scene file asking for an absurd size is refused with its line.
    std::fs::write(
        dir.path().join("huge.toml"),
        SCENE.replace("size = [64, 48]", "size = [100000, 48]"),
    )
    .unwrap();
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "huge.toml", "-o", "out.png"],
    ));
    assert!(err.contains("huge.toml"), "{err}");
}

#[test]
fn the_output_may_not_be_the_input() {
    let dir = dir_with_scene();
    for out in ["scene.toml", "./scene.toml"] {
        let err = assert_fails(&lumen(dir.path(), &["render", "scene.toml", "-o", out]));
        assert!(err.contains("scene.toml") && err.contains("input"), "{err}");
    }
    assert_eq!(
        std::fs::read_to_string(dir.path().join("scene.toml")).unwrap(),
        SCENE
    );
    // Nor a model file the scene loads.
    std::fs::write(dir.path().join("tri.gltf"), TRIANGLE_GLTF).unwrap();
    std::fs::write(
        dir.path().join("uses-model.toml"),
        "[[object]]\nfile = \"tri.gltf\"\n",
    )
    .unwrap();
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "uses-model.toml", "-o", "tri.gltf"],
    ));
    assert!(err.contains("tri.gltf"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("tri.gltf")).unwrap(),
        TRIANGLE_GLTF
    );
}

#[test]
fn a_failed_render_leaves_the_old_output_untouched() {
    let dir = dir_with_scene();
    std::fs::write(dir.path().join("out.png"), b"previous").unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[[light]]\ncutoff = 400\n").unwrap();
    let err = assert_fails(&lumen(dir.path(), &["render", "bad.toml", "-o", "out.png"]));
    assert!(err.contains("bad.toml"), "{err}");
    assert_eq!(
        std::fs::read(dir.path().join("out.png")).unwrap(),
        b"previous"
    );
    // An output in a missing directory fails without leaving anything.
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "scene.toml", "-o", "missing/out.png"],
    ));
    assert!(err.contains("missing/out.png"), "{err}");
    // No temporary file is left behind.
    assert_eq!(entries(dir.path()), ["bad.toml", "out.png", "scene.toml"]);
    // A good render replaces it whole.
    assert_ok(&lumen(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png"],
    ));
    assert!(image::open(dir.path().join("out.png")).is_ok());
    assert_eq!(entries(dir.path()), ["bad.toml", "out.png", "scene.toml"]);
}

#[test]
fn a_gltf_model_gets_the_default_rig_and_srgb_output() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tri.gltf"), TRIANGLE_GLTF).unwrap();
    let o = lumen(
        dir.path(),
        &["render", "tri.gltf", "-o", "tri.png", "--size", "48x32"],
    );
    assert_ok(&o);
    assert!(stderr(&o).contains("default"), "{}", stderr(&o));
    let img = image::open(dir.path().join("tri.png")).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (48, 32));
    assert!(
        img.pixels().any(|p| p.0[0] > 50),
        "the triangle is drawn and lit"
    );
    let err = assert_fails(&lumen(
        dir.path(),
        &["render", "tri.gltf", "-o", "x.png", "--camera", "3"],
    ));
    assert!(err.contains("tri.gltf") && err.contains("camera"), "{err}");
    // A broken model is an error naming it.
    std::fs::write(dir.path().join("broken.glb"), b"glTF\x02\0\0\0").unwrap();
    let err = assert_fails(&lumen(dir.path(), &["render", "broken.glb", "-o", "x.png"]));
    assert!(err.contains("broken.glb"), "{err}");
}

#[test]
fn info_describes_scene_files_and_models() {
    let dir = dir_with_scene();
    std::fs::write(dir.path().join("tri.gltf"), TRIANGLE_GLTF).unwrap();
    let o = lumen(dir.path(), &["info", "scene.toml"]);
    assert_ok(&o);
    let out = stdout(&o);
    assert!(
        out.contains("scene.toml") && out.contains("triangles: 528"),
        "{out}"
    );
    assert!(out.contains("1 point"), "{out}");
    let o = lumen(dir.path(), &["info", "tri.gltf"]);
    assert_ok(&o);
    assert!(stdout(&o).contains("tri.gltf"), "{}", stdout(&o));
}

#[test]
fn gallery_writes_every_figure_and_an_index() {
    let dir = tempfile::tempdir().unwrap();
    let o = lumen(
        dir.path(),
        &[
            "gallery", "-o", "g", "--size", "32", "--ssaa", "1", "--quiet",
        ],
    );
    assert_ok(&o);
    assert!(stdout(&o).is_empty());
    let files = entries(&dir.path().join("g"));
    // 19 figures and the index.
    assert_eq!(files.len(), 20, "{files:?}");
    let index = std::fs::read_to_string(dir.path().join("g/README.md")).unwrap();
    for f in files.iter().filter(|f| f.ends_with(".png")) {
        assert!(index.contains(f.as_str()), "{f} is not in the index");
        assert!(image::open(dir.path().join("g").join(f)).is_ok());
    }
    // A file in the way of the directory is an error naming it.
    std::fs::write(dir.path().join("file"), b"x").unwrap();
    let err = assert_fails(&lumen(dir.path(), &["gallery", "-o", "file"]));
    assert!(err.contains("file"), "{err}");
    // Absurd panel sizes are refused by the argument parser.
    let o = lumen(dir.path(), &["gallery", "-o", "g2", "--size", "100000"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("4096"), "{}", stderr(&o));
}

/// The triangle with a material whose occlusion texture (a 1 x 1 PNG) the
/// Phong mapping ignores.
const OCCLUDED_TRIANGLE_GLTF: &str = r#"{
  "asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
  "materials": [{"occlusionTexture": {"index": 0}}],
  "textures": [{"source": 0}],
  "images": [{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR4nGP4////fwAJ+wP9KobjigAAAABJRU5ErkJggg=="}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "buffers": [{"byteLength": 36,
    "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
}"#;

/// The warning about textures the Phong mapping ignores names the Phong
/// model, and is shown only when rendering with it (the default
/// metallic-roughness model applies them), from the command line or a
/// scene file's `[render]` section.
#[test]
fn ignored_texture_warnings_follow_the_material_model() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("occ.gltf"), OCCLUDED_TRIANGLE_GLTF).unwrap();
    let render = |extra: &[&str]| {
        let mut args = vec!["render", "occ.gltf", "-o", "occ.png", "--size", "32x24"];
        args.extend_from_slice(extra);
        let o = lumen(dir.path(), &args);
        assert_ok(&o);
        stderr(&o)
    };
    let pbr = render(&[]);
    assert!(!pbr.contains("occlusion"), "{pbr}");
    let phong = render(&["--material-model", "phong"]);
    assert!(
        phong.contains("occ.gltf")
            && phong.contains("occlusion textures, which the Phong material model ignores"),
        "{phong}"
    );
    assert_eq!(phong.matches("occlusion").count(), 1, "{phong}");
    for (model, shown) in [("phong", true), ("pbr", false)] {
        std::fs::write(
            dir.path().join("s.toml"),
            format!("[render]\nmaterial_model = \"{model}\"\n\n[[object]]\nfile = \"occ.gltf\"\n"),
        )
        .unwrap();
        let o = lumen(
            dir.path(),
            &["render", "s.toml", "-o", "s.png", "--size", "32x24"],
        );
        assert_ok(&o);
        assert_eq!(
            stderr(&o).contains("Phong material model ignores"),
            shown,
            "{}",
            stderr(&o)
        );
    }
}
