//! OpenGL fixed-function conformance, measured against Mesa (issue 6).
//!
//! Every case is a glref mesh and scene file. glref (OpenGL 2.1 on Mesa's
//! llvmpipe, `shared/glref`) renders it; lumen renders the same files, read
//! with `lumen_suite::glscene`; the two PNGs are compared pixel by pixel.
//! The bar (issue 12, `lumen_suite::glcompare::check_bar`, shared with the
//! differential fuzzer `tests/gl_fuzz.rs`):
//!
//! - coverage identical: 0 pixels covered by only one renderer; a pixel won
//!   by another surface (visibility) differs by more than 1 level and is
//!   refused by the next two rules;
//! - flat and smooth (`LightModel::OPENGL` with `FlatSource::LastVertex` or
//!   Gouraud): at least 99.99% of the pixels identical, none off by more
//!   than 1 level of 255;
//! - phong (glref's per-fragment GLSL evaluation of the same equation
//!   against lumen's Phong strategy): at least 99.9% identical, none off by
//!   more than 1 level.
//!
//! Coverage is measured exactly: each scene is drawn a second time with
//! another clear colour, and a pixel is covered when it differs from the
//! clear colour in either image.
//!
//! Each case prints pixels compared, % identical, max difference and PSNR
//! (`cargo test --test gl_conformance -- --nocapture`); the table is also
//! written to `target/gl-conformance/<test>.md`, and a failing case leaves
//! its scene, mesh, two images and a difference heat-map there (every case
//! does with `LUMEN_GL_KEEP=1`).
//!
//! Besides the built-in cases, the scenes of `shared/glref/scenes` run (at
//! 480x270; fill8 and bench1m also at their own 1920x1080), and
//! every `NAME.scene` in `tests/gl_cases` and in the directory named by
//! `$LUMEN_GL_CASES` runs with `NAME.mesh` or the mesh named by a
//! `# mesh: FILE` comment line.
//!
//! Without glref (`target/glref/glref`, or `$LUMEN_GLREF`) or without
//! `../shared` the glref comparisons skip with a message, or fail with
//! `LUMEN_REQUIRE_GLREF=1` (which `.ci/run` sets). The reader and
//! writer tests run everywhere.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use lumen_render::math::{Mesh, Vec3};
use lumen_suite::glcompare::{check_bar, other_clear, skip};
use lumen_suite::glscene::{
    Comparison, GlCull, GlLight, GlMaterial, GlProjection, GlScene, GlShade, GlView, Glref,
    LumenSetup, MAX_LIGHTS, coverage, heatmap, load_mesh, mesh_comment, parse_mesh, rgb_of_rgb,
    rgb_of_rgba, write_mesh,
};
use lumen_suite::shared_dir;
use proptest::prelude::*;
use rayon::prelude::*;

// ---------------------------------------------------------------------------
// The environment: glref, shared/, a work directory, generated meshes.

struct Env {
    glref: Glref,
    shared: PathBuf,
    work: tempfile::TempDir,
    meshes: Mutex<HashMap<String, PathBuf>>,
    out: PathBuf,
}

/// Cases that meet the bar of issue 6 but not yet issue 12's tightened bar
/// (coverage identical; flat and smooth 99.99 %, Phong 99.9 %, max 1).
/// Like Mesa's expected-failure lists, each is still run and reported on
/// every run; it does not fail the test, every other case does, and a
/// listed case that passes is reported so that the list is shortened.
/// Empty since session 10: the last five (per-vertex arithmetic, the
/// spheres' visibility at 1920x1080, their Phong) all meet the bar after
/// the classes of `tests/gl_cases` were fixed, the last by Phong's
/// varyings on llvmpipe's planes and GLSL's `normalize`.
const KNOWN_OPEN: [&str; 0] = [];

/// The environment, or `None` after printing why the comparison is skipped.
fn env(test: &str) -> Option<Env> {
    let glref = match Glref::locate() {
        Ok(g) => g,
        Err(why) => {
            skip(test, &why);
            return None;
        }
    };
    let Some(shared) = shared_dir() else {
        skip(
            test,
            "../shared (glref's scenes, mkmesh.py, glTF assets) is absent",
        );
        return None;
    };
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/gl-conformance");
    std::fs::create_dir_all(&out).expect("create target/gl-conformance");
    Some(Env {
        glref,
        shared,
        work: tempfile::tempdir().expect("temp dir"),
        meshes: Mutex::new(HashMap::new()),
        out,
    })
}

