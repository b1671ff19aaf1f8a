//! The lecture's figures as scenes: the built-in demo (one contact sheet) and
//! the gallery (one captioned PNG per figure).
//!
//! Every figure is built from lumen's facade alone, at a tile size chosen by
//! the caller (the gallery's `--size`, or a small size in the golden-image
//! tests), so the same code draws the committed golden images and the
//! full-size gallery. The scenes use OpenGL's lighting model
//! ([`LightModel::OPENGL`]: Blinn-Phong, infinite viewer) and linear output,
//! as the fixed-function pipeline writes it, unless a figure says otherwise.

use image::{Rgba, RgbaImage};
use lumen_render::light::{
    Attenuation, Degrees, Light, LightModel, Material, Materials, SpecularModel,
};
use lumen_render::math::{
    Color, Mat4, Mesh, NormalWeighting, Vec3, cylinder, icosphere, plane_grid, uv_sphere,
};
use lumen_render::shade::{DebugView, FlatSource, Shading, Term};
use lumen_render::{Camera, Object, Projection, RenderOptions, Scene, render};

use crate::font::fill_rect;

mod mipmap;
mod traced;
use crate::plot::LinePlot;
use crate::sheet::{CaptionStyle, ContactSheet, caption_with, vstack};

/// The background of every rendered panel (linear): a dark blue-grey, so
/// that black (unlit) parts of a surface stay visible against it.
pub const PANEL_BACKGROUND: Color = Color::new(0.03, 0.03, 0.045);

/// How figures are drawn: the size of one rendered panel and the
/// supersampling factor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Look {
    /// Width and height of one rendered panel, in pixels (16 to 4096).
    pub tile: u32,
    /// Supersampling per axis, 1 to 4 (see [`RenderOptions::ssaa`]).
    pub ssaa: u32,
}

impl Look {
    /// The smallest accepted tile.
    pub const MIN_TILE: u32 = 16;
    /// The largest accepted tile.
    pub const MAX_TILE: u32 = 4096;

    /// A look with `tile`-pixel panels and `ssaa` supersampling, both
    /// clamped to their ranges (tile 16 to 4096, ssaa 1 to 4).
    #[must_use]
    pub fn new(tile: u32, ssaa: u32) -> Self {
        Self {
            tile: tile.clamp(Self::MIN_TILE, Self::MAX_TILE),
            ssaa: ssaa.clamp(1, 4),
        }
    }

    /// The font scale of labels and captions: 1 for tiles under 160 pixels,
    /// 2 up to 511, 3 above.
    #[must_use]
    pub fn font_scale(&self) -> u32 {
        match self.tile {
            0..160 => 1,
            160..512 => 2,
            _ => 3,
        }
    }

    fn options(&self, shading: Shading) -> RenderOptions {
        RenderOptions::default()
            .with_size(self.tile, self.tile)
            .with_shading(shading)
            .with_ssaa(self.ssaa)
    }

    fn sheet(&self, columns: u32) -> ContactSheet {
        let s = self.font_scale();
        let mut sheet = ContactSheet::new(columns);
        sheet.label_scale = s;
        sheet.title_scale = s + 1;
        sheet.margin = 4 * s + 4;
        sheet.gap = 4 * s + 4;
        sheet
    }
}

impl Default for Look {
    /// 256-pixel panels, 2x2 supersampling: the gallery's default.
    fn default() -> Self {
        Self::new(256, 2)
    }
}

/// A scene, its camera and the light model to render it with.
#[derive(Clone, Debug)]
struct Shot {
    scene: Scene,
    camera: Camera,
    light_model: LightModel,
}

impl Shot {
    fn new(camera: Camera) -> Self {
        let mut scene = Scene::new();
        scene.background = PANEL_BACKGROUND;
        Self {
            scene,
            camera,
            light_model: LightModel::OPENGL,
        }
    }

    fn object(mut self, mesh: Mesh, materials: Materials, transform: Mat4) -> Self {
        self.scene
            .add(Object::new("object", mesh, materials).with_transform(transform));
        self
    }

    fn light(mut self, light: Light) -> Self {
        self.scene.add_light(light);
        self
    }

    fn model(mut self, light_model: LightModel) -> Self {
        self.light_model = light_model;
        self
    }

    fn render(&self, look: &Look, shading: Shading) -> Result<RgbaImage, lumen_render::Error> {
        let options = look.options(shading).with_light_model(self.light_model);
        crate::shots::note(&self.scene, &self.camera, &options);
        render(&self.scene, &self.camera, &options)
    }
}

