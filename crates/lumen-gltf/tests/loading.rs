//! Loading features, on the copied models in `tests/assets` and on small
//! synthetic documents: instancing, transforms, mirrored nodes, topologies,
//! index and attribute types, sparse accessors, materials, lights, cameras.

mod common;

use std::sync::Arc;

use common::{Doc, TRIANGLE, f32s, local_assets, u16s};
use lumen_gltf::{LoadOptions, SceneSelector, Warning, load, load_slice};
use lumen_render::light::Spot;
use lumen_render::math::{Color, Vec3};
use lumen_render::shade::{AlphaMode, Filter, Wrap};
use lumen_render::{Projection, RenderOptions, render};

fn opts() -> LoadOptions {
    LoadOptions::default()
}

fn load_json(json: &str) -> lumen_gltf::Loaded {
    load_slice(json.as_bytes(), None, "test.gltf", &opts()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn copied_models_load_on_a_fresh_clone() {
    // name, file, drawn triangles, nodes, objects, cameras
    let expected = [
        ("Box", "Box/Box.glb", 12, 2, 1, 0),
        (
            "BoxVertexColors",
            "BoxVertexColors/BoxVertexColors.glb",
            12,
            1,
            1,
            0,
        ),
        ("Triangle", "Triangle/Triangle.gltf", 1, 1, 1, 0),
        (
            "TriangleWithoutIndices",
            "TriangleWithoutIndices/TriangleWithoutIndices.gltf",
            1,
            1,
            1,
            0,
        ),
        ("SimpleMeshes", "SimpleMeshes/SimpleMeshes.gltf", 2, 2, 2, 0),
        ("Cameras", "Cameras/Cameras.gltf", 2, 3, 1, 2),
        (
            "OrientationTest",
            "OrientationTest/OrientationTest.glb",
            524,
            13,
            13,
            0,
        ),
    ];
    let dir = local_assets();
    for (name, file, tris, nodes, objects, cameras) in expected {
        let l = load(&dir.join(file), &opts()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(l.info.triangles, tris, "{name}");
        assert_eq!(l.info.nodes, nodes, "{name}");
        assert_eq!(l.scene.objects.len(), objects, "{name}");
        assert_eq!(l.cameras.len(), cameras, "{name}");
        assert!(l.used_default_lights, "{name}");
        assert_eq!(l.scene.camera_lights.len(), 1, "{name}");
        for o in &l.scene.objects {
            assert_eq!(o.mesh.validate(), Ok(()), "{name}");
        }
    }
}

#[test]
fn box_material_and_hierarchy() {
    let l = load(&local_assets().join("Box/Box.glb"), &opts()).unwrap();
    let o = &l.scene.objects[0];
    // Box: baseColorFactor (0.8, 0, 0), metallic 0, default roughness 1.
    let m = o.materials.front;
    assert!((m.diffuse.r - 0.8).abs() < 1e-6 && m.diffuse.g == 0.0);
    assert_eq!(m.ambient, m.diffuse);
    assert_eq!(m.shininess, 1.0);
    assert!(!o.double_sided);
    assert_eq!(o.alpha_mode, AlphaMode::Opaque);
    // The root node rotates Z-up to Y-up: the box's 1x1x1 extent stays
    // centred on the origin.
    let (lo, hi) = l.scene.bounds().unwrap();
    assert!((lo + Vec3::splat(0.5)).length() < 1e-5, "{lo}");
    assert!((hi - Vec3::splat(0.5)).length() < 1e-5, "{hi}");
    // The default camera looks at the centre from +Z.
    let eye = l.default_camera.position();
    assert!(eye.z > 1.0 && eye.x.abs() < 1e-5, "{eye}");
}

#[test]
fn vertex_colours_are_read() {
    let l = load(
        &local_assets().join("BoxVertexColors/BoxVertexColors.glb"),
        &opts(),
    )
    .unwrap();
    let colors = l.scene.objects[0].mesh.colors.as_ref().expect("COLOR_0");
    assert!(colors.iter().any(|c| c.r > 0.5 && c.b < 0.5));
    assert!(colors.iter().all(|c| c.is_finite()));
}

#[test]
fn simple_meshes_share_one_mesh_between_two_nodes() {
    let l = load(
        &local_assets().join("SimpleMeshes/SimpleMeshes.gltf"),
        &opts(),
    )
    .unwrap();
    let [a, b] = [&l.scene.objects[0], &l.scene.objects[1]];
    assert!(Arc::ptr_eq(&a.mesh, &b.mesh));
    assert_ne!(a.transform, b.transform);
    assert_eq!(l.info.unique_triangles, 1);
}

#[test]
fn cameras_model_has_a_perspective_and_an_orthographic_camera() {
    let l = load(&local_assets().join("Cameras/Cameras.gltf"), &opts()).unwrap();
    let kinds: Vec<_> = l.cameras.iter().map(|(_, c)| c.projection).collect();
    assert!(
        matches!(
            kinds[0],
            Projection::Perspective { aspect: Some(a), near, far: Some(f), fovy_deg }
                if (a - 1.0).abs() < 1e-6 && (near - 0.01).abs() < 1e-6 && (f - 100.0).abs() < 1e-4
                   && (fovy_deg - 0.7f32.to_degrees()).abs() < 1e-3
        ),
        "{kinds:?}"
    );
    assert!(
        matches!(kinds[1], Projection::Orthographic { half_height, .. } if (half_height - 1.0).abs() < 1e-6),
        "{kinds:?}"
    );
    // Both cameras sit at z = 3 looking down -Z at the quad (node
    // translation (0.5, 0.5, 3.0)).
    for (_, c) in &l.cameras {
        let p = c.position();
        assert!((p - Vec3::new(0.5, 0.5, 3.0)).length() < 1e-5, "{p}");
        let centre = c.view.transform_point3(Vec3::new(0.5, 0.5, 0.0));
        assert!(
            (centre - Vec3::new(0.0, 0.0, -3.0)).length() < 1e-5,
            "{centre}"
        );
    }
    assert_eq!(l.default_camera, l.cameras[0].1);
}

/// A one-triangle document with the given node JSON and mesh attributes.
fn triangle_doc(node: &str, material: &str) -> String {
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    d.json(&format!(
        r#""scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{node}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}{material}}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.2, 0.4, 0.6, 0.5], "metallicFactor": 0}},
                 "alphaMode": "MASK", "alphaCutoff": 0.25, "doubleSided": true,
                 "emissiveFactor": [0.5, 0.25, 0],
                 "extensions": {{"KHR_materials_emissive_strength": {{"emissiveStrength": 2}}}}}}]"#
    ))
}

