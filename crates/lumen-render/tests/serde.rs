//! With the `serde` feature, the public value types (render options,
//! cameras, lights, materials, shading options) survive a round trip
//! through a text format unchanged.

use lumen_render::light::{
    Attenuation, Degrees, Light, LightModel, Material, Materials, Radians, Spot,
};
use lumen_render::math::{Color, Vec3};
use lumen_render::shade::{DebugView, FlatSource, Shading, Term};
use lumen_render::{Camera, Culling, RenderOptions};
use serde::{Deserialize, Serialize};

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Everything {
    options: Vec<RenderOptions>,
    camera: Camera,
    lights: Vec<Light>,
    materials: Materials,
}

#[test]
fn value_types_round_trip_through_toml() {
    let shadings = [
        Shading::Phong,
        Shading::Gouraud,
        Shading::Flat(FlatSource::LastVertex),
        Shading::Debug(DebugView::Term(Term::Specular)),
    ];
    let options = shadings
        .iter()
        .map(|&s| {
            RenderOptions::default()
                .with_size(320, 200)
                .with_shading(s)
                .with_culling(Culling::Back)
                .with_light_model(LightModel::TEXTBOOK.with_ambient(Color::splat(0.25)))
                .with_threads(Some(3))
        })
        .collect();
    let lights = vec![
        Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE),
        Light::point(Vec3::Y, Color::new(1.0, 0.5, 0.25))
            .with_attenuation(Attenuation::INVERSE_SQUARE)
            .with_range(Some(10.0)),
        Light::spot_cutoff(Vec3::Y, Vec3::NEG_Y, Degrees(20.0), 8.0, Color::WHITE),
        Light::point(Vec3::Z, Color::WHITE).with_spot(Spot::cone(
            Vec3::NEG_Z,
            Radians(0.1),
            Degrees(30.0),
        )),
    ];
    let all = Everything {
        options,
        camera: Camera::look_at(Vec3::new(0.0, 1.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0),
        lights,
        materials: Materials::same(Material::shiny(Color::splat(0.8), Color::WHITE, 32.0)),
    };
    let text = toml::to_string(&all).unwrap();
    let back: Everything = toml::from_str(&text).unwrap();
    assert_eq!(back, all, "{text}");
}