const FLAT: Shading = Shading::Flat(FlatSource::Centroid);

fn front_camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.0, 3.4), Vec3::ZERO, Vec3::Y, 40.0)
}

fn floor_camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 5.0, 6.0), Vec3::ZERO, Vec3::Y, 45.0)
}

/// The lecture's "sphere (light from left)": a distant light from the left,
/// slightly above and in front.
fn light_from_left() -> Light {
    Light::directional(Vec3::new(-1.0, 0.35, 0.6), Color::WHITE).with_ambient(Color::splat(0.3))
}

/// An orange, fairly shiny plastic.
fn orange() -> Material {
    Material::shiny(Color::new(0.85, 0.38, 0.16), Color::splat(0.7), 40.0)
}

/// The lecture's sphere lit from the left, with the given tessellation.
fn sphere_shot(slices: u32, stacks: u32) -> Shot {
    Shot::new(front_camera())
        .object(
            uv_sphere(slices, stacks),
            Materials::same(orange()),
            Mat4::IDENTITY,
        )
        .light(light_from_left())
}

/// The four panels of the "ambient + diffuse + specular = result" figure.
fn term_panels(look: &Look) -> Result<Vec<(RgbaImage, String)>, lumen_render::Error> {
    let shot = sphere_shot(48, 24);
    Ok(vec![
        (
            shot.render(look, Shading::Debug(DebugView::Term(Term::Ambient)))?,
            "ambient".into(),
        ),
        (
            shot.render(look, Shading::Debug(DebugView::Term(Term::Diffuse)))?,
            "+ diffuse".into(),
        ),
        (
            shot.render(look, Shading::Debug(DebugView::Term(Term::Specular)))?,
            "+ specular".into(),
        ),
        (shot.render(look, Shading::Phong)?, "= all three".into()),
    ])
}

/// A coarse floor (`n` x `n` quads of side 2) under a narrow spot light whose
/// pool falls between the floor's vertices.
fn spot_floor_shot(n: u32) -> Shot {
    let floor = Material::shiny(Color::new(0.7, 0.7, 0.75), Color::splat(0.5), 30.0);
    Shot::new(floor_camera())
        .object(plane_grid(n, 8.0), Materials::same(floor), Mat4::IDENTITY)
        .light(Light::spot_cutoff(
            Vec3::new(1.0, 3.0, 1.0),
            Vec3::NEG_Y,
            Degrees(20.0),
            10.0,
            Color::WHITE,
        ))
        .model(LightModel::OPENGL.with_ambient(Color::splat(0.25)))
}

/// The low-poly sphere of the demo's second row.
fn low_poly_panels(look: &Look) -> Result<Vec<(RgbaImage, String)>, lumen_render::Error> {
    let shot = sphere_shot(12, 6);
    Ok(vec![
        (shot.render(look, FLAT)?, "flat".into()),
        (shot.render(look, Shading::Gouraud)?, "Gouraud".into()),
        (shot.render(look, Shading::Phong)?, "Phong".into()),
    ])
}

fn floor_panels(look: &Look) -> Result<Vec<(RgbaImage, String)>, lumen_render::Error> {
    let shot = spot_floor_shot(4);
    Ok(vec![
        (shot.render(look, Shading::Gouraud)?, "Gouraud".into()),
        (shot.render(look, Shading::Phong)?, "Phong".into()),
    ])
}

fn titled_sheet(look: &Look, title: &str, panels: Vec<(RgbaImage, String)>) -> RgbaImage {
    let mut sheet = look.sheet(panels.len() as u32);
    sheet.title = Some(title.to_owned());
    sheet.title_scale = look.font_scale();
    for (img, label) in panels {
        sheet.add(img, label);
    }
    sheet.render()
}

/// The built-in demo: a labelled contact sheet of the lecture's key
/// figures, one row each: a sphere lit from the left in ambient only,
/// diffuse only, specular only and all three; a low-poly sphere in flat,
/// Gouraud and Phong shading; a coarse floor under a spot light in Gouraud
/// and in Phong shading (the highlight Gouraud misses).
///
/// # Errors
/// Only if the renderer refuses the size, which [`Look::new`] rules out.
pub fn demo(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let rows = [
        titled_sheet(
            look,
            "Ambient + diffuse + specular: a sphere lit from the left",
            term_panels(look)?,
        ),
        titled_sheet(
            look,
            "A low-poly sphere (12 x 6): flat, Gouraud, Phong",
            low_poly_panels(look)?,
        ),
        titled_sheet(
            look,
            "A coarse floor under a spot light: Gouraud misses the pool",
            floor_panels(look)?,
        ),
    ];
    let body = vstack(&rows, 0, [255, 255, 255, 255]);
    let style = CaptionStyle {
        scale: look.font_scale(),
        ..CaptionStyle::default()
    };
    let note = "lumen: the lighting and shading lecture (Unit 3, Part 5) in figures. \
                OpenGL lighting (Blinn-Phong), rendered by lumen's software rasterizer. \
                `lumen gallery -o DIR` draws every figure.";
    Ok(caption_with(&body, note, &style))
}

