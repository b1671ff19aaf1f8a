//! Every corpus file and every kept regression through its target's body,
//! on stable Rust: `cargo test` in `fuzz/`. A crash found by a campaign is
//! copied into `regressions/TARGET/NAME` (a name that says what it was) and
//! stays here as a test.

use std::path::Path;

fn replay(target: &str, body: fn(&[u8])) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut n = 0;
    for dir in [root.join("corpus").join(target), root.join("regressions").join(target)] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let bytes = std::fs::read(e.path()).unwrap();
            eprintln!("{target}: {}", e.path().display());
            body(&bytes);
            n += 1;
        }
    }
    assert!(n > 0, "no corpus for {target}");
}

#[test]
fn gltf() {
    replay("gltf", lumen_fuzz::gltf);
}

#[test]
fn scene_file() {
    replay("scene_file", lumen_fuzz::scene_file);
}

#[test]
fn obj() {
    replay("obj", lumen_fuzz::obj);
}

#[test]
fn ply() {
    replay("ply", lumen_fuzz::ply);
}

#[test]
fn stl() {
    replay("stl", lumen_fuzz::stl);
}

#[test]
fn raster() {
    replay("raster", lumen_fuzz::raster);
}
