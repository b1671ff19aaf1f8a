//! Differential fuzzing of lumen's OpenGL preset against Mesa (issue 12).
//!
//! Each case is a random GL state and mesh (`lumen_suite::glfuzz`, every key
//! glref reads), rendered by glref (Mesa llvmpipe) and by lumen, and held
//! to the conformance bar of `lumen_suite::glcompare` (coverage identical;
//! flat and smooth at least 99.99 % identical, phong 99.9 %, never more than
//! 1 level apart). A failing case is shrunk (fewer lights, fewer triangles,
//! simpler numbers) and written, with its images and heat-map, to
//! `target/gl-fuzz/`; with `LUMEN_GL_FUZZ_WRITE=1` also to `tests/gl_cases/`
//! as a named regression, which `tests/gl_conformance.rs` then runs.
//!
//! - default: a fixed-seed budget of [`CI_CASES`] cases (seed [`CI_SEED`]),
//!   small enough for CI;
//! - `LUMEN_GL_FUZZ=N`: N cases; `LUMEN_GL_FUZZ_SEED=S` another campaign;
//!   `LUMEN_GL_FUZZ_CASE=I`: only case I (to rerun a failure);
//!   `LUMEN_GL_FUZZ_NO_SHRINK=1`: failures written as drawn, not shrunk;
//! - the report (`target/gl-fuzz/report-SEED.md`) lists every failure.
//!
//! Without glref the comparison skips with a message, and fails under
//! `LUMEN_REQUIRE_GLREF=1` (CI). The generator's coverage and the shrinker
//! are tested without glref.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use lumen_suite::glcompare::{compare_scene, skip};
use lumen_suite::glfuzz::{FailureKind, FuzzCase, MeshSource, generate, shrink};
use lumen_suite::glscene::{GlCull, GlProjection, GlView, Glref, load_mesh};
use lumen_suite::shared_dir;
use rayon::prelude::*;

/// The CI budget's seed.
const CI_SEED: u64 = 12;
/// The CI budget: cases per run.
const CI_CASES: u64 = 160;

/// Cases known to miss the bar, as `(seed, case)`: the open classes of
/// issue 12, each shrunk into `tests/gl_cases/open/` with what it shows
/// (1-level differences of per-vertex arithmetic or interpolation, under
/// tiny model scales and two-sided lighting). Like Mesa's own
/// expected-failure lists: a listed case that still fails is reported as
/// open and does not fail the run; any other failure does; a listed case
/// that passes is reported so that the list is shortened. (12, 122),
/// (12, 149), (7, 205) and (7, 269), the `LIT` power at shininess 0, are
/// fixed: `tests/gl_cases/twosided_lit_pow_*`; (7, 234), the matrices
/// multiplied as OpenGL does: `tests/gl_cases/matrices_*`; (7, 64), the
/// normal matrix inverted as Mesa does: `tests/gl_cases/normals_*`.
const KNOWN_OPEN: [(u64, u64); 1] = [(12, 127)];

/// The shared glTF models the fuzzer draws (MetalRoughSpheresNoTextures, a
/// million triangles, runs in the full-size scenes of gl_conformance).
const MODELS: [&str; 8] = [
    "Box/Box.glb",
    "Duck/Duck.glb",
    "Suzanne/Suzanne.gltf",
    "2CylinderEngine/2CylinderEngine.glb",
    "Avocado/Avocado.gltf",
    "SimpleMeshes/SimpleMeshes.gltf",
    "OrientationTest/OrientationTest.glb",
    "SpecularTest/SpecularTest.glb",
];

fn env_u64(key: &str) -> Option<u64> {
    std::env::var(key).ok().map(|v| {
        v.trim()
            .parse()
            .unwrap_or_else(|_| panic!("{key}={v} is not a number"))
    })
}

fn out_dir() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/gl-fuzz");
    std::fs::create_dir_all(p.join("meshes")).expect("create target/gl-fuzz");
    p
}

