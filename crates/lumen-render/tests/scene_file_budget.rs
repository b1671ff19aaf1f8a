//! The scene file's procedural meshes are counted against a memory budget
//! before they are built (`scene_file::parse_with_budget`): a file of a few
//! lines asking for 2^22 flat-shaded triangles is refused at once, with an
//! error that names the object and the bytes, instead of taking 600 MB and
//! only then failing the render's budget.

use std::path::Path;

use lumen_render::math::budget::Budget;
use lumen_render::scene_file::{self, ErrorKind, MESH_BYTES_PER_TRIANGLE, refuse_models};
use proptest::prelude::*;

fn sphere(slices: u32, stacks: u32) -> String {
    format!(
        "[[object]]\nmesh = \"sphere\"\nslices = {slices}\nstacks = {stacks}\nnormals = \"flat\"\n"
    )
}

#[test]
fn a_mesh_over_the_budget_is_refused_before_it_is_built() {
    let text = sphere(1024, 1024).repeat(2);
    let budget = Budget::new(64 << 20);
    let e = scene_file::parse_with_budget(&text, Path::new("."), &mut refuse_models, &budget)
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Value);
    let msg = e.to_string();
    assert!(msg.contains("object[0]"), "{msg}");
    assert!(
        msg.contains("a procedural mesh of 2095104 triangles needs 287.7 MiB"),
        "{msg}"
    );
    assert_eq!(budget.used(), 0, "nothing was charged (nor built)");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any number of spheres of any tessellation: the budget ends up charged
    /// exactly `MESH_BYTES_PER_TRIANGLE` bytes a triangle when the scene
    /// fits, and the file is refused when it does not; the budget is never
    /// overdrawn, and an unlimited budget reads the same scene as `parse`.
    #[test]
    fn every_triangle_is_charged(
        spheres in prop::collection::vec((3u32..200, 2u32..100), 1..5),
        limit in 1u64..(64 << 20),
    ) {
        let text: String = spheres.iter().map(|&(s, t)| sphere(s, t)).collect();
        let triangles: u64 = spheres.iter().map(|&(s, t)| u64::from(s) * (2 * u64::from(t) - 2)).sum();
        let budget = Budget::new(limit);
        let got = scene_file::parse_with_budget(&text, Path::new("."), &mut refuse_models, &budget);
        prop_assert!(budget.used() <= limit);
        if triangles * MESH_BYTES_PER_TRIANGLE <= limit {
            let f = got.unwrap();
            prop_assert_eq!(budget.used(), triangles * MESH_BYTES_PER_TRIANGLE);
            prop_assert_eq!(f.scene.triangle_count() as u64, triangles);
            let plain = scene_file::parse(&text, Path::new("."), &mut refuse_models).unwrap();
            prop_assert_eq!(plain.scene.triangle_count(), f.scene.triangle_count());
        } else {
            let e = got.unwrap_err();
            prop_assert!(e.to_string().contains("memory budget"), "{}", e);
        }
    }
}
