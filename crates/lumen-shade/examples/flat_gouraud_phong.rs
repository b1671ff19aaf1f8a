//! Tutorial: one mesh in flat, Gouraud and Phong shading.
//!
//! `cargo run -p lumen-shade --example flat_gouraud_phong`
//!
//! A coarse sphere (12 x 6) under a spot light whose narrow cone falls
//! between the vertices: flat shading lights each triangle once (at its
//! centroid), Gouraud lights the vertices and interpolates the colours (and
//! misses most of the pool of light), Phong interpolates the normals and
//! lights every pixel (and shows it). Prints the red channel along the
//! middle row of each picture and writes `shading-{flat,gouraud,phong}.ppm`.

use lumen_shade::light::{Color, Degrees, Light, LightModel, Material, Materials, Vec3};
use lumen_shade::math::{Mat4, glam, uv_sphere};
use lumen_shade::raster::{Renderer, Target};
use lumen_shade::{DrawCall, FlatSource, Shading, draw};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mesh = uv_sphere(12, 6);
    let materials = Materials::same(Material::shiny(
        Color::new(0.9, 0.6, 0.3),
        Color::splat(0.5),
        20.0,
    ));
    // In eye space (the camera at the origin looking down -Z): a spot light
    // beside the camera aimed at the sphere's centre.
    let light_pos = Vec3::new(1.5, 1.0, -1.0);
    let lights = [Light::spot_cutoff(
        light_pos,
        Vec3::new(0.0, 0.0, -4.0) - light_pos,
        Degrees(12.0),
        4.0,
        Color::WHITE,
    )];
    let model = LightModel::OPENGL.with_ambient(Color::splat(0.1));
    let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -4.0));
    let projection = glam::camera::rh::proj::opengl::perspective(0.6, 1.0, 0.5, 10.0);
    let mut renderer = Renderer::new();
    let size = 64;
    for (name, shading) in [
        ("flat", Shading::Flat(FlatSource::Centroid)),
        ("gouraud", Shading::Gouraud),
        ("phong", Shading::Phong),
    ] {
        let mut target = Target::new(size, size)?;
        target.clear([0, 0, 0, 255], 1.0);
        // The lights are given in eye space: camera lights.
        let call = DrawCall::new(&mesh, &materials)
            .with_matrices(Mat4::IDENTITY, view, projection)
            .with_camera_lights(&lights)
            .with_light_model(&model)
            .with_shading(shading);
        let stats = draw(&mut renderer, &mut target, &call);
        let row: Vec<u8> = (0..size)
            .step_by(4)
            .map(|x| target.pixel(x, size / 2).map_or(0, |p| p[0]))
            .collect();
        println!(
            "{name:8} {} triangles, middle row (red): {row:?}",
            stats.drawn
        );
        let mut ppm = format!("P6\n{size} {size}\n255\n").into_bytes();
        for px in target.color() {
            ppm.extend_from_slice(&px[..3]);
        }
        let path = format!("shading-{name}.ppm");
        std::fs::write(&path, ppm)?;
        println!("         wrote {path}");
    }
    Ok(())
}
