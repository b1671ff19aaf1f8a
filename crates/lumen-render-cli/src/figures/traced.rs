//! The recursive half of the lecture in figures, drawn by the ray tracer
//! (`RenderMethod::Trace`): surface classes, hard shadows, recursion
//! depth between two mirrors, refraction with total internal reflection,
//! and the Fresnel reflectance.

use image::RgbaImage;
use lumen_render::RenderMethod;
use lumen_render::light::{Attenuation, Light, LightModel, Material, Materials};
use lumen_render::math::{Color, Mat4, Mesh, Vec3, cube, uv_sphere};
use lumen_render::shade::Shading;
use lumen_render::trace::optics::{brewster_angle, critical_angle, fresnel_dielectric_f64};
use lumen_render::{Camera, Object};

use super::{Look, Shot, sheet_of};
use crate::font::{draw_text, fill_rect};
use crate::plot::LinePlot;
use crate::sheet::vstack;

impl Shot {
    /// Renders with the ray tracer at `depth`, with or without shadows.
    fn trace(
        &self,
        look: &Look,
        depth: u32,
        shadows: bool,
    ) -> Result<RgbaImage, lumen_render::Error> {
        let mut options = look
            .options(Shading::Phong)
            .with_light_model(self.light_model);
        options.renderer = RenderMethod::Trace;
        options.depth = depth;
        options.shadows = shadows;
        crate::shots::note(&self.scene, &self.camera, &options);
        lumen_render::render(&self.scene, &self.camera, &options)
    }

    fn named(mut self, name: &str, mesh: Mesh, materials: Materials, transform: Mat4) -> Self {
        self.scene
            .add(Object::new(name, mesh, materials).with_transform(transform));
        self
    }
}

/// A checkered floor of `n` x `n` squares of side `size / n` on `y = 0`,
/// as two meshes (light and dark squares).
fn checker(n: u32, size: f32) -> (Mesh, Mesh) {
    let mut parts = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
    let s = size / n as f32;
    let h = size / 2.0;
    for i in 0..n {
        for j in 0..n {
            let (p, idx): &mut (Vec<Vec3>, Vec<u32>) = &mut parts[((i + j) % 2) as usize];
            let b = p.len() as u32;
            let (x0, z0) = (-h + i as f32 * s, -h + j as f32 * s);
            p.extend([
                Vec3::new(x0, 0.0, z0),
                Vec3::new(x0, 0.0, z0 + s),
                Vec3::new(x0 + s, 0.0, z0 + s),
                Vec3::new(x0 + s, 0.0, z0),
            ]);
            idx.extend([b, b + 1, b + 2, b, b + 2, b + 3]);
        }
    }
    let [(pa, ia), (pb, ib)] = parts;
    let mk = |p: Vec<Vec3>, i: Vec<u32>| {
        let n = vec![Vec3::Y; p.len()];
        let mut m = Mesh::new(p, i);
        m.normals = Some(n);
        m
    };
    (mk(pa, ia), mk(pb, ib))
}

fn checker_shot(camera: Camera) -> Shot {
    let (light, dark) = checker(12, 12.0);
    Shot::new(camera)
        .named(
            "floor-light",
            light,
            Materials::same(Material::matte(Color::splat(0.85))),
            Mat4::IDENTITY,
        )
        .named(
            "floor-dark",
            dark,
            Materials::same(Material::matte(Color::new(0.15, 0.17, 0.22))),
            Mat4::IDENTITY,
        )
        .model(LightModel::OPENGL.with_ambient(Color::splat(0.2)))
}

fn mirror_material(k: f32) -> Material {
    Material {
        mirror: Color::splat(k),
        ..Material::shiny(Color::splat(0.03), Color::splat(0.8), 100.0)
    }
}

fn glass_material(tint: Color) -> Material {
    Material {
        transmission: 1.0,
        ior: 1.5,
        absorption: tint,
        absorption_distance: 1.5,
        ..Material::shiny(Color::BLACK, Color::splat(0.9), 120.0)
    }
}

fn ball(y: f32, x: f32, r: f32) -> Mat4 {
    Mat4::from_translation(Vec3::new(x, y, 0.0)) * Mat4::from_scale(Vec3::splat(r))
}

