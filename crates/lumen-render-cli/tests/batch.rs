//! `lumen batch` end to end: what it writes, its report, and every failure
//! path (unreadable file, unsupported extension, a model failing half-way
//! through its views, a killed run resumed, shards that partition).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const LUMEN: &str = env!("CARGO_BIN_EXE_lumen");

fn lumen(args: &[&str]) -> Output {
    Command::new(LUMEN)
        .args(args)
        .output()
        .expect("the lumen binary runs")
}

fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = u32::from(c[0]) << 16
            | u32::from(*c.get(1).unwrap_or(&0)) << 8
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A self-contained glTF file: `objects` tetrahedra side by side (one mesh
/// node each), positions and indices in an embedded buffer.
fn write_gltf(path: &Path, objects: usize) {
    let p: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.5],
        [0.5, 0.0, -0.3],
        [-0.5, 0.0, -0.3],
        [0.0, 0.8, 0.0],
    ];
    let idx: [u16; 12] = [0, 1, 3, 1, 2, 3, 2, 0, 3, 0, 2, 1];
    let mut buf = Vec::new();
    for v in p.iter().flatten() {
        buf.extend_from_slice(&v.to_le_bytes());
    }
    for i in idx {
        buf.extend_from_slice(&i.to_le_bytes());
    }
    let nodes: Vec<String> = (0..objects)
        .map(|i| format!(r#"{{"mesh":0,"translation":[{},0,0]}}"#, i as f32 * 1.2))
        .collect();
    let scene_nodes: Vec<String> = (0..objects).map(|i| i.to_string()).collect();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[{}]}}],"nodes":[{}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,0,-0.3],"max":[0.5,0.8,0.5]}},
{{"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":24}}],
"buffers":[{{"byteLength":72,"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        scene_nodes.join(","),
        nodes.join(","),
        base64(&buf)
    );
    std::fs::write(path, json).unwrap();
}

fn report(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("bad report line {l:?}: {e}")))
        .collect()
}

fn status_of(lines: &[serde_json::Value]) -> BTreeMap<(String, Option<u64>), String> {
    lines
        .iter()
        .map(|l| {
            (
                (l["key"].as_str().unwrap().to_owned(), l["view"].as_u64()),
                l["status"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn no_panic(o: &Output) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err}"
    );
}

#[test]
fn a_directory_gives_every_view_with_depth_normals_and_ids() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("sub")).unwrap();
    write_gltf(&models.join("two.gltf"), 2);
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/spheres.toml");
    std::fs::copy(scene, models.join("sub/spheres.toml")).unwrap();
    std::fs::write(models.join("notes.md"), "not a model").unwrap();
    let out = dir.path().join("out");
    let o = lumen(&[
        "batch",
        s(&models),
        "-o",
        s(&out),
        "--views",
        "3",
        "--size",
        "40x30",
        "--depth",
        "npy",
        "--normals",
        "--ids",
    ]);
    no_panic(&o);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines = report(&out.join("report.jsonl"));
    assert_eq!(lines.len(), 6, "{lines:?}");
    for l in &lines {
        assert_eq!(l["status"], "ok", "{l}");
        assert!(l["triangles"].as_u64().unwrap() > 0);
        assert!(l["milliseconds"].as_f64().unwrap() >= 0.0);
        assert_eq!(l["outputs"].as_array().unwrap().len(), 4);
    }
    for key in ["two.gltf", "sub/spheres.toml"] {
        for v in 0..3 {
            let base = out.join(key);
            let png = image::open(base.join(format!("{v:03}.png"))).unwrap();
            assert_eq!((png.width(), png.height()), (40, 30));
            let normals = image::open(base.join(format!("{v:03}.normals.png"))).unwrap();
            assert_eq!(normals.width(), 40);
            // The ID mask: 16-bit, object index + 1, 0 for the background.
            let ids = image::open(base.join(format!("{v:03}.ids.png")))
                .unwrap()
                .into_luma16();
            let seen: BTreeSet<u16> = ids.pixels().map(|p| p.0[0]).collect();
            assert!(seen.contains(&0) && seen.len() >= 2, "{key} {v}: {seen:?}");
            // Depth: float32 NPY of shape (30, 40), > 0 exactly where an ID is.
            let npy = std::fs::read(base.join(format!("{v:03}.depth.npy"))).unwrap();
            let hlen = u16::from_le_bytes([npy[8], npy[9]]) as usize;
            let header = std::str::from_utf8(&npy[10..10 + hlen]).unwrap();
            assert!(header.contains("'shape': (30, 40)"), "{header}");
            let depth: Vec<f32> = npy[10 + hlen..]
                .chunks(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect();
            assert_eq!(depth.len(), 1200);
            let covered = depth.iter().filter(|&&d| d > 0.0).count();
            let with_id = ids.pixels().filter(|p| p.0[0] > 0).count();
            assert!(covered > 0);
            // Both are drawn at the same size and camera without
            // supersampling: the same coverage.
            assert_eq!(covered, with_id, "{key} {v}");
        }
    }
    // Nothing else was written: no report line for notes.md, no temporary.
    assert!(!out.join("notes.md").exists());
    for e in walk(&out) {
        assert!(!e.to_string_lossy().contains(".lumen-"), "{}", e.display());
    }
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut all = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            all.extend(walk(&p));
        }
        all.push(p);
    }
    all
}