/// One figure of the gallery: its file name, its caption and how to draw it.
#[derive(Clone, Copy, Debug)]
pub struct FigureSpec {
    /// The PNG's file name (also the golden image's).
    pub file: &'static str,
    /// A short title, used in the index.
    pub title: &'static str,
    /// The caption drawn under the figure: what it shows, in the lecture's
    /// terms.
    pub caption: &'static str,
    draw: fn(&Look) -> Result<RgbaImage, lumen_render::Error>,
}

impl FigureSpec {
    /// Draws the figure's panels (and, for the Mach bands, its plot),
    /// without the caption.
    ///
    /// # Errors
    /// Only if the renderer refuses the size, which [`Look::new`] rules out.
    pub fn draw(&self, look: &Look) -> Result<RgbaImage, lumen_render::Error> {
        (self.draw)(look)
    }

    /// Draws the figure with its caption underneath.
    ///
    /// # Errors
    /// As [`FigureSpec::draw`].
    pub fn render(&self, look: &Look) -> Result<RgbaImage, lumen_render::Error> {
        let img = self.draw(look)?;
        let style = CaptionStyle {
            scale: look.font_scale(),
            ..CaptionStyle::default()
        };
        Ok(caption_with(&img, self.caption, &style))
    }
}

/// Every figure of the gallery, in the lecture's order.
pub const GALLERY: &[FigureSpec] = &[
    FigureSpec {
        file: "01-terms.png",
        title: "The three terms and their sum",
        caption: "Phong illumination model, I = k_a I_a + k_d (l.n) L_d + k_s (n.h)^b L_s: \
                  a sphere lit from the left in ambient only (uniform colour), diffuse only \
                  (Lambert's cosine law, dark away from the light), specular only (a white \
                  highlight, no dependence on the object's colour) and all three.",
        draw: fig_terms,
    },
    FigureSpec {
        file: "02-shading-tessellation.png",
        title: "Flat, Gouraud and Phong at several tessellations",
        caption: "Flat shading (one colour per polygon, lit at its centre), Gouraud (lit at \
                  the vertices, colours interpolated) and Phong (normals interpolated, lit at \
                  every pixel) on spheres of 8 x 4, 16 x 8 and 32 x 16 slices. Facets stay \
                  visible in flat shading as the polygon count grows; Gouraud smears the \
                  highlight at low counts; Phong keeps it round.",
        draw: fig_tessellation,
    },
    FigureSpec {
        file: "03-floor-gouraud-phong.png",
        title: "Gouraud versus Phong shaded floor",
        caption: "A floor of 4 x 4 quads under a narrow spot light whose pool falls between \
                  the vertices. Gouraud shading lights only the vertices, which the cone \
                  misses, so the pool vanishes; Phong shading lights every pixel and shows it. \
                  Gouraud is not good when the polygon count is low: 32 x 32 quads bring the \
                  pool back.",
        draw: fig_floor,
    },
    FigureSpec {
        file: "04-light-types.png",
        title: "Light types",
        caption: "The same floor and sphere under a distant light (homogeneous w = 0, a \
                  direction: the floor is lit evenly), a point light (w = 1, light equally in \
                  all directions, fading with distance as 1/(1 + 0.25 d^2)) and a spot light \
                  (a point source limited to a cone).",
        draw: fig_light_types,
    },
    FigureSpec {
        file: "05-spot-cutoff.png",
        title: "Spot light cutoff series",
        caption: "A spot light straight above the floor with cone half-angle theta = 10, 20, \
                  35 degrees (exponent 0: a hard-edged pool that widens with theta) and 180 \
                  degrees, where the spot light becomes a point source.",
        draw: fig_spot_cutoff,
    },
    FigureSpec {
        file: "06-spot-exponent.png",
        title: "Spot light exponent series",
        caption: "A spot light of cutoff 40 degrees with falloff cos^e phi for e = 0, 4, 16 \
                  and 64: the larger the exponent, the more the light is concentrated at the \
                  centre of the cone.",
        draw: fig_spot_exponent,
    },
    FigureSpec {
        file: "07-attenuation.png",
        title: "Distance attenuation series",
        caption: "A point light 1 unit above a matte floor, attenuated by 1/(a + b d + c d^2): \
                  constant (a = 1: no falloff but the cosine), linear (b = 1: 1/d) and \
                  quadratic (c = 1: the inverse-square law of a point source). All are 1 \
                  directly under the light.",
        draw: fig_attenuation,
    },
    FigureSpec {
        file: "08-shininess.png",
        title: "Shininess series",
        caption: "Specular highlights for shininess n = 3, 10, 30 and 100 in k_s L_s \
                  cos^n alpha (OpenGL's form, (n.h)^n): the larger the exponent, the \
                  smaller and sharper the highlight (a smoother, more mirror-like \
                  surface).",
        draw: fig_shininess,
    },
    FigureSpec {
        file: "09-phong-blinn.png",
        title: "Phong versus Blinn-Phong",
        caption: "Phong's specular term (r.v)^a with a = 16, the modified (Blinn-Phong) \
                  term (n.h)^b with the same exponent b = 16 (a wider highlight: the halfway \
                  angle is half the angle between r and v), and with b = 4a = 64, chosen to \
                  match the shininess. Light from the upper left, viewer in front.",
        draw: fig_phong_blinn,
    },
    FigureSpec {
        file: "10-coloured-lights.png",
        title: "Several coloured lights summed",
        caption: "Multiple light sources: a white sphere lit by a red light from the left, \
                  a green light from above and a blue light from the right (no ambient), then \
                  all three. The lighting is computed for each light and summed: red + green \
                  = yellow, green + blue = cyan, all three = white.",
        draw: fig_coloured_lights,
    },
    FigureSpec {
        file: "11-two-sided.png",
        title: "Two-sided lighting",
        caption: "An open bowl (a hemisphere without its cap), orange outside, blue inside. \
                  One-sided lighting lights the inside with the front material and the \
                  outward normal, which faces away from the light: dark. Two-sided lighting \
                  uses the back material (GL_BACK) and the flipped normal.",
        draw: fig_two_sided,
    },
    FigureSpec {
        file: "12-face-vertex-normals.png",
        title: "Face normals versus averaged vertex normals",
        caption: "An 80-triangle icosphere: face normals (n = (p1 - p0) x (p2 - p0), one per \
                  polygon) and vertex normals averaged from the faces around each vertex \
                  (N_v = sum N_i / |sum N_i|), drawn as colours (0.5 n + 0.5), then lit: flat \
                  shading with the face normal, Gouraud shading with the vertex normals.",
        draw: fig_normals,
    },
    FigureSpec {
        file: "13-mach-bands.png",
        title: "Mach bands",
        caption: "A 10-sided cylinder, flat, Gouraud and Phong shaded, and the intensity \
                  along the marked scanline read from each image: flat shading is a \
                  staircase (the steps the eye exaggerates into Mach bands), Gouraud is \
                  piecewise linear (kinks at the vertices, still visible as bands), Phong is \
                  smooth.",
        draw: fig_mach_bands,
    },
    FigureSpec {
        file: "14-surface-classes.png",
        title: "Diffuse, specular (mirror) and translucent (glass) surfaces",
        caption: "The lecture's three surface classes, ray traced (Whitted, depth 8, hard \
                  shadows): a diffuse sphere, a mirror (angle of incidence = angle of \
                  reflection, r = 2 (n.v) n - v) and a glass sphere (light refracts by Snell's \
                  law, and some is reflected at the surface by the Fresnel equations), on a \
                  checkered floor.",
        draw: traced::fig_surface_classes,
    },
    FigureSpec {
        file: "15-hard-shadows.png",
        title: "Hard shadows of point, spot and distant lights",
        caption: "One shadow ray per light from every visible point: a light is blocked or \
                  not, so shadows are hard. A point light casts a shadow that grows with \
                  distance from the sphere, a spot light only inside its cone, a distant \
                  light a parallel projection of the sphere.",
        draw: traced::fig_hard_shadows,
    },
    FigureSpec {
        file: "16-mirror-depth.png",
        title: "Recursion depth between two facing mirrors",
        caption: "Colour as a recursive process: two facing mirrors and a ball traced with \
                  depth 0 (local illumination only: the mirrors are dark), 1, 2, 3 and 8; \
                  each level adds one more reflection of a reflection.",
        draw: traced::fig_mirror_depth,
    },
    FigureSpec {
        file: "17-glass-block.png",
        title: "Refraction through a glass block, total internal reflection",
        caption: "A glass block (n = 1.5) on the checkered floor. From above the squares \
                  seen through it are shifted by refraction; seen from the side, rays inside \
                  meet the top face beyond the critical angle asin(1/1.5) = 41.8 degrees and \
                  are totally reflected: the face turns into a mirror of the floor.",
        draw: traced::fig_glass_block,
    },
    FigureSpec {
        file: "18-fresnel.png",
        title: "Fresnel reflectance against the angle of incidence",
        caption: "The exact dielectric Fresnel reflectance R = (r_s^2 + r_p^2) / 2 for water \
                  (n = 1.33) and glass (n = 1.5), from air into the medium (R = ((n-1)/(n+1))^2 \
                  at normal incidence, 0 for p-polarised light at Brewster's angle, 1 at \
                  grazing incidence) and from the medium into air (total internal reflection \
                  above the critical angle).",
        draw: traced::fig_fresnel,
    },
    FigureSpec {
        file: "19-mipmaps.png",
        title: "Texture minification: nearest, bilinear, trilinear",
        caption: "A checkered plane receding to the horizon: its texture magnified near the \
                  viewer, hundreds of texels a pixel far away. Nearest and bilinear filtering of the full-size \
                  texture pick a few texels of each pixel's footprint: moire patterns that \
                  shimmer as the view moves. Trilinear filtering reads a prefiltered mipmap \
                  level (log2 of the footprint) and fades to the checker's mean grey; 4x4 \
                  supersampling without mipmaps, for reference, averages 16 samples a pixel.",
        draw: mipmap::fig_mipmaps,
    },
];

