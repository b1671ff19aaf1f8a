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
    Comparison, GlScene, GlShade, Glref, LumenSetup, MAX_LIGHTS, coverage, heatmap, load_mesh,
    mesh_comment, rgb_of_rgb, rgb_of_rgba, write_mesh,
};
use lumen_suite::shared_dir;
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

// The built-in cases: `gl_conformance/cases.rs`.
#[path = "gl_conformance/cases.rs"]
mod cases;
use cases::*;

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

// The reader and writer of glref's files (no glref needed) are tested in
// `tests/glscene_files.rs`.
