//! KHR_materials_transmission, KHR_materials_ior, KHR_materials_volume and
//! polished metals map to the traced renderer's material fields.

mod common;

use common::{Doc, TRIANGLE};
use lumen_gltf::{LoadOptions, load_slice};
use lumen_render::light::Material;
use lumen_render::math::Color;

fn material_of(material_json: &str) -> Material {
    loaded_with(material_json).scene.objects[0].materials.front
}

fn loaded_with(material_json: &str) -> lumen_gltf::Loaded {
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    let json = d.json(&format!(
        r#""scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_ior"],
  "extensionsRequired": ["KHR_materials_transmission", "KHR_materials_volume"],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}, "material": 0}}]}}],
  "materials": [{material_json}]"#
    ));
    load_slice(json.as_bytes(), None, "test.gltf", &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The rasterizer draws transmissive materials opaque, and says so; a
/// factor of 0 (or none) says nothing.
#[test]
fn transmission_warns_that_the_rasterizer_draws_it_opaque() {
    let w = lumen_gltf::Warning::TransmissionNotRasterized { materials: 1 };
    let l = loaded_with(
        r#"{"extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.5}}}"#,
    );
    assert!(l.warnings.contains(&w), "{:?}", l.warnings);
    assert!(w.to_string().contains("draws them opaque"));
    for m in [
        r#"{"extensions": {"KHR_materials_transmission": {"transmissionFactor": 0}}}"#,
        r#"{}"#,
    ] {
        let l = loaded_with(m);
        assert!(
            !l.warnings
                .iter()
                .any(|w| matches!(w, lumen_gltf::Warning::TransmissionNotRasterized { .. })),
            "{m}: {:?}",
            l.warnings
        );
    }
}

#[test]
fn glass_extensions_map_to_transmission_ior_and_absorption() {
    let m = material_of(
        r#"{"pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0.1},
            "extensions": {"KHR_materials_transmission": {"transmissionFactor": 0.8},
                           "KHR_materials_ior": {"ior": 1.33},
                           "KHR_materials_volume": {"thicknessFactor": 1, "attenuationColor": [0.5, 0.9, 1.5], "attenuationDistance": 2.5}}}"#,
    );
    assert_eq!(m.transmission, 0.8);
    assert_eq!(m.ior, 1.33);
    assert_eq!(m.absorption, Color::new(0.5, 0.9, 1.0));
    assert_eq!(m.absorption_distance, 2.5);
    assert!(!m.is_mirror());
}

#[test]
fn polished_metal_is_a_mirror_and_rough_metal_is_not() {
    let m = material_of(
        r#"{"pbrMetallicRoughness": {"baseColorFactor": [1, 0.8, 0.4, 1], "metallicFactor": 1, "roughnessFactor": 0}}"#,
    );
    assert_eq!(m.mirror, Color::new(1.0, 0.8, 0.4));
    assert_eq!(m.transmission, 0.0);
    let m =
        material_of(r#"{"pbrMetallicRoughness": {"metallicFactor": 1, "roughnessFactor": 0.2}}"#);
    assert!(!m.is_mirror());
    // Defaults: nothing traced-only, glTF's ior 1.5.
    let m = material_of(r#"{"pbrMetallicRoughness": {"metallicFactor": 0}}"#);
    assert!(!m.is_mirror() && !m.is_transmissive());
    assert_eq!(m.ior, 1.5);
    assert_eq!(m.absorption_distance, f32::INFINITY);
    // Bad values fall back to defined ones.
    let m = material_of(
        r#"{"extensions": {"KHR_materials_transmission": {"transmissionFactor": 7},
                           "KHR_materials_volume": {"attenuationDistance": -1, "attenuationColor": [1, 1]}}}"#,
    );
    assert_eq!(m.transmission, 1.0);
    assert_eq!(m.absorption_distance, f32::INFINITY);
    assert_eq!(m.absorption, Color::WHITE);
}
