//! The glTF material extensions of the traced renderer: transmission, index
//! of refraction, volume absorption, and smooth metals as mirrors.
//!
//! The mapping (applied on top of [`PbrMaterial::to_material`]; the
//! rasterizer ignores every field set here, so rasterized images do not
//! change):
//!
//! | glTF | lumen `Material` |
//! |---|---|
//! | `KHR_materials_transmission.transmissionFactor` | `transmission` (clamped to `[0, 1]`; `transmissionTexture` is not read) |
//! | `KHR_materials_ior.ior` | `ior` (glTF's default 1.5; values below 1 are taken as 1) |
//! | `KHR_materials_volume.attenuationColor` | `absorption` (clamped to `[0, 1]`) |
//! | `KHR_materials_volume.attenuationDistance` | `absorption_distance` (default infinite: none; `thicknessFactor` is not used, the traced path length is) |
//! | `metallicFactor` with `roughnessFactor = 0` | `mirror = metallic * baseColor` (a polished metal is a mirror of its own colour) |

use gltf::json;
use lumen_light::Material;
use lumen_math::Color;

use crate::material::PbrMaterial;

fn factor(ext: Option<&json::Value>, key: &str) -> Option<f64> {
    ext.and_then(|v| v.get(key)).and_then(json::Value::as_f64)
}

/// `KHR_materials_transmission.transmissionFactor` of `m` in `[0, 1]`, 0
/// without the extension (or for a non-finite factor).
pub(crate) fn transmission(m: &json::Material) -> f64 {
    let t = m
        .extensions
        .as_ref()
        .and_then(|e| e.others.get("KHR_materials_transmission"));
    factor(t, "transmissionFactor")
        .filter(|t| t.is_finite())
        .map_or(0.0, |t| t.clamp(0.0, 1.0))
}

/// Sets the traced renderer's fields of `out` from the glTF material `m`
/// and its core parameters `p` (see the module doc).
pub(crate) fn apply(m: &json::Material, p: &PbrMaterial, out: &mut Material) {
    let others = m.extensions.as_ref().map(|e| &e.others);
    let get = |name: &str| others.and_then(|o| o.get(name));
    if let Some(t) = factor(get("KHR_materials_transmission"), "transmissionFactor")
        && t.is_finite()
    {
        out.transmission = t.clamp(0.0, 1.0) as f32;
    }
    out.ior = if p.ior.is_finite() {
        p.ior.max(1.0)
    } else {
        1.5
    };
    let volume = get("KHR_materials_volume");
    if let Some(c) = volume
        .and_then(|v| v.get("attenuationColor"))
        .and_then(|c| c.as_array())
        .filter(|c| c.len() == 3)
    {
        let ch = |i: usize| {
            c[i].as_f64()
                .filter(|v| v.is_finite())
                .unwrap_or(1.0)
                .clamp(0.0, 1.0) as f32
        };
        out.absorption = Color::new(ch(0), ch(1), ch(2));
    }
    if let Some(d) = factor(volume, "attenuationDistance")
        && d > 0.0
    {
        out.absorption_distance = d as f32;
    }
    if p.roughness == 0.0 && p.metallic > 0.0 && p.metallic.is_finite() {
        let k = p.metallic.min(1.0);
        let b = |i: usize| {
            if p.base_color[i].is_finite() {
                p.base_color[i].clamp(0.0, 1.0)
            } else {
                1.0
            }
        };
        out.mirror = Color::new(b(0), b(1), b(2)) * k;
    }
}