/// Where a case's mesh comes from.
#[derive(Clone, Copy, Debug)]
enum MeshSpec {
    /// `mkmesh.py ARGS... OUT` (uvsphere, icosphere, plane).
    Mkmesh(&'static [&'static str]),
    /// `mkmesh.py gltf shared/assets/gltf/PATH OUT`.
    Gltf(&'static str),
    /// The open bowl of glref's `check.sh`: `uvsphere 48 32` without the
    /// triangles that reach above `y = 0.45`.
    Bowl,
    /// A mesh built here.
    Custom(&'static str, fn() -> Mesh),
}

impl Env {
    fn mkmesh(&self, args: &[&str], out: &Path) {
        let script = self.shared.join("glref/mkmesh.py");
        let output = Command::new("python3")
            .arg(&script)
            .args(args)
            .arg(out)
            .output()
            .expect("run python3 (glref's build.sh installs it with numpy and pygltflib)");
        assert!(
            output.status.success(),
            "mkmesh.py {args:?} failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }

    /// The path of the mesh file, generated once per test.
    fn mesh(&self, spec: MeshSpec) -> PathBuf {
        let key = match spec {
            MeshSpec::Mkmesh(a) => a.join("_"),
            MeshSpec::Gltf(p) => format!("gltf_{}", p.replace(['/', '.'], "_")),
            MeshSpec::Bowl => "bowl".to_owned(),
            MeshSpec::Custom(name, _) => format!("custom_{name}"),
        };
        let mut cache = self.meshes.lock().expect("mesh cache");
        if let Some(p) = cache.get(&key) {
            return p.clone();
        }
        let mut path = self.work.path().join(format!("{key}.mesh"));
        if let MeshSpec::Gltf(_) = spec {
            // Converted glTF models are kept between runs (the converter
            // takes seconds on the large ones).
            let dir = self.out.join("meshes");
            std::fs::create_dir_all(&dir).expect("create target/gl-conformance/meshes");
            path = dir.join(format!("{key}.mesh"));
            if path.is_file() {
                cache.insert(key, path.clone());
                return path;
            }
        }
        match spec {
            MeshSpec::Mkmesh(a) => self.mkmesh(a, &path),
            MeshSpec::Gltf(p) => {
                let src = self.shared.join("assets/gltf").join(p);
                let part = path.with_extension("mesh.part");
                self.mkmesh(&["gltf", src.to_str().expect("utf-8 path")], &part);
                std::fs::rename(&part, &path).expect("rename the converted mesh");
            }
            MeshSpec::Bowl => {
                let sphere = self.work.path().join("bowl_source.mesh");
                self.mkmesh(&["uvsphere", "48", "32"], &sphere);
                let mut m = load_mesh(&sphere).expect("read mkmesh's sphere");
                let keep: Vec<u32> = m
                    .indices
                    .chunks_exact(3)
                    .filter(|t| t.iter().all(|&i| m.positions[i as usize].y <= 0.45))
                    .flatten()
                    .copied()
                    .collect();
                m.indices = keep;
                std::fs::write(&path, write_mesh(&m)).expect("write bowl");
            }
            MeshSpec::Custom(_, build) => {
                std::fs::write(&path, write_mesh(&build())).expect("write custom mesh");
            }
        }
        cache.insert(key, path.clone());
        path
    }
}

// ---------------------------------------------------------------------------
// Comparing one scene.

/// The outcome of one case.
struct CaseResult {
    name: String,
    shade: GlShade,
    cmp: Comparison,
    coverage_diff: u64,
    notes: Vec<String>,
    failure: Option<String>,
}

/// Renders `scene` + `mesh` (with glref's `-D` `overrides`) with glref and
/// with lumen, twice (the second time with another clear colour), and
/// compares.
fn compare_files(
    env: &Env,
    name: &str,
    scene: &Path,
    mesh: &Path,
    overrides: &[&str],
) -> CaseResult {
    compare_files_with(env, name, scene, mesh, overrides, &|_| {}, true)
}

/// [`compare_files`] with lumen's setup changed by `tweak` (to check that
/// the bar catches a wrong setting); `save_failures` writes the files of a
/// failing case to `target/gl-conformance`.
fn compare_files_with(
    env: &Env,
    name: &str,
    scene: &Path,
    mesh: &Path,
    overrides: &[&str],
    tweak: &dyn Fn(&mut LumenSetup),
    save_failures: bool,
) -> CaseResult {
    let fail = |shade, why: String| CaseResult {
        name: name.to_owned(),
        shade,
        cmp: Comparison::default(),
        coverage_diff: 0,
        notes: Vec::new(),
        failure: Some(why),
    };
    let gl = match GlScene::load(scene, overrides) {
        Ok(s) => s,
        Err(e) => return fail(GlShade::Smooth, format!("lumen's reader: {e}")),
    };
    let alt = other_clear(gl.clear);
    let alt_line = format!("clear {} {} {}", alt[0], alt[1], alt[2]);
    let mut overrides2: Vec<&str> = overrides.to_vec();
    overrides2.push(&alt_line);
    let gl2 = match GlScene::load(scene, &overrides2) {
        Ok(s) => s,
        Err(e) => return fail(gl.shade, format!("lumen's reader: {e}")),
    };
    let m = match load_mesh(mesh) {
        Ok(m) => m,
        Err(e) => return fail(gl.shade, format!("lumen's mesh reader: {e}")),
    };
    let dir = env.work.path();
    let run_glref = |suffix: &str, ov: &[&str]| {
        env.glref
            .render(scene, mesh, &dir.join(format!("{name}{suffix}.png")), ov)
    };
    let (g1, g2) = match (
        run_glref("-glref", overrides),
        run_glref("-glref2", &overrides2),
    ) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return fail(gl.shade, e),
    };
    let mut setup = gl.to_lumen(&m);
    let mut setup2 = gl2.to_lumen(&m);
    tweak(&mut setup);
    tweak(&mut setup2);
    let (l1, l2) = match (setup.render(), setup2.render()) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return fail(gl.shade, format!("lumen: {e}")),
    };
    let cmp = match Comparison::new(&l1, &g1) {
        Ok(c) => c,
        Err(e) => return fail(gl.shade, e),
    };
    let q = |c: [f32; 4]| [c[0], c[1], c[2]].map(lumen_render::math::quantize);
    let cov_gl = coverage(
        &rgb_of_rgb(&g1),
        q(gl.clear),
        &rgb_of_rgb(&g2),
        q(gl2.clear),
    );
    let cov_lu = coverage(
        &rgb_of_rgba(&l1),
        q(gl.clear),
        &rgb_of_rgba(&l2),
        q(gl2.clear),
    );
    let cov_diff: Vec<bool> = match (cov_gl, cov_lu) {
        (Some(a), Some(b)) => a.iter().zip(&b).map(|(x, y)| x != y).collect(),
        _ => return fail(gl.shade, "image sizes differ".to_owned()),
    };
    let coverage_diff = cov_diff.iter().filter(|&&d| d).count() as u64;
    let failure = check_bar(gl.shade, &cmp, coverage_diff);
    // `LUMEN_GL_KEEP=1` keeps every case's files, for inspection with
    // glref's verify_pixel.py.
    if (save_failures && failure.is_some()) || std::env::var_os("LUMEN_GL_KEEP").is_some() {
        for (from, ext) in [(scene, "scene"), (mesh, "mesh")] {
            let _ = std::fs::copy(from, env.out.join(format!("{name}.{ext}")));
        }
        let save = |what: &str, r: image::ImageResult<()>| {
            if let Err(e) = r {
                println!("{name}: cannot write the {what}: {e}");
            }
        };
        save(
            "heat-map",
            heatmap(&l1, &g1, &cov_diff).save(env.out.join(format!("{name}-diff.png"))),
        );
        save(
            "lumen image",
            l1.save(env.out.join(format!("{name}-lumen.png"))),
        );
        save(
            "glref image",
            g1.save(env.out.join(format!("{name}-glref.png"))),
        );
    }
    CaseResult {
        name: name.to_owned(),
        shade: gl.shade,
        cmp,
        coverage_diff,
        notes: setup.notes,
        failure,
    }
}

/// Prints the table, writes it to `target/gl-conformance/<test>.md`, and
/// fails listing the cases that miss the bar.
fn report(env: &Env, test: &str, mut results: Vec<CaseResult>) {
    results.sort_by(|a, b| a.name.cmp(&b.name));
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| case | shade | pixels | identical % | max diff | PSNR dB | coverage diff | result |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for r in &results {
        let psnr = r.cmp.psnr();
        let psnr = if psnr.is_infinite() {
            "inf".to_owned()
        } else {
            format!("{psnr:.1}")
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {:.4} | {} | {} | {} | {} |",
            r.name,
            r.shade.keyword(),
            r.cmp.pixels,
            r.cmp.identical_percent(),
            r.cmp.max_diff,
            psnr,
            r.coverage_diff,
            match &r.failure {
                None => "ok".to_owned(),
                Some(why) => format!("FAIL: {why}"),
            }
        );
        for n in &r.notes {
            let _ = writeln!(t, "|  | note: {n} | | | | | | |");
        }
    }
    println!("{t}");
    if let Err(e) = std::fs::write(env.out.join(format!("{test}.md")), &t) {
        println!("cannot write the report: {e}");
    }
    let failed: Vec<String> = results
        .iter()
        .filter(|r| !KNOWN_OPEN.contains(&r.name.as_str()))
        .filter_map(|r| r.failure.as_ref().map(|f| format!("{}: {f}", r.name)))
        .collect();
    for r in &results {
        if KNOWN_OPEN.contains(&r.name.as_str()) {
            match &r.failure {
                Some(f) => println!("{test}: known open (issue 12): {}: {f}", r.name),
                None => println!(
                    "{test}: known open case {} now meets the bar: remove it from KNOWN_OPEN",
                    r.name
                ),
            }
        }
    }
    assert!(!results.is_empty(), "{test}: no case ran");
    assert!(
        failed.is_empty(),
        "{} of {} cases miss the bar (heat-maps in {}):\n{}",
        failed.len(),
        results.len(),
        env.out.display(),
        failed.join("\n")
    );
}

// ---------------------------------------------------------------------------
// The built-in cases.

/// The scene every built-in case starts from: a small image, dim materials
/// (so that few pixels saturate and comparisons stay sensitive), a clear
/// colour no lit pixel is likely to have.
const BASE: &str = "\
size 160 120
clear 0.05 0.1 0.2
perspective 35 auto 1 10
lookat 0 0 4  0 0 0  0 1 0
lightmodel_ambient 0.1 0.1 0.1
material front ambient 0.2 0.2 0.2
material front diffuse 0.6 0.5 0.4
material front specular 0.4 0.4 0.4
material front shininess 20
frames 0
";

const SPHERE: MeshSpec = MeshSpec::Mkmesh(&["uvsphere", "32", "24"]);
const SPHERE_FINE: MeshSpec = MeshSpec::Mkmesh(&["uvsphere", "64", "48"]);
const ICO: MeshSpec = MeshSpec::Mkmesh(&["icosphere", "2"]);
const PLANE: MeshSpec = MeshSpec::Mkmesh(&["plane", "12", "--size", "3"]);

/// A flat grid in the XY plane facing +Z whose vertex normals tilt every
/// which way (and are not unit length): flat shading shows which vertex is
/// the provoking one, smooth shading shows the normalisation.
fn tilted_grid() -> Mesh {
    let n = 10;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            positions.push(Vec3::new(2.4 * u - 1.2, 1.8 * v - 0.9, 0.0));
            let a = (i * 7 + j * 13) as f32;
            let tilt = Vec3::new(0.6 * a.sin(), 0.6 * (1.3 * a).cos(), 1.0);
            normals.push(tilt * (0.5 + ((i + j) % 3) as f32));
        }
    }
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = (j * (n + 1) + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32 + 1, a + n as u32 + 2);
            indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    let mut m = Mesh::new(positions, indices);
    m.normals = Some(normals);
    m
}