#[test]
fn mirrored_nodes_keep_their_front_faces() {
    // A single-sided triangle facing +Z, mirrored in x: still facing +Z
    // (a mirror in x does not turn the plane), so seen from +Z it must be
    // drawn with back-face culling on.
    let json = triangle_doc(r#"{"mesh": 0, "scale": [-1, 1, 1]}"#, "");
    let l = load_json(&json);
    let o = &l.scene.objects[0];
    assert_eq!(o.transform, lumen_render::math::Mat4::IDENTITY);
    assert!(!o.double_sided);
    // The baked mesh is counter-clockwise seen from +Z again.
    let f = o.mesh.face_normals();
    assert!((f[0] - Vec3::Z).length() < 1e-6, "{:?}", f[0]);
    assert!((o.mesh.normals.as_ref().unwrap()[0] - Vec3::Z).length() < 1e-6);
    let cam = lumen_render::Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 45.0);
    let img = render(&l.scene, &cam, &RenderOptions::default().with_size(32, 32)).unwrap();
    let centre = img.get_pixel(16, 18).0;
    assert_ne!(&centre[..3], &[0, 0, 0], "the mirrored triangle was culled");
    // Unmirrored, the same view shows it too; from behind it is culled.
    let l = load_json(&triangle_doc(r#"{"mesh": 0}"#, ""));
    let back = lumen_render::Camera::look_at(Vec3::new(0.0, 0.0, -4.0), Vec3::ZERO, Vec3::Y, 45.0);
    let img = render(&l.scene, &back, &RenderOptions::default().with_size(32, 32)).unwrap();
    assert!(img.pixels().all(|p| p.0[..3] == [0, 0, 0]));
}

#[test]
fn trs_and_matrix_transforms_compose_with_the_parent() {
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    let json = d.json(&format!(
        r#""scenes": [{{"nodes": [0]}}],
  "nodes": [{{"translation": [10, 0, 0], "children": [1]}},
            {{"matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 0,5,0,1], "children": [2]}},
            {{"mesh": 0, "rotation": [0, 0, 0.7071068, 0.7071068]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}}}]}}]"#
    ));
    let l = load_json(&json);
    let m = l.scene.objects[0].transform;
    // world = T(10,0,0) * (S(2) then T(0,5,0)) * Rz(90): (1, 0, 0) -> (0, 1, 0)
    // -> (0, 2, 0) -> (0, 7, 0) -> (10, 7, 0).
    let p = m.transform_point3(Vec3::X);
    assert!((p - Vec3::new(10.0, 7.0, 0.0)).length() < 1e-5, "{p}");
}