fn sheet_of(look: &Look, columns: u32, panels: Vec<(RgbaImage, String)>) -> RgbaImage {
    let mut sheet = look.sheet(columns);
    for (img, label) in panels {
        sheet.add(img, label);
    }
    sheet.render()
}

fn fig_terms(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    Ok(sheet_of(look, 4, term_panels(look)?))
}

fn fig_tessellation(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let mut panels = Vec::new();
    for (slices, stacks) in [(8, 4), (16, 8), (32, 16)] {
        let shot = sphere_shot(slices, stacks);
        for (shading, name) in [
            (FLAT, "flat"),
            (Shading::Gouraud, "Gouraud"),
            (Shading::Phong, "Phong"),
        ] {
            panels.push((
                shot.render(look, shading)?,
                format!("{name} {slices}x{stacks}"),
            ));
        }
    }
    Ok(sheet_of(look, 3, panels))
}

fn fig_floor(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let coarse = spot_floor_shot(4);
    let fine = spot_floor_shot(32);
    Ok(sheet_of(
        look,
        3,
        vec![
            (coarse.render(look, Shading::Gouraud)?, "Gouraud 4x4".into()),
            (coarse.render(look, Shading::Phong)?, "Phong 4x4".into()),
            (fine.render(look, Shading::Gouraud)?, "Gouraud 32x32".into()),
        ],
    ))
}