/// Two overlapping quads at different depths, the far one drawn last: with
/// the depth test the near one wins, without it the far one.
fn overlapping_quads() -> Mesh {
    let quad = |z: f32, dx: f32| {
        [
            Vec3::new(-0.8 + dx, -0.6, z),
            Vec3::new(0.6 + dx, -0.6, z),
            Vec3::new(0.6 + dx, 0.7, z),
            Vec3::new(-0.8 + dx, 0.7, z),
        ]
    };
    let mut positions = quad(0.5, -0.3).to_vec();
    positions.extend(quad(-0.5, 0.4));
    let normals = vec![Vec3::new(0.1, 0.2, 1.0); 8];
    let indices = vec![0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7];
    let mut m = Mesh::new(positions, indices);
    m.normals = Some(normals);
    m
}

const TILTED: MeshSpec = MeshSpec::Custom("tilted_grid", tilted_grid);
const QUADS: MeshSpec = MeshSpec::Custom("overlapping_quads", overlapping_quads);

const DIR: &str = "light 0 position -1 1 1 0\nlight 0 ambient 0.1 0.1 0.1\nlight 0 diffuse 0.8 0.8 0.8\nlight 0 specular 0.6 0.6 0.6";
const POINT: &str =
    "light 0 position 1.2 1 2 1\nlight 0 diffuse 0.9 0.85 0.8\nlight 0 specular 0.7 0.7 0.7";
