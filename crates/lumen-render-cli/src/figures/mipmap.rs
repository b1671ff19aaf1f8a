//! The mipmap figure (issue 15: "no shimmering on minified textures"): a
//! checkered plane receding to the horizon, textured through the
//! metallic-roughness path's sampler (`lumen_shade::mip`) with nearest,
//! bilinear without mipmaps and trilinear filtering, and a supersampled
//! reference.
//!
//! The plane is emissive only (no lights, black base colour, no ambient):
//! each pixel shows the filtered texel alone. It is a fine grid, since the
//! level of detail is chosen per triangle (see `lumen_shade::pbr`).

use std::sync::Arc;

use image::RgbaImage;
use lumen_render::light::{LightModel, Materials};
use lumen_render::math::{Color, Mat4, Vec2, Vec3, plane_grid};
use lumen_render::shade::mip::{MipImage, MipSampler};
use lumen_render::shade::{Encoding, Filter, PbrSurface, PbrVertices, Shading, TextureRef};
use lumen_render::{Camera, MaterialModel, Object, PbrObject};

use super::{Look, Shot, sheet_of};

/// Texels of the checker texture per side, and squares per side.
const TEXELS: u32 = 64;
const SQUARES: u32 = 8;
/// Texture repeats across the plane.
const REPEATS: f32 = 24.0;

/// A black and white checker of `SQUARES` x `SQUARES` squares.
fn checker_texture() -> MipImage {
    let cell = TEXELS / SQUARES;
    let rgba = (0..TEXELS * TEXELS)
        .flat_map(|i| {
            let (x, y) = (i % TEXELS, i / TEXELS);
            let v = if (x / cell + y / cell).is_multiple_of(2) {
                255
            } else {
                0
            };
            [v, v, v, 255]
        })
        .collect();
    MipImage::new(TEXELS, TEXELS, rgba).expect("a 64 x 64 texture is within every limit")
}

/// The sampler of one panel: `min`/`mag` texel filter, `mip` filter
/// between levels (`None`: level 0 only). (Built from `Default` and
/// assigned: the struct is another crate's.)
#[allow(clippy::field_reassign_with_default)]
fn sampler(filter: Filter, mip: Option<Filter>) -> MipSampler {
    let mut s = MipSampler::default();
    s.mag = filter;
    s.min = filter;
    s.mip = mip;
    s
}

/// The plane (side 40, 160 x 160 quads) with the checker repeated
/// `REPEATS` times, seen from 1 unit above looking towards the horizon.
fn plane_shot(texture: &Arc<MipImage>, s: MipSampler) -> Shot {
    let mesh = plane_grid(160, 40.0);
    let uv: Vec<Vec2> = mesh
        .uvs
        .as_ref()
        .map(|u| u.iter().map(|t| *t * REPEATS).collect())
        .unwrap_or_default();
    let mut surface = PbrSurface::default();
    surface.factors.base_color = Color::BLACK;
    surface.factors.metallic = 0.0;
    surface.emissive = Color::WHITE;
    surface.emissive_texture = Some(TextureRef::new(Arc::clone(texture), s));
    let mut vertices = PbrVertices::default();
    vertices.uv[0] = Some(uv);
    let object = Object::new("plane", mesh, Materials::default())
        .with_transform(Mat4::IDENTITY)
        .with_pbr(Some(PbrObject::new(Arc::new(surface), Arc::new(vertices))));
    let mut shot = Shot::new(Camera::look_at(
        Vec3::new(0.0, 1.0, 19.5),
        Vec3::new(0.0, 0.2, 0.0),
        Vec3::Y,
        50.0,
    ));
    shot.scene.add(object);
    shot.model(LightModel::OPENGL.with_ambient(Color::BLACK))
}

impl Shot {
    /// Renders with the metallic-roughness path, sRGB output and `ssaa`
    /// supersampling (the figure's own, not the look's: it shows texture
    /// filtering alone).
    fn render_pbr(&self, look: &Look, ssaa: u32) -> Result<RgbaImage, lumen_render::Error> {
        let mut options = look
            .options(Shading::Phong)
            .with_light_model(self.light_model)
            .with_ssaa(ssaa);
        options.material_model = MaterialModel::Pbr;
        options.encoding = Encoding::Srgb;
        crate::shots::note(&self.scene, &self.camera, &options);
        lumen_render::render(&self.scene, &self.camera, &options)
    }
}

/// Nearest, bilinear without mipmaps, trilinear, and a 4 x 4 supersampled
/// bilinear reference, side by side.
pub(super) fn fig_mipmaps(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let texture = Arc::new(checker_texture());
    let panel = |f: Filter, mip: Option<Filter>, ssaa: u32| {
        plane_shot(&texture, sampler(f, mip)).render_pbr(look, ssaa)
    };
    Ok(sheet_of(
        look,
        4,
        vec![
            (panel(Filter::Nearest, None, 1)?, "nearest".into()),
            (panel(Filter::Linear, None, 1)?, "bilinear".into()),
            (
                panel(Filter::Linear, Some(Filter::Linear), 1)?,
                "trilinear".into(),
            ),
            (panel(Filter::Linear, None, 4)?, "4x4 SSAA".into()),
        ],
    ))
}