/// Diffuse, mirror and glass spheres on a checkered floor.
pub(super) fn fig_surface_classes(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.8, 10.5),
        Vec3::new(0.0, 0.6, 0.0),
        Vec3::Y,
        34.0,
    );
    let shot = checker_shot(camera)
        .named(
            "diffuse",
            uv_sphere(48, 24),
            Materials::same(Material::shiny(
                Color::new(0.85, 0.38, 0.16),
                Color::splat(0.4),
                30.0,
            )),
            ball(0.8, -1.9, 0.8),
        )
        .named(
            "mirror",
            uv_sphere(48, 24),
            Materials::same(mirror_material(0.9)),
            ball(0.8, 0.0, 0.8),
        )
        .named(
            "glass",
            uv_sphere(48, 24),
            Materials::same(glass_material(Color::new(0.75, 0.95, 0.8))),
            ball(0.8, 1.9, 0.8),
        )
        .light(
            Light::point(Vec3::new(-3.0, 5.0, 4.0), Color::WHITE)
                .with_attenuation(Attenuation::new(1.0, 0.0, 0.004)),
        );
    let img = shot.trace(&Look::new(look.tile * 2, look.ssaa), 8, true)?;
    Ok(sheet_of(
        look,
        1,
        vec![(img, "diffuse, mirror and glass (depth 8, shadows)".into())],
    ))
}

/// Hard shadows of a point, a spot and a distant light.
pub(super) fn fig_hard_shadows(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let lights = [
        (
            Light::point(Vec3::new(-1.8, 2.5, 1.2), Color::WHITE),
            "point",
        ),
        (
            Light::spot_cutoff(
                Vec3::new(-1.0, 3.5, 0.5),
                Vec3::new(0.3, -1.0, -0.15),
                lumen_render::math::Degrees(35.0),
                2.0,
                Color::WHITE,
            ),
            "spot",
        ),
        (
            Light::directional(Vec3::new(-0.6, 1.0, 0.5), Color::WHITE),
            "distant",
        ),
    ];
    let mut panels = Vec::new();
    for (light, name) in lights {
        let shot = super::floor_scene(true, false).light(light);
        panels.push((shot.trace(look, 0, true)?, name.to_owned()));
    }
    Ok(sheet_of(look, 3, panels))
}

/// Two facing mirrors and a sphere between them, at depth 0, 1, 2, 3, 8.
pub(super) fn fig_mirror_depth(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    // The camera stands between the mirrors, in front of the near one,
    // looking at the far one over the ball.
    let camera = Camera::look_at(
        Vec3::new(0.9, 1.5, 1.9),
        Vec3::new(-0.2, 0.6, -2.0),
        Vec3::Y,
        50.0,
    );
    let wall = |z: f32| {
        Mat4::from_translation(Vec3::new(0.0, 1.0, z)) * Mat4::from_scale(Vec3::new(1.4, 0.9, 0.03))
    };
    let shot = checker_shot(camera)
        .named(
            "far mirror",
            cube(),
            Materials::same(mirror_material(0.85)),
            wall(-2.0),
        )
        .named(
            "near mirror",
            cube(),
            Materials::same(mirror_material(0.85)),
            wall(2.0),
        )
        .named(
            "ball",
            uv_sphere(32, 16),
            Materials::same(Material::shiny(
                Color::new(0.2, 0.45, 0.9),
                Color::splat(0.5),
                40.0,
            )),
            Mat4::from_translation(Vec3::new(0.0, 0.35, -0.6))
                * Mat4::from_scale(Vec3::splat(0.35)),
        )
        .light(Light::point(Vec3::new(0.8, 3.0, 0.5), Color::WHITE));
    let mut panels = Vec::new();
    for depth in [0, 1, 2, 3, 8] {
        panels.push((shot.trace(look, depth, true)?, format!("depth {depth}")));
    }
    Ok(sheet_of(look, 5, panels))
}