const ATTEN: &str = "light 0 position -1 1.5 1.5 1\nlight 0 ambient 0.2 0.1 0.1\nlight 0 diffuse 1 0.9 0.8\nlight 0 specular 0.8 0.8 0.8\nlight 0 attenuation 0.4 0.25 0.12";
const SPOT: &str = "light 0 position 0.4 0.5 3 1\nlight 0 ambient 0.05 0.05 0.05\nlight 0 diffuse 1 1 0.9\nlight 0 specular 0.6 0.6 0.6\nlight 0 spot_direction -0.1 -0.15 -1\nlight 0 spot_cutoff 18";
const MULTI: &str = "\
light 0 position -1 1 1 0
light 0 diffuse 0.35 0.3 0.3
light 0 specular 0.3 0.3 0.3
light 1 position 1.5 -0.5 2 1
light 1 ambient 0 0 0.1
light 1 diffuse 0.2 0.4 0.7
light 1 specular 0.4 0.4 0.6
light 1 attenuation 0.6 0.2 0.08
light 2 position 0 2.5 1.5 1
light 2 diffuse 0.8 0.3 0.2
light 2 specular 0.7 0.7 0.7
light 2 spot_direction 0 -1 -0.6
light 2 spot_exponent 6
light 2 spot_cutoff 28
light 3 position 0.3 0 1 0
light 3 diffuse 0.1 0.2 0.1
light 3 specular 0.2 0.2 0.2";

/// A rotation about y by 30 degrees, then the scale (1.5, 0.6, 1), row-major.
const NONUNIFORM: &str = "model 1.299038 0 0.5 0.1  0 0.6 0 -0.05  -0.75 0 0.866025 0  0 0 0 1";

/// Looking at the bowl from above and the side.
const BOWL_VIEW: &str = "lookat 0.6 2.4 2.6  0 -0.1 0  0 1 0";
const BACK_MATERIAL: &str = "\
two_side 1
material back ambient 0.4 0.2 0.1
material back diffuse 0.9 0.6 0.2
material back specular 0.3 0.3 0.3
material back emission 0 0.03 0
material back shininess 5";

/// The inside of the bowl lit from below and behind, one-sided: back faces
/// keep their outward normals, so `n . l > 0` where `n . h <= 0`, and at
/// shininess 0 OpenGL still adds the full specular term there.
const SHIN0_INSIDE: &str = "\
lookat 0.6 2.4 2.6  0 -0.1 0  0 1 0
light 0 position 0.2 -1 -1 0
light 0 diffuse 0.3 0.3 0.3
light 0 specular 0.5 0.45 0.4
material front specular 0.6 0.6 0.6
material front shininess 0";

/// One built-in case: a mesh and lines applied over [`BASE`].
struct Case {
    name: String,
    mesh: MeshSpec,
    lines: String,
}

fn case(name: &str, mesh: MeshSpec, parts: &[&str]) -> Case {
    Case {
        name: name.to_owned(),
        mesh,
        lines: parts.join("\n"),
    }
}

/// `case` once per shading mode, named `NAME_MODE`.
fn modes(out: &mut Vec<Case>, name: &str, mesh: MeshSpec, parts: &[&str], which: &[GlShade]) {
    for s in which {
        let shade = format!("shade {}", s.keyword());
        let mut p = parts.to_vec();
        p.push(&shade);
        out.push(case(&format!("{name}_{}", s.keyword()), mesh, &p));
    }
}

use GlShade::{Flat, Phong, Smooth};
const ALL: &[GlShade] = &[Flat, Smooth, Phong];

