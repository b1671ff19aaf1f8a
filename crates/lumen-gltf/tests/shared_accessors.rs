//! Files whose many primitives name the same huge accessor (zero-filled,
//! with a sparse value, as positions or as indices) cost that accessor
//! once: the memory charged to the budget does not grow with the number of
//! primitives, and the same file with more primitives loads within the same
//! budget. Before each accessor was decoded once, a 2.9 KB file of this
//! kind took 1.25 GB and 39 s.
//!
//! The files are generated over a grid of accessor sizes, primitive counts
//! and uses (positions, indices, both), over an external `.bin` buffer
//! (charged by its size; accessors without a buffer view may have as many
//! elements as the buffers have bytes, at least 2^16).

use lumen_gltf::render::math::budget::Budget;
use lumen_gltf::{LoadOptions, load_with_budget};

/// A buffer of [`BIN`] zero bytes in `zeros.bin` (an accessor without a
/// buffer view may have as many elements as the buffers have bytes), the
/// views of a position, a sparse index and a sparse value, and the
/// accessors: 0 one position, 1 `count` positions (zeros but one sparse
/// value), 2 `count` u32 indices (zeros but one).
fn file(count: u64, prims: usize, positions_shared: bool, indices_shared: bool) -> String {
    let prim = match (positions_shared, indices_shared) {
        (true, true) => r#"{"attributes": {"POSITION": 1}, "indices": 2}"#,
        (true, false) => r#"{"attributes": {"POSITION": 1}}"#,
        (false, true) => r#"{"attributes": {"POSITION": 0}, "indices": 2}"#,
        (false, false) => r#"{"attributes": {"POSITION": 0}}"#,
    };
    let prims = vec![prim; prims].join(",");
    let sparse = r#""sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5121},
                    "values": {"bufferView": 2}}"#;
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
          "meshes": [{{"primitives": [{prims}]}}],
          "buffers": [{{"byteLength": {BIN}, "uri": "zeros.bin"}}],
          "bufferViews": [{{"buffer": 0, "byteLength": 12}}, {{"buffer": 0, "byteOffset": 32, "byteLength": 1}},
                          {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}],
          "accessors": [
            {{"bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3", "min": [0,0,0], "max": [0,0,0]}},
            {{"componentType": 5126, "count": {count}, "type": "VEC3", "min": [0,0,0], "max": [0,0,0], {sparse}}},
            {{"componentType": 5125, "count": {count}, "type": "SCALAR", {sparse}}}
          ]}}"#
    )
}

/// The buffer file's size.
const BIN: usize = 256 << 10;

/// Loads `text` under a budget of `limit` bytes; returns the bytes charged
/// or the error.
fn charged(dir: &std::path::Path, text: &str, limit: u64) -> Result<u64, String> {
    let path = dir.join("shared.gltf");
    std::fs::write(&path, text).unwrap();
    let budget = Budget::new(limit);
    load_with_budget(&path, &LoadOptions::default(), &budget)
        .map(|_| budget.used())
        .map_err(|e| e.to_string())
}

#[test]
fn primitives_sharing_an_accessor_cost_it_once() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("zeros.bin"), vec![0u8; BIN]).unwrap();
    for count in [3 * 1024u64, 3 * 65_536] {
        for (positions, indices) in [(true, false), (false, true), (true, true)] {
            let one = charged(dir.path(), &file(count, 1, positions, indices), u64::MAX)
                .unwrap_or_else(|e| panic!("{count} {positions} {indices}: {e}"));
            // Every size of the file is charged: at least the accessor's
            // 4 bytes a value and the buffer file.
            let values = if positions { 3 * count } else { count };
            assert!(one >= 4 * values + BIN as u64, "{one}");
            for prims in [2usize, 16, 64] {
                let text = file(count, prims, positions, indices);
                assert!(text.len() < 16 << 10);
                let many = charged(dir.path(), &text, u64::MAX).unwrap();
                // Only the file's own text and a few bytes an object grow.
                assert!(
                    many <= one + text.len() as u64 * 2 + 4096 * prims as u64,
                    "{count} values, {prims} primitives (positions {positions}, indices \
                     {indices}): {many} bytes charged against {one} for one primitive"
                );
                // So the file loads within a budget a little above one
                // primitive's cost.
                charged(dir.path(), &text, one * 2 + (64 << 10)).unwrap();
            }
        }
    }
}

#[test]
fn an_external_buffer_is_charged_by_its_size() {
    let dir = tempfile::tempdir().unwrap();
    // A buffer file of 4 times the byteLength the model gives; a budget
    // below its size refuses it before it is read.
    std::fs::write(dir.path().join("zeros.bin"), vec![0u8; 4 * BIN]).unwrap();
    let e = charged(dir.path(), &file(3, 1, false, false), 2 * BIN as u64).unwrap_err();
    assert!(
        e.contains("zeros.bin") && e.contains("memory budget"),
        "{e}"
    );
    let used = charged(dir.path(), &file(3, 1, false, false), u64::MAX).unwrap();
    assert!(used >= 4 * BIN as u64, "{used}");
}
