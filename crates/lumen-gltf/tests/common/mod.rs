//! Builds small glTF documents with one embedded buffer, for tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// This crate's `tests/assets` folder (small models copied with their
/// licences), inside the package so that its tests run when it is packaged
/// alone.
pub fn local_assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/assets")
}

/// Little-endian bytes of `f32`s.
pub fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of `u16`s.
pub fn u16s(v: &[u16]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of `u32`s.
pub fn u32s(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in data.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A document under construction: one buffer (as a data URI), its views
/// and accessors; the caller writes meshes, nodes and the rest as JSON.
#[derive(Default)]
pub struct Doc {
    pub bin: Vec<u8>,
    pub views: Vec<String>,
    pub accessors: Vec<String>,
}

impl Doc {
    /// Appends `bytes` as a buffer view (4-byte aligned); returns its index.
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#,
            self.bin.len(),
            bytes.len()
        ));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    /// Adds an accessor with raw JSON fields; returns its index.
    pub fn accessor(&mut self, fields: &str) -> usize {
        self.accessors.push(format!("{{{fields}}}"));
        self.accessors.len() - 1
    }

    /// Adds a VEC3 float accessor over new data (with min and max).
    pub fn vec3(&mut self, v: &[[f32; 3]]) -> usize {
        let flat: Vec<f32> = v.iter().flatten().copied().collect();
        let view = self.view(&f32s(&flat));
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in v {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let f = |a: [f32; 3]| {
            a.iter()
                .map(|x| {
                    if x.is_finite() {
                        format!("{x}")
                    } else {
                        "0".into()
                    }
                })
                .collect::<Vec<_>>()
                .join(",")
        };
        self.accessor(&format!(
            r#""bufferView": {view}, "componentType": 5126, "count": {}, "type": "VEC3", "min": [{}], "max": [{}]"#,
            v.len(),
            f(lo),
            f(hi)
        ))
    }

    /// The whole document, `rest` being the other top-level members
    /// (`"meshes": [...], "nodes": [...], ...`, without a trailing comma).
    pub fn json(&self, rest: &str) -> String {
        format!(
            r#"{{"asset": {{"version": "2.0"}}, {rest},
  "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
  "bufferViews": [{}],
  "accessors": [{}]}}"#,
            self.bin.len(),
            base64(&self.bin),
            self.views.join(","),
            self.accessors.join(",")
        )
    }
}

/// The three corners of a triangle in z = 0 facing +Z (counter-clockwise
/// seen from +Z).
pub const TRIANGLE: [[f32; 3]; 3] = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];
