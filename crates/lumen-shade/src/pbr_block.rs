//! The metallic-roughness fragment shader on blocks of fragments: the
//! per-fragment part that reads textures (base colour, metallic-roughness,
//! specular, normal, occlusion, emissive: [`PbrShader::prepare`]) runs
//! fragment by fragment, then the lights and the BRDF are evaluated eight
//! fragments at a time by [`lumen_light::PbrLights::shade_group`] (AVX2
//! when the CPU has it, else portable lanes), then each fragment is
//! finished ([`PbrShader::finish`]: ambient, emissive, exposure, tone
//! mapping, encoding). `shade_group` is bit-identical to the scalar
//! `PbrLights::shade`, so a block gives exactly the pixels of
//! [`LaneShader::shade_lanes`] per fragment (tested below).

use lumen_light::simd::{LANES, PbrGroup};
use lumen_math::Color;
use lumen_raster::{BATCH, BlockOutput, FragmentBlock};

use super::{PbrShader, Prepared};
use crate::draw::{FragInfo, LaneShader};

/// Writes one fragment's result into a block's output.
#[inline(always)]
fn store(out: &mut BlockOutput, i: usize, c: Option<[f32; 4]>) {
    match c {
        Some(c) => {
            for (ch, v) in out.rgba.iter_mut().zip(c) {
                ch[i] = v;
            }
            out.keep[i] = true;
        }
        None => out.keep[i] = false,
    }
}

impl PbrShader<'_> {
    /// [`LaneShader::shade_block_lanes`] for the metallic-roughness shader
    /// (see the module docs). Groups of one or two fragments (the tail of
    /// a block, tiny triangles) are shaded one by one, which is cheaper
    /// than eight lanes and gives the same bits.
    pub(super) fn shade_block_groups<const N: usize>(
        &self,
        block: &FragmentBlock<N>,
        out: &mut BlockOutput,
    ) {
        let info = FragInfo {
            front_facing: block.front_facing,
            primitive: block.primitive,
        };
        let len = block.len.min(BATCH);
        let mut start = 0;
        while start < len {
            let end = (start + LANES).min(len);
            let lanes = |i: usize| -> [f32; N] { std::array::from_fn(|k| block.varyings[k][i]) };
            if end - start <= 2 {
                for i in start..end {
                    store(out, i, self.shade_lanes(&lanes(i), info));
                }
                start = end;
                continue;
            }
            let mut group = PbrGroup::default();
            let mut prepared: [Option<Prepared>; LANES] = [None; LANES];
            for (j, i) in (start..end).enumerate() {
                prepared[j] = self.prepare(&lanes(i), info);
                if let Some(f) = &prepared[j] {
                    group.set(j, &f.mr, f.p, f.n, f.v);
                }
            }
            if prepared.iter().any(Option::is_some) {
                let shaded = self.lights.shade_group(&group);
                for (j, i) in (start..end).enumerate() {
                    let c = prepared[j].as_ref().map(|f| {
                        let d = Color::new(
                            shaded.diffuse[0][j],
                            shaded.diffuse[1][j],
                            shaded.diffuse[2][j],
                        );
                        let s = Color::new(
                            shaded.specular[0][j],
                            shaded.specular[1][j],
                            shaded.specular[2][j],
                        );
                        self.finish(f, d, s)
                    });
                    store(out, i, c);
                }
            } else {
                for i in start..end {
                    store(out, i, None);
                }
            }
            start = end;
        }
    }
}

#[cfg(test)]
// Another crate's structs are built from `Default` and then assigned (they
// may become `#[non_exhaustive]`).
#[allow(clippy::field_reassign_with_default)]
mod tests {
    use std::sync::Arc;

    use glam::{Mat3, Vec2, Vec3};
    use lumen_light::{Light, MetallicRoughness, PbrLights};
    use proptest::prelude::*;

    use super::*;
    use crate::mip::{Decode, MipImage, MipSampler};
    use crate::pbr::{PbrSurface, TextureRef};
    use crate::{AlphaMode, Encoding, Exposure, ToneMap};