#[test]
fn material_alpha_emission_and_double_sided() {
    let l = load_json(&triangle_doc(r#"{"mesh": 0}"#, r#", "material": 0"#));
    let o = &l.scene.objects[0];
    assert!(o.double_sided);
    assert_eq!(o.alpha_mode, AlphaMode::Mask(0.25));
    let m = o.materials.front;
    assert_eq!(m.alpha, 0.5);
    assert_eq!(m.emission, Color::new(1.0, 0.5, 0.0));
    assert_eq!(m.diffuse, Color::new(0.2, 0.4, 0.6));
    assert_eq!(o.materials.back, m);
}

#[test]
fn strips_fans_u8_indices_and_normalized_attributes() {
    let mut d = Doc::default();
    let quad = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let pos = d.vec3(&quad);
    let strip_idx = d.view(&[0u8, 1, 2, 3]);
    let strip = d.accessor(&format!(
        r#""bufferView": {strip_idx}, "componentType": 5121, "count": 4, "type": "SCALAR""#
    ));
    let fan_idx = d.view(&u16s(&[0, 1, 3, 2]));
    let fan = d.accessor(&format!(
        r#""bufferView": {fan_idx}, "componentType": 5123, "count": 4, "type": "SCALAR""#
    ));
    // COLOR_0 as normalised u8 RGBA, TEXCOORD_0 as normalised u16.
    let col = d.view(&[
        255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 0,
    ]);
    let colors = d.accessor(&format!(
        r#""bufferView": {col}, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4""#
    ));
    let uvv = d.view(&u16s(&[0, 0, 65535, 0, 0, 65535, 65535, 65535]));
    let uvs = d.accessor(&format!(
        r#""bufferView": {uvv}, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC2""#
    ));
    let json = d.json(&format!(
        r#""scenes": [{{"nodes": [0, 1, 2]}}],
  "nodes": [{{"mesh": 0}}, {{"mesh": 1}}, {{"mesh": 2}}],
  "meshes": [
    {{"primitives": [{{"attributes": {{"POSITION": {pos}, "COLOR_0": {colors}}}, "indices": {strip}, "mode": 5}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": {pos}}}, "indices": {fan}, "mode": 6}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": {pos}}}, "mode": 0}},
                     {{"attributes": {{"POSITION": {pos}}}, "mode": 1}},
                     {{"attributes": {{"POSITION": {pos}, "TEXCOORD_0": {uvs}}}, "mode": 4}}]}}]"#
    ));
    let l = load_json(&json);
    // strip: 2 triangles, fan: 2, points and lines skipped, list: 1.
    assert_eq!(l.scene.objects.len(), 3);
    assert_eq!(l.info.triangles, 5);
    assert!(
        l.warnings
            .iter()
            .any(|w| matches!(w, Warning::NotTriangles { mode, .. } if mode == "Points")),
        "{:?}",
        l.warnings
    );
    assert!(
        l.warnings
            .iter()
            .any(|w| matches!(w, Warning::NotTriangles { mode, .. } if mode == "Lines")),
        "{:?}",
        l.warnings
    );
    // Every converted triangle faces +Z (flat normals, no NORMAL given).
    for o in &l.scene.objects[..2] {
        for n in o.mesh.face_normals() {
            assert!((n - Vec3::Z).length() < 1e-6, "{}: {n}", o.name);
        }
        for n in o.mesh.normals.as_ref().unwrap() {
            assert!((*n - Vec3::Z).length() < 1e-6);
        }
    }
    // Flat shading unshares the vertices and copies the colours.
    let strip_mesh = &l.scene.objects[0].mesh;
    assert_eq!(strip_mesh.vertex_count(), 6);
    let c = strip_mesh.colors.as_ref().unwrap();
    assert_eq!(c[0], Color::new(1.0, 0.0, 0.0));
    assert_eq!(c[1], Color::new(0.0, 1.0, 0.0));
    // A primitive without a base colour texture keeps no UVs.
    assert!(l.scene.objects[2].mesh.uvs.is_none());
}

