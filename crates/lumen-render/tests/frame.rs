//! A [`FrameRenderer`] clears each frame inside its first draw (band by
//! band); these check that every frame starts from the background whatever
//! the previous frame drew, also when the frame draws nothing, and that a
//! reused frame renderer gives the one-shot [`render`]'s pixels.

use lumen_render::light::{Light, Material, Materials};
use lumen_render::math::{Color, Mesh, Vec3, uv_sphere};
use lumen_render::shade::Shading;
use lumen_render::{Camera, FrameRenderer, Object, RenderOptions, Scene, render, resolve};

fn ball_scene(background: Color) -> Scene {
    let mut scene = Scene::new();
    scene.background = background;
    scene.add(Object::new(
        "ball",
        uv_sphere(24, 12),
        Materials::same(Material::matte(Color::new(0.9, 0.5, 0.2))),
    ));
    scene.add_light(Light::directional(Vec3::new(0.3, 0.5, 1.0), Color::WHITE));
    scene
}

fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y, 45.0)
}

fn every_pixel_is(
    frame: &mut FrameRenderer,
    scene: &Scene,
    options: &RenderOptions,
    rgba: [u8; 4],
) {
    let target = frame.render(scene, &camera(), options).expect("renders");
    let image = resolve(target, options.ssaa, options.encoding);
    let wrong = image.pixels().filter(|p| p.0 != rgba).count();
    assert_eq!(wrong, 0, "{wrong} pixels are not {rgba:?}");
}

#[test]
fn each_frame_starts_from_the_background() {
    for shading in [Shading::Gouraud, Shading::Phong] {
        let options = RenderOptions::default()
            .with_size(96, 64)
            .with_shading(shading);
        let mut frame = FrameRenderer::new();
        // A frame that draws the ball over black...
        let ball = ball_scene(Color::BLACK);
        let first = resolve(
            frame.render(&ball, &camera(), &options).expect("renders"),
            1,
            options.encoding,
        );
        let lit = first.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
        assert!(lit > 1000, "only {lit} pixels of the ball");
        // ...then a frame with nothing in it: the background everywhere.
        let mut empty = Scene::new();
        empty.background = Color::new(0.0, 0.0, 1.0);
        every_pixel_is(&mut frame, &empty, &options, [0, 0, 255, 255]);
        // An object whose mesh has no triangles draws nothing either.
        let mut hollow = Scene::new();
        hollow.background = Color::new(0.0, 1.0, 0.0);
        hollow.add(Object::new(
            "nothing",
            Mesh::new(vec![Vec3::ZERO; 3], Vec::new()),
            Materials::same(Material::matte(Color::WHITE)),
        ));
        every_pixel_is(&mut frame, &hollow, &options, [0, 255, 0, 255]);
        // The ball again, on the reused buffers: the one-shot image.
        let again = resolve(
            frame.render(&ball, &camera(), &options).expect("renders"),
            1,
            options.encoding,
        );
        let once = render(&ball, &camera(), &options).expect("renders");
        assert!(
            again == once,
            "{shading:?}: a reused frame renderer differs"
        );
        assert!(first == once);
    }
}