#[test]
fn bad_files_are_error_lines_and_never_stop_the_batch() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    write_gltf(&models.join("good.gltf"), 1);
    write_gltf(&models.join("also-good.gltf"), 1);
    // Malformed, truncated, unreadable (a dangling link: unreadable even as
    // root), and an extension lumen does not read.
    std::fs::write(models.join("garbage.glb"), b"glTF\x02\x00\x00\x00junk").unwrap();
    let mut half = std::fs::read_to_string(models.join("good.gltf")).unwrap();
    half.truncate(half.len() / 2);
    std::fs::write(models.join("truncated.gltf"), half).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(models.join("missing.glb"), models.join("gone.glb")).unwrap();
    let unsupported = dir.path().join("model.xyz");
    std::fs::write(&unsupported, "1 2 3").unwrap();
    // A model that fails half-way through its views: a directory stands
    // where its second view's PNG must be written.
    let out = dir.path().join("out");
    std::fs::create_dir_all(out.join("good.gltf/001.png")).unwrap();
    let missing = dir.path().join("no-such-dir");
    let o = lumen(&[
        "batch",
        s(&models),
        s(&unsupported),
        s(&missing),
        "-o",
        s(&out),
        "--views",
        "3",
        "--size",
        "16x16",
    ]);
    no_panic(&o);
    assert!(!o.status.success(), "a failed output must fail the batch");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("lumen: error:") && err.contains("report.jsonl"),
        "{err}"
    );
    let lines = report(&out.join("report.jsonl"));
    let st = status_of(&lines);
    let get = |k: &str, v: Option<u64>| st.get(&(k.to_owned(), v)).cloned().unwrap_or_default();
    // The half-way failure: views 0 and 2 written, view 1 an error.
    assert_eq!(get("good.gltf", Some(0)), "ok");
    assert_eq!(get("good.gltf", Some(1)), "error");
    assert_eq!(get("good.gltf", Some(2)), "ok");
    for v in 0..3 {
        assert_eq!(get("also-good.gltf", Some(v)), "ok");
    }
    for bad in [
        "garbage.glb",
        "truncated.gltf",
        "gone.glb",
        "model.xyz",
        "no-such-dir",
    ] {
        assert_eq!(get(bad, None), "error", "{bad}: {lines:?}");
    }
    let message = |k: &str| {
        lines
            .iter()
            .find(|l| l["key"] == k && l["status"] == "error")
            .map(|l| l["error"].as_str().unwrap().to_owned())
            .unwrap()
    };
    assert!(
        message("model.xyz").contains("unknown input type"),
        "{}",
        message("model.xyz")
    );
    assert!(message("gone.glb").contains("gone.glb"));
    assert!(message("good.gltf").contains("001.png"));
    assert_eq!(lines.len(), 3 + 3 + 5, "{lines:?}");
    // Every good output is a whole PNG; the failed one was not written.
    assert!(image::open(out.join("good.gltf/000.png")).is_ok());
    assert!(out.join("good.gltf/001.png").is_dir());
}