#[test]
fn smooth_normals_on_request() {
    let mut d = Doc::default();
    // Two triangles folded along the y axis, sharing two vertices.
    let pos = d.vec3(&[
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
    ]);
    let idx = d.view(&u16s(&[0, 1, 2, 0, 3, 1]));
    let ind = d.accessor(&format!(
        r#""bufferView": {idx}, "componentType": 5123, "count": 6, "type": "SCALAR""#
    ));
    let json = d.json(&format!(
        r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}, "indices": {ind}}}]}}]"#
    ));
    let flat = load_json(&json);
    assert_eq!(flat.scene.objects[0].mesh.vertex_count(), 6);
    let smooth = load_slice(
        json.as_bytes(),
        None,
        "fold.gltf",
        &opts().with_smooth_normals_when_missing(true),
    )
    .unwrap();
    let m = &smooth.scene.objects[0].mesh;
    assert_eq!(m.vertex_count(), 4);
    // The shared vertices average the two faces: pointing along +Z.
    let n0 = m.normals.as_ref().unwrap()[0];
    assert!(n0.x.abs() < 1e-6 && n0.z > 0.9, "{n0}");
}

#[test]
fn sparse_accessors_replace_elements() {
    let mut d = Doc::default();
    let base = d.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [9.0, 9.0, 9.0]]);
    let si = d.view(&u16s(&[2]));
    let sv = d.view(&f32s(&[0.0, 1.0, 0.0]));
    let json = d.json(
        r#""scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"mesh": 1}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 1}}]},
             {"primitives": [{"attributes": {"POSITION": 2}}]}]"#,
    );
    // Accessor 1: the base with element 2 replaced; accessor 2: zeros with
    // element 2 replaced (no buffer view).
    let json = json.replace(
        r#""accessors": ["#,
        &format!(
            r#""accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [9,9,9]}},
  {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0],
    "sparse": {{"count": 1, "indices": {{"bufferView": {si}, "componentType": 5123}}, "values": {{"bufferView": {sv}}}}}}},
  {{"componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [0,1,0],
    "sparse": {{"count": 1, "indices": {{"bufferView": {si}, "componentType": 5123}}, "values": {{"bufferView": {sv}}}}}}},"#
        ),
    );
    let _ = base; // accessor 3, the view-0 data the sparse ones refer to
    let l = load_json(&json);
    // Flat-shaded copies: the positions are the corners in order.
    let p = &l.scene.objects[0].mesh.positions;
    assert_eq!(p[2], Vec3::Y);
    assert_eq!(p[1], Vec3::X);
    let p = &l.scene.objects[1].mesh.positions;
    assert_eq!(p[0], Vec3::ZERO);
    assert_eq!(p[2], Vec3::Y);
}

#[test]
fn punctual_lights_are_placed_by_their_nodes() {
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    let json = d.json(&format!(
        r#""scenes": [{{"nodes": [0, 1, 2, 3]}}],
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {{"KHR_lights_punctual": {{"lights": [
     {{"type": "directional", "intensity": 2, "color": [1, 0.5, 0]}},
     {{"type": "point", "intensity": 10, "range": 5}},
     {{"type": "spot", "intensity": 3, "spot": {{"innerConeAngle": 0.1, "outerConeAngle": 0.5}}}}]}}}},
  "nodes": [{{"mesh": 0}},
            {{"rotation": [-0.7071068, 0, 0, 0.7071068], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
            {{"translation": [1, 2, 3], "extensions": {{"KHR_lights_punctual": {{"light": 1}}}}}},
            {{"translation": [0, 4, 0], "rotation": [-0.7071068, 0, 0, 0.7071068],
              "extensions": {{"KHR_lights_punctual": {{"light": 2}}}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}}}]}}]"#
    ));
    let opts = opts().with_exposure(0.5);
    let l = load_slice(json.as_bytes(), None, "lights.gltf", &opts).unwrap();
    assert!(!l.used_default_lights);
    assert!(l.scene.camera_lights.is_empty());
    assert_eq!(l.info.lights.directional, 1);
    assert_eq!(l.info.lights.point, 1);
    assert_eq!(l.info.lights.spot, 1);
    let [sun, point, spot] = [l.scene.lights[0], l.scene.lights[1], l.scene.lights[2]];
    // Rotated -90 degrees about x, the sun's -Z points down: the light
    // comes from +Y. Colour = color * intensity * exposure.
    assert!(sun.is_directional());
    assert!(
        (sun.position.truncate() - Vec3::Y).length() < 1e-5,
        "{:?}",
        sun.position
    );
    assert_eq!(sun.diffuse, Color::new(1.0, 0.5, 0.0));
    assert_eq!(point.position.truncate(), Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(point.diffuse, Color::splat(5.0));
    assert_eq!(
        point.attenuation,
        lumen_render::light::Attenuation::INVERSE_SQUARE
    );
    assert_eq!(point.range, Some(5.0));
    match spot.spot {
        Spot::Cone {
            direction,
            inner_cone_angle,
            outer_cone_angle,
        } => {
            assert!((direction - Vec3::NEG_Y).length() < 1e-5, "{direction}");
            assert_eq!((inner_cone_angle, outer_cone_angle), (0.1, 0.5));
        }
        s => panic!("{s:?}"),
    }
    assert_eq!(spot.position.truncate(), Vec3::new(0.0, 4.0, 0.0));
    assert_eq!(spot.range, None);
}

