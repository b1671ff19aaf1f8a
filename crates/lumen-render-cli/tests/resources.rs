//! Hostile files of every kind lumen reads, each a few hundred bytes to a
//! few KB, run by the `lumen` binary in a child process under an address
//! space limit (`ulimit -v`, i.e. `setrlimit(RLIMIT_AS)` in the child shell
//! that `exec`s lumen) and a wall-clock guard: each must end with a clear
//! one-line error or a correct image, within the memory budget, never a
//! panic, an abort or a hang.
//!
//! The budget given to lumen (`--max-memory 256M`) is well below the
//! address-space limit (1 GiB: rayon's thread stacks and the binary's
//! mappings take some), so a file that slipped past the budget would show
//! as an abort ("memory allocation failed"), which fails the test.

#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const LUMEN: &str = env!("CARGO_BIN_EXE_lumen");
/// The child's address-space limit, KiB.
const LIMIT_KIB: u64 = 1 << 20;
/// Generous: a loaded CI machine, and debug builds.
const GUARD: Duration = Duration::from_secs(120);

struct Outcome {
    code: Option<i32>,
    stderr: String,
}

fn run(dir: &Path, args: &[&str]) -> Outcome {
    run_with(dir, "256M", args)
}

/// [`run`] with another `--max-memory`.
fn run_with(dir: &Path, max_memory: &str, args: &[&str]) -> Outcome {
    let mut cmd = String::from("ulimit -v ");
    cmd.push_str(&LIMIT_KIB.to_string());
    cmd.push_str("; exec \"$0\" \"$@\"");
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(&cmd)
        .arg(LUMEN)
        .args(["--max-memory", max_memory, "--quiet"])
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sh runs");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let mut stderr = String::new();
            use std::io::Read;
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut stderr)
                .unwrap();
            return Outcome {
                code: status.code(),
                stderr,
            };
        }
        if start.elapsed() > GUARD {
            let _ = child.kill();
            let _ = child.wait();
            panic!("lumen {args:?} still runs after {GUARD:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A file and whether it must fail (`Some(text in the message)`) or may
/// render.
struct Case {
    name: &'static str,
    bytes: Vec<u8>,
    error: Option<&'static str>,
}

fn gltf(json: &str) -> Vec<u8> {
    json.as_bytes().to_vec()
}

/// A 64-byte buffer of zeros and four views into it: a position, a uv, a
/// sparse index and a sparse value.
const VIEWS: &str = r#""buffers": [{"byteLength": 64, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA=="}],
  "bufferViews": [{"buffer": 0, "byteLength": 12}, {"buffer": 0, "byteOffset": 16, "byteLength": 8},
                  {"buffer": 0, "byteOffset": 32, "byteLength": 1}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}]"#;
/// Accessor: one position at the origin (view 0).
const POS: &str = r#"{"bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3", "min": [0,0,0], "max": [0,0,0]}"#;
/// Accessor: one texture coordinate (view 1).
const UV: &str = r#"{"bufferView": 1, "componentType": 5126, "count": 1, "type": "VEC2"}"#;

/// An accessor of `count` elements without a buffer view (zeros) but one
/// sparse value.
fn sparse(count: u64, component: u32, ty: &str, extra: &str) -> String {
    format!(
        r#"{{"componentType": {component}, "count": {count}, "type": "{ty}"{extra},
            "sparse": {{"count": 1, "indices": {{"bufferView": 2, "componentType": 5121}},
                        "values": {{"bufferView": 3}}}}}}"#
    )
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    // glTF: an accessor of 2^24 VEC3 that is all zeros but one sparse
    // value (so nearly all "zero-filled"), used by 64 primitives (2.9 KB:
    // it took 1.25 GB and 39 s with the default budget).
    let prims: Vec<String> = (0..64)
        .map(|_| r#"{"attributes": {"POSITION": 2}}"#.to_owned())
        .collect();
    v.push(Case {
        name: "zero-filled.gltf",
        bytes: gltf(&format!(
            r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
              "meshes": [{{"primitives": [{}]}}], {VIEWS},
              "accessors": [{POS}, {UV}, {}]}}"#,
            prims.join(","),
            sparse(16_777_216, 5126, "VEC3", r#", "min": [0,0,0], "max": [0,0,0]"#)
        )),
        error: Some("without a buffer view"),
    });
    // glTF: many primitives naming one huge accessor (zeros but one
    // sparse value), as positions, as indices, or both: each accessor is
    // decoded once and primitives of the same accessors share one mesh, so
    // these render within the budget that one primitive needs (before,
    // each primitive decoded its own copy).
    // A zero-filled accessor may have at most max(2^16, the file's buffer
    // bytes) elements, so in a file of a few KB the larger ones are refused
    // at once.
    for (count, prims, error) in [
        (1u64 << 16, 250usize, None),
        (1 << 16, 64, None),
        (1 << 18, 64, Some("without a buffer view")),
    ] {
        for (label, prim) in [
            ("positions", r#"{"attributes": {"POSITION": 2}}"#),
            (
                "indices",
                r#"{"attributes": {"POSITION": 0}, "indices": 3}"#,
            ),
            ("both", r#"{"attributes": {"POSITION": 2}, "indices": 3}"#),
        ] {
            let name = format!("shared-{label}-{count}-{prims}.gltf");
            let prims = vec![prim; prims].join(",");
            v.push(Case {
                name: Box::leak(name.into_boxed_str()),
                bytes: gltf(&format!(
                    r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
                      "meshes": [{{"primitives": [{prims}]}}], {VIEWS},
                      "accessors": [{POS}, {UV}, {}, {}]}}"#,
                    sparse(count, 5126, "VEC3", r#", "min": [0,0,0], "max": [0,0,0]"#),
                    sparse(count, 5125, "SCALAR", "")
                )),
                error,
            });
        }
    }
    // glTF: a strip of 2^24 indices over one vertex.
    v.push(Case {
        name: "strip.gltf",
        bytes: gltf(&format!(
            r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
              "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 2, "mode": 5}}]}}],
              {VIEWS}, "accessors": [{POS}, {UV}, {}]}}"#,
            sparse(16_777_216, 5125, "SCALAR", "")
        )),
        error: Some("without a buffer view"),
    });
    // glTF: 3000 nodes instancing one mesh of 128 primitives (384 000
    // objects).
    let nodes: Vec<String> = (0..3000).map(|_| r#"{"mesh":0}"#.to_owned()).collect();
    let roots: Vec<String> = (0..3000).map(|i| i.to_string()).collect();
    let prims: Vec<String> = (0..128)
        .map(|_| r#"{"attributes": {"POSITION": 0}}"#.to_owned())
        .collect();
    v.push(Case {
        name: "instances.gltf",
        bytes: gltf(&format!(
            r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [{}]}}], "nodes": [{}],
              "meshes": [{{"primitives": [{}]}}], {VIEWS}, "accessors": [{POS}]}}"#,
            roots.join(","),
            nodes.join(","),
            prims.join(",")
        )),
        error: Some("objects"),
    });
    // glTF: a truncated JPEG whose header says 13000 x 13000.
    let jpeg = huge_truncated_jpeg();
    let b64 = base64_encode(&jpeg);
    v.push(Case {
        name: "jpeg.gltf",
        bytes: gltf(&format!(
            r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
              "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "material": 0}}]}}],
              "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}],
              "textures": [{{"source": 0}}],
              "images": [{{"uri": "data:image/jpeg;base64,{b64}"}}],
              {VIEWS}, "accessors": [{POS}, {UV}]}}"#
        )),
        error: Some("texels"),
    });
    // PLY and STL headers promising 2^40 and 2^32 - 1 elements.
    v.push(Case {
        name: "huge.ply",
        bytes: b"ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\n\
                 property float x\nproperty float y\nproperty float z\nend_header\n"
            .to_vec(),
        error: Some("promises"),
    });
    let mut stl = vec![0u8; 84];
    stl[80..].copy_from_slice(&u32::MAX.to_le_bytes());
    v.push(Case {
        name: "huge.stl",
        bytes: stl,
        error: Some("promises"),
    });
    // OBJ: one face of 30 000 corners over 3 vertices: a fan whose 29 998
    // triangles cover the frame 30 000 times over, refused by the fill
    // estimate before drawing (it took 17 s to draw).
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
    for i in 0..30_000 {
        obj.push_str([" 1", " 2", " 3"][i % 3]);
    }
    obj.push('\n');
    v.push(Case {
        name: "fan.obj",
        bytes: obj.into_bytes(),
        error: Some("times over"),
    });
    // OBJ: mtllib naming a device.
    v.push(Case {
        name: "device.obj",
        bytes: b"mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
        error: None,
    });
    // Scene file: two flat-shaded spheres of 2^21 triangles each (600 MB
    // of meshes from 130 bytes), refused by the budget before the first is
    // built (it used to be built, and the render's budget refused it after).
    v.push(Case {
        name: "tessellation.toml",
        bytes: b"[[object]]\nmesh = \"sphere\"\nslices = 1024\nstacks = 1024\nnormals = \"flat\"\n\
                 [[object]]\nmesh = \"sphere\"\nslices = 1024\nstacks = 1024\nnormals = \"flat\"\n"
            .to_vec(),
        error: Some("a procedural mesh of 2095104 triangles"),
    });
    // Scene file: a traced render of a mirror-and-glass cube seen from
    // inside at depth 64, a ray tree the path weight does not prune
    // (3^64 rays a pixel): ends, by the tracer's per-pixel ray cap.
    v.push(Case {
        name: "trace-box.toml",
        bytes: b"[materials.glass]\ncolor = 0.1\nmirror = 1\ntransmission = 1\nior = 10\n\
                 [[object]]\nmesh = \"cube\"\nmaterial = \"glass\"\nscale = 3\n\
                 [camera]\neye = [0, 0, 2]\ntarget = [0, 0, 0]\n\
                 [light_model]\ntwo_sided = true\n\
                 [render]\nrenderer = \"trace\"\ndepth = 64\nsize = [8, 8]\n"
            .to_vec(),
        error: None,
    });
    // Scene file: a 16384 x 16384 render with supersampling refused by
    // size, and one within the size limit but beyond the budget.
    v.push(Case {
        name: "big.toml",
        bytes: b"[[object]]\nmesh = \"sphere\"\n[render]\nsize = [16384, 16384]\n".to_vec(),
        error: Some("memory budget"),
    });
    // Scene file: a 10000 x 10000 render that the budget allows
    // (`--max-memory 64G` below) but the address-space limit does not:
    // the target, or the final copy (`resolve`), is refused by the system,
    // a clear error and never an abort.
    v.push(Case {
        name: "huge-budget.toml",
        bytes: b"[[object]]\nmesh = \"cube\"\n[render]\nsize = [10000, 10000]\n".to_vec(),
        error: Some("could not allocate"),
    });
    v
}