fn lighting_cases() -> Vec<Case> {
    let mut c = Vec::new();
    modes(&mut c, "directional", SPHERE, &[DIR], ALL);
    modes(&mut c, "point", SPHERE, &[POINT], &[Smooth, Phong]);
    modes(&mut c, "attenuation", SPHERE, &[ATTEN], ALL);
    modes(
        &mut c,
        "spot_cutoff",
        SPHERE_FINE,
        &[SPOT],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "spot_exponent",
        SPHERE_FINE,
        &[SPOT, "light 0 spot_exponent 20", "light 0 spot_cutoff 40"],
        ALL,
    );
    modes(
        &mut c,
        "spot_cutoff_90",
        SPHERE,
        &[SPOT, "light 0 spot_cutoff 90", "light 0 spot_exponent 3"],
        &[Smooth],
    );
    // cutoff 180 is not a spot: the exponent and direction are ignored.
    modes(
        &mut c,
        "spot_cutoff_180",
        SPHERE,
        &[SPOT, "light 0 spot_cutoff 180", "light 0 spot_exponent 50"],
        &[Smooth],
    );
    // A spot cutoff on a directional light: the factor is the same for
    // every point (inside the cone here, with an exponent), or 0.
    let dir_spot = "light 0 position -0.5 0.4 1 0\nlight 0 ambient 0.15 0.1 0.1\nlight 0 diffuse 0.9 0.9 0.9\nlight 0 specular 0.5 0.5 0.5\nlight 0 spot_direction 0.3 -0.2 -1\nlight 0 spot_cutoff 60\nlight 0 spot_exponent 5";
    modes(
        &mut c,
        "spot_on_directional",
        SPHERE,
        &[dir_spot],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "spot_on_directional_outside",
        SPHERE,
        &[dir_spot, "light 0 spot_cutoff 10"],
        &[Smooth],
    );
    modes(&mut c, "multi_light", SPHERE_FINE, &[MULTI], ALL);
    let eight: String = (0..MAX_LIGHTS)
        .map(|i| {
            let a = i as f32 * 0.785;
            let w = if i % 2 == 0 { 0 } else { 1 };
            let mut s = format!(
                "light {i} position {} {} 1.5 {w}\nlight {i} diffuse {} 0.12 {}\nlight {i} specular 0.15 0.15 0.15\n",
                1.8 * a.cos(),
                1.8 * a.sin(),
                0.05 + 0.02 * i as f32,
                0.2 - 0.02 * i as f32
            );
            if w == 1 {
                s.push_str(&format!("light {i} attenuation 0.5 0.2 0.1\n"));
            }
            if i == 3 {
                s.push_str("light 3 spot_direction -0.5 -0.5 -1\nlight 3 spot_cutoff 35\nlight 3 spot_exponent 4\n");
            }
            s
        })
        .collect();
    modes(&mut c, "eight_lights", SPHERE, &[&eight], &[Smooth, Phong]);
    let local = "local_viewer 1\nmaterial front shininess 12\nlookat 0 0 2.6  0 0 0  0 1 0\nperspective 60 auto 0.5 10";
    modes(
        &mut c,
        "local_viewer",
        SPHERE_FINE,
        &[POINT, local],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "infinite_viewer",
        SPHERE_FINE,
        &[
            POINT,
            "material front shininess 12\nlookat 0 0 2.6  0 0 0  0 1 0\nperspective 60 auto 0.5 10",
        ],
        &[Smooth],
    );
    modes(
        &mut c,
        "emission",
        SPHERE,
        &[DIR, "material front emission 0.25 0.05 0.15"],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "global_ambient_only",
        SPHERE,
        &[
            "light 0 enable 0",
            "lightmodel_ambient 0.6 0.4 0.3",
            "material front emission 0.05 0.1 0",
        ],
        &[Smooth],
    );
    modes(
        &mut c,
        "shininess_0",
        SPHERE,
        &[
            DIR,
            "material front specular 0.2 0.25 0.3",
            "material front shininess 0",
        ],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "shininess_0_n_dot_h_negative",
        MeshSpec::Bowl,
        &[SHIN0_INSIDE],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "shininess_128",
        SPHERE_FINE,
        &[
            DIR,
            "material front specular 0.9 0.9 0.9",
            "material front shininess 128",
        ],
        &[Smooth, Phong],
    );
    // Light positions given in eye space, with the camera off-axis.
    let eye = "lightspace eye\nlookat 2 1.5 3  0 0 0  0 1 0";
    modes(
        &mut c,
        "eye_space_lights",
        SPHERE_FINE,
        &[MULTI, eye],
        &[Smooth, Phong],
    );
    modes(
        &mut c,
        "world_space_lights",
        SPHERE_FINE,
        &[MULTI, "lookat 2 1.5 3  0 0 0  0 1 0"],
        &[Smooth],
    );
    c
}

fn geometry_cases() -> Vec<Case> {
    let mut c = Vec::new();
    modes(
        &mut c,
        "nonuniform_scale",
        SPHERE_FINE,
        &[MULTI, NONUNIFORM],
        ALL,
    );
    modes(
        &mut c,
        "nonunit_normals",
        TILTED,
        &[ATTEN, "material front shininess 8"],
        &[Flat, Smooth, Phong],
    );
    modes(
        &mut c,
        "normalize_0_unit",
        SPHERE,
        &[DIR, "normalize 0", "lookat 1 0.5 3.5  0 0 0  0 1 0"],
        &[Smooth],
    );
    modes(
        &mut c,
        "ortho",
        SPHERE,
        &[POINT, "ortho -1.6 1.6 -1.2 1.2 1 10"],
        &[Flat, Smooth, Phong],
    );
    // An off-centre frustum as a raw matrix, and a raw view matrix (a
    // rotation about x by 20 degrees, then 4 back).
    modes(
        &mut c,
        "raw_matrices",
        SPHERE,
        &[
            MULTI,
            "projection 2.8 0 0.3 0  0 3.5 -0.2 0  0 0 -1.2222 -2.2222  0 0 -1 0",
            "view 1 0 0 0  0 0.939693 -0.342020 0  0 0.342020 0.939693 -4  0 0 0 1",
        ],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_two_sided",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL],
        ALL,
    );
    modes(
        &mut c,
        "bowl_one_sided",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, "material back diffuse 1 0 0"],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_cull_back",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL, "cull back"],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_cull_front",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL, "cull front"],
        &[Flat, Smooth],
    );
    modes(
        &mut c,
        "bowl_cull_front_and_back",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, "cull front_and_back"],
        &[Smooth],
    );
    modes(
        &mut c,
        "bowl_front_face_cw",
        MeshSpec::Bowl,
        &[MULTI, BOWL_VIEW, BACK_MATERIAL, "front_face cw"],
        &[Flat, Smooth],
    );
    modes(&mut c, "depth_test_on", QUADS, &[DIR], &[Smooth]);
    modes(
        &mut c,
        "depth_test_off",
        QUADS,
        &[DIR, "depth_test 0"],
        &[Smooth],
    );
    modes(&mut c, "icosphere", ICO, &[MULTI], &[Flat, Smooth]);
    let plane = "lookat 0 2.5 3  0 0 0  0 1 0\nlight 0 position 0 1.2 0.3 1\nlight 0 diffuse 1 1 1\nlight 0 spot_direction 0.2 -1 0.1\nlight 0 spot_cutoff 35\nlight 0 spot_exponent 2\nlight 0 attenuation 1 0.3 0";
    modes(&mut c, "plane_spot", PLANE, &[plane], &[Smooth, Phong]);
    c
}

