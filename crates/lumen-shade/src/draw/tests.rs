//! Tests of `draw`.

use super::*;
use crate::LightingSpace;
use glam::Mat4;
use lumen_light::{Attenuation, Degrees, Material};
use lumen_math::Mesh;
use proptest::prelude::*;

fn lights() -> Vec<Light> {
    vec![
        Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::splat(0.3)),
        Light::point(Vec3::new(0.5, 0.4, 1.8), Color::splat(0.3))
            .with_attenuation(Attenuation::new(0.5, 0.3, 0.2)),
        Light::spot_cutoff(
            Vec3::new(0.0, 1.5, 1.5),
            Vec3::new(0.0, -1.0, -1.0),
            Degrees(30.0),
            4.0,
            Color::splat(0.4),
        ),
    ]
}

fn materials() -> Materials {
    Materials {
        front: Material::shiny(Color::splat(0.7), Color::splat(0.5), 20.0),
        back: Material {
            alpha: 0.5,
            ..Material::shiny(Color::new(0.2, 0.6, 0.3), Color::WHITE, 5.0)
        },
    }
}

/// A block of `len` fragments with lanes from `seed`: positions near the
/// unit sphere, unnormalised normals, colours in and out of `[0, 1]`.
fn block<const N: usize>(len: usize, seed: u32, front: bool) -> FragmentBlock<N> {
    let mut b = FragmentBlock::<N> {
        len,
        front_facing: front,
        ..FragmentBlock::default()
    };
    let mut x = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
    for i in 0..BATCH {
        for k in 0..N {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            b.varyings[k][i] = (x % 20_000) as f32 / 10_000.0 - 0.8;
        }
    }
    b
}

fn same(a: &BlockOutput, b: &BlockOutput, len: usize) -> Result<(), TestCaseError> {
    for i in 0..len {
        prop_assert_eq!(a.keep[i], b.keep[i], "keep {}", i);
        if a.keep[i] {
            for c in 0..4 {
                prop_assert_eq!(
                    a.rgba[c][i].to_bits(),
                    b.rgba[c][i].to_bits(),
                    "{} {}",
                    c,
                    i
                );
            }
        }
    }
    Ok(())
}

/// What the default `shade_block` computes: `shade_lanes` per fragment.
fn reference<const N: usize>(s: &impl LaneShader, b: &FragmentBlock<N>) -> BlockOutput {
    let mut out = BlockOutput::default();
    let info = FragInfo {
        front_facing: b.front_facing,
        primitive: b.primitive,
    };
    for i in 0..b.len {
        let lanes: [f32; N] = std::array::from_fn(|k| b.varyings[k][i]);
        store(&mut out, i, s.shade_lanes(&lanes, info));
    }
    out
}

fn gouraud(mesh: &Mesh, two_sided: bool, flat: bool) -> Vec<u8> {
    let materials = materials();
    let lights = lights();
    let model = LightModel::OPENGL.with_two_sided(two_sided);
    let mut target = Target::new(96, 80).unwrap();
    target.clear([0, 0, 0, 255], 1.0);
    let call = DrawCall::new(mesh, &materials)
        .with_matrices(
            Mat4::from_rotation_y(0.4),
            Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0)),
            glam::camera::rh::proj::opengl::perspective(0.9, 1.2, 0.5, 10.0),
        )
        .with_lights(&lights)
        .with_light_model(&model)
        .with_shading(if flat {
            Shading::Flat(FlatSource::LastVertex)
        } else {
            Shading::Gouraud
        })
        .with_space(LightingSpace::Eye)
        .with_encoding(Encoding::Linear);
    draw(&mut Renderer::with_threads(1), &mut target, &call);
    target.color_bytes().to_vec()
}

/// The batched vertex lighting (`shade_soa`) gives the pixels of the
/// per-vertex path, which white vertex colours take (a white tint
/// changes no bit of the material).
#[test]
fn batched_vertex_lighting_equals_per_vertex_lighting() {
    let plain = lumen_math::uv_sphere(40, 20);
    let mut white = plain.clone();
    white.colors = Some(vec![Color::WHITE; plain.positions.len()]);
    for (two_sided, flat) in [(false, false), (true, false), (false, true)] {
        let a = gouraud(&plain, two_sided, flat);
        assert_eq!(a, gouraud(&white, two_sided, flat), "{two_sided} {flat}");
        // Something was drawn and lit.
        assert!(a.chunks(4).filter(|p| p[0] > 40).count() > 1000);
    }
}