/// A glass block over the checkered floor: refraction shifts the squares
/// seen through it, and seen through its side total internal reflection
/// turns the top face into a mirror.
pub(super) fn fig_glass_block(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let block = Mat4::from_translation(Vec3::new(0.0, 0.62, 0.0))
        * Mat4::from_rotation_y(0.5)
        * Mat4::from_scale(Vec3::new(1.2, 0.6, 0.8));
    let glass = Materials::same(glass_material(Color::new(0.85, 0.95, 1.0)));
    let light = Light::directional(Vec3::new(-0.5, 1.0, 0.8), Color::WHITE);
    let mut panels = Vec::new();
    for (eye, label) in [
        (Vec3::new(0.0, 3.0, 4.0), "from above: refraction"),
        (
            Vec3::new(0.0, 0.75, 4.5),
            "from the side: TIR at the top face",
        ),
    ] {
        let camera = Camera::look_at(eye, Vec3::new(0.0, 0.5, 0.0), Vec3::Y, 40.0);
        let shot = checker_shot(camera)
            .named("glass block", cube(), glass, block)
            .light(light);
        panels.push((shot.trace(look, 10, false)?, label.to_owned()));
    }
    Ok(sheet_of(look, 2, panels))
}

/// The dielectric Fresnel reflectance against the angle of incidence.
pub(super) fn fig_fresnel(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let samples = 361;
    let curve = |n1: f64, n2: f64| -> Vec<f32> {
        (0..samples)
            .map(|i| {
                let theta = (i as f64 / (samples - 1) as f64) * std::f64::consts::FRAC_PI_2;
                fresnel_dielectric_f64(theta.cos(), n1, n2) as f32
            })
            .collect()
    };
    let series = [
        ("air to water, n = 1.33", [40, 110, 210, 255], 1.0, 1.33),
        ("air to glass, n = 1.5", [210, 60, 40, 255], 1.0, 1.5),
        ("water to air", [120, 170, 240, 255], 1.33, 1.0),
        ("glass to air", [240, 150, 120, 255], 1.5, 1.0),
    ];
    let mut plot = LinePlot::new("Fresnel reflectance R of unpolarised light");
    for (name, colour, n1, n2) in series {
        plot = plot.with_series(name, colour, curve(n1, n2));
    }
    plot.x_range = Some((0.0, 90.0));
    plot.y_range = Some((0.0, 1.0));
    plot.x_label = "angle of incidence (degrees)".into();
    plot.y_label = "R".into();
    let s = look.font_scale();
    plot.font_scale = s;
    plot.line_width = s as f32;
    let (w, h) = (look.tile * 3, look.tile * 2);
    let mut img = plot.render(w, h);
    let frame = plot.frame(w, h);
    // Brewster's angles (external) and the critical angles (internal).
    let marks = [
        (brewster_angle(1.0, 1.33), "B 53.1", [40, 110, 210, 255]),
        (brewster_angle(1.0, 1.5), "B 56.3", [210, 60, 40, 255]),
        (
            critical_angle(1.33, 1.0).unwrap_or(0.0),
            "C 48.8",
            [120, 170, 240, 255],
        ),
        (
            critical_angle(1.5, 1.0).unwrap_or(0.0),
            "C 41.8",
            [240, 150, 120, 255],
        ),
    ];
    for (k, (angle, label, colour)) in marks.into_iter().enumerate() {
        let x = frame.x_of(angle.to_degrees()).round() as i64;
        let (top, bottom) = (i64::from(frame.top), i64::from(frame.bottom));
        let mut y = top;
        while y < bottom {
            fill_rect(&mut img, x, y, 1, 4, colour);
            y += 8;
        }
        let ty = top + 4 + k as i64 * i64::from(crate::font::line_height(s));
        draw_text(&mut img, x as i32 + 3, ty as i32, label, s, colour);
    }
    let note = format!(
        "B: Brewster's angle atan(n) (r_p = 0); C: critical angle asin(1/n), total internal reflection above it. R at normal incidence: {:.3} and {:.3}",
        fresnel_dielectric_f64(1.0, 1.0, 1.33),
        fresnel_dielectric_f64(1.0, 1.0, 1.5)
    );
    let lines = crate::font::wrap_text(&note, w.saturating_sub(8), s);
    let lh = crate::font::line_height(s);
    let mut foot = RgbaImage::from_pixel(
        w,
        lh * lines.len() as u32 + 8,
        image::Rgba([255, 255, 255, 255]),
    );
    for (i, line) in lines.iter().enumerate() {
        draw_text(
            &mut foot,
            4,
            4 + (i as u32 * lh) as i32,
            line,
            s,
            [30, 30, 30, 255],
        );
    }
    Ok(vstack(&[img, foot], 0, [255, 255, 255, 255]))
}
