//! The analytic check of the metallic-roughness path: the shared
//! MetalRoughSpheresNoTextures model under one `KHR_lights_punctual`
//! directional light (added to the file here), no ambient, no tone
//! mapping, linear output, compared pixel by pixel with glTF 2.0's
//! Appendix B evaluated in this test, in `f64`, from the specification's
//! formulas (not calling lumen's BRDF), on analytic spheres ray-cast here
//! (centre and radius from each sphere's bounds).
//!
//! Measured at 800 x 600 (the test prints it): roughness > 0, 148,560
//! channel values, 99.9946 % within 1 level, at most 2 apart; roughness 0
//! (a delta lobe in the specification), 28,188 values, 99.62 % within 1,
//! the rest the few pixels of each mirror highlight.
//!
//! Pixels next to a silhouette (a 3 x 3 neighbourhood not all on the same
//! sphere) are left out: coverage there depends on the tessellation.

use lumen_gltf::LoadOptions;
use lumen_render::light::LightModel;
use lumen_render::math::Color;
use lumen_render::shade::Encoding;
use lumen_render::{MaterialModel, RenderOptions, render};

const E_LUX: f64 = 3.0;

/// Appendix B's BRDF times `E (n.l)`, for one channel of base colour `c`.
fn appendix_b(c: f64, metallic: f64, roughness: f64, n: [f64; 3], l: [f64; 3], v: [f64; 3]) -> f64 {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let nl = dot(n, l);
    let nv = dot(n, v);
    if nl <= 0.0 || nv <= 0.0 {
        return 0.0;
    }
    let h = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
    let hl = dot(h, h).sqrt();
    let h = [h[0] / hl, h[1] / hl, h[2] / hl];
    let nh = dot(n, h);
    let vh = dot(v, h).abs();
    let a = roughness * roughness;
    let a2 = a * a;
    // D: Trowbridge-Reitz.
    let f = nh * nh * (a2 - 1.0) + 1.0;
    let d = if f > 0.0 {
        a2 / (std::f64::consts::PI * f * f)
    } else {
        0.0
    };
    // V: height-correlated Smith.
    let den = nl * (nv * nv * (1.0 - a2) + a2).sqrt() + nv * (nl * nl * (1.0 - a2) + a2).sqrt();
    let vis = if den > 0.0 { 0.5 / den } else { 0.0 };
    let specular = vis * d;
    let w = (1.0 - vh).powi(5);
    let metal = specular * (c + (1.0 - c) * w);
    let fd = 0.04 + 0.96 * w;
    let dielectric = (1.0 - fd) * c / std::f64::consts::PI + fd * specular;
    let brdf = (1.0 - metallic) * dielectric + metallic * metal;
    brdf * E_LUX * nl
}

