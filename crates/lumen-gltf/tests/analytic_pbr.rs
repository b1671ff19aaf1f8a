//! The analytic check of the metallic-roughness path: the shared
//! MetalRoughSpheresNoTextures model under one `KHR_lights_punctual`
//! directional light (added to the file here), no ambient, no tone
//! mapping, linear output, compared pixel by pixel with glTF 2.0's
//! Appendix B evaluated in this test, in `f64`, from the specification's
//! formulas (not calling lumen's BRDF), with `alpha = roughness^2`.
//!
//! Two reference geometries, both ray-cast here through each pixel
//! centre: the analytic spheres (centre and radius from each sphere's
//! bounds), and the triangle meshes the renderer drew, with the file's
//! vertex normals interpolated barycentrically at the hit (what a
//! rasterizer's perspective-correct interpolation gives). Measured at
//! 800 x 600 (the test prints it):
//!
//! - against the meshes, every channel value of all 176,748 within 1 level
//!   (roughness 0: none apart at all);
//! - against the analytic spheres, roughness 0 likewise, and above 0, 8 of
//!   148,560 values 2 apart: highlights of the smoothest lobes (roughness
//!   1/6, `alpha = 0.028`), where the tessellation's normal, up to 0.11
//!   degrees from the sphere's, moves the highlight. The mesh comparison
//!   shows these are the tessellation, not the BRDF.
//!
//! Before issue 15's last changes lumen clamped `alpha` to at least 1e-3;
//! at roughness 0 (a delta lobe: the specification's `D` is 0 everywhere
//! but at `n.h = 1`, and the Khronos Sample Viewer has no lower bound)
//! that lit a few pixels of each mirror highlight up to 255 levels above
//! the specification (107 of 28,188 values more than 1 level apart; with
//! the same clamp in the reference: 3 on the analytic spheres, 0 on the
//! meshes). lumen now follows the specification (see
//! `lumen_light::pbr::d_ggx`).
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
    let objects: Vec<&lumen_render::Object> = loaded
        .scene
        .objects
        .iter()
        .filter(|o| o.name.contains("_r"))
        .collect();
    let meshes: Vec<Vec<[glam::DVec3; 6]>> = objects.iter().map(|o| world_triangles(o)).collect();
    let spheres: Vec<(glam::DVec3, f64, [f64; 3], f64, f64)> = objects
        .iter()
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
    // Per group (roughness 0, a delta lobe; the rest) and reference
    // geometry (the analytic sphere's normal and point, or the mesh's
    // interpolated normal and point): channel values compared, how many
    // within 1 level, the largest difference and where.
    const GEOMETRY: [&str; 2] = ["analytic sphere", "mesh's interpolated normal"];
    let mut stats: Vec<[(usize, usize, i32, String); 2]> = (0..2)
        .map(|_| std::array::from_fn(|_| (0usize, 0usize, 0i32, String::new())))
        .collect();
    // The largest angle between the two normals, in degrees.
    let mut max_angle = 0.0f64;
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
            let Some((pm, nm)) = ray_mesh(&meshes[i], eye, (p - eye).normalize()) else {
                continue;
            };
            let na = (p - s.0).normalize();
            max_angle = max_angle.max(na.dot(nm).clamp(-1.0, 1.0).acos().to_degrees());
            let geo = [(na, (eye - p).normalize()), (nm, (eye - pm).normalize())];
            let px_val = img.get_pixel(px, py).0;
            for (g, (n, v)) in stats[usize::from(s.4 > 0.0)].iter_mut().zip(geo) {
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
    }
    for (name, gs) in ["roughness 0", "roughness > 0"].iter().zip(&stats) {
        for (geometry, g) in GEOMETRY.iter().zip(gs) {
            println!(
                "{name}, {geometry}: {} channel values, {} more than 1 level apart ({:.4} % within 1), max difference {} ({})",
                g.0,
                g.0 - g.1,
                g.1 as f64 / g.0.max(1) as f64 * 100.0,
                g.2,
                g.3
            );
        }
    }
    println!("largest angle between the mesh's and the sphere's normal: {max_angle:.3} degrees");
    for gs in &stats {
        assert!(
            gs[0].0 > 10_000 && gs[1].0 == gs[0].0,
            "{} {}",
            gs[0].0,
            gs[1].0
        );
    }
    assert!(stats[1][0].0 > 100_000, "{}", stats[1][0].0);
    // The mesh the renderer drew: every value of every group within 1 level.
    for (name, gs) in ["roughness 0", "roughness > 0"].iter().zip(&stats) {
        let g = &gs[1];
        assert_eq!(g.1, g.0, "{name}: {}", g.3);
    }
    // The analytic sphere: a mirror has no specular term off its delta's
    // support, so roughness 0 (diffuse only) matches it too. The smoothest
    // lobes above 0 (roughness 1/6) see the tessellation: a few values 2
    // apart (measured: 8 of 148,560), none more.
    assert_eq!(stats[0][0].1, stats[0][0].0, "{}", stats[0][0].3);
    let rough = &stats[1][0];
    assert!(rough.1 as f64 >= 0.9999 * rough.0 as f64, "{}", rough.3);
    assert!(rough.2 <= 2, "{}", rough.3);
}

/// The triangles of `o` in world space: three positions, three normals
/// (the file's vertex normals times the inverse transpose).
fn world_triangles(o: &lumen_render::Object) -> Vec<[glam::DVec3; 6]> {
    let m = o.transform.as_dmat4();
    let nm = glam::DMat3::from_mat4(m).inverse().transpose();
    let normals = o.mesh.normals.as_ref().unwrap();
    o.mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let p = |k: usize| m.transform_point3(o.mesh.positions[t[k] as usize].as_dvec3());
            let n = |k: usize| nm * normals[t[k] as usize].as_dvec3();
            [p(0), p(1), p(2), n(0), n(1), n(2)]
        })
        .collect()
}

/// The nearest hit of the ray `o + t d` on `tris` (Moller-Trumbore): the
/// point and the normalised barycentric interpolation of the vertex
/// normals there (what a rasterizer's perspective-correct interpolation
/// gives at the pixel centre).
fn ray_mesh(
    tris: &[[glam::DVec3; 6]],
    o: glam::DVec3,
    d: glam::DVec3,
) -> Option<(glam::DVec3, glam::DVec3)> {
    let mut best: Option<(f64, glam::DVec3)> = None;
    for t in tris {
        let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
        let pv = d.cross(e2);
        let det = e1.dot(pv);
        if det.abs() < 1e-18 {
            continue;
        }
        let inv = 1.0 / det;
        let tv = o - t[0];
        let u = tv.dot(pv) * inv;
        let qv = tv.cross(e1);
        let v = d.dot(qv) * inv;
        let dist = e2.dot(qv) * inv;
        if u < 0.0 || v < 0.0 || u + v > 1.0 || dist <= 0.0 {
            continue;
        }
        if best.is_none_or(|(b, _)| dist < b) {
            let n = (t[3] * (1.0 - u - v) + t[4] * u + t[5] * v).normalize();
            best = Some((dist, n));
        }
    }
    best.map(|(dist, n)| (o + d * dist, n))
}
