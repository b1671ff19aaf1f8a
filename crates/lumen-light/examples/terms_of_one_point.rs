//! Tutorial: the terms of the lighting sum at one surface point.
//!
//! `cargo run -p lumen-light --example terms_of_one_point`
//!
//! A point on a floor (normal +Y) seen from above, lit by a white point
//! light with inverse-square attenuation and by a dim distant light, under a
//! global ambient. `shade_terms` itemises the lecture's sum
//! `I = e + k_a I_a + sum_i att_i spot_i (k_a L_a + k_d L_d max(l.n, 0) + k_s L_s max(n.h, 0)^b)`,
//! and the terms add up to what `shade` returns.

use lumen_light::{
    Attenuation, Color, Light, LightModel, Material, Vec3, Viewer, shade, shade_terms,
};

fn main() {
    let p = Vec3::new(0.0, 0.0, 0.0);
    let n = Vec3::Y;
    let viewer = Viewer::looking_at(Vec3::new(0.0, 3.0, 3.0), p);
    let lights = [
        Light::point(Vec3::new(1.0, 2.0, 0.0), Color::WHITE)
            .with_ambient(Color::splat(0.1))
            .with_attenuation(Attenuation::INVERSE_SQUARE),
        Light::directional(Vec3::new(-1.0, 1.0, 0.0), Color::splat(0.2)),
    ];
    let material = Material::shiny(Color::new(0.8, 0.5, 0.2), Color::WHITE, 32.0);
    let model = LightModel::OPENGL
        .with_ambient(Color::splat(0.2))
        .with_local_viewer(true);

    let terms = shade_terms(&model, &lights, &material, p, n, &viewer);
    println!("emission            e      = {:?}", terms.emission);
    println!("global ambient      k_a I_a = {:?}", terms.global_ambient);
    for (i, l) in terms.lights().iter().enumerate() {
        println!("light {i}:");
        println!("  n.l (Lambert's cos theta) = {:.4}", l.n_dot_l);
        println!("  attenuation 1/(a+bd+cd^2) = {:.4}", l.attenuation);
        println!("  spot factor               = {:.4}", l.spot);
        println!("  ambient  k_a L_a          = {:?}", l.ambient);
        println!("  diffuse  k_d L_d (l.n)    = {:?}", l.diffuse);
        println!("  specular k_s L_s (n.h)^b  = {:?}", l.specular);
    }
    println!("total (clamped)            = {:?}", terms.total);
    let c = shade(&model, &lights, &material, p, n, &viewer);
    assert_eq!(c, terms.total);
    println!("shade() returns the same colour: {c:?}");
}