/// The model with one directional light of `E_LUX` lux whose node is
/// rotated by -30 degrees about X: the light travels along its node's -Z,
/// so the direction towards it is `(0, sin 30, cos 30)`.
fn with_light(glb: &[u8]) -> Vec<u8> {
    let jlen = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json: gltf::json::Value =
        gltf::json::deserialize::from_slice(&glb[20..20 + jlen]).unwrap();
    let bin = &glb[20 + jlen..];
    let half = (-30f64).to_radians() / 2.0;
    let nodes = json["nodes"].as_array_mut().unwrap();
    nodes.push(serde_light_node(half));
    let li = nodes.len() - 1;
    json["scenes"][0]["nodes"]
        .as_array_mut()
        .unwrap()
        .push(li.into());
    json["extensionsUsed"] = vec!["KHR_lights_punctual"].into();
    json["extensions"] = gltf::json::deserialize::from_str(&format!(
        r#"{{"KHR_lights_punctual": {{"lights": [{{"type": "directional", "intensity": {E_LUX}}}]}}}}"#
    ))
    .unwrap();
    let mut j = gltf::json::serialize::to_vec(&json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let total = 12 + 8 + j.len() + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(bin);
    out
}

fn serde_light_node(half: f64) -> gltf::json::Value {
    gltf::json::deserialize::from_str(&format!(
        r#"{{"name": "sun", "rotation": [{}, 0, 0, {}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}"#,
        half.sin(),
        half.cos()
    ))
    .unwrap()
}

#[test]
fn metal_rough_spheres_match_appendix_b() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(
        "../../../shared/assets/gltf/MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb",
    );
    if !path.is_file() {
        assert!(
            std::env::var_os("CI").is_none(),
            "{} is absent in CI",
            path.display()
        );
        eprintln!("skipping: {} is absent", path.display());
        return;
    }
    let glb = std::fs::read(&path).unwrap();
    let bytes = with_light(&glb);
    let loaded =
        lumen_gltf::load_slice(&bytes, None, "spheres.glb", &LoadOptions::default()).unwrap();
    assert!(!loaded.used_default_lights);
    assert_eq!(loaded.scene.lights.len(), 1);
    let (w, h) = (800u32, 600u32);
    let mut options = RenderOptions::default().with_size(w, h);
    options.material_model = MaterialModel::Pbr;
    options.encoding = Encoding::Linear;
    options.light_model = LightModel::OPENGL.with_ambient(Color::BLACK);
    let camera = loaded.default_camera;
    let img = render(&loaded.scene, &camera, &options).unwrap();

    // The spheres: centre, radius, base colour, metallic, roughness.
    let spheres: Vec<(glam::DVec3, f64, [f64; 3], f64, f64)> = loaded
        .scene
        .objects
        .iter()
        .filter(|o| o.name.contains("_r"))
        .map(|o| {
            let (lo, hi) = o.world_bounds().unwrap();
            let f = o.pbr.as_ref().unwrap().surface.factors;
            (
                ((lo + hi) * 0.5).as_dvec3(),
                f64::from(hi.x - lo.x) * 0.5,
                [f.base_color.r, f.base_color.g, f.base_color.b].map(f64::from),
                f64::from(f.metallic),
                f64::from(f.roughness),
            )
        })
        .collect();
    assert!(spheres.len() >= 25, "{}", spheres.len());

    let vp = (camera.projection.matrix(w as f32 / h as f32) * camera.view)
        .as_dmat4()
        .inverse();
    let eye = camera
        .view
        .as_dmat4()
        .inverse()
        .transform_point3(glam::DVec3::ZERO);
    let l = glam::DVec3::new(0.0, 30f64.to_radians().sin(), 30f64.to_radians().cos());
    let hit = |x: f64, y: f64| -> Option<(usize, glam::DVec3)> {
        let ndc = glam::DVec2::new(x / f64::from(w) * 2.0 - 1.0, 1.0 - y / f64::from(h) * 2.0);
        let far = vp.project_point3(glam::DVec3::new(ndc.x, ndc.y, 1.0));
        let d = (far - eye).normalize();
        let mut best: Option<(f64, usize)> = None;
        for (i, s) in spheres.iter().enumerate() {
            let oc = eye - s.0;
            let b = oc.dot(d);
            let c = oc.length_squared() - s.1 * s.1;
            let disc = b * b - c;
            if disc > 0.0 {
                let t = -b - disc.sqrt();
                if t > 0.0 && best.is_none_or(|(bt, _)| t < bt) {
                    best = Some((t, i));
                }
            }
        }
        best.map(|(t, i)| (i, eye + d * t))
    };
    // Per group (roughness 0: the spec's delta highlight; the rest):
    // channel values compared, within 1 level, the largest difference.
    let mut stats = [
        (0usize, 0usize, 0i32, String::new()),
        (0, 0, 0, String::new()),
    ];
    for py in 1..h - 1 {
        for px in 1..w - 1 {
            let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
            let Some((i, p)) = hit(x, y) else { continue };
            let interior = (-1..=1).all(|dy| {
                (-1..=1).all(|dx| hit(x + f64::from(dx), y + f64::from(dy)).map(|h| h.0) == Some(i))
            });
            if !interior {
                continue;
            }
            let s = &spheres[i];
            let n = (p - s.0).normalize();
            let v = (eye - p).normalize();
            let px_val = img.get_pixel(px, py).0;
            let g = &mut stats[usize::from(s.4 > 0.0)];
            for (k, (&got, &c)) in px_val.iter().zip(&s.2).enumerate() {
                let e = appendix_b(c, s.3, s.4, n.to_array(), l.to_array(), v.to_array());
                let expected = (e.clamp(0.0, 1.0) * 255.0).round() as i32;
                let diff = (i32::from(got) - expected).abs();
                if diff > g.2 {
                    g.2 = diff;
                    g.3 = format!(
                        "pixel ({px}, {py}) channel {k}: lumen {} vs {expected}, metallic {} roughness {}",
                        got, s.3, s.4
                    );
                }
                g.0 += 1;
                g.1 += usize::from(diff <= 1);
            }
        }
    }
    for (name, g) in ["roughness 0", "roughness > 0"].iter().zip(&stats) {
        println!(
            "{name}: {} channel values, {:.4} % within 1 level, max difference {} ({})",
            g.0,
            g.1 as f64 / g.0.max(1) as f64 * 100.0,
            g.2,
            g.3
        );
    }
    let [zero, rough] = &stats;
    assert!(
        rough.0 > 100_000 && zero.0 > 10_000,
        "{} {}",
        rough.0,
        zero.0
    );
    // Every roughness above 0: at least 99.99 % of the values within 1
    // level (measured: 99.9946 %), none more than 2 apart (the highlights of
    // the smoothest lobes, roughness 1/6, on the tessellated sphere whose
    // interpolated normal is not exactly the analytic one).
    assert!(rough.1 as f64 >= 0.9999 * rough.0 as f64, "{}", rough.3);
    assert!(rough.2 <= 2, "{}", rough.3);
    // Roughness 0 is a delta lobe in the specification (alpha = 0); lumen
    // clamps alpha to 1e-3 (lumen_light::pbr::MIN_ALPHA), which lights a
    // few pixels at each mirror highlight: at most 3 pixels a sphere.
    let spheres_zero = spheres.iter().filter(|s| s.4 == 0.0).count();
    assert!(
        zero.0 - zero.1 <= 3 * 3 * spheres_zero,
        "{} {}",
        zero.0 - zero.1,
        zero.3
    );
}