/// A fine floor (32 x 32 quads, side 8) and, optionally, a sphere of radius
/// 0.8 standing on it, seen from above and in front.
fn floor_scene(with_sphere: bool, matte: bool) -> Shot {
    let floor = if matte {
        Material::matte(Color::new(0.75, 0.75, 0.72))
    } else {
        Material::shiny(Color::new(0.7, 0.72, 0.75), Color::splat(0.3), 20.0)
    };
    let mut shot = Shot::new(Camera::look_at(
        Vec3::new(0.0, 4.2, 5.6),
        Vec3::new(0.0, 0.2, 0.0),
        Vec3::Y,
        45.0,
    ))
    .object(plane_grid(32, 8.0), Materials::same(floor), Mat4::IDENTITY);
    if with_sphere {
        shot = shot.object(
            uv_sphere(48, 24),
            Materials::same(Material::shiny(
                Color::new(0.25, 0.45, 0.85),
                Color::splat(0.6),
                40.0,
            )),
            Mat4::from_translation(Vec3::new(0.0, 0.8, 0.0)) * Mat4::from_scale(Vec3::splat(0.8)),
        );
    }
    shot.model(LightModel::OPENGL.with_ambient(Color::splat(0.25)))
}

fn fig_light_types(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let lights = [
        (
            Light::directional(Vec3::new(-0.6, 1.0, 0.5), Color::WHITE),
            "directional",
        ),
        (
            Light::point(Vec3::new(-1.8, 1.2, 1.2), Color::WHITE)
                .with_attenuation(Attenuation::new(1.0, 0.0, 0.25)),
            "point",
        ),
        (
            Light::spot_cutoff(
                Vec3::new(0.0, 3.5, 0.0),
                Vec3::NEG_Y,
                Degrees(30.0),
                2.0,
                Color::WHITE,
            ),
            "spot",
        ),
    ];
    let mut panels = Vec::new();
    for (light, name) in lights {
        let shot = floor_scene(true, false).light(light);
        panels.push((shot.render(look, Shading::Phong)?, name.to_owned()));
    }
    Ok(sheet_of(look, 3, panels))
}