    /// A small texture of pseudo-random texels.
    fn texture(seed: u32, set: u32) -> TextureRef {
        let mut x = seed | 1;
        let rgba = (0..8 * 8 * 4)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                (x >> 24) as u8
            })
            .collect();
        let mut t = TextureRef::new(
            Arc::new(MipImage::new(8, 8, rgba).unwrap()),
            MipSampler::default(),
        );
        t.set = set;
        t.transform = seed
            .is_multiple_of(3)
            .then(|| Mat3::from_scale(Vec2::new(2.0, 0.5)));
        t
    }

    fn surface(textured: bool, seed: u32) -> PbrSurface {
        let mut s = PbrSurface::default();
        let mut f = MetallicRoughness::default();
        f.base_color = Color::new(0.9, 0.5, 0.2);
        f.metallic = (seed % 5) as f32 / 4.0;
        f.roughness = (seed % 7) as f32 / 6.0;
        s.factors = f;
        s.alpha = 0.7;
        s.emissive = Color::new(0.1, 0.0, 0.05);
        if textured {
            s.base_color_texture = Some(texture(seed, 0));
            s.metallic_roughness_texture = Some(texture(seed ^ 0x55, 1));
            s.normal_texture = Some((texture(seed ^ 0x99, 0), 0.8));
            s.occlusion_texture = Some((texture(seed ^ 0x17, 1), 0.6));
            s.emissive_texture = Some(texture(seed ^ 0x33, 0));
        }
        s
    }

    fn lights() -> Vec<Light> {
        vec![
            Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::splat(1.5)),
            Light::point(Vec3::new(0.5, 0.4, 1.8), Color::new(2.0, 1.0, 0.5)).with_range(Some(4.0)),
            Light::spot_cone(
                Vec3::new(0.0, 1.5, 1.5),
                Vec3::new(0.0, -1.0, -1.0),
                lumen_light::Degrees(10.0),
                lumen_light::Degrees(30.0),
                Color::splat(3.0),
            ),
        ]
    }

    /// A block of `len` fragments with varyings from `seed`: positions near
    /// the origin, unnormalised normals and tangents, UVs in and out of
    /// `[0, 1]`, colours around 1.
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

    /// The property below compares lit pixels: a full block under these
    /// lights has lit fragments of different colours on both paths.
    #[test]
    fn blocks_are_lit() {
        let s = surface(true, 7);
        let lights = lights();
        let lods = [0.3f32];
        let shader = PbrShader {
            surface: &s,
            lights: PbrLights::new(&lights),
            ambient: Color::BLACK,
            viewer_position: Vec3::new(0.0, 0.0, 3.0),
            has_tangents: true,
            has_uv: [true, false],
            lods: [Some(&lods[..]), None],
            srgb: Decode::srgb(),
            linear: Decode::linear(),
            exposure: Exposure::default(),
            encoding: Encoding::Linear,
            alpha_mode: AlphaMode::Opaque,
        };
        let b = block::<18>(BATCH, 11, true);
        let mut out = BlockOutput::default();
        shader.shade_block_groups(&b, &mut out);
        let reds: Vec<u32> = out.rgba[0].iter().map(|r| r.to_bits()).collect();
        let lit = out.rgba[0].iter().filter(|&&r| r > 0.05).count();
        let distinct = reds.iter().collect::<std::collections::HashSet<_>>().len();
        // (Random normals: about a quarter face the lights.)
        assert!(lit >= 8 && distinct >= 8, "{lit} {distinct}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// A block shaded in groups of eight is bit for bit the block shaded
        /// fragment by fragment, with and without textures, in every alpha
        /// mode and encoding, both faces.
        #[test]
        fn pbr_block_equals_pbr_per_fragment(
            len in 0usize..=BATCH,
            seed in any::<u32>(),
            front in any::<bool>(),
            textured in any::<bool>(),
            ambient in any::<bool>(),
            mode in 0u8..4,
        ) {
            let s = surface(textured, seed);
            let lights = lights();
            let lods = [0.3f32, -1.0, 2.5];
            let shader = PbrShader {
                surface: &s,
                lights: PbrLights::new(&lights),
                ambient: if ambient { Color::splat(0.2) } else { Color::BLACK },
                viewer_position: Vec3::new(0.0, 0.0, 3.0),
                has_tangents: textured,
                has_uv: [textured, textured && seed.is_multiple_of(2)],
                lods: [Some(&lods[..]), None],
                srgb: Decode::srgb(),
                linear: Decode::linear(),
                exposure: Exposure { ev: 0.5, tonemap: if mode == 3 { ToneMap::Aces } else { ToneMap::PbrNeutral } },
                encoding: if mode == 2 { Encoding::Srgb } else { Encoding::Linear },
                alpha_mode: match mode {
                    1 => AlphaMode::Blend,
                    2 => AlphaMode::Mask(0.4),
                    _ => AlphaMode::Opaque,
                },
            };
            let mut b = block::<18>(len, seed, front);
            b.primitive = seed % 4; // primitive 3 has no level of detail
            let mut out = BlockOutput::default();
            shader.shade_block_groups(&b, &mut out);
            let info = FragInfo { front_facing: front, primitive: b.primitive };
            let mut kept = 0;
            for i in 0..len {
                let lanes: [f32; 18] = std::array::from_fn(|k| b.varyings[k][i]);
                let r = shader.shade_lanes(&lanes, info);
                prop_assert_eq!(out.keep[i], r.is_some(), "keep {}", i);
                if let Some(c) = r {
                    kept += 1;
                    for (ch, v) in c.iter().enumerate() {
                        prop_assert_eq!(out.rgba[ch][i].to_bits(), v.to_bits(), "{} {}", ch, i);
                    }
                }
            }
            // Masking keeps some fragments of most blocks; the others keep all.
            if mode != 2 {
                prop_assert_eq!(kept, len);
            }
        }
    }
}