/// The shared models as glref meshes, converted once by `mkmesh.py gltf`
/// into `target/gl-fuzz/meshes`.
fn models(shared: &Path, out: &Path) -> MeshSource {
    let models = MODELS
        .par_iter()
        .map(|m| {
            let name = m.split('/').next().unwrap_or(m).to_owned();
            let path = out.join("meshes").join(format!("{name}.mesh"));
            if !path.is_file() {
                let tmp = path.with_extension("mesh.part");
                let o = Command::new("python3")
                    .arg(shared.join("glref/mkmesh.py"))
                    .arg("gltf")
                    .arg(shared.join("assets/gltf").join(m))
                    .arg(&tmp)
                    .output()
                    .expect("run python3 (glref's build.sh installs it)");
                assert!(
                    o.status.success(),
                    "mkmesh.py gltf {m}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
                std::fs::rename(&tmp, &path).expect("rename the mesh");
            }
            let mesh = load_mesh(&path).unwrap_or_else(|e| panic!("{e}"));
            (name, mesh)
        })
        .collect();
    MeshSource { models }
}

/// One case's result.
struct Ran {
    case: FuzzCase,
    failure: Option<(FailureKind, String)>,
    covered: f64,
}

/// One case: its failure (kind and what) if any, and the share of pixels
/// glref covered (0 when it failed to run). With `LUMEN_GL_KEEP=1` both
/// images are kept in `target/gl-fuzz/cases`.
fn run_one(glref: &Glref, dir: &Path, case: &FuzzCase) -> Option<(FailureKind, String)> {
    run_one_covered(glref, dir, case).0
}

fn run_one_covered(
    glref: &Glref,
    dir: &Path,
    case: &FuzzCase,
) -> (Option<(FailureKind, String)>, f64) {
    let o = compare_scene(glref, dir, &case.name, &case.scene, &case.mesh);
    let covered = o.as_ref().map_or(0.0, |o| o.covered_share());
    if let (Some(_), Ok(o)) = (std::env::var_os("LUMEN_GL_KEEP"), &o) {
        {
            let keep = out_dir().join("cases");
            let _ = std::fs::create_dir_all(&keep);
            let _ = o.glref.save(keep.join(format!("{}-glref.png", case.name)));
            let _ = o.lumen.save(keep.join(format!("{}-lumen.png", case.name)));
            let _ = std::fs::write(
                keep.join(format!("{}.scene", case.name)),
                case.scene.to_text(),
            );
        }
    }
    let failure = match o {
        Ok(o) => o.failure.map(|f| {
            (
                FailureKind::of(o.coverage_diff, o.cmp.max_diff),
                format!("{f} ({:.4}% identical)", o.cmp.identical_percent()),
            )
        }),
        Err(e) => Some((FailureKind::Error, e)),
    };
    (failure, covered)
}

/// Writes the shrunk case as `NAME.scene` + `NAME.mesh` (the scene opening
/// with what it shows), with images and heat-map, to `target/gl-fuzz`, and
/// to `tests/gl_cases` with `LUMEN_GL_FUZZ_WRITE=1`. Returns its scene path.
fn write_regression(glref: &Glref, out: &Path, original: &FuzzCase, small: &FuzzCase) -> PathBuf {
    let dir = out.join("regressions");
    std::fs::create_dir_all(&dir).expect("create regressions");
    let o = compare_scene(glref, &dir, &small.name, &small.scene, &small.mesh);
    let what = match &o {
        Ok(o) => o.failure.clone().unwrap_or_else(|| "passes".to_owned()),
        Err(e) => e.clone(),
    };
    if let Ok(o) = &o {
        let _ = o
            .heatmap()
            .save(dir.join(format!("{}-diff.png", small.name)));
        let _ = o.lumen.save(dir.join(format!("{}-lumen.png", small.name)));
    }
    let header = format!(
        "# {}: found by the differential fuzzer (tests/gl_fuzz.rs), shrunk from\n\
         # {} lights and {} triangles to {} and {}.\n\
         # Shows: {}; {}.\n",
        small.name,
        original.scene.lights.iter().filter(|l| l.enabled).count(),
        original.mesh.indices.len() / 3,
        small.scene.lights.iter().filter(|l| l.enabled).count(),
        small.mesh.indices.len() / 3,
        original.summary,
        what
    );
    let scene_path = dir.join(format!("{}.scene", small.name));
    std::fs::write(&scene_path, format!("{header}{}", small.scene.to_text()))
        .expect("write the regression scene");
    if std::env::var("LUMEN_GL_FUZZ_WRITE").is_ok_and(|v| v == "1") {
        let cases = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/gl_cases");
        for ext in ["scene", "mesh"] {
            let from = dir.join(format!("{}.{ext}", small.name));
            std::fs::copy(&from, cases.join(format!("{}.{ext}", small.name)))
                .expect("copy the regression into tests/gl_cases");
        }
    }
    scene_path
}

/// The campaign: CI's fixed-seed budget by default, `LUMEN_GL_FUZZ=N`
/// cases of `LUMEN_GL_FUZZ_SEED` otherwise.
#[test]
fn lumen_matches_mesa_on_random_gl_states() {
    let test = "gl_fuzz";
    let glref = match Glref::locate() {
        Ok(g) => g,
        Err(why) => return skip(test, &why),
    };
    let Some(shared) = shared_dir() else {
        return skip(test, "../shared (mkmesh.py, glTF models) is absent");
    };
    let out = out_dir();
    let source = models(&shared, &out);
    let seed = env_u64("LUMEN_GL_FUZZ_SEED").unwrap_or(CI_SEED);
    let n = env_u64("LUMEN_GL_FUZZ").unwrap_or(CI_CASES);
    let only = env_u64("LUMEN_GL_FUZZ_CASE");
    let indices: Vec<u64> = match only {
        Some(i) => vec![i],
        None => (0..n).collect(),
    };
    let work = tempfile::tempdir().expect("temp dir");
    let done = AtomicUsize::new(0);
    let total = indices.len();
    let results: Vec<Ran> = indices
        .par_iter()
        .map(|&i| {
            let case = generate(seed, i, &source);
            let (failure, covered) = run_one_covered(&glref, work.path(), &case);
            for ext in ["scene", "mesh"] {
                let _ = std::fs::remove_file(work.path().join(format!("{}.{ext}", case.name)));
            }
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            if k.is_multiple_of(500) {
                eprintln!("gl_fuzz: {k} of {total} cases");
            }
            Ran {
                case,
                failure,
                covered,
            }
        })
        .collect();
    let known = |r: &Ran| {
        KNOWN_OPEN
            .iter()
            .any(|&(s, i)| s == seed && r.case.name == format!("fuzz_{s}_{i}"))
    };
    let still_open: Vec<&Ran> = results
        .iter()
        .filter(|r| r.failure.is_some() && known(r))
        .collect();
    let now_pass: Vec<&Ran> = results
        .iter()
        .filter(|r| r.failure.is_none() && known(r))
        .collect();
    let failed: Vec<&Ran> = results
        .iter()
        .filter(|r| r.failure.is_some() && !known(r))
        .collect();
    // Shrink the failures (each at most `budget` renders).
    let budget = if n > CI_CASES { 160 } else { 60 };
    // `LUMEN_GL_FUZZ_NO_SHRINK=1`: write the failing cases as drawn (a
    // campaign that only counts its failures).
    let shrinking = std::env::var("LUMEN_GL_FUZZ_NO_SHRINK").map_or(true, |v| v != "1");
    let mut lines = Vec::new();
    for r in &failed {
        let (kind, why) = r
            .failure
            .clone()
            .unwrap_or((FailureKind::Error, String::new()));
        let dir = tempfile::tempdir().expect("temp dir");
        let small = if kind == FailureKind::Error || !shrinking {
            r.case.clone()
        } else {
            shrink(&r.case, kind, budget, &mut |c| {
                run_one(&glref, dir.path(), c).map(|(k, _)| k)
            })
        };
        let path = write_regression(&glref, &out, &r.case, &small);
        lines.push(format!(
            "| {} | {} | {:?} | {} | {} |",
            r.case.name,
            r.case.summary,
            kind,
            why,
            path.display()
        ));
    }
    let mut by_kind: BTreeMap<String, usize> = BTreeMap::new();
    for r in &failed {
        let k = r.failure.as_ref().map_or(FailureKind::Error, |f| f.0);
        *by_kind.entry(format!("{k:?}")).or_default() += 1;
    }
    let mut report = String::new();
    let drew = results.iter().filter(|r| r.covered > 0.0).count();
    let mean_cover = results.iter().map(|r| r.covered).sum::<f64>() / results.len().max(1) as f64;
    let _ = writeln!(
        report,
        "gl_fuzz seed {seed}: {} cases, {} failures {by_kind:?}; glref drew something in {drew} \
         (mean coverage {:.1}% of the pixels)\n",
        results.len(),
        failed.len(),
        100.0 * mean_cover
    );
    if !lines.is_empty() {
        let _ = writeln!(report, "| case | what | kind | failure | regression |");
        let _ = writeln!(report, "|---|---|---|---|---|");
        for l in &lines {
            let _ = writeln!(report, "{l}");
        }
    }
    for r in &still_open {
        let why = r.failure.as_ref().map_or(String::new(), |f| f.1.clone());
        let _ = writeln!(
            report,
            "known open (tests/gl_cases/open/{}): {why}",
            r.case.name
        );
    }
    for r in &now_pass {
        let _ = writeln!(
            report,
            "known open case {} now meets the bar: remove it from KNOWN_OPEN",
            r.case.name
        );
    }
    println!("{report}");
    let _ = std::fs::write(out.join(format!("report-{seed}.md")), &report);
    assert!(
        failed.is_empty(),
        "{} of {} random cases miss the bar:\n{report}",
        failed.len(),
        results.len()
    );
}

/// Over many cases the generator reaches every state the issue lists
/// (glref is not needed).
#[test]
fn generator_covers_every_gl_state() {
    let mut big = lumen_math::uv_sphere(8, 4);
    for p in &mut big.positions {
        *p *= 370.0;
    }
    let source = MeshSource {
        models: vec![("big".to_owned(), big)],
    };
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    let mut see = |k: &'static str, yes: bool| {
        if yes {
            *seen.entry(k).or_default() += 1;
        }
    };
    let n = 3000;
    for i in 0..n {
        let c = generate(5, i, &source);
        let s = &c.scene;
        let lights: Vec<_> = s.lights.iter().filter(|l| l.enabled).collect();
        see("8 lights", lights.len() == 8);
        see("no light", lights.is_empty());
        for l in &lights {
            let spot = l.spot_cutoff != 180.0;
            see("directional", l.position[3] == 0.0 && !spot);
            see("point", l.position[3] == 1.0 && !spot);
            see("spot", l.position[3] == 1.0 && spot);
            see("directional spot", l.position[3] == 0.0 && spot);
            see("attenuated", l.attenuation != [1.0, 0.0, 0.0]);
            see("cutoff 0", l.spot_cutoff == 0.0);
            see("cutoff 90", l.spot_cutoff == 90.0);
            see(
                "cutoff other",
                spot && l.spot_cutoff > 0.0 && l.spot_cutoff < 90.0,
            );
            see("exponent 0", spot && l.spot_exponent == 0.0);
            see("exponent 128", spot && l.spot_exponent == 128.0);
        }
        see("local viewer", s.local_viewer);
        see("infinite viewer", !s.local_viewer);
        see(
            "two-sided, own back",
            s.two_side && s.back_set && s.back != s.front,
        );
        see("shininess 0", s.front.shininess == 0.0);
        see("shininess 128", s.front.shininess == 128.0);
        see("emission", s.front.emission[..3] != [0.0; 3]);
        see("global ambient", s.lightmodel_ambient[..3] != [0.0; 3]);
        see("eye-space lights", s.lightspace_eye);
        let m = &s.model;
        let det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8])
            + m[2] * (m[4] * m[9] - m[5] * m[8]);
        see("negative determinant", det < 0.0);
        let col = |j: usize| (m[j] * m[j] + m[4 + j] * m[4 + j] + m[8 + j] * m[8 + j]).sqrt();
        let (a, b) = (col(0), col(1));
        see("non-uniform", (a / b - 1.0).abs() > 0.05);
        see(
            "tiny scale",
            a < 0.011 && c.mesh.positions.iter().any(|p| p.length() > 50.0),
        );
        see("ortho", matches!(s.projection, GlProjection::Ortho(_)));
        see(
            "ortho near behind the eye",
            matches!(s.projection, GlProjection::Ortho(o) if o[4] < 0.0),
        );
        if let (GlProjection::Perspective { near, .. }, GlView::LookAt { eye, .. }) =
            (s.projection, s.view)
        {
            let d = (eye[0] * eye[0] + eye[1] * eye[1] + eye[2] * eye[2]).sqrt();
            // The object (radius about 1 at the origin) reaches the near
            // plane.
            see("crosses the near plane", d - 1.0 < near && d + 1.0 > near);
        }
        see("cull none", s.cull == GlCull::None);
        see("cull back", s.cull == GlCull::Back);
        see("cull front", s.cull == GlCull::Front);
        see("cull front_and_back", s.cull == GlCull::FrontAndBack);
        see("front face cw", s.front_face_cw);
        see("depth test off", !s.depth_test);
        see("normalize 0", !s.normalize);
        see("odd size", s.size.0 % 2 == 1 && s.size.1 % 2 == 1);
        see("1 pixel tall or wide", s.size.0 == 1 || s.size.1 == 1);
        for k in [
            "soup",
            "slivers",
            "grid",
            "uvsphere",
            "icosphere",
            "coplanar",
            "big",
        ] {
            let name: &'static str = k;
            see(name, c.summary.starts_with(k));
        }
    }
    let want = [
        "8 lights",
        "no light",
        "directional",
        "point",
        "spot",
        "directional spot",
        "attenuated",
        "cutoff 0",
        "cutoff 90",
        "cutoff other",
        "exponent 0",
        "exponent 128",
        "local viewer",
        "infinite viewer",
        "two-sided, own back",
        "shininess 0",
        "shininess 128",
        "emission",
        "global ambient",
        "eye-space lights",
        "negative determinant",
        "non-uniform",
        "tiny scale",
        "ortho",
        "ortho near behind the eye",
        "crosses the near plane",
        "cull none",
        "cull back",
        "cull front",
        "cull front_and_back",
        "front face cw",
        "depth test off",
        "normalize 0",
        "odd size",
        "1 pixel tall or wide",
        "soup",
        "slivers",
        "grid",
        "uvsphere",
        "icosphere",
        "coplanar",
        "big",
    ];
    println!("{seen:?}");
    for k in want {
        assert!(
            seen.get(k).copied().unwrap_or(0) >= 5,
            "{k}: reached {} times in {n} cases",
            seen.get(k).copied().unwrap_or(0)
        );
    }
}