fn overhead_spot(cutoff_deg: f32, exponent: f32) -> Light {
    Light::spot_cutoff(
        Vec3::new(0.0, 3.0, 0.0),
        Vec3::NEG_Y,
        Degrees(cutoff_deg),
        exponent,
        Color::WHITE,
    )
}

fn fig_spot_cutoff(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let mut panels = Vec::new();
    for cutoff in [10.0, 20.0, 35.0, 180.0] {
        let shot = floor_scene(false, true).light(overhead_spot(cutoff, 0.0));
        panels.push((
            shot.render(look, Shading::Phong)?,
            format!("cutoff {cutoff}"),
        ));
    }
    Ok(sheet_of(look, 4, panels))
}

fn fig_spot_exponent(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let mut panels = Vec::new();
    for exponent in [0.0, 4.0, 16.0, 64.0] {
        let shot = floor_scene(false, true).light(overhead_spot(40.0, exponent));
        panels.push((
            shot.render(look, Shading::Phong)?,
            format!("exponent {exponent}"),
        ));
    }
    Ok(sheet_of(look, 4, panels))
}

fn fig_attenuation(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let mut panels = Vec::new();
    for (att, name) in [
        (Attenuation::new(1.0, 0.0, 0.0), "constant"),
        (Attenuation::new(0.0, 1.0, 0.0), "linear"),
        (Attenuation::new(0.0, 0.0, 1.0), "quadratic"),
    ] {
        let light = Light::point(Vec3::new(0.0, 1.0, 0.0), Color::WHITE).with_attenuation(att);
        let shot = floor_scene(false, true)
            .light(light)
            .model(LightModel::OPENGL.with_ambient(Color::splat(0.15)));
        panels.push((shot.render(look, Shading::Phong)?, name.to_owned()));
    }
    Ok(sheet_of(look, 3, panels))
}

/// A dark blue sphere with a white specular reflectance of the given
/// shininess, lit from the upper left.
fn shiny_sphere(shininess: f32) -> Shot {
    let m = Material::shiny(Color::new(0.12, 0.18, 0.45), Color::splat(0.8), shininess);
    Shot::new(front_camera())
        .object(uv_sphere(48, 24), Materials::same(m), Mat4::IDENTITY)
        .light(Light::directional(Vec3::new(-0.8, 0.8, 1.0), Color::WHITE))
}

fn fig_shininess(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let mut panels = Vec::new();
    for n in [3.0, 10.0, 30.0, 100.0] {
        panels.push((
            shiny_sphere(n).render(look, Shading::Phong)?,
            format!("n = {n}"),
        ));
    }
    Ok(sheet_of(look, 4, panels))
}

fn fig_phong_blinn(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let a = 16.0;
    let phong = LightModel::OPENGL.with_specular(SpecularModel::Phong);
    let blinn = LightModel::OPENGL.with_specular(SpecularModel::BlinnPhong);
    Ok(sheet_of(
        look,
        3,
        vec![
            (
                shiny_sphere(a).model(phong).render(look, Shading::Phong)?,
                format!("Phong a = {a}"),
            ),
            (
                shiny_sphere(a).model(blinn).render(look, Shading::Phong)?,
                format!("Blinn b = {a}"),
            ),
            (
                shiny_sphere(4.0 * a)
                    .model(blinn)
                    .render(look, Shading::Phong)?,
                format!("Blinn b = {}", 4.0 * a),
            ),
        ],
    ))
}