fn gltf_cases() -> Vec<Case> {
    let mut c = Vec::new();
    // Duck: about 1.6 units tall, its base at y = 0.1.
    let duck = "lookat 1.5 1.6 2.6  0.1 0.85 0  0 1 0\nsize 200 160";
    modes(
        &mut c,
        "gltf_duck",
        MeshSpec::Gltf("Duck/Duck.glb"),
        &[MULTI, duck],
        &[Flat, Smooth, Phong],
    );
    let suzanne = "lookat 0.5 0.4 3.4  0 0 0  0 1 0\nsize 200 160";
    modes(
        &mut c,
        "gltf_suzanne",
        MeshSpec::Gltf("Suzanne/Suzanne.gltf"),
        &[
            MULTI,
            suzanne,
            "two_side 1",
            "material back diffuse 0.8 0.2 0.2",
        ],
        &[Flat, Smooth],
    );
    let boxv = "lookat 1.2 1 1.6  0 0 0  0 1 0\ncull back";
    modes(
        &mut c,
        "gltf_box",
        MeshSpec::Gltf("Box/Box.glb"),
        &[MULTI, boxv],
        &[Flat, Smooth],
    );
    // 2CylinderEngine, normalised by the model matrix as in real_engine.scene.
    let engine = "size 320 200\nperspective 40 auto 0.1 20\nlookat 1.2 0.9 2.4  0 0 0  0 1 0\nmodel 0.002690 0 0 0  0 0.002690 0 0.118  0 0 0.002690 0.016  0 0 0 1\nmaterial front shininess 40";
    modes(
        &mut c,
        "gltf_engine",
        MeshSpec::Gltf("2CylinderEngine/2CylinderEngine.glb"),
        &[
            DIR,
            "light 1 position 1 0.5 0.2 0\nlight 1 diffuse 0.4 0.4 0.45\nlight 1 specular 0.3 0.3 0.3",
            engine,
        ],
        &[Smooth],
    );
    c
}

/// Writes each case's scene (through the writer) and compares.
fn run_cases(test: &str, cases: Vec<Case>) {
    let Some(env) = env(test) else { return };
    let results: Vec<CaseResult> = cases
        .par_iter()
        .map(|c| {
            let text = format!("{BASE}{}\n", c.lines);
            let scene = match GlScene::parse(&text, &c.name) {
                Ok(s) => s,
                Err(e) => panic!("case {}: {e}", c.name),
            };
            let path = env.work.path().join(format!("{}.scene", c.name));
            std::fs::write(&path, scene.to_text()).expect("write scene");
            let mesh = env.mesh(c.mesh);
            compare_files(&env, &c.name, &path, &mesh, &[])
        })
        .collect();
    report(&env, test, results);
}

#[test]
fn gl_lighting_matches_mesa() {
    run_cases("gl_lighting", lighting_cases());
}

#[test]
fn gl_geometry_matches_mesa() {
    run_cases("gl_geometry", geometry_cases());
}

#[test]
fn gl_gltf_models_match_mesa() {
    run_cases("gl_gltf", gltf_cases());
}

/// The comparison is sharp enough to see each OpenGL rule: lumen with one
/// rule changed misses the bar on the case that exercises it.
#[test]
fn the_bar_catches_each_deviation_from_opengl() {
    use lumen_render::light::SpecularModel;
    use lumen_render::shade::{FlatSource, Shading};
    let test = "bar_negative";
    let Some(env) = env(test) else { return };
    type Tweak = fn(&mut LumenSetup);
    let deviations: Vec<(&str, MeshSpec, &[&str], Tweak)> = vec![
        (
            "first_provoking_vertex",
            TILTED,
            &[ATTEN, "shade flat"],
            |s| {
                s.options.shading = Shading::Flat(FlatSource::FirstVertex);
            },
        ),
        (
            "lecture_flat_centroid",
            SPHERE,
            &[MULTI, "shade flat"],
            |s| {
                s.options.shading = Shading::Flat(FlatSource::Centroid);
            },
        ),
        ("phong_specular", SPHERE, &[DIR, "shade smooth"], |s| {
            s.options.light_model.specular = SpecularModel::Phong;
        }),
        (
            "unattenuated_ambient",
            SPHERE,
            &[ATTEN, "shade smooth"],
            |s| {
                s.options.light_model.ambient_attenuated = false;
            },
        ),
        (
            "specular_without_f",
            SPHERE,
            &[DIR, "material front shininess 2", "shade smooth"],
            |s| {
                s.options.light_model.specular_needs_lit = false;
            },
        ),
        (
            "shininess_0_is_0",
            MeshSpec::Bowl,
            &[SHIN0_INSIDE, "shade smooth"],
            |s| {
                s.options.light_model.shininess_zero_is_one = false;
            },
        ),
        ("local_viewer_on", SPHERE, &[POINT, "shade smooth"], |s| {
            s.options.light_model.local_viewer = true;
        }),
        (
            "one_sided",
            MeshSpec::Bowl,
            &[MULTI, BOWL_VIEW, BACK_MATERIAL, "shade smooth"],
            |s| {
                s.options.light_model.two_sided = false;
            },
        ),
        (
            "world_lights_as_eye",
            SPHERE,
            &[MULTI, "lookat 2 1.5 3  0 0 0  0 1 0", "shade smooth"],
            |s| {
                s.scene.camera_lights = std::mem::take(&mut s.scene.lights);
            },
        ),
        ("phong_for_gouraud", SPHERE, &[DIR, "shade smooth"], |s| {
            s.options.shading = Shading::Phong;
        }),
    ];
    let results: Vec<CaseResult> = deviations
        .par_iter()
        .map(|(name, mesh, lines, tweak)| {
            let text = format!("{BASE}{}\n", lines.join("\n"));
            let scene = GlScene::parse(&text, name).expect("case parses");
            let path = env.work.path().join(format!("neg_{name}.scene"));
            std::fs::write(&path, scene.to_text()).expect("write scene");
            let mesh = env.mesh(*mesh);
            // Without the tweak the case passes ...
            let exact = compare_files(&env, name, &path, &mesh, &[]);
            assert!(exact.failure.is_none(), "{name}: {:?}", exact.failure);
            compare_files_with(
                &env,
                &format!("neg_{name}"),
                &path,
                &mesh,
                &[],
                tweak,
                false,
            )
        })
        .collect();
    for r in &results {
        println!(
            "{}: {:.4}% identical, max difference {} -> {}",
            r.name,
            r.cmp.identical_percent(),
            r.cmp.max_diff,
            r.failure.as_deref().unwrap_or("passes")
        );
        // ... and with it, it does not.
        assert!(r.failure.is_some(), "{} is not caught by the bar", r.name);
    }
}

