//! Tutorial: a scene from a TOML scene file, rendered to PNG.
//!
//! `cargo run -p lumen-render --example scene_file [SCENE.toml] [OUT.png]`
//!
//! Without arguments, renders the scene text below (a red sphere on a floor
//! under a spot light; the format is in `docs/scene-format.md`) to
//! `scene-file.png`. With a path, renders that file (glTF models that it
//! names are refused here; the `lumen` command loads them).

use std::path::Path;

use lumen_render::render;
use lumen_render::scene_file::{self, refuse_models};

const SCENE: &str = r#"
[camera]
eye = [0, 2, 5]
target = [0, 0, 0]
fovy = 40

[[light]]
position = [0, 3, 0]
direction = [0, -1, 0]
cutoff = 35
exponent = 8

[materials.red]
diffuse = [0.8, 0.1, 0.1]
specular = 0.5
shininess = 40

[[object]]
mesh = "sphere"
material = "red"

[[object]]
mesh = "plane"
n = 16
size = 6
translate = [0, -1, 0]

[render]
size = [320, 240]
shading = "phong"
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = match args.next() {
        Some(path) => scene_file::load(&path, &mut refuse_models)?,
        None => scene_file::parse(SCENE, Path::new("."), &mut refuse_models)?,
    };
    let out = args.next().unwrap_or_else(|| "scene-file.png".into());
    println!(
        "{} objects, {} lights, {}x{} pixels, {:?}",
        file.scene.objects.len(),
        file.scene.lights.len(),
        file.options.width,
        file.options.height,
        file.options.shading
    );
    let image = render(&file.scene, &file.camera, &file.options)?;
    image.save(&out)?;
    println!("wrote {out}");
    Ok(())
}