/// The red, green and blue lights of the coloured-lights figure.
fn rgb_lights() -> [(Light, &'static str); 3] {
    [
        (
            Light::directional(Vec3::new(-1.0, -0.3, 1.2), Color::new(1.0, 0.0, 0.0)),
            "red",
        ),
        (
            Light::directional(Vec3::new(0.0, 1.0, 1.2), Color::new(0.0, 1.0, 0.0)),
            "green",
        ),
        (
            Light::directional(Vec3::new(1.0, -0.3, 1.2), Color::new(0.0, 0.0, 1.0)),
            "blue",
        ),
    ]
}

fn white_sphere() -> Shot {
    let m = Material::shiny(Color::splat(0.9), Color::splat(0.4), 30.0);
    Shot::new(front_camera())
        .object(uv_sphere(48, 24), Materials::same(m), Mat4::IDENTITY)
        .model(LightModel::OPENGL.with_ambient(Color::BLACK))
}

fn fig_coloured_lights(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let mut panels = Vec::new();
    let mut all = white_sphere();
    for (light, name) in rgb_lights() {
        panels.push((
            white_sphere().light(light).render(look, Shading::Phong)?,
            name.to_owned(),
        ));
        all = all.light(light);
    }
    panels.push((all.render(look, Shading::Phong)?, "sum".to_owned()));
    Ok(sheet_of(look, 4, panels))
}

/// The lower half of the unit UV sphere (`y <= 0`): a bowl open at the top,
/// with the sphere's outward normals and winding (the outside is the front).
/// Vertices of the upper half are dropped and the indices renumbered.
#[must_use]
pub fn hemisphere(slices: u32, stacks: u32) -> Mesh {
    let full = uv_sphere(slices, stacks);
    let keep: Vec<bool> = full.positions.iter().map(|p| p.y <= 1e-6).collect();
    let mut remap = vec![u32::MAX; full.positions.len()];
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let full_normals = full.normals.unwrap_or_default();
    for (i, p) in full.positions.iter().enumerate() {
        if keep[i] {
            remap[i] = positions.len() as u32;
            positions.push(*p);
            normals.push(full_normals.get(i).copied().unwrap_or(Vec3::Y));
        }
    }
    let indices = full
        .indices
        .chunks_exact(3)
        .filter(|t| t.iter().all(|&i| keep[i as usize]))
        .flat_map(|t| t.iter().map(|&i| remap[i as usize]).collect::<Vec<_>>())
        .collect();
    Mesh {
        positions,
        normals: Some(normals),
        colors: None,
        uvs: None,
        indices,
    }
}

fn fig_two_sided(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let materials = Materials {
        front: Material::shiny(Color::new(0.9, 0.45, 0.15), Color::splat(0.4), 30.0),
        back: Material::shiny(Color::new(0.2, 0.45, 0.9), Color::splat(0.4), 30.0),
    };
    let shot = Shot::new(Camera::look_at(
        Vec3::new(0.0, 2.3, 2.9),
        Vec3::new(0.0, -0.35, 0.0),
        Vec3::Y,
        40.0,
    ))
    .object(hemisphere(48, 24), materials, Mat4::IDENTITY)
    .light(Light::directional(Vec3::new(-0.3, 1.0, 0.9), Color::WHITE));
    Ok(sheet_of(
        look,
        2,
        vec![
            (shot.render(look, Shading::Phong)?, "one-sided".into()),
            (
                shot.clone()
                    .model(LightModel::OPENGL.with_two_sided(true))
                    .render(look, Shading::Phong)?,
                "two-sided".into(),
            ),
        ],
    ))
}

/// An icosphere of 80 triangles whose vertex normals are the lecture's
/// averages of the surrounding face normals, `N_v = sum N_i / |sum N_i|`.
#[must_use]
pub fn averaged_icosphere() -> Mesh {
    let mut mesh = icosphere(1);
    mesh.normals = None;
    mesh.compute_vertex_normals(NormalWeighting::Uniform);
    mesh
}

fn fig_normals(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let smooth = averaged_icosphere();
    let faceted = smooth.flat_shaded();
    let material = Materials::same(orange());
    let shot = |mesh: Mesh| {
        Shot::new(front_camera())
            .object(
                mesh,
                material,
                Mat4::from_rotation_y(0.3) * Mat4::from_rotation_x(0.2),
            )
            .light(light_from_left())
    };
    let normals = Shading::Debug(DebugView::Normals);
    Ok(sheet_of(
        look,
        4,
        vec![
            (shot(faceted).render(look, normals)?, "face normals".into()),
            (
                shot(smooth.clone()).render(look, normals)?,
                "vertex normals".into(),
            ),
            (shot(smooth.clone()).render(look, FLAT)?, "flat".into()),
            (
                shot(smooth).render(look, Shading::Gouraud)?,
                "Gouraud".into(),
            ),
        ],
    ))
}

/// The Mach-band scene: a 10-sided matte cylinder seen from the side with
/// an orthographic camera, lit from the left.
fn mach_shot() -> Shot {
    Shot::new(
        Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 40.0).with_projection(
            Projection::Orthographic {
                half_height: 1.25,
                aspect: None,
                near: 0.1,
                far: 10.0,
            },
        ),
    )
    .object(
        cylinder(10),
        Materials::same(Material::matte(Color::splat(0.85))),
        Mat4::from_rotation_y(0.13),
    )
    .light(Light::directional(Vec3::new(-0.8, 0.0, 1.0), Color::WHITE))
    .model(LightModel::OPENGL.with_ambient(Color::splat(0.1)))
}