/// The shrinker finds the one light and the one triangle a made-up failure
/// needs, and keeps its kind.
#[test]
fn shrinker_keeps_what_the_failure_needs() {
    let source = MeshSource::procedural();
    let case = (0..)
        .map(|i| generate(9, i, &source))
        .find(|c| {
            c.scene.lights[3].enabled
                && c.scene.lights.iter().filter(|l| l.enabled).count() >= 3
                && c.mesh.indices.len() / 3 > 40
        })
        .expect("a case with light 3 and many triangles");
    let needle = case.mesh.positions[case.mesh.indices[3 * 17] as usize];
    let mut calls = 0;
    let small = shrink(&case, FailureKind::Level, 400, &mut |c| {
        calls += 1;
        let has = c
            .mesh
            .indices
            .iter()
            .any(|&i| c.mesh.positions[i as usize] == needle);
        (c.scene.lights[3].enabled && has).then_some(FailureKind::Level)
    });
    assert!(calls <= 400);
    let lights: Vec<usize> = (0..8).filter(|&i| small.scene.lights[i].enabled).collect();
    assert_eq!(lights, vec![3]);
    assert_eq!(small.mesh.indices.len(), 3, "one triangle left");
    assert!(small.mesh.positions.len() <= 3, "unused vertices dropped");
    assert!(small.mesh.positions.contains(&needle));
    // A simplification that changes the failure's kind is refused.
    let same = shrink(&case, FailureKind::Coverage, 50, &mut |_| {
        Some(FailureKind::Level)
    });
    assert_eq!(same.scene, case.scene);
    assert_eq!(same.mesh.indices, case.mesh.indices);
}