/// glref's own scenes, at smaller sizes and with smaller meshes where the
/// originals are big (the lighting is theirs, unchanged).
#[test]
fn glref_scenes_match_mesa() {
    let test = "glref_scenes";
    let Some(env) = env(test) else { return };
    let scenes = env.shared.join("glref/scenes");
    let bench_sphere = MeshSpec::Mkmesh(&["uvsphere", "200", "101"]);
    let fill_sphere = MeshSpec::Mkmesh(&["uvsphere", "100", "101"]);
    let engine = MeshSpec::Gltf("2CylinderEngine/2CylinderEngine.glb");
    let small = "size 480 270";
    let runs: Vec<(String, &str, MeshSpec, Vec<&str>)> = ["flat", "smooth", "phong"]
        .iter()
        .flat_map(|m| {
            let shade: &str = match *m {
                "flat" => "shade flat",
                "smooth" => "shade smooth",
                _ => "shade phong",
            };
            [
                (format!("sphere1_{m}"), "sphere1", SPHERE_FINE, vec![shade]),
                (
                    format!("features_{m}"),
                    "features",
                    MeshSpec::Bowl,
                    vec![shade],
                ),
                (
                    format!("fill8_{m}"),
                    "fill8",
                    fill_sphere,
                    vec![shade, small],
                ),
            ]
        })
        .chain([
            (
                "bench1m_smooth".to_owned(),
                "bench1m",
                bench_sphere,
                vec![small],
            ),
            (
                "real_engine_smooth".to_owned(),
                "real_engine",
                engine,
                vec![small],
            ),
            (
                "real_engine_phong".to_owned(),
                "real_engine",
                engine,
                vec![small, "shade phong"],
            ),
        ])
        .collect();
    let results: Vec<CaseResult> = runs
        .par_iter()
        .map(|(name, file, mesh, ov)| {
            let scene = scenes.join(format!("{file}.scene"));
            let mesh = env.mesh(*mesh);
            compare_files(&env, name, &scene, &mesh, ov)
        })
        .collect();
    report(&env, test, results);
}

/// glref's fill-rate and 1M-triangle scenes at their own size, 1920x1080,
/// with the meshes of their headers (`uvsphere 100 101` for fill8,
/// `uvsphere 1000 501` for bench1m): at 2 million pixels a case meets
/// pixel centres within a thousandth of a pixel of an edge or of a spot
/// cone's rim, which the 480x270 runs of [`glref_scenes_match_mesa`]
/// rarely do: fill8's PNG pixel (1115, 932) in phong mode, whose spot
/// cosine for light 7 lies 0.73 f32 ulp above `cos(25 deg)`, and its pixels
/// (1866, 242), (1859, 277) and (1866, 837) in flat mode, whose owner
/// depends on a vertex snapped after a fused multiply-add.
#[test]
fn glref_scenes_full_size_match_mesa() {
    let test = "glref_scenes_full";
    let Some(env) = env(test) else { return };
    let scenes = env.shared.join("glref/scenes");
    let fill_sphere = MeshSpec::Mkmesh(&["uvsphere", "100", "101"]);
    let million = MeshSpec::Mkmesh(&["uvsphere", "1000", "501"]);
    let runs: Vec<(&str, &str, MeshSpec, &str)> = vec![
        ("fill8_smooth_full", "fill8", fill_sphere, "shade smooth"),
        ("fill8_phong_full", "fill8", fill_sphere, "shade phong"),
        ("fill8_flat_full", "fill8", fill_sphere, "shade flat"),
        ("bench1m_smooth_full", "bench1m", million, "shade smooth"),
        ("bench1m_phong_full", "bench1m", million, "shade phong"),
        ("bench1m_flat_full", "bench1m", million, "shade flat"),
    ];
    let results: Vec<CaseResult> = runs
        .par_iter()
        .map(|(name, file, mesh, shade)| {
            let scene = scenes.join(format!("{file}.scene"));
            let mesh = env.mesh(*mesh);
            compare_files(&env, name, &scene, &mesh, &[shade])
        })
        .collect();
    for r in results.iter().filter(|r| r.failure.is_none()) {
        assert_eq!(
            r.cmp.pixels,
            1920 * 1080,
            "{}: the scenes' own size, 1920x1080",
            r.name
        );
    }
    report(&env, test, results);
}