/// The row the Mach-band figure reads its scanline from, for a panel of
/// `tile` rows: the middle one.
#[must_use]
pub fn mach_scanline_row(tile: u32) -> u32 {
    tile / 2
}

/// The intensity (the mean of R, G and B, in `[0, 1]`) of each pixel of row
/// `y` of `img`, left to right. An out-of-range row gives an empty vector.
#[must_use]
pub fn scanline(img: &RgbaImage, y: u32) -> Vec<f32> {
    if y >= img.height() {
        return Vec::new();
    }
    (0..img.width())
        .map(|x| {
            let Rgba([r, g, b, _]) = *img.get_pixel(x, y);
            (f32::from(r) + f32::from(g) + f32::from(b)) / (3.0 * 255.0)
        })
        .collect()
}

/// The flat, Gouraud and Phong renders of the Mach-band scene, in that
/// order, as rendered (without the scanline marks of the figure).
///
/// # Errors
/// As [`FigureSpec::draw`].
pub fn mach_renders(look: &Look) -> Result<[RgbaImage; 3], lumen_render::Error> {
    let shot = mach_shot();
    Ok([
        shot.render(look, FLAT)?,
        shot.render(look, Shading::Gouraud)?,
        shot.render(look, Shading::Phong)?,
    ])
}

fn fig_mach_bands(look: &Look) -> Result<RgbaImage, lumen_render::Error> {
    let renders = mach_renders(look)?;
    let row = mach_scanline_row(look.tile);
    let lines: Vec<Vec<f32>> = renders.iter().map(|img| scanline(img, row)).collect();
    // Plot only the columns the cylinder covers (where any render differs
    // from the background).
    let bg = PANEL_BACKGROUND.to_rgb8();
    let covered: Vec<u32> = (0..look.tile)
        .filter(|&x| {
            renders.iter().any(|img| {
                let p = img.get_pixel(x, row).0;
                [p[0], p[1], p[2]] != bg
            })
        })
        .collect();
    let (x0, x1) = match (covered.first(), covered.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => (0, look.tile - 1),
    };
    let crop = |v: &Vec<f32>| v[x0 as usize..=x1 as usize].to_vec();
    let colours = [[210, 40, 40, 255], [40, 150, 40, 255], [40, 70, 210, 255]];
    let names = ["flat", "Gouraud", "Phong"];
    let mut plot = LinePlot::new("");
    plot.y_range = Some((0.0, 1.0));
    for ((line, name), colour) in lines.iter().zip(names).zip(colours) {
        plot = plot.with_series(name, colour, crop(line));
    }
    plot.x_range = Some((x0 as f32, x1 as f32));
    plot.x_label = "pixel column".into();
    plot.y_label = format!("intensity along row {row}");
    plot.font_scale = look.font_scale();
    plot.line_width = look.font_scale() as f32;
    // Mark the scanline at both sides of each panel.
    let mark = (look.tile / 16).max(3);
    let panels = renders
        .into_iter()
        .zip(names)
        .zip(colours)
        .map(|((mut img, name), colour)| {
            let (t, r) = (i64::from(look.tile), i64::from(row));
            fill_rect(&mut img, 0, r, u64::from(mark), 1, colour);
            fill_rect(&mut img, t - i64::from(mark), r, u64::from(mark), 1, colour);
            (img, name.to_owned())
        })
        .collect();
    let sheet = sheet_of(look, 3, panels);
    let plot_img = plot.render(
        sheet.width(),
        look.tile + look.tile / 4 + 40 * look.font_scale(),
    );
    Ok(vstack(&[sheet, plot_img], 0, [255, 255, 255, 255]))
}

#[cfg(test)]
mod tests;
