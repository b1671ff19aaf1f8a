//! Bad input is an error that names the file and the problem, never a
//! panic.

mod common;

use std::path::Path;

use common::{Doc, TRIANGLE, local_assets, u16s};
use lumen_gltf::{ErrorKind, GltfError, LoadOptions, load, load_slice};

fn load_str(json: &str) -> Result<lumen_gltf::Loaded, GltfError> {
    load_slice(json.as_bytes(), None, "bad.gltf", &LoadOptions::default())
}

fn expect_err(json: &str, needle: &str) -> GltfError {
    let e = load_str(json).map(|_| ()).expect_err(needle);
    let msg = e.to_string();
    assert!(msg.starts_with("bad.gltf: "), "{msg}");
    assert!(msg.contains(needle), "{msg:?} lacks {needle:?}");
    e
}

fn triangle_with(indices: &[u16], rest: &str) -> String {
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    let iv = d.view(&u16s(indices));
    let ind = d.accessor(&format!(
        r#""bufferView": {iv}, "componentType": 5123, "count": {}, "type": "SCALAR""#,
        indices.len()
    ));
    d.json(&format!(
        r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}, "indices": {ind}}}]}}]{rest}"#
    ))
}

#[test]
fn malformed_json() {
    let e = expect_err(
        r#"{"asset": {"version": "2.0"}, "nodes": [ "#,
        "not a valid glTF file",
    );
    assert!(matches!(e.kind, ErrorKind::Parse(_)));
    expect_err("", "not a valid glTF file");
    expect_err(
        r#"{"asset": {"version": "2.0"}, "nodes": 5}"#,
        "not a valid glTF file",
    );
}

#[test]
fn truncated_glb() {
    let bytes = std::fs::read(local_assets().join("Box/Box.glb")).unwrap();
    for cut in [4, 11, 12, 20, 100, bytes.len() / 2, bytes.len() - 1] {
        let e = load_slice(&bytes[..cut], None, "Box.glb", &LoadOptions::default())
            .map(|_| ())
            .expect_err("truncated");
        let msg = e.to_string();
        assert!(msg.starts_with("Box.glb: "), "{msg}");
        assert!(matches!(e.kind, ErrorKind::Parse(_)), "{cut}: {msg}");
    }
}

#[test]
fn unsupported_required_extension_is_named() {
    let json = triangle_with(
        &[0, 1, 2],
        r#", "extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"]"#,
    );
    let e = expect_err(&json, "KHR_draco_mesh_compression");
    assert!(
        matches!(e.kind, ErrorKind::UnsupportedExtension(ref x) if x == "KHR_draco_mesh_compression")
    );
    // Required but supported: fine.
    let ok = triangle_with(
        &[0, 1, 2],
        r#", "extensionsUsed": ["KHR_materials_specular"], "extensionsRequired": ["KHR_materials_specular"]"#,
    );
    load_str(&ok).unwrap();
}

#[test]
fn indices_out_of_range_and_nan_positions() {
    let e = expect_err(&triangle_with(&[0, 1, 7], ""), "vertex 7");
    assert!(matches!(
        e.kind,
        ErrorKind::Mesh {
            mesh: 0,
            primitive: 0,
            ..
        }
    ));
    let mut d = Doc::default();
    let pos = d.vec3(&[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let json = d.json(&format!(
        r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}}}]}}]"#
    ));
    expect_err(&json, "not finite");
}