/// `GL_NORMALIZE` off: per-vertex lighting uses the normal at its length,
/// so normals of length 2 double the diffuse term; on (the default) they
/// are renormalised; Phong interpolates them at their length and
/// normalises per pixel.
#[test]
fn normalize_off_lights_with_the_normals_length() {
    let mut mesh = Mesh::new(
        vec![
            Vec3::new(-0.8, -0.8, 0.0),
            Vec3::new(0.8, -0.8, 0.0),
            Vec3::new(0.0, 0.8, 0.0),
        ],
        vec![0, 1, 2],
    );
    mesh.normals = Some(vec![Vec3::new(0.0, 0.0, 2.0); 3]);
    let light = [Light::directional(Vec3::Z, Color::WHITE)];
    let m = Materials::same(Material::matte(Color::splat(0.25)));
    let model = LightModel::OPENGL.with_ambient(Color::BLACK);
    let centre = |shading: Shading, normalize: bool| {
        let mut target = Target::new(32, 32).unwrap();
        target.clear([0, 0, 0, 255], 1.0);
        let call = DrawCall::new(&mesh, &m)
            .with_lights(&light)
            .with_light_model(&model)
            .with_shading(shading)
            .with_encoding(Encoding::Linear)
            .with_normalize(normalize);
        draw(&mut Renderer::with_threads(1), &mut target, &call);
        target.color_bytes()[4 * (16 * 32 + 16)]
    };
    for shading in [Shading::Gouraud, Shading::Flat(FlatSource::LastVertex)] {
        assert_eq!(centre(shading, true), 64, "{shading:?}");
        assert_eq!(centre(shading, false), 128, "{shading:?}");
    }
    assert_eq!(centre(Shading::Phong, false), 64);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn phong_block_equals_phong_per_fragment(
        len in 0usize..=BATCH,
        seed in any::<u32>(),
        front in any::<bool>(),
        two_sided in any::<bool>(),
        local in any::<bool>(),
        mode in 0u8..3,
    ) {
        let model = LightModel::OPENGL.with_two_sided(two_sided).with_local_viewer(local);
        let lights = lights();
        let materials = materials();
        let viewer = Viewer::EYE;
        let prepared = [
            PreparedLights::new(&model, &lights, &materials.front),
            PreparedLights::new(&model, &lights, &materials.back),
        ];
        let shader = PhongShader {
            layout: PhongLayout { uv: None, color: None },
            prepared: &prepared,
            soa: [prepared[0].for_viewer(&viewer), prepared[1].for_viewer(&viewer)],
            lights: &lights,
            materials: &materials,
            model: &model,
            viewer,
            texture: None,
            encoding: if mode == 2 { Encoding::Srgb } else { Encoding::Linear },
            alpha_mode: if mode == 1 { AlphaMode::Blend } else { AlphaMode::Opaque },
            debug: None,
            depth_range: (0.0, 1.0),
        };
        let b = block::<6>(len, seed, front);
        let mut out = BlockOutput::default();
        shader.shade_block_lanes(&b, &mut out);
        same(&out, &reference(&shader, &b), len)?;
    }

    #[test]
    fn color_block_equals_color_per_fragment(
        len in 0usize..=BATCH,
        seed in any::<u32>(),
        front in any::<bool>(),
        two_sided in any::<bool>(),
        mode in 0u8..4,
    ) {
        let sides = if two_sided { 2 } else { 1 };
        let tri = [[SideColor { lit: Vec4::new(0.2, 0.4, 1.5, 0.6), add: Vec3::ZERO }; 2]];
        let shader = ColorShader {
            layout: ColorLayout::new(sides, false),
            with_vertex_colors: mode != 3,
            tri_colors: (mode == 3).then_some(&tri[..]),
            texture: None,
            encoding: if mode == 2 { Encoding::Srgb } else { Encoding::Linear },
            alpha_mode: match mode {
                1 => AlphaMode::Blend,
                2 => AlphaMode::Mask(0.4),
                _ => AlphaMode::Opaque,
            },
            two_sided,
        };
        let mut b = block::<8>(len, seed, front);
        b.primitive = seed % 2; // primitive 1 has no centroid colour
        let mut out = BlockOutput::default();
        shader.shade_block_lanes(&b, &mut out);
        same(&out, &reference(&shader, &b), len)?;
    }
}