#[test]
fn scenes_are_chosen_by_index_or_name() {
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    let json = d.json(&format!(
        r#""scene": 1, "scenes": [{{"name": "one", "nodes": [0]}}, {{"name": "two", "nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"mesh": 0, "translation": [3, 0, 0]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}}}}}]}}]"#
    ));
    let with = |scene| {
        load_slice(
            json.as_bytes(),
            None,
            "scenes.gltf",
            &opts().with_scene(scene),
        )
    };
    assert_eq!(with(None).unwrap().scene.objects.len(), 2);
    assert_eq!(
        with(Some(SceneSelector::Index(0)))
            .unwrap()
            .scene
            .objects
            .len(),
        1
    );
    let named = with(Some(SceneSelector::Name("two".into()))).unwrap();
    assert_eq!(named.scene.objects.len(), 2);
    assert!(named.info.scene.contains("two"));
    let e = with(Some(SceneSelector::Index(5))).unwrap_err();
    assert!(e.to_string().contains("scene 5 does not exist"), "{e}");
    assert!(with(Some(SceneSelector::Name("three".into()))).is_err());
}

#[test]
fn samplers_map_to_wrap_and_filter() {
    // A 2x1 PNG stored in the buffer.
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 1, image::Rgba([255, 128, 0, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut d = Doc::default();
    let pos = d.vec3(&TRIANGLE);
    let uv = d.view(&f32s(&[0.0, 0.0, 1.0, 0.0, 0.5, 1.0]));
    let uva = d.accessor(&format!(
        r#""bufferView": {uv}, "componentType": 5126, "count": 3, "type": "VEC2""#
    ));
    let img = d.view(&png);
    let json = d.json(&format!(
        r#""scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": {pos}, "TEXCOORD_0": {uva}}}, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0,
      "extensions": {{"KHR_texture_transform": {{"offset": [0.5, 0], "scale": [2, 1]}}}}}}}}}}],
  "textures": [{{"source": 0, "sampler": 0}}],
  "samplers": [{{"magFilter": 9728, "wrapS": 33071, "wrapT": 33648}}],
  "images": [{{"bufferView": {img}, "mimeType": "image/png"}}]"#
    ));
    let l = load_json(&json);
    let o = &l.scene.objects[0];
    let t = o.texture.as_ref().expect("texture");
    assert_eq!((t.width(), t.height()), (2, 1));
    assert_eq!(t.sampler.filter, Filter::Nearest);
    assert_eq!(t.sampler.wrap_u, Wrap::ClampToEdge);
    assert_eq!(t.sampler.wrap_v, Wrap::MirroredRepeat);
    // sRGB decoded: 128 -> about 0.216.
    let c = t.sample_color(lumen_render::math::Vec2::new(0.25, 0.5));
    assert!((c.g - lumen_render::math::srgb_to_linear(128.0 / 255.0)).abs() < 1e-6);
    // KHR_texture_transform baked into the (flat-shaded) mesh's UVs:
    // u' = 2 u + 0.5.
    let uvs = o.mesh.uvs.as_ref().unwrap();
    assert!((uvs[1].x - 2.5).abs() < 1e-6, "{uvs:?}");
}