#[test]
fn a_second_run_skips_complete_views_and_renders_changed_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.gltf");
    let b = dir.path().join("b.gltf");
    write_gltf(&a, 1);
    write_gltf(&b, 1);
    let out = dir.path().join("out");
    let args = [
        "batch",
        s(&a),
        s(&b),
        "-o",
        s(&out),
        "--views",
        "2",
        "--size",
        "16x16",
        "--depth",
        "png16",
    ];
    assert!(lumen(&args).status.success());
    let first = report(&out.join("report.jsonl"));
    assert!(first.iter().all(|l| l["status"] == "ok"));
    // The 16-bit depth's range is stated: two positive distances.
    let r = first[0]["depth_range"].as_array().unwrap();
    assert!(r[0].as_f64().unwrap() > 0.0 && r[1].as_f64().unwrap() >= r[0].as_f64().unwrap());
    let o = lumen(&args);
    assert!(o.status.success());
    let second = report(&out.join("report.jsonl"));
    assert_eq!(second.len(), 4);
    assert!(
        second.iter().all(|l| l["status"] == "skipped"),
        "{second:?}"
    );
    // A changed input is rendered again (its outputs are older).
    std::thread::sleep(Duration::from_millis(20));
    write_gltf(&b, 2);
    assert!(lumen(&args).status.success());
    let st = status_of(&report(&out.join("report.jsonl")));
    assert_eq!(st[&("a.gltf".to_owned(), Some(0))], "skipped");
    assert_eq!(st[&("b.gltf".to_owned(), Some(0))], "ok");
    assert_eq!(st[&("b.gltf".to_owned(), Some(1))], "ok");
}