#[test]
fn accessors_and_views_beyond_their_buffers() {
    let json = triangle_with(&[0, 1, 2], "");
    // The index accessor claims 300 elements.
    let bad = json.replace(
        r#""count": 3, "type": "SCALAR""#,
        r#""count": 300, "type": "SCALAR""#,
    );
    expect_err(&bad, "do not fit");
    // A view beyond the buffer.
    let bad = json.replace(r#""byteLength": 6}"#, r#""byteLength": 6000}"#);
    expect_err(&bad, "extends beyond buffer");
    // A buffer shorter than its byteLength.
    let bad = json.replacen(
        r#""buffers": [{"byteLength": "#,
        r#""buffers": [{"byteLength": 9"#,
        1,
    );
    expect_err(&bad, "truncated file?");
    // Huge counts and offsets do not overflow or allocate.
    let bad = json.replace(
        r#""count": 3, "type": "SCALAR""#,
        r#""count": 18446744073709551615, "byteOffset": 18446744073709551615, "type": "SCALAR""#,
    );
    assert!(load_str(&bad).is_err());
    // Dangling references are errors, with or without validation.
    let bad = json.replace(r#""POSITION": 0"#, r#""POSITION": 42"#);
    assert!(load_str(&bad).is_err());
    let no_validation = LoadOptions::default().with_validate(false);
    let e = load_slice(bad.as_bytes(), None, "bad.gltf", &no_validation).unwrap_err();
    assert!(e.to_string().contains("accessor 42"), "{e}");
    let bad = json.replace(r#""nodes": [{"mesh": 0}]"#, r#""nodes": [{"mesh": 3}]"#);
    let e = load_slice(bad.as_bytes(), None, "bad.gltf", &no_validation).unwrap_err();
    assert!(e.to_string().contains("mesh 3 does not exist"), "{e}");
}

#[test]
fn node_cycles_are_refused() {
    let json = triangle_with(&[0, 1, 2], "");
    let bad = json.replace(
        r#""nodes": [{"mesh": 0}]"#,
        r#""nodes": [{"mesh": 0, "children": [1]}, {"children": [0]}]"#,
    );
    let no_validation = LoadOptions::default().with_validate(false);
    let e = load_slice(bad.as_bytes(), None, "cycle.gltf", &no_validation).unwrap_err();
    assert!(e.to_string().contains("reached twice"), "{e}");
}

/// Writes `json` as `model.gltf` in a new folder inside a temporary
/// directory (so that `..` has somewhere to go) and loads it.
fn load_in_folder(json: &str, files: &[(&str, &[u8])]) -> Result<lumen_gltf::Loaded, GltfError> {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("model");
    std::fs::create_dir(&model).unwrap();
    for (name, data) in files {
        std::fs::write(dir.path().join(name), data).unwrap();
    }
    let path = model.join("model.gltf");
    std::fs::write(&path, json).unwrap();
    load(&path, &LoadOptions::default())
}

fn external_buffer_doc(uri: &str) -> (String, Vec<u8>) {
    let mut d = Doc::default();
    let _ = d.vec3(&TRIANGLE);
    let json = d.json(
        r#""scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]"#,
    );
    let start = json.find("\"uri\": \"").unwrap() + 8;
    let end = start + json[start..].find('"').unwrap();
    (format!("{}{uri}{}", &json[..start], &json[end..]), d.bin)
}

#[test]
fn external_files_missing_and_escaping() {
    let (json, bin) = external_buffer_doc("tri.bin");
    // Present next to the model: loads.
    {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("tri.bin"), &bin).unwrap();
        std::fs::write(dir.path().join("m.gltf"), &json).unwrap();
        let l = load(&dir.path().join("m.gltf"), &LoadOptions::default()).unwrap();
        assert_eq!(l.info.triangles, 1);
    }
    // Missing.
    let e = load_in_folder(&json, &[]).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::MissingFile { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("model.gltf") && msg.contains("tri.bin") && msg.contains("buffer 0"),
        "{msg}"
    );
    // Escaping: the file exists one level up, but is refused.
    let (up, _) = external_buffer_doc("../tri.bin");
    let e = load_in_folder(&up, &[("tri.bin", &bin)]).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::UriRefused { .. }), "{e}");
    assert!(e.to_string().contains("../tri.bin"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let abs = dir.path().join("tri.bin");
    std::fs::write(&abs, &bin).unwrap();
    let (absolute, _) = external_buffer_doc(&abs.display().to_string().replace('\\', "/"));
    let e = load_in_folder(&absolute, &[]).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::UriRefused { .. }), "{e}");
    let (file_uri, _) = external_buffer_doc(&format!("file://{}", abs.display()));
    assert!(matches!(
        load_in_folder(&file_uri, &[]).unwrap_err().kind,
        ErrorKind::UriRefused { .. }
    ));
    // From memory without a base folder, external files cannot be used.
    let e = load_str(&json).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::UriRefused { .. }), "{e}");
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_the_folder_are_refused() {
    let (json, bin) = external_buffer_doc("tri.bin");
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("tri.bin"), &bin).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(outside.path().join("tri.bin"), dir.path().join("tri.bin")).unwrap();
    std::fs::write(dir.path().join("m.gltf"), &json).unwrap();
    let e = load(&dir.path().join("m.gltf"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::UriRefused { .. }), "{e}");
}

#[test]
fn missing_images_are_errors() {
    let json = triangle_with(&[0, 1, 2], r#", "images": [{"uri": "nowhere.png"}]"#);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("img.gltf");
    std::fs::write(&path, json).unwrap();
    let e = load(&path, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::MissingFile { .. }), "{e}");
    assert!(e.to_string().contains("image 0"), "{e}");
}

#[test]
fn a_missing_model_file_names_it() {
    let e = load(
        Path::new("/nonexistent/dir/model.glb"),
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with("/nonexistent/dir/model.glb: "),
        "{e}"
    );
    assert!(matches!(e.kind, ErrorKind::Io { .. }));
}

#[test]
fn iridescence_suzanne_names_the_extension() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/assets/gltf/IridescenceSuzanne/IridescenceSuzanne.glb");
    if !p.is_file() {
        eprintln!("skipping: {} is absent", p.display());
        return;
    }
    let e = load(&p, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("KHR_materials_iridescence"), "{e}");
}