/// glref's real-model scenes at their own size, 1920x1080, with the meshes
/// their headers name (`mkmesh.py gltf` of the shared 2CylinderEngine,
/// 121,496 triangles, and MetalRoughSpheresNoTextures, 1,040,409
/// triangles), smooth and phong: where two surfaces meet or overlap the
/// depth values and the coverage of clipped and snapped edges decide which
/// surface a pixel shows (issue 12, class 4).
#[test]
fn real_model_scenes_full_size_match_mesa() {
    let test = "real_models_full";
    let Some(env) = env(test) else { return };
    let scenes = env.shared.join("glref/scenes");
    let engine = MeshSpec::Gltf("2CylinderEngine/2CylinderEngine.glb");
    let spheres = MeshSpec::Gltf("MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb");
    let runs: Vec<(&str, &str, MeshSpec, &str)> = vec![
        (
            "real_engine_smooth_full",
            "real_engine",
            engine,
            "shade smooth",
        ),
        (
            "real_engine_phong_full",
            "real_engine",
            engine,
            "shade phong",
        ),
        (
            "real_spheres_smooth_full",
            "real_spheres",
            spheres,
            "shade smooth",
        ),
        (
            "real_spheres_phong_full",
            "real_spheres",
            spheres,
            "shade phong",
        ),
    ];
    // Convert each model once, before the runs share it.
    env.mesh(engine);
    env.mesh(spheres);
    let results: Vec<CaseResult> = runs
        .par_iter()
        .map(|(name, file, mesh, shade)| {
            let scene = scenes.join(format!("{file}.scene"));
            let mesh = env.mesh(*mesh);
            compare_files(&env, name, &scene, &mesh, &[shade])
        })
        .collect();
    for r in results.iter().filter(|r| r.failure.is_none()) {
        assert_eq!(r.cmp.pixels, 1920 * 1080, "{}: full size", r.name);
    }
    report(&env, test, results);
}

/// The scenes of a case directory: every `NAME.scene`, paired with
/// `NAME.mesh` or with the mesh its `# mesh: FILE` line names (relative to
/// the directory).
fn run_case_dir(env: &Env, dir: &Path, prefix: &str) -> Vec<CaseResult> {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("case directory {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "scene"))
        .collect();
    scenes.sort();
    println!("{}: {} scene(s)", dir.display(), scenes.len());
    scenes
        .par_iter()
        .map(|scene| {
            let stem = scene
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            let name = format!("{prefix}{stem}");
            let text = std::fs::read_to_string(scene).unwrap_or_default();
            let mesh = match mesh_comment(&text) {
                Some(m) => dir.join(m),
                None => dir.join(format!("{stem}.mesh")),
            };
            if !mesh.is_file() {
                return CaseResult {
                    name,
                    shade: GlShade::Smooth,
                    cmp: Comparison::default(),
                    coverage_diff: 0,
                    notes: Vec::new(),
                    failure: Some(format!("no mesh {}", mesh.display())),
                };
            }
            compare_files(env, &name, scene, &mesh, &[])
        })
        .collect()
}

/// The case files of the repository (`tests/gl_cases`), and every scene in
/// the directory named by `$LUMEN_GL_CASES`, so that cases can be added
/// without code.
#[test]
fn gl_case_directories_match_mesa() {
    let test = "gl_cases";
    let Some(env) = env(test) else { return };
    let ours = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/gl_cases");
    let mut results = run_case_dir(&env, &ours, "");
    match std::env::var_os("LUMEN_GL_CASES") {
        Some(dir) => results.extend(run_case_dir(&env, Path::new(&dir), "env_")),
        None => println!("LUMEN_GL_CASES is not set: only tests/gl_cases runs"),
    }
    report(&env, test, results);
}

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

#[test]
fn conversion_maps_gl_state_to_lumen() {
    use lumen_render::shade::{FlatSource, Shading};
    let text = format!(
        "{BASE}{MULTI}\nshade flat\nlightspace eye\ntwo_side 1\nlocal_viewer 1\ncull front\nfront_face cw\n{BACK_MATERIAL}\n"
    );
    let s = GlScene::parse(&text, "t").expect("parses");
    let quad = overlapping_quads();
    let l = s.to_lumen(&quad);
    assert_eq!(l.options.shading, Shading::Flat(FlatSource::LastVertex));
    assert_eq!(l.options.light_model.ambient.r, 0.1);
    assert!(l.options.light_model.two_sided && l.options.light_model.local_viewer);
    assert_eq!(l.options.culling, lumen_render::Culling::Front);
    assert_eq!((l.options.width, l.options.height), (160, 120));
    assert!(l.scene.lights.is_empty());
    assert_eq!(l.scene.camera_lights.len(), 4);
    assert_eq!(l.scene.camera_lights[1].attenuation.linear, 0.2);
    let o = &l.scene.objects[0];
    assert_eq!(o.materials.back.diffuse.g, 0.6);
    assert_eq!(o.materials.back.shininess, 5.0);
    // front_face cw: the triangles as given, clockwise fronts.
    assert_eq!(&o.mesh.indices[..3], &[0, 1, 2]);
    assert_eq!(o.front_face, lumen_render::raster::FrontFace::Cw);
    assert!(l.notes.is_empty());
    // The rendered image has the scene's size, and the clear colour in a
    // corner.
    let img = l.render().expect("renders");
    assert_eq!(img.dimensions(), (160, 120));
    let c = img.get_pixel(0, 0).0;
    assert_eq!([c[0], c[1], c[2]], [13, 26, 51]);
    // normalize 0 is GL_NORMALIZE off, which lumen reproduces (no note).
    assert!(l.options.normalize);
    let s = GlScene::parse("normalize 0\n", "t").expect("parses");
    let l = s.to_lumen(&tilted_grid());
    assert!(!l.options.normalize && l.notes.is_empty());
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