/// A small JPEG whose frame header is patched to say 13000 x 13000, cut
/// short after its header.
fn huge_truncated_jpeg() -> Vec<u8> {
    let img = image::RgbImage::from_pixel(16, 16, image::Rgb([200, 100, 50]));
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new(&mut bytes)
        .encode_image(&img)
        .unwrap();
    let sof = bytes
        .windows(2)
        .position(|w| w == [0xFF, 0xC0])
        .expect("a baseline frame header");
    bytes[sof + 5..sof + 7].copy_from_slice(&13000u16.to_be_bytes());
    bytes[sof + 7..sof + 9].copy_from_slice(&13000u16.to_be_bytes());
    let sos = bytes
        .windows(2)
        .position(|w| w == [0xFF, 0xDA])
        .expect("a scan");
    bytes.truncate(sos + 20);
    bytes
}

fn base64_encode(b: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[test]
fn hostile_files_end_with_a_clear_error_or_an_image_within_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for case in cases() {
        assert!(case.bytes.len() < 64 << 10, "{} is not small", case.name);
        let path: PathBuf = dir.path().join(case.name);
        std::fs::write(&path, &case.bytes).unwrap();
        let out = dir.path().join(format!("{}.png", case.name));
        let memory = if case.name == "huge-budget.toml" {
            "64G"
        } else {
            "256M"
        };
        let o = run_with(
            dir.path(),
            memory,
            &["render", case.name, "-o", out.to_str().unwrap()],
        );
        let ok = match case.error {
            Some(text) => {
                o.code == Some(1)
                    && o.stderr.starts_with("lumen: error: ")
                    && o.stderr.contains(text)
                    && o.stderr.lines().count() == 1
                    && !out.exists()
            }
            None => o.code == Some(0) && out.exists(),
        };
        if !ok {
            failures.push(format!("{}: status {:?}: {}", case.name, o.code, o.stderr));
        }
        // `info` reads the same files without rendering.
        let o = run(dir.path(), &["info", case.name]);
        if o.code.is_none()
            || o.stderr.contains("internal error")
            || o.stderr.contains("memory allocation")
        {
            failures.push(format!(
                "info {}: status {:?}: {}",
                case.name, o.code, o.stderr
            ));
        }
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_fifo_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("x.toml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    for args in [
        vec!["info", "x.toml"],
        vec!["render", "x.toml", "-o", "o.png"],
    ] {
        let o = run(dir.path(), &args);
        assert_eq!(o.code, Some(1), "{}", o.stderr);
        assert!(o.stderr.contains("FIFO"), "{}", o.stderr);
    }
}

/// A traced render counts the tracer's copy of the triangles and its BVH
/// against the budget: 250 primitives sharing one zero-filled accessor of
/// 2^16 positions (2.9 KB, 5.5 million triangles) render with the
/// rasterizer, but traced they are refused by the budget before the BVH is
/// built (it used to be built, and abort under the address-space limit).
#[test]
fn a_traced_render_counts_its_bvh_against_the_budget() {
    let dir = tempfile::tempdir().unwrap();
    let case = cases()
        .into_iter()
        .find(|c| c.name == "shared-positions-65536-250.gltf")
        .expect("the case exists");
    std::fs::write(dir.path().join(case.name), &case.bytes).unwrap();
    let o = run(
        dir.path(),
        &["render", case.name, "--renderer", "trace", "-o", "t.png"],
    );
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.starts_with("lumen: error: ") && o.stderr.contains("memory budget"),
        "{}",
        o.stderr
    );
    assert!(
        o.stderr.contains("the tracer's copy of") || o.stderr.contains("the BVH over"),
        "{}",
        o.stderr
    );
    assert!(!dir.path().join("t.png").exists());
}