#[test]
fn a_killed_batch_resumes_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    let n = 40;
    for i in 0..n {
        write_gltf(&models.join(format!("m{i:02}.gltf")), 3);
    }
    let out = dir.path().join("out");
    let args = [
        "batch",
        s(&models),
        "-o",
        s(&out),
        "--views",
        "6",
        "--size",
        "160x120",
        "--depth",
        "npy",
        "--ids",
        "--threads",
        "1",
        "--ssaa",
        "2",
    ];
    let mut child = Command::new(LUMEN)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once the first outputs are reported.
    let start = Instant::now();
    let report_path = out.join("report.jsonl");
    let mut killed_early = false;
    loop {
        if let Some(_status) = child.try_wait().unwrap() {
            break;
        }
        let lines = std::fs::read_to_string(&report_path).map_or(0, |t| t.lines().count());
        if lines >= 3 {
            child.kill().unwrap();
            child.wait().unwrap();
            killed_early = true;
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "batch never reported"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    // Whatever the kill interrupted, every output on disk is whole: no
    // half-written file under an output name.
    for p in walk(&out) {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".png") {
            image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
        if name.ends_with(".npy") {
            assert_eq!(std::fs::metadata(&p).unwrap().len(), 128 + 160 * 120 * 4);
        }
    }
    let o = lumen(&args);
    no_panic(&o);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines = report(&report_path);
    let st = status_of(&lines);
    // One line per output, each ok or skipped, and every file present.
    assert_eq!(lines.len(), n * 6);
    assert_eq!(st.len(), n * 6);
    let skipped = st.values().filter(|v| *v == "skipped").count();
    assert!(st.values().all(|v| v == "ok" || v == "skipped"));
    if killed_early {
        assert!(skipped >= 1 && skipped < n * 6, "{skipped} skipped");
    } else {
        assert_eq!(skipped, n * 6);
    }
    for i in 0..n {
        for v in 0..6 {
            let base = out.join(format!("m{i:02}.gltf"));
            assert!(image::open(base.join(format!("{v:03}.png"))).is_ok());
            assert!(image::open(base.join(format!("{v:03}.ids.png"))).is_ok());
            assert!(base.join(format!("{v:03}.depth.npy")).is_file());
        }
    }
}

#[test]
fn shards_partition_the_inputs_for_every_count_up_to_8() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("deep/er")).unwrap();
    let mut all = BTreeSet::new();
    for i in 0..9 {
        let rel = if i % 3 == 0 {
            format!("deep/er/x{i}.gltf")
        } else {
            format!("x{i}.gltf")
        };
        write_gltf(&models.join(&rel), 1);
        all.insert(rel);
    }
    for n in 1..=8u32 {
        let out = dir.path().join(format!("out{n}"));
        let mut union = BTreeSet::new();
        let mut total = 0;
        for k in 0..n {
            let shard = format!("{k}/{n}");
            let o = lumen(&[
                "batch",
                s(&models),
                "-o",
                s(&out),
                "--size",
                "8x8",
                "--shard",
                &shard,
                "-q",
            ]);
            assert!(o.status.success());
            let lines = report(&out.join(format!("report-{k}-of-{n}.jsonl")));
            total += lines.len();
            union.extend(lines.iter().map(|l| l["key"].as_str().unwrap().to_owned()));
        }
        assert_eq!(total, all.len(), "n = {n}: an input in two shards");
        assert_eq!(union, all, "n = {n}");
    }
    let o = lumen(&[
        "batch",
        s(&models),
        "-o",
        s(&dir.path().join("x")),
        "--shard",
        "3/3",
    ]);
    assert!(!o.status.success());
}

#[test]
fn manifests_list_paths_and_per_file_options() {
    let dir = tempfile::tempdir().unwrap();
    write_gltf(&dir.path().join("a.gltf"), 1);
    write_gltf(&dir.path().join("b.gltf"), 1);
    let jsonl = dir.path().join("list.jsonl");
    std::fs::write(
        &jsonl,
        "{\"path\": \"a.gltf\", \"size\": [20, 10], \"views\": 2}\n\
         # a comment\n\n\
         {\"path\": \"b.gltf\", \"shading\": \"normals\"}\n\
         {\"path\": \"b.gltf\", \"size\": \"0x1\"}\n",
    )
    .unwrap();
    let txt = dir.path().join("list.txt");
    std::fs::write(&txt, "a.gltf\n").unwrap();
    let out = dir.path().join("out");
    let o = lumen(&["batch", s(&jsonl), "-o", s(&out), "--size", "12x12"]);
    assert!(!o.status.success(), "the bad line fails the batch");
    let lines = report(&out.join("report.jsonl"));
    assert_eq!(lines.len(), 2 + 1 + 1, "{lines:?}");
    assert_eq!(image::open(out.join("a.gltf/001.png")).unwrap().width(), 20);
    assert_eq!(image::open(out.join("b.gltf/000.png")).unwrap().width(), 12);
    let bad = lines.iter().find(|l| l["status"] == "error").unwrap();
    assert!(bad["error"].as_str().unwrap().contains("size"), "{bad}");
    assert!(
        bad["file"].as_str().unwrap().ends_with("list.jsonl:5"),
        "{bad}"
    );
    let out2 = dir.path().join("out2");
    assert!(
        lumen(&["batch", s(&txt), "-o", s(&out2), "-q"])
            .status
            .success()
    );
    assert!(out2.join("a.gltf/000.png").is_file());
}
