//! Renders a sphere lit from the upper left with each shading strategy and
//! writes `spheres-{flat,gouraud,phong}.png` to the current directory.

use lumen_render::light::{Light, Material, Materials};
use lumen_render::math::{Color, Vec3, uv_sphere};
use lumen_render::shade::{FlatSource, Shading};
use lumen_render::{Camera, Object, RenderOptions, Scene, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut scene = Scene::new();
    scene.background = Color::new(0.1, 0.1, 0.15);
    let material = Material::shiny(Color::new(0.8, 0.3, 0.2), Color::splat(0.8), 32.0);
    scene.add(Object::new(
        "sphere",
        uv_sphere(16, 8),
        Materials::same(material),
    ));
    scene.add_light(Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE));
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y, 45.0);
    for (name, shading) in [
        ("flat", Shading::Flat(FlatSource::Centroid)),
        ("gouraud", Shading::Gouraud),
        ("phong", Shading::Phong),
    ] {
        let options = RenderOptions::default()
            .with_size(256, 256)
            .with_shading(shading);
        let img = render(&scene, &camera, &options)?;
        let path = format!("spheres-{name}.png");
        img.save(&path)?;
        println!("wrote {path}");
    }
    Ok(())
}
