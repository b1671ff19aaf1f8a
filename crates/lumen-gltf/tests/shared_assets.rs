//! Every model of the shared asset set (`../shared/assets/gltf`, next to
//! the workspace) loads, with the triangle, node, light and camera counts
//! of its README table. Skipped, with a message, when the set is absent.

use std::path::{Path, PathBuf};

use lumen_gltf::{ErrorKind, LoadOptions, load};

fn assets() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets");
    if dir.join("README.md").is_file() {
        Some(dir)
    } else {
        eprintln!("skipping: {} is absent", dir.display());
        None
    }
}

/// One row of the README table.
#[derive(Debug)]
struct Row {
    name: String,
    file: String,
    triangles: usize,
    nodes: usize,
    lights: String,
    cameras: String,
    notes: String,
}

fn number(s: &str) -> usize {
    s.split_whitespace()
        .next()
        .unwrap()
        .replace(',', "")
        .parse()
        .unwrap()
}

fn rows(readme: &str) -> Vec<Row> {
    readme
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains('`'))
        .map(|l| {
            let c: Vec<&str> = l.split('|').map(str::trim).collect();
            // | name | file | source | license | triangles | nodes | normals | textures | lights | cameras | MB | notes |
            Row {
                name: c[1].to_owned(),
                file: c[2].trim_matches('`').to_owned(),
                triangles: number(c[5]),
                nodes: number(c[6]),
                lights: c[9].to_owned(),
                cameras: c[10].to_owned(),
                notes: c[12].to_owned(),
            }
        })
        .collect()
}

/// "5x point" -> (5, "point"); "no" -> 0.
fn light_count(s: &str) -> usize {
    if s == "no" {
        0
    } else {
        s.split('x').next().unwrap().parse().unwrap()
    }
}

#[test]
fn every_shared_model_loads_with_the_readme_counts() {
    let Some(dir) = assets() else {
        return;
    };
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let rows = rows(&readme);
    assert!(rows.len() >= 20, "{} rows", rows.len());
    let mut checked = 0;
    for row in &rows {
        let path = dir.join("gltf").join(&row.file);
        let required_unsupported = row.notes.contains("required: materials_iridescence");
        let result = load(&path, &LoadOptions::default());
        if required_unsupported {
            let err = result.expect_err(&row.name);
            assert!(
                matches!(&err.kind, ErrorKind::UnsupportedExtension(e) if e == "KHR_materials_iridescence"),
                "{err}"
            );
            assert!(err.to_string().contains("KHR_materials_iridescence"));
            assert!(err.to_string().contains("IridescenceSuzanne.glb"));
            checked += 1;
            continue;
        }
        let loaded = result.unwrap_or_else(|e| panic!("{}: {e}", row.name));
        let info = &loaded.info;
        assert_eq!(info.triangles, row.triangles, "{} triangles", row.name);
        assert_eq!(
            loaded.scene.triangle_count(),
            row.triangles,
            "{} scene triangles",
            row.name
        );
        assert_eq!(info.nodes, row.nodes, "{} nodes", row.name);
        assert_eq!(
            info.lights.total(),
            light_count(&row.lights),
            "{} lights",
            row.name
        );
        if row.lights.contains("point") {
            assert_eq!(info.lights.point, info.lights.total(), "{}", row.name);
        }
        if row.lights.contains("directional") {
            assert_eq!(info.lights.directional, info.lights.total(), "{}", row.name);
        }
        assert_eq!(
            loaded.used_default_lights,
            row.lights == "no",
            "{}",
            row.name
        );
        assert!(
            loaded.scene.lights.len() + loaded.scene.camera_lights.len() > 0,
            "{}",
            row.name
        );
        let cams = &info.cameras;
        match row.cameras.as_str() {
            "no" => assert_eq!(cams.total(), 0, "{}", row.name),
            "perspective" => {
                assert!(
                    cams.perspective >= 1 && cams.orthographic == 0,
                    "{}",
                    row.name
                )
            }
            "perspective, orthographic" => {
                assert!(
                    cams.perspective >= 1 && cams.orthographic >= 1,
                    "{}",
                    row.name
                )
            }
            other => panic!("{}: unknown camera column {other:?}", row.name),
        }
        assert_eq!(loaded.cameras.len(), cams.total());
        // "2 (1 unique)"-style entries.
        if let Some(u) = readme
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", row.name)))
            .and_then(|l| l.split('|').nth(5))
            .and_then(|c| c.split('(').nth(1))
        {
            assert_eq!(info.unique_triangles, number(u), "{} unique", row.name);
        }
        for o in &loaded.scene.objects {
            assert_eq!(o.mesh.validate(), Ok(()), "{} {}", row.name, o.name);
            assert!(o.mesh.normals.is_some(), "{} {}", row.name, o.name);
            assert!(o.transform.is_finite());
        }
        assert!(loaded.scene.bounds().is_some(), "{}", row.name);
        println!("{}\n", loaded.info);
        checked += 1;
    }
    assert_eq!(checked, rows.len());
}
