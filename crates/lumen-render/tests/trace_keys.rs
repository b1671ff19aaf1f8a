//! The traced renderer's scene-file keys: material fields and `[render]`
//! options, their defaults and their range errors.

use std::path::Path;

use lumen_render::light::Material;
use lumen_render::math::Color;
use lumen_render::scene_file;
use lumen_render::{Object, RenderMethod, RenderOptions};

fn no_models(_: &Path) -> Result<Vec<Object>, String> {
    Err("no models in this test".into())
}

#[test]
fn material_and_render_keys_reach_the_scene() {
    let text = r#"
[materials.glass]
mirror = [0.1, 0.2, 0.3]
transmission = 0.75
ior = 1.33
absorption = [0.5, 0.6, 2.0]
absorption_distance = 3

[[object]]
mesh = "cube"
material = "glass"

[[object]]
mesh = "cube"

[render]
renderer = "trace"
depth = 7
shadows = true
"#;
    let f = scene_file::parse(text, Path::new("."), &mut no_models).unwrap();
    let m = f.scene.objects[0].materials.front;
    assert_eq!(m.mirror, Color::new(0.1, 0.2, 0.3));
    assert_eq!(m.transmission, 0.75);
    assert_eq!(m.ior, 1.33);
    assert_eq!(m.absorption, Color::new(0.5, 0.6, 1.0)); // clamped
    assert_eq!(m.absorption_distance, 3.0);
    assert_eq!(f.scene.objects[0].materials.back, m);
    // The defaults change nothing.
    let d = f.scene.objects[1].materials.front;
    assert_eq!(d, Material::GL_DEFAULT);
    assert!(!d.is_mirror() && !d.is_transmissive());
    assert_eq!(f.options.renderer, RenderMethod::Trace);
    assert_eq!(f.options.depth, 7);
    assert!(f.options.shadows);

    let f = scene_file::parse(
        "[[object]]\nmesh = \"cube\"\n",
        Path::new("."),
        &mut no_models,
    )
    .unwrap();
    let d = RenderOptions::default();
    assert_eq!(
        (f.options.renderer, f.options.depth, f.options.shadows),
        (d.renderer, d.depth, d.shadows)
    );
    assert_eq!(d.renderer, RenderMethod::Raster);
    assert!(!d.shadows);
}

#[test]
fn out_of_range_values_are_errors_at_their_key() {
    for (text, key) in [
        (
            "[materials.a]\ntransmission = 1.5\n",
            "materials.a.transmission",
        ),
        ("[materials.a]\nior = 0.5\n", "materials.a.ior"),
        ("[materials.a]\nior = nan\n", "materials.a.ior"),
        (
            "[materials.a]\nmirror = [-1, 0, 0]\n",
            "materials.a.mirror[0]",
        ),
        (
            "[materials.a]\nabsorption_distance = 0\n",
            "materials.a.absorption_distance",
        ),
        ("[render]\ndepth = 65\n", "render.depth"),
        ("[render]\ndepth = -1\n", "render.depth"),
    ] {
        let e = scene_file::parse(text, Path::new("."), &mut no_models).unwrap_err();
        assert_eq!(e.key.as_deref(), Some(key), "{text}: {e}");
    }
    let e = scene_file::parse(
        "[render]\nrenderer = \"path\"\n",
        Path::new("."),
        &mut no_models,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("renderer") || e.key.as_deref() == Some("render.renderer"),
        "{e}"
    );
}
