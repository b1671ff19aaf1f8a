//! Property tests: mutated real files (byte flips, truncations, changed
//! JSON numbers) never make the loader panic; it returns a scene or an
//! error naming the file. `catch_unwind` only reports which input
//! panicked: the claim is that the loader returns.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};

use common::local_assets;
use lumen_gltf::{LoadOptions, load_slice};
use proptest::prelude::*;

fn model(name: &str) -> Vec<u8> {
    std::fs::read(local_assets().join(name)).unwrap()
}

fn check(bytes: &[u8], what: &str) -> Result<(), TestCaseError> {
    for validate in [true, false] {
        let opts = LoadOptions::default().with_validate(validate);
        let r = catch_unwind(AssertUnwindSafe(|| {
            load_slice(bytes, None, "fuzz.glb", &opts)
        }));
        match r {
            Err(_) => {
                let path = std::env::temp_dir().join("lumen-gltf-fuzz-panic.bin");
                let _ = std::fs::write(&path, bytes);
                return Err(TestCaseError::fail(format!(
                    "{what}: the loader panicked (validate {validate}); input saved to {}",
                    path.display()
                )));
            }
            Ok(Err(e)) => prop_assert!(e.to_string().starts_with("fuzz.glb: "), "{e}"),
            Ok(Ok(l)) => {
                for o in &l.scene.objects {
                    prop_assert!(o.mesh.validate().is_ok());
                }
            }
        }
    }
    Ok(())
}

const GLBS: [&str; 3] = [
    "Box/Box.glb",
    "BoxVertexColors/BoxVertexColors.glb",
    "OrientationTest/OrientationTest.glb",
];

const GLTFS: [&str; 4] = [
    "Triangle/Triangle.gltf",
    "TriangleWithoutIndices/TriangleWithoutIndices.gltf",
    "SimpleMeshes/SimpleMeshes.gltf",
    "Cameras/Cameras.gltf",
];

/// Byte offsets of the integer and decimal literals of a JSON text.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_string = false;
    while i < text.len() {
        let c = text[i];
        if c == b'"' {
            in_string = !in_string;
        }
        if !in_string && (c.is_ascii_digit() || c == b'-') {
            let s = i;
            while i < text.len() && (text[i].is_ascii_digit() || b"-+.eE".contains(&text[i])) {
                i += 1;
            }
            out.push((s, i));
            continue;
        }
        i += 1;
    }
    out
}

const VALUES: [&str; 12] = [
    "0",
    "1",
    "2",
    "3",
    "-1",
    "255",
    "65535",
    "4294967295",
    "4294967296",
    "18446744073709551615",
    "1e39",
    "5126",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(384))]

    /// Random byte changes anywhere in a GLB (header, JSON, binary chunk).
    #[test]
    fn mutated_glb_bytes_never_panic(
        file in 0..GLBS.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
    ) {
        let mut bytes = model(GLBS[file]);
        for (at, v) in &edits {
            let i = at.index(bytes.len());
            bytes[i] = *v;
        }
        check(&bytes, GLBS[file])?;
    }

    /// Truncated GLB files.
    #[test]
    fn truncated_glb_never_panics(file in 0..GLBS.len(), cut in any::<prop::sample::Index>()) {
        let bytes = model(GLBS[file]);
        let n = cut.index(bytes.len());
        check(&bytes[..n], GLBS[file])?;
    }

    /// JSON numbers (indices, counts, offsets, strides, component types,
    /// modes) replaced by edge values.
    #[test]
    fn mutated_json_numbers_never_panic(
        file in 0..GLTFS.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0..VALUES.len()), 1..5),
    ) {
        let mut text = model(GLTFS[file]);
        for (at, v) in &edits {
            let nums = numbers(&text);
            let (s, e) = nums[at.index(nums.len())];
            text.splice(s..e, VALUES[*v].bytes());
        }
        check(&text, GLTFS[file])?;
    }

    /// The same in the JSON chunk of a GLB (whose binary chunk then holds
    /// real data for the mutated views to point into).
    #[test]
    fn mutated_glb_json_numbers_never_panic(
        file in 0..GLBS.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0..VALUES.len()), 1..5),
    ) {
        let bytes = model(GLBS[file]);
        let json_len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        let mut json = bytes[20..20 + json_len].to_vec();
        for (at, v) in &edits {
            let nums = numbers(&json);
            let (s, e) = nums[at.index(nums.len())];
            json.splice(s..e, VALUES[*v].bytes());
        }
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let bin = &bytes[20 + json_len.div_ceil(4) * 4..];
        let mut out = b"glTF".to_vec();
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&((20 + json.len() + bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
        out.extend_from_slice(&json);
        out.extend_from_slice(bin);
        check(&out, GLBS[file])?;
    }
}
