//! Hostile files: absurd counts refused before allocation, budgets honoured,
//! and random bytes never panic.

use lumen_meshio::{Format, LoadOptions, load_slice};
use lumen_render::math::budget::Budget;
use proptest::prelude::*;

fn try_load(bytes: &[u8], format: Format, budget: &Budget) -> Result<usize, String> {
    load_slice(bytes, format, None, "h", &LoadOptions::default(), budget)
        .map(|l| l.scene.triangle_count())
        .map_err(|e| e.to_string())
}

#[test]
fn absurd_headers_are_refused_at_once() {
    let b = Budget::new(64 << 20);
    for (count, encoding) in [
        ("1099511627776", "binary_little_endian"),
        ("18446744073709551615", "binary_big_endian"),
        ("4000000000", "ascii"),
    ] {
        let ply = format!(
            "ply\nformat {encoding} 1.0\nelement vertex {count}\nproperty float x\n\
             property float y\nproperty float z\nelement face 1\n\
             property list uchar int vertex_indices\nend_header\n"
        );
        let e = try_load(ply.as_bytes(), Format::Ply, &b).unwrap_err();
        assert!(e.contains("promises") || e.contains("line"), "{e}");
    }
    // An element with no properties but a huge count.
    let ply = "ply\nformat binary_little_endian 1.0\nelement junk 1000000000000\nend_header\n";
    assert!(
        try_load(ply.as_bytes(), Format::Ply, &b)
            .unwrap_err()
            .contains("no data")
    );
    // A binary STL promising 2^32 - 1 triangles.
    let mut stl = vec![0u8; 84];
    stl[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = try_load(&stl, Format::Stl, &b).unwrap_err();
    assert!(e.contains("promises 4294967295 triangles"), "{e}");
    assert!(b.used() < 1 << 20, "{}", b.used());
}

#[test]
fn big_faces_are_counted_against_the_budget_and_the_triangle_cap() {
    // One face of 100 000 corners: a fan of 99 998 triangles.
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
    for i in 0..100_000 {
        obj.push_str(if i % 2 == 0 { " 1" } else { " 2" });
    }
    obj.push('\n');
    let small = Budget::new(1 << 20);
    let e = try_load(obj.as_bytes(), Format::Obj, &small).unwrap_err();
    assert!(e.contains("memory budget"), "{e}");
    let opts = LoadOptions {
        max_triangles: 1000,
        ..LoadOptions::default()
    };
    let e = load_slice(
        obj.as_bytes(),
        Format::Obj,
        None,
        "h",
        &opts,
        &Budget::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("more than the limit of 1000"), "{e}");
}

#[test]
fn out_of_range_and_non_finite_values_are_errors() {
    let ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
               property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
               end_header\n0 0 0\n3 0 0 -5\n";
    let e = try_load(ply.as_bytes(), Format::Ply, &Budget::default()).unwrap_err();
    assert!(e.contains("negative"), "{e}");
    let ply = ply.replace("-5", "7");
    let e = try_load(ply.as_bytes(), Format::Ply, &Budget::default()).unwrap_err();
    assert!(e.contains("index 7 is out of range"), "{e}");
    let obj = "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    assert!(try_load(obj.as_bytes(), Format::Obj, &Budget::default()).is_err());
}

fn seeds() -> Vec<(Format, Vec<u8>)> {
    vec![
        (
            Format::Obj,
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n".to_vec(),
        ),
        (
            Format::Ply,
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
              property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
              end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
                .to_vec(),
        ),
        (
            Format::Stl,
            b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
              endloop\nendfacet\nendsolid s\n"
                .to_vec(),
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600), f in 0usize..3) {
        let format = [Format::Obj, Format::Ply, Format::Stl][f];
        let budget = Budget::new(64 << 20);
        if let Err(e) = try_load(&bytes, format, &budget) {
            prop_assert!(e.starts_with("h: ") && !e.contains('\n'));
        }
    }

    #[test]
    fn mutated_seeds_never_panic(k in 0usize..3, edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8)) {
        let (format, mut bytes) = seeds().swap_remove(k);
        for (at, b) in edits {
            let i = at % bytes.len();
            bytes[i] = b;
        }
        let budget = Budget::new(64 << 20);
        if let Err(e) = try_load(&bytes, format, &budget) {
            prop_assert!(e.starts_with("h: ") && !e.contains('\n'));
        }
    }
}
