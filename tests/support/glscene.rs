//! glref's scene and mesh files (see `shared/glref/README.md`): a reader
//! that covers every key glref accepts, a writer, the conversion of a scene
//! into lumen's [`Scene`], [`Camera`] and [`RenderOptions`], a runner for the
//! `glref` binary, and the pixel comparison of a lumen image with glref's.
//!
//! The reader follows `glref.c` line for line: the same tokenisation (`#`
//! starts a comment, blanks separate values, at most 40 values a line), the
//! same defaults (OpenGL's), the same range checks, `-D` override lines
//! applied after the file, and "no `back`/`both` material line: back =
//! front" decided after all lines. Numbers are parsed as `f64` (glref's
//! `strtod`) and rounded to `f32` where glref stores floats; matrices stay in
//! `f64` until lumen's draw rounds them, as glref loads them with
//! `glLoadMatrixd`. Errors name the origin and the line.
//!
//! The conversion ([`GlScene::to_lumen`]) maps each GL state to lumen's:
//! `shade flat` to [`Shading::Flat`]`(`[`FlatSource::LastVertex`]`)` (GL's
//! provoking vertex), `smooth` to [`Shading::Gouraud`], `phong` to
//! [`Shading::Phong`]; the light model to [`LightModel::OPENGL`] with its
//! global ambient, local viewer and two-sided fields set from the scene;
//! [`Encoding::Linear`]. The projection and `gluLookAt` view are built in
//! `f64` exactly as glref builds them; as glref loads `P` and `MV = V M`
//! (multiplied in `f64`) into OpenGL, which multiplies them in `f32`, lumen
//! gets `MV` rounded once as the model matrix, the identity as the view,
//! [`MatrixArithmetic::OpenGl`], and every light in eye space
//! ([`Scene::camera_lights`]): `lightspace world` lights transformed by the
//! rounded `V`, as OpenGL transforms them when they are specified.
//!
//! ```
//! use lumen_suite::glscene::GlScene;
//!
//! let s = GlScene::parse("size 64 48\nlight 1 position 0 1 0 1\n", "demo").unwrap();
//! assert_eq!(s.size, (64, 48));
//! assert!(s.lights[1].enabled && !s.lights[0].enabled);
//! let err = GlScene::parse("size 64 48\nlight 9 diffuse 1 1 1\n", "demo").unwrap_err();
//! assert_eq!(err.to_string(), "demo:2: light index must be 0..7");
//! ```

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::Command;

use image::{Rgb, RgbImage, RgbaImage};
use lumen_render::light::{Attenuation, Light, LightModel, Material, Materials, Spot};
use lumen_render::math::{Color, Mat4, Mesh, NormalWeighting, Vec3, Vec4};
use lumen_render::raster::{CullMode, DepthFunc, FrontFace, RasterState, Renderer, Target};
use lumen_render::shade::{
    AlphaMode, DrawCall, Encoding, FlatSource, LightingSpace, MatrixArithmetic, Shading,
};
use lumen_render::{Camera, Culling, Object, Projection, RenderOptions, Scene, mat4_from_rows_f64};

/// OpenGL's (and glref's) number of lights, `GL_MAX_LIGHTS`.
pub const MAX_LIGHTS: usize = 8;

/// The most values glref accepts on one scene line (key included).
pub const MAX_TOKENS: usize = 40;

/// The largest vertex or triangle count glref accepts in a mesh file.
pub const MAX_MESH_COUNT: u64 = 200_000_000;

/// A scene or mesh file that glref would refuse: where, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlSceneError {
    /// The file name (or `-D` for override lines, or any label the caller
    /// gave).
    pub origin: String,
    /// The 1-based line number (for `-D` lines: which override).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for GlSceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.origin, self.line, self.message)
    }
}

impl std::error::Error for GlSceneError {}

/// glref's projection: `perspective`, `ortho` or a raw `projection` matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GlProjection {
    /// `gluPerspective(fovy, aspect, near, far)`; an aspect `<= 0` (the file's
    /// `auto` or 0) takes the image's width / height.
    Perspective {
        /// Vertical field of view, degrees.
        fovy_deg: f64,
        /// Width / height, or `<= 0` for the image's.
        aspect: f64,
        /// Near plane distance.
        near: f64,
        /// Far plane distance.
        far: f64,
    },
    /// `glOrtho(left, right, bottom, top, near, far)`.
    Ortho([f64; 6]),
    /// A raw matrix, row-major.
    Matrix([f64; 16]),
}

/// glref's view: `lookat` or a raw `view` matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GlView {
    /// `gluLookAt(eye, center, up)`.
    LookAt {
        /// The eye position.
        eye: [f64; 3],
        /// The point looked at.
        center: [f64; 3],
        /// The up vector.
        up: [f64; 3],
    },
    /// A raw world-to-eye matrix, row-major.
    Matrix([f64; 16]),
}

/// glref's `shade` modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GlShade {
    /// `GL_FLAT`: the provoking (last) vertex's colour.
    Flat,
    /// `GL_SMOOTH`: per-vertex colours, interpolated (`smooth` or `gouraud`).
    Smooth,
    /// glref's GLSL per-fragment evaluation of the same equation.
    Phong,
}

impl GlShade {
    /// The keyword glref reads.
    #[must_use]
    pub fn keyword(self) -> &'static str {
        match self {
            GlShade::Flat => "flat",
            GlShade::Smooth => "smooth",
            GlShade::Phong => "phong",
        }
    }
}

/// glref's `cull` modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GlCull {
    /// Culling disabled (`none` or `0`).
    None,
    /// `GL_BACK` (`back` or `1`).
    Back,
    /// `GL_FRONT`.
    Front,
    /// `GL_FRONT_AND_BACK`: every triangle is culled.
    FrontAndBack,
}

impl GlCull {
    /// The keyword glref reads.
    #[must_use]
    pub fn keyword(self) -> &'static str {
        match self {
            GlCull::None => "none",
            GlCull::Back => "back",
            GlCull::Front => "front",
            GlCull::FrontAndBack => "front_and_back",
        }
    }
}

/// One GL light's state, as glref stores it (floats, colours with alpha).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlLight {
    /// `glEnable(GL_LIGHTi)`; any `light I ...` line sets it.
    pub enabled: bool,
    /// `GL_POSITION` as given (`w = 0`: directional, `xyz` towards the light).
    pub position: [f32; 4],
    /// `GL_AMBIENT`.
    pub ambient: [f32; 4],
    /// `GL_DIFFUSE`.
    pub diffuse: [f32; 4],
    /// `GL_SPECULAR`.
    pub specular: [f32; 4],
    /// `GL_SPOT_DIRECTION` as given.
    pub spot_direction: [f32; 3],
    /// `GL_SPOT_EXPONENT`, `[0, 128]`.
    pub spot_exponent: f32,
    /// `GL_SPOT_CUTOFF`, `[0, 90]` or 180.
    pub spot_cutoff: f32,
    /// Constant, linear and quadratic attenuation, each `>= 0`.
    pub attenuation: [f32; 3],
}

impl GlLight {
    /// OpenGL's initial state of light `index` (GL 2.1 table 6.10):
    /// disabled, position `(0, 0, 1, 0)`, ambient black, diffuse and
    /// specular white for light 0 and black otherwise, spot `(0, 0, -1)`,
    /// exponent 0, cutoff 180, attenuation `(1, 0, 0)`.
    #[must_use]
    pub fn gl_default(index: usize) -> Self {
        let c = if index == 0 {
            [1.0; 4]
        } else {
            [0.0, 0.0, 0.0, 1.0]
        };
        Self {
            enabled: false,
            position: [0.0, 0.0, 1.0, 0.0],
            ambient: [0.0, 0.0, 0.0, 1.0],
            diffuse: c,
            specular: c,
            spot_direction: [0.0, 0.0, -1.0],
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            attenuation: [1.0, 0.0, 0.0],
        }
    }

    /// This light as a lumen [`Light`] (colour alphas are dropped: the GL
    /// equation uses only the rgb of light colours).
    #[must_use]
    pub fn to_lumen(&self) -> Light {
        let p = self.position;
        let [k0, k1, k2] = self.attenuation;
        Light {
            position: Vec4::new(p[0], p[1], p[2], p[3]),
            ambient: rgb(self.ambient),
            diffuse: rgb(self.diffuse),
            specular: rgb(self.specular),
            attenuation: Attenuation::new(k0, k1, k2),
            spot: Spot::Cutoff {
                direction: Vec3::from_array(self.spot_direction),
                cutoff_deg: self.spot_cutoff,
                exponent: self.spot_exponent,
            },
            range: None,
        }
    }
}

/// One GL material, as glref stores it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlMaterial {
    /// `GL_AMBIENT` (default 0.2).
    pub ambient: [f32; 4],
    /// `GL_DIFFUSE` (default 0.8); its alpha is the fragment alpha.
    pub diffuse: [f32; 4],
    /// `GL_SPECULAR` (default 0).
    pub specular: [f32; 4],
    /// `GL_EMISSION` (default 0).
    pub emission: [f32; 4],
    /// `GL_SHININESS`, `[0, 128]` (default 0).
    pub shininess: f32,
}

impl Default for GlMaterial {
    /// OpenGL's initial material.
    fn default() -> Self {
        Self {
            ambient: [0.2, 0.2, 0.2, 1.0],
            diffuse: [0.8, 0.8, 0.8, 1.0],
            specular: [0.0, 0.0, 0.0, 1.0],
            emission: [0.0, 0.0, 0.0, 1.0],
            shininess: 0.0,
        }
    }
}

impl GlMaterial {
    /// This material as a lumen [`Material`] (alpha from the diffuse alpha).
    #[must_use]
    pub fn to_lumen(&self) -> Material {
        Material {
            ambient: rgb(self.ambient),
            diffuse: rgb(self.diffuse),
            specular: rgb(self.specular),
            emission: rgb(self.emission),
            shininess: self.shininess,
            alpha: self.diffuse[3],
            ..Material::GL_DEFAULT
        }
    }
}

fn rgb(c: [f32; 4]) -> Color {
    Color::new(c[0], c[1], c[2])
}

/// The whole state a glref scene file describes. [`GlScene::default`] is
/// glref's (OpenGL's) initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct GlScene {
    /// Image width and height, 1 to 16384 each (default 512 x 512).
    pub size: (u32, u32),
    /// Clear colour with alpha (default black, alpha 1).
    pub clear: [f32; 4],
    /// The projection (default `perspective 45 auto 0.1 100`).
    pub projection: GlProjection,
    /// The view (default `lookat 0 0 3  0 0 0  0 1 0`).
    pub view: GlView,
    /// The model matrix, row-major (default identity).
    pub model: [f64; 16],
    /// The shading mode (default smooth).
    pub shade: GlShade,
    /// `lightspace eye`: light positions and spot directions are eye-space
    /// values; otherwise (default) world-space ones, multiplied by the view.
    pub lightspace_eye: bool,
    /// The eight lights.
    pub lights: [GlLight; MAX_LIGHTS],
    /// `GL_LIGHT_MODEL_AMBIENT` (default 0.2, alpha 1).
    pub lightmodel_ambient: [f32; 4],
    /// `GL_LIGHT_MODEL_LOCAL_VIEWER` (default off).
    pub local_viewer: bool,
    /// `GL_LIGHT_MODEL_TWO_SIDE` (default off).
    pub two_side: bool,
    /// The front material.
    pub front: GlMaterial,
    /// The back material; only used when `back_set` (see
    /// [`GlScene::back_material`]).
    pub back: GlMaterial,
    /// A `material back` or `material both` line appeared.
    pub back_set: bool,
    /// Face culling (default none).
    pub cull: GlCull,
    /// `glFrontFace(GL_CW)` (default counter-clockwise).
    pub front_face_cw: bool,
    /// `GL_DEPTH_TEST` with `GL_LESS` (default on).
    pub depth_test: bool,
    /// `GL_NORMALIZE` (default on).
    pub normalize: bool,
    /// Timed frames (default 10; 0 = none).
    pub frames: u32,
}

const IDENTITY: [f64; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

impl Default for GlScene {
    fn default() -> Self {
        Self {
            size: (512, 512),
            clear: [0.0, 0.0, 0.0, 1.0],
            projection: GlProjection::Perspective {
                fovy_deg: 45.0,
                aspect: 0.0,
                near: 0.1,
                far: 100.0,
            },
            view: GlView::LookAt {
                eye: [0.0, 0.0, 3.0],
                center: [0.0; 3],
                up: [0.0, 1.0, 0.0],
            },
            model: IDENTITY,
            shade: GlShade::Smooth,
            lightspace_eye: false,
            lights: std::array::from_fn(GlLight::gl_default),
            lightmodel_ambient: [0.2, 0.2, 0.2, 1.0],
            local_viewer: false,
            two_side: false,
            front: GlMaterial::default(),
            back: GlMaterial::default(),
            back_set: false,
            cull: GlCull::None,
            front_face_cw: false,
            depth_test: true,
            normalize: true,
            frames: 10,
        }
    }
}

/// One scene line being parsed: its tokens and where it came from.
struct Line<'a> {
    t: Vec<&'a str>,
    origin: &'a str,
    line: usize,
}

impl Line<'_> {
    fn err(&self, message: impl Into<String>) -> GlSceneError {
        GlSceneError {
            origin: self.origin.to_owned(),
            line: self.line,
            message: message.into(),
        }
    }

    /// glref's `need`: exactly `want` tokens, key included.
    fn need(&self, want: usize, key: &str) -> Result<(), GlSceneError> {
        if self.t.len() == want {
            Ok(())
        } else {
            Err(self.err(format!(
                "'{key}' takes {} value(s), got {}",
                want - 1,
                self.t.len() - 1
            )))
        }
    }

    /// glref's `num` (`strtod` of the whole token). Non-finite values are
    /// refused (glref would take `inf`/`nan` tokens; nothing sensible can be
    /// rendered with them).
    fn num(&self, i: usize) -> Result<f64, GlSceneError> {
        let s = self.t[i];
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.err(format!("bad number '{s}'"))),
        }
    }

    fn f32(&self, i: usize) -> Result<f32, GlSceneError> {
        let v = self.num(i)? as f32;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(format!("bad number '{}' (out of float range)", self.t[i])))
        }
    }

    /// glref's `ival`: an integral number.
    fn int(&self, i: usize) -> Result<i64, GlSceneError> {
        let v = self.num(i)?;
        if v != v.floor() || v.abs() > 1e15 {
            return Err(self.err(format!("expected integer, got '{}'", self.t[i])));
        }
        Ok(v as i64)
    }

    /// glref's `bval`.
    fn bool(&self, i: usize) -> Result<bool, GlSceneError> {
        match self.t[i] {
            "on" | "true" | "1" => Ok(true),
            "off" | "false" | "0" => Ok(false),
            s => Err(self.err(format!("expected 0/1/on/off, got '{s}'"))),
        }
    }

    /// glref's `rgba`: `r g b [a]` from token `first` on (alpha 1 when
    /// absent).
    fn rgba(&self, first: usize, key: &str) -> Result<[f32; 4], GlSceneError> {
        let k = self.t.len().saturating_sub(first);
        if k != 3 && k != 4 {
            return Err(self.err(format!("'{key}' needs r g b [a]")));
        }
        let mut c = [0.0, 0.0, 0.0, 1.0];
        for (j, slot) in c.iter_mut().enumerate().take(k) {
            *slot = self.f32(first + j)?;
        }
        Ok(c)
    }

    fn f64s<const N: usize>(&self, first: usize) -> Result<[f64; N], GlSceneError> {
        let mut out = [0.0; N];
        for (j, slot) in out.iter_mut().enumerate() {
            *slot = self.num(first + j)?;
        }
        Ok(out)
    }

    fn f32s<const N: usize>(&self, first: usize) -> Result<[f32; N], GlSceneError> {
        let mut out = [0.0; N];
        for (j, slot) in out.iter_mut().enumerate() {
            *slot = self.f32(first + j)?;
        }
        Ok(out)
    }
}

impl GlScene {
    /// Parses a scene file's text (`origin` names it in errors), starting
    /// from the defaults.
    ///
    /// # Errors
    /// The first line glref would refuse: unknown key or property, wrong
    /// number of values, bad number, value out of range.
    pub fn parse(text: &str, origin: &str) -> Result<Self, GlSceneError> {
        Self::parse_with_overrides(text, origin, &[])
    }

    /// Parses a scene file's text, then applies `overrides` (glref's `-D`
    /// lines, named `-D:1`, `-D:2`, ... in errors) and finally gives the back
    /// material the front's when no `back`/`both` line appeared.
    ///
    /// # Errors
    /// As [`GlScene::parse`].
    pub fn parse_with_overrides(
        text: &str,
        origin: &str,
        overrides: &[&str],
    ) -> Result<Self, GlSceneError> {
        let mut s = Self::default();
        for (i, line) in text.lines().enumerate() {
            s.apply_line(line, origin, i + 1)?;
        }
        for (i, line) in overrides.iter().enumerate() {
            s.apply_line(line, "-D", i + 1)?;
        }
        s.finish();
        Ok(s)
    }

    /// Reads and parses a scene file, then applies `overrides` (see
    /// [`GlScene::parse_with_overrides`]).
    ///
    /// # Errors
    /// An unreadable file (line 0) or the first refused line.
    pub fn load(path: &Path, overrides: &[&str]) -> Result<Self, GlSceneError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| GlSceneError {
            origin: origin.clone(),
            line: 0,
            message: format!("cannot read scene: {e}"),
        })?;
        Self::parse_with_overrides(&text, &origin, overrides)
    }

    /// After all lines: no `material back`/`both` line means back = front
    /// (glref's `main`). Idempotent.
    pub fn finish(&mut self) {
        if !self.back_set {
            self.back = self.front;
        }
    }

    /// The material of back faces under two-sided lighting: `back` if a
    /// `back`/`both` line set it, else the front material.
    #[must_use]
    pub fn back_material(&self) -> GlMaterial {
        if self.back_set { self.back } else { self.front }
    }

    /// Applies one scene line (glref's `scene_line`): a comment or blank
    /// line does nothing.
    ///
    /// # Errors
    /// What glref would refuse on this line, named `origin:line_no`.
    pub fn apply_line(
        &mut self,
        text: &str,
        origin: &str,
        line_no: usize,
    ) -> Result<(), GlSceneError> {
        let body = text.split('#').next().unwrap_or("");
        let t: Vec<&str> = body
            .split([' ', '\t', '\r', '\n'])
            .filter(|s| !s.is_empty())
            .collect();
        let l = Line {
            t,
            origin,
            line: line_no,
        };
        if l.t.len() > MAX_TOKENS {
            return Err(l.err("too many values"));
        }
        let Some(&key) = l.t.first() else {
            return Ok(());
        };
        match key {
            "size" => {
                l.need(3, key)?;
                let (w, h) = (l.int(1)?, l.int(2)?);
                if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
                    return Err(l.err("bad size"));
                }
                self.size = (w as u32, h as u32);
            }
            "clear" => self.clear = l.rgba(1, key)?,
            "perspective" => {
                l.need(5, key)?;
                let fovy_deg = l.num(1)?;
                let aspect = if l.t[2] == "auto" { 0.0 } else { l.num(2)? };
                self.projection = GlProjection::Perspective {
                    fovy_deg,
                    aspect,
                    near: l.num(3)?,
                    far: l.num(4)?,
                };
            }
            "ortho" => {
                l.need(7, key)?;
                self.projection = GlProjection::Ortho(l.f64s(1)?);
            }
            "projection" => {
                l.need(17, key)?;
                self.projection = GlProjection::Matrix(l.f64s(1)?);
            }
            "lookat" => {
                l.need(10, key)?;
                self.view = GlView::LookAt {
                    eye: l.f64s(1)?,
                    center: l.f64s(4)?,
                    up: l.f64s(7)?,
                };
            }
            "view" => {
                l.need(17, key)?;
                self.view = GlView::Matrix(l.f64s(1)?);
            }
            "model" => {
                l.need(17, key)?;
                self.model = l.f64s(1)?;
            }
            "shade" => {
                l.need(2, key)?;
                self.shade = match l.t[1] {
                    "flat" => GlShade::Flat,
                    "smooth" | "gouraud" => GlShade::Smooth,
                    "phong" => GlShade::Phong,
                    _ => return Err(l.err("shade must be flat|smooth|phong")),
                };
            }
            "lightspace" => {
                l.need(2, key)?;
                self.lightspace_eye = match l.t[1] {
                    "world" => false,
                    "eye" => true,
                    _ => return Err(l.err("lightspace must be world|eye")),
                };
            }
            "light" => self.apply_light(&l)?,
            "lightmodel_ambient" => self.lightmodel_ambient = l.rgba(1, key)?,
            "local_viewer" => {
                l.need(2, key)?;
                self.local_viewer = l.bool(1)?;
            }
            "two_side" => {
                l.need(2, key)?;
                self.two_side = l.bool(1)?;
            }
            "material" => self.apply_material(&l)?,
            "cull" => {
                l.need(2, key)?;
                self.cull = match l.t[1] {
                    "none" => GlCull::None,
                    "back" => GlCull::Back,
                    "front" => GlCull::Front,
                    "front_and_back" => GlCull::FrontAndBack,
                    _ if l.bool(1)? => GlCull::Back,
                    _ => GlCull::None,
                };
            }
            "front_face" => {
                l.need(2, key)?;
                self.front_face_cw = match l.t[1] {
                    "ccw" => false,
                    "cw" => true,
                    _ => return Err(l.err("front_face must be ccw|cw")),
                };
            }
            "depth_test" => {
                l.need(2, key)?;
                self.depth_test = l.bool(1)?;
            }
            "normalize" => {
                l.need(2, key)?;
                self.normalize = l.bool(1)?;
            }
            "frames" => {
                l.need(2, key)?;
                let f = l.int(1)?;
                if f < 0 {
                    return Err(l.err("frames must be >= 0"));
                }
                self.frames = u32::try_from(f).map_err(|_| l.err("frames out of range"))?;
            }
            _ => return Err(l.err(format!("unknown key '{key}'"))),
        }
        Ok(())
    }

    fn apply_light(&mut self, l: &Line<'_>) -> Result<(), GlSceneError> {
        let n = l.t.len();
        if n < 3 {
            return Err(l.err("light needs an index and a property"));
        }
        let i = l.int(1)?;
        if !(0..MAX_LIGHTS as i64).contains(&i) {
            return Err(l.err("light index must be 0..7"));
        }
        let light = &mut self.lights[i as usize];
        // Any mention enables the light (even a line refused below, as in
        // glref, where the refusal ends the program anyway).
        light.enabled = true;
        match l.t[2] {
            "enable" => {
                l.need(4, "light I enable")?;
                light.enabled = l.bool(3)?;
            }
            "position" => {
                l.need(7, "light I position")?;
                light.position = l.f32s(3)?;
            }
            "ambient" => light.ambient = l.rgba(3, "light I ambient")?,
            "diffuse" => light.diffuse = l.rgba(3, "light I diffuse")?,
            "specular" => light.specular = l.rgba(3, "light I specular")?,
            "spot_direction" => {
                l.need(6, "light I spot_direction")?;
                light.spot_direction = l.f32s(3)?;
            }
            "spot_exponent" => {
                l.need(4, "light I spot_exponent")?;
                let e = l.f32(3)?;
                if !(0.0..=128.0).contains(&e) {
                    return Err(l.err("spot_exponent must be in [0,128]"));
                }
                light.spot_exponent = e;
            }
            "spot_cutoff" => {
                l.need(4, "light I spot_cutoff")?;
                let c = l.f32(3)?;
                if !(c == 180.0 || (0.0..=90.0).contains(&c)) {
                    return Err(l.err("spot_cutoff must be in [0,90] or 180"));
                }
                light.spot_cutoff = c;
            }
            "attenuation" => {
                l.need(6, "light I attenuation")?;
                let a: [f32; 3] = l.f32s(3)?;
                if a.iter().any(|&k| k < 0.0) {
                    return Err(l.err("attenuation must be >= 0"));
                }
                light.attenuation = a;
            }
            p => return Err(l.err(format!("unknown light property '{p}'"))),
        }
        Ok(())
    }

    fn apply_material(&mut self, l: &Line<'_>) -> Result<(), GlSceneError> {
        let n = l.t.len();
        if n < 4 {
            return Err(l.err("material needs SIDE PROPERTY values"));
        }
        let (front, back) = match l.t[1] {
            "front" => (true, false),
            "back" => (false, true),
            "both" => (true, true),
            _ => return Err(l.err("material side must be front|back|both")),
        };
        if back {
            self.back_set = true;
        }
        let apply = |m: &mut GlMaterial| -> Result<(), GlSceneError> {
            match l.t[2] {
                "ambient" => m.ambient = l.rgba(3, "material ambient")?,
                "diffuse" => m.diffuse = l.rgba(3, "material diffuse")?,
                "specular" => m.specular = l.rgba(3, "material specular")?,
                "emission" => m.emission = l.rgba(3, "material emission")?,
                "shininess" => {
                    l.need(4, "material shininess")?;
                    let s = l.f32(3)?;
                    if !(0.0..=128.0).contains(&s) {
                        return Err(l.err("shininess must be in [0,128]"));
                    }
                    m.shininess = s;
                }
                p => return Err(l.err(format!("unknown material property '{p}'"))),
            }
            Ok(())
        };
        if front {
            apply(&mut self.front)?;
        }
        if back {
            apply(&mut self.back)?;
        }
        Ok(())
    }

    /// The scene as glref scene-file text: every key, so that
    /// [`GlScene::parse`] of the text gives this scene back (with the back
    /// material replaced by the front one when `back_set` is false).
    /// Numbers are written in the shortest form that reads back to the same
    /// value.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let mut line = |parts: &[String]| {
            o.push_str(&parts.join(" "));
            o.push('\n');
        };
        let s = |v: &str| v.to_owned();
        line(&[s("size"), self.size.0.to_string(), self.size.1.to_string()]);
        line(&[s("clear"), f32s(&self.clear)]);
        match self.projection {
            GlProjection::Perspective {
                fovy_deg,
                aspect,
                near,
                far,
            } => line(&[
                s("perspective"),
                num64(fovy_deg),
                if aspect == 0.0 {
                    s("auto")
                } else {
                    num64(aspect)
                },
                num64(near),
                num64(far),
            ]),
            GlProjection::Ortho(o6) => line(&[s("ortho"), f64s(&o6)]),
            GlProjection::Matrix(m) => line(&[s("projection"), f64s(&m)]),
        }
        match self.view {
            GlView::LookAt { eye, center, up } => {
                line(&[s("lookat"), f64s(&eye), f64s(&center), f64s(&up)]);
            }
            GlView::Matrix(m) => line(&[s("view"), f64s(&m)]),
        }
        line(&[s("model"), f64s(&self.model)]);
        line(&[s("shade"), s(self.shade.keyword())]);
        line(&[
            s("lightspace"),
            s(if self.lightspace_eye { "eye" } else { "world" }),
        ]);
        for (i, l) in self.lights.iter().enumerate() {
            if !l.enabled && *l == GlLight::gl_default(i) {
                continue;
            }
            let p = |prop: &str, v: String| vec![s("light"), i.to_string(), s(prop), v];
            line(&p("position", f32s(&l.position)));
            line(&p("ambient", f32s(&l.ambient)));
            line(&p("diffuse", f32s(&l.diffuse)));
            line(&p("specular", f32s(&l.specular)));
            line(&p("spot_direction", f32s(&l.spot_direction)));
            line(&p("spot_exponent", num32(l.spot_exponent)));
            line(&p("spot_cutoff", num32(l.spot_cutoff)));
            line(&p("attenuation", f32s(&l.attenuation)));
            line(&p("enable", s(if l.enabled { "1" } else { "0" })));
        }
        line(&[s("lightmodel_ambient"), f32s(&self.lightmodel_ambient)]);
        line(&[s("local_viewer"), bit(self.local_viewer)]);
        line(&[s("two_side"), bit(self.two_side)]);
        let mut sides = vec![("front", self.front)];
        if self.back_set {
            sides.push(("back", self.back));
        }
        for (side, m) in sides {
            let p = |prop: &str, v: String| vec![s("material"), s(side), s(prop), v];
            line(&p("ambient", f32s(&m.ambient)));
            line(&p("diffuse", f32s(&m.diffuse)));
            line(&p("specular", f32s(&m.specular)));
            line(&p("emission", f32s(&m.emission)));
            line(&p("shininess", num32(m.shininess)));
        }
        line(&[s("cull"), s(self.cull.keyword())]);
        line(&[
            s("front_face"),
            s(if self.front_face_cw { "cw" } else { "ccw" }),
        ]);
        line(&[s("depth_test"), bit(self.depth_test)]);
        line(&[s("normalize"), bit(self.normalize)]);
        line(&[s("frames"), self.frames.to_string()]);
        o
    }

    /// The projection matrix, row-major in `f64`, built as glref's
    /// `build_projection` does (perspective:
    /// `[f/a 0 0 0; 0 f 0 0; 0 0 (F+N)/(N-F) 2FN/(N-F); 0 0 -1 0]` with
    /// `f = 1 / tan(fovy / 2)` and `a` the aspect or `W / H`; ortho: `glOrtho`).
    #[must_use]
    pub fn projection_matrix(&self) -> [f64; 16] {
        let mut p = [0.0; 16];
        match self.projection {
            GlProjection::Perspective {
                fovy_deg,
                aspect,
                near,
                far,
            } => {
                let a = if aspect > 0.0 {
                    aspect
                } else {
                    f64::from(self.size.0) / f64::from(self.size.1)
                };
                let f = 1.0 / (fovy_deg * std::f64::consts::PI / 360.0).tan();
                p[0] = f / a;
                p[5] = f;
                p[10] = (far + near) / (near - far);
                p[11] = 2.0 * far * near / (near - far);
                p[14] = -1.0;
            }
            GlProjection::Ortho([l, r, b, t, n, f]) => {
                p[0] = 2.0 / (r - l);
                p[3] = -(r + l) / (r - l);
                p[5] = 2.0 / (t - b);
                p[7] = -(t + b) / (t - b);
                p[10] = -2.0 / (f - n);
                p[11] = -(f + n) / (f - n);
                p[15] = 1.0;
            }
            GlProjection::Matrix(m) => p = m,
        }
        p
    }

    /// The view matrix, row-major in `f64`, built as glref's `build_view`
    /// does: `fw = normalize(c - e)`, `s = normalize(fw x up)`,
    /// `u = s x fw`, `V = [s; u; -fw] T(-e)` (a zero vector is left
    /// unnormalised, as glref's `norm3`).
    #[must_use]
    pub fn view_matrix(&self) -> [f64; 16] {
        match self.view {
            GlView::Matrix(m) => m,
            GlView::LookAt { eye, center, up } => {
                let mut fw = [center[0] - eye[0], center[1] - eye[1], center[2] - eye[2]];
                norm3(&mut fw);
                let mut sd = cross3(fw, up);
                norm3(&mut sd);
                let u = cross3(sd, fw);
                let r = [
                    sd[0], sd[1], sd[2], 0.0, u[0], u[1], u[2], 0.0, -fw[0], -fw[1], -fw[2], 0.0,
                    0.0, 0.0, 0.0, 1.0,
                ];
                let mut t = IDENTITY;
                t[3] = -eye[0];
                t[7] = -eye[1];
                t[11] = -eye[2];
                mat_mul(&r, &t)
            }
        }
    }

    /// The scene as lumen sees it: one object (the mesh with the model
    /// matrix and the front/back materials), the lights, the camera and the
    /// render options (see the module docs for the mapping).
    ///
    /// `front_face cw` is [`FrontFace::Cw`] (the triangles are drawn in the
    /// order given, as OpenGL draws them, so that a clipped triangle's
    /// pieces are llvmpipe's); `cull front_and_back` draws nothing; `depth_test 0`
    /// is honoured by [`LumenSetup::render`]. lumen always renormalises
    /// normals: with `normalize 0` the result is the same only when the
    /// eye-space normals are already unit length, and
    /// [`LumenSetup::notes`] says so otherwise.
    #[must_use]
    pub fn to_lumen(&self, mesh: &Mesh) -> LumenSetup {
        // As glref gives them to OpenGL: the modelview `MV = V M` computed
        // in f64 and loaded (rounded once to f32), the projection loaded;
        // OpenGL multiplies them in f32 (`MatrixArithmetic::OpenGl`). So
        // lumen gets `MV` as the model matrix and the identity as the view,
        // and the world-space lights transformed by the loaded `V` here, as
        // OpenGL transforms them when they are specified (`glLightfv` under
        // `V`; the same f32 operations lumen applies to world-space lights).
        let view_f32 = mat4_rows(&self.view_matrix());
        let model = mat4_rows(&mat_mul_rows(&self.view_matrix(), &self.model));
        let view = Mat4::IDENTITY;
        let projection = mat4_rows(&self.projection_matrix());
        let mesh = mesh.clone();
        // `normalize 0` is `RenderOptions::normalize` (GL_NORMALIZE off);
        // every GL state glref reads has its lumen counterpart.
        let notes = Vec::new();
        let materials = Materials {
            front: self.front.to_lumen(),
            back: self.back_material().to_lumen(),
        };
        let mut object = Object::new("glref mesh", mesh, materials)
            .with_transform(model)
            .with_front_face(if self.front_face_cw {
                FrontFace::Cw
            } else {
                FrontFace::Ccw
            });
        object.double_sided = true;
        let lights: Vec<Light> = self
            .lights
            .iter()
            .filter(|l| l.enabled)
            .map(GlLight::to_lumen)
            .collect();
        let mut scene = Scene::new();
        scene.background = Color::new(self.clear[0], self.clear[1], self.clear[2]);
        scene.camera_lights = if self.lightspace_eye {
            lights
        } else {
            lights.iter().map(|l| l.transformed(&view_f32)).collect()
        };
        scene.add(object);
        let light_model = LightModel::OPENGL
            .with_ambient(rgb(self.lightmodel_ambient))
            .with_local_viewer(self.local_viewer)
            .with_two_sided(self.two_side);
        let options = RenderOptions::default()
            .with_size(self.size.0, self.size.1)
            .with_shading(match self.shade {
                GlShade::Flat => Shading::Flat(FlatSource::LastVertex),
                GlShade::Smooth => Shading::Gouraud,
                GlShade::Phong => Shading::Phong,
            })
            .with_light_model(light_model)
            .with_encoding(Encoding::Linear)
            .with_ssaa(1)
            .with_culling(match self.cull {
                GlCull::None | GlCull::FrontAndBack => Culling::None,
                GlCull::Back => Culling::Back,
                GlCull::Front => Culling::Front,
            })
            .with_lighting_space(LightingSpace::Eye)
            .with_matrix_arithmetic(MatrixArithmetic::OpenGl)
            .with_normalize(self.normalize)
            .with_threads(None);
        LumenSetup {
            scene,
            camera: Camera {
                view,
                projection: Projection::Matrix(projection),
            },
            options,
            depth_test: self.depth_test,
            draw_nothing: self.cull == GlCull::FrontAndBack,
            notes,
        }
    }
}

/// A glref scene converted for lumen (see [`GlScene::to_lumen`]).
#[derive(Clone, Debug)]
pub struct LumenSetup {
    /// The object and the lights.
    pub scene: Scene,
    /// The view and the projection.
    pub camera: Camera,
    /// Size, shading, light model, encoding, culling.
    pub options: RenderOptions,
    /// `depth_test 1`: draw with [`lumen_render::render`]; otherwise draw with the
    /// depth test off (and no depth writes), as `glDisable(GL_DEPTH_TEST)`.
    pub depth_test: bool,
    /// `cull front_and_back`: only the clear colour is drawn.
    pub draw_nothing: bool,
    /// Where lumen cannot reproduce the GL state exactly.
    pub notes: Vec<String>,
}

impl LumenSetup {
    /// Renders the scene with lumen (row 0 at the top, like glref's PNG).
    ///
    /// # Errors
    /// lumen's refusal of the options (size, supersampling).
    pub fn render(&self) -> Result<RgbaImage, lumen_render::Error> {
        if self.draw_nothing {
            let empty = Scene {
                objects: Vec::new(),
                ..self.scene.clone()
            };
            return lumen_render::render(&empty, &self.camera, &self.options);
        }
        if self.depth_test {
            return lumen_render::render(&self.scene, &self.camera, &self.options);
        }
        // The facade always depth-tests; without the depth test every
        // fragment is drawn in submission order, so draw the one object
        // directly with lumen-shade.
        let o = &self.options;
        let (w, h) = (o.width, o.height);
        if w == 0 || h == 0 || w > lumen_render::MAX_SIZE || h > lumen_render::MAX_SIZE {
            return Err(lumen_render::Error::InvalidSize {
                width: w,
                height: h,
            });
        }
        let mut target = Target::new(w, h)?;
        let [r, g, b] = self.scene.background.to_rgb8();
        target.clear([r, g, b, 255], 1.0);
        let projection = self.camera.projection.matrix(w as f32 / h as f32);
        let mut renderer = match o.threads {
            Some(n) => Renderer::with_threads(n.max(1)),
            None => Renderer::new(),
        };
        for object in &self.scene.objects {
            let mut raster = RasterState::default();
            raster.cull = match o.culling {
                Culling::Back => CullMode::Back,
                Culling::Front => CullMode::Front,
                _ => CullMode::None,
            };
            raster.front_face = object.front_face;
            raster.depth_func = DepthFunc::Always;
            raster.depth_write = false;
            let call = DrawCall::new(&object.mesh, &object.materials)
                .with_matrices(object.transform, self.camera.view, projection)
                .with_lights(&self.scene.lights)
                .with_camera_lights(&self.scene.camera_lights)
                .with_light_model(&o.light_model)
                .with_shading(o.shading)
                .with_space(o.lighting_space)
                .with_encoding(o.encoding)
                .with_alpha_mode(AlphaMode::Opaque)
                .with_raster(raster)
                .with_matrix_arithmetic(o.matrix_arithmetic)
                .with_normalize(o.normalize);
            lumen_render::shade::draw(&mut renderer, &mut target, &call);
        }
        Ok(lumen_render::resolve(&target, 1, o.encoding))
    }
}

/// The product `a b` of two row-major matrices as glref's `mat_mul`
/// computes it: each entry `((0 + a_i0 b_0j) + a_i1 b_1j) + ...` in `f64`.
fn mat_mul_rows(a: &[f64; 16], b: &[f64; 16]) -> [f64; 16] {
    std::array::from_fn(|k| {
        let (i, j) = (k / 4, k % 4);
        let mut acc = 0.0;
        for t in 0..4 {
            acc += a[i * 4 + t] * b[t * 4 + j];
        }
        acc
    })
}

fn mat4_rows(m: &[f64; 16]) -> Mat4 {
    mat4_from_rows_f64(std::array::from_fn(|r| {
        std::array::from_fn(|c| m[4 * r + c])
    }))
}

fn norm3(v: &mut [f64; 3]) {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 0.0 {
        for x in v.iter_mut() {
            *x /= l;
        }
    }
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Row-major `a b`, accumulated in glref's order.
fn mat_mul(a: &[f64; 16], b: &[f64; 16]) -> [f64; 16] {
    let mut t = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            let mut acc = 0.0;
            for k in 0..4 {
                acc += a[i * 4 + k] * b[k * 4 + j];
            }
            t[i * 4 + j] = acc;
        }
    }
    t
}

/// An `f64` in the shortest text that reads back to it (exponent form for
/// very large or small magnitudes, so lines stay short).
fn num64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An `f32` in the shortest text that reads back to it through `f64` and a
/// rounding to `f32` (glref's `(float)strtod`).
fn num32(v: f32) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn f32s(v: &[f32]) -> String {
    v.iter().map(|&x| num32(x)).collect::<Vec<_>>().join(" ")
}

fn f64s(v: &[f64]) -> String {
    v.iter().map(|&x| num64(x)).collect::<Vec<_>>().join(" ")
}

fn bit(b: bool) -> String {
    if b { "1" } else { "0" }.to_owned()
}

/// The mesh named by a `# mesh: FILE` comment line of a scene file, if any
/// (the first such line).
#[must_use]
pub fn mesh_comment(text: &str) -> Option<&str> {
    text.lines().find_map(|l| {
        let rest = l.trim_start().strip_prefix('#')?.trim_start();
        let file = rest.strip_prefix("mesh:")?.trim();
        (!file.is_empty()).then_some(file)
    })
}

/// Parses a glref mesh file: `V T`, then `V` lines `px py pz nx ny nz`, then
/// `T` lines of 0-based indices (counter-clockwise = front). Any blanks
/// separate values and `#` starts a comment. Values are read as `f32`, as
/// glref's `strtof`. The mesh has positions, normals and indices.
///
/// # Errors
/// Missing or bad counts (each must be 1 to [`MAX_MESH_COUNT`]), a bad
/// value, an index out of range, trailing data; each names its line.
pub fn parse_mesh(text: &str, origin: &str) -> Result<Mesh, GlSceneError> {
    let mut tokens = text.lines().enumerate().flat_map(|(i, l)| {
        l.split('#')
            .next()
            .unwrap_or("")
            .split_ascii_whitespace()
            .map(move |t| (i + 1, t))
    });
    let last_line = text.lines().count().max(1);
    let err = |line: usize, message: String| GlSceneError {
        origin: origin.to_owned(),
        line,
        message,
    };
    let mut count = |what: &str| -> Result<usize, GlSceneError> {
        let (line, t) = tokens
            .next()
            .ok_or_else(|| err(last_line, format!("expected {what} count")))?;
        match t.parse::<u64>() {
            Ok(v) if (1..=MAX_MESH_COUNT).contains(&v) => Ok(v as usize),
            _ => Err(err(line, format!("bad {what} count '{t}'"))),
        }
    };
    let nv = count("vertex")?;
    let nt = count("triangle")?;
    // Reserve no more than the text can hold, whatever the counts claim.
    let cap = text.len() / 2;
    let mut positions = Vec::with_capacity(nv.min(cap));
    let mut normals = Vec::with_capacity(nv.min(cap));
    for v in 0..nv {
        let mut f = [0.0f32; 6];
        for slot in &mut f {
            let (line, t) = tokens
                .next()
                .ok_or_else(|| err(last_line, format!("bad vertex value (vertex {v})")))?;
            *slot = t
                .parse::<f32>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(line, format!("bad vertex value '{t}' (vertex {v})")))?;
        }
        positions.push(Vec3::new(f[0], f[1], f[2]));
        normals.push(Vec3::new(f[3], f[4], f[5]));
    }
    let mut indices = Vec::with_capacity((3 * nt).min(cap));
    for i in 0..3 * nt {
        let (line, t) = tokens
            .next()
            .ok_or_else(|| err(last_line, format!("bad index (triangle {})", i / 3)))?;
        match t.parse::<u32>() {
            Ok(k) if (k as usize) < nv => indices.push(k),
            Ok(k) => {
                return Err(err(
                    line,
                    format!("index {k} out of range (triangle {})", i / 3),
                ));
            }
            Err(_) => return Err(err(line, format!("bad index '{t}' (triangle {})", i / 3))),
        }
    }
    if let Some((line, _)) = tokens.next() {
        return Err(err(line, format!("trailing data after {nt} triangles")));
    }
    let mut mesh = Mesh::new(positions, indices);
    mesh.normals = Some(normals);
    Ok(mesh)
}

/// Reads and parses a glref mesh file (see [`parse_mesh`]).
///
/// # Errors
/// An unreadable file (line 0) or what [`parse_mesh`] refuses.
pub fn load_mesh(path: &Path) -> Result<Mesh, GlSceneError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GlSceneError {
        origin: origin.clone(),
        line: 0,
        message: format!("cannot read mesh: {e}"),
    })?;
    parse_mesh(&text, &origin)
}

/// A mesh as glref mesh-file text. Values are written in the shortest form
/// that reads back to the same `f32`, so [`parse_mesh`] (and glref) read
/// exactly this mesh back. A mesh without normals (or with the wrong number)
/// gets area-weighted vertex normals, as `mkmesh.py` gives glTF meshes
/// without normals; a trailing partial triangle is dropped.
#[must_use]
pub fn write_mesh(mesh: &Mesh) -> String {
    use std::fmt::Write as _;
    let computed;
    let normals = match &mesh.normals {
        Some(n) if n.len() == mesh.positions.len() => n,
        _ => {
            let mut m = Mesh::new(mesh.positions.clone(), mesh.indices.clone());
            m.compute_vertex_normals(NormalWeighting::Area);
            computed = m.normals.unwrap_or_default();
            &computed
        }
    };
    let tris = mesh.indices.len() / 3;
    let mut o = String::with_capacity(mesh.positions.len() * 60 + tris * 20);
    let _ = writeln!(o, "{} {}", mesh.positions.len(), tris);
    for (p, n) in mesh.positions.iter().zip(normals) {
        let _ = writeln!(
            o,
            "{} {} {} {} {} {}",
            num32(p.x),
            num32(p.y),
            num32(p.z),
            num32(n.x),
            num32(n.y),
            num32(n.z)
        );
    }
    for t in mesh.indices.chunks_exact(3) {
        let _ = writeln!(o, "{} {} {}", t[0], t[1], t[2]);
    }
    o
}

/// The glref binary, located.
#[derive(Clone, Debug)]
pub struct Glref {
    /// Path of the executable.
    pub binary: PathBuf,
}

impl Glref {
    /// Finds glref with [`crate::glref::binary`]: `$LUMEN_GLREF` if set,
    /// else `target/glref/glref` under the workspace root (where `.ci/run`
    /// builds it). The error is the reason to skip, for a message.
    ///
    /// # Errors
    /// The binary does not exist.
    pub fn locate() -> Result<Self, String> {
        crate::glref::binary().map(|binary| Self { binary })
    }

    /// Runs `glref -q -D "frames 0" [-D line]... SCENE MESH OUT` (with one
    /// llvmpipe rasterizer thread, which gives the same image as any other
    /// count) and returns the PNG it wrote.
    ///
    /// # Errors
    /// glref fails (its stderr is in the message) or its PNG cannot be read.
    pub fn render(
        &self,
        scene: &Path,
        mesh: &Path,
        out: &Path,
        overrides: &[&str],
    ) -> Result<RgbImage, String> {
        let mut cmd = Command::new(&self.binary);
        cmd.env("LP_NUM_THREADS", "1").arg("-q");
        for d in std::iter::once(&"frames 0").chain(overrides) {
            cmd.arg("-D").arg(d);
        }
        cmd.arg(scene).arg(mesh).arg(out);
        let output = cmd
            .output()
            .map_err(|e| format!("cannot run {}: {e}", self.binary.display()))?;
        if !output.status.success() {
            return Err(format!(
                "glref failed ({}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr).trim()
            ));
        }
        image::open(out)
            .map(|i| i.to_rgb8())
            .map_err(|e| format!("cannot read glref's {}: {e}", out.display()))
    }
}

/// The comparison of a lumen image with glref's, channel by channel
/// (lumen's alpha ignored).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Comparison {
    /// Pixels compared (width x height).
    pub pixels: u64,
    /// Pixels whose three channels are all equal.
    pub identical: u64,
    /// Pixels whose largest channel difference is exactly 1.
    pub off_by_one: u64,
    /// The largest channel difference over the image, in levels of 255.
    pub max_diff: u8,
    /// Sum of squared channel differences.
    pub sum_sq: f64,
}

impl Comparison {
    /// Compares two images of the same size.
    ///
    /// # Errors
    /// The sizes differ.
    pub fn new(lumen: &RgbaImage, glref: &RgbImage) -> Result<Self, String> {
        if lumen.dimensions() != glref.dimensions() {
            return Err(format!(
                "size differs: lumen {:?}, glref {:?}",
                lumen.dimensions(),
                glref.dimensions()
            ));
        }
        let mut c = Comparison {
            pixels: u64::from(lumen.width()) * u64::from(lumen.height()),
            ..Comparison::default()
        };
        for (a, b) in lumen.pixels().zip(glref.pixels()) {
            let d = pixel_diff(a.0, b.0);
            c.max_diff = c.max_diff.max(d);
            match d {
                0 => c.identical += 1,
                1 => c.off_by_one += 1,
                _ => {}
            }
            for k in 0..3 {
                let e = f64::from(a.0[k]) - f64::from(b.0[k]);
                c.sum_sq += e * e;
            }
        }
        Ok(c)
    }

    /// The share of identical pixels, in percent (100 for an empty image).
    #[must_use]
    pub fn identical_percent(&self) -> f64 {
        if self.pixels == 0 {
            100.0
        } else {
            100.0 * self.identical as f64 / self.pixels as f64
        }
    }

    /// The peak signal-to-noise ratio over the rgb channels,
    /// `10 log10(255^2 / MSE)` in dB (infinite for identical images).
    #[must_use]
    pub fn psnr(&self) -> f64 {
        let n = 3.0 * self.pixels as f64;
        if self.sum_sq == 0.0 || n == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0f64 * 255.0 / (self.sum_sq / n)).log10()
        }
    }
}

/// The largest channel difference of two pixels (rgb only).
fn pixel_diff(a: [u8; 4], b: [u8; 3]) -> u8 {
    (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// Which pixels a draw covered, from two renders of the same scene with two
/// different clear colours: a pixel is covered when it differs from the
/// clear colour in either render (a drawn pixel has the same value in both,
/// which cannot equal both clear colours). `None` if the sizes differ.
#[must_use]
pub fn coverage(
    a: &[[u8; 3]],
    clear_a: [u8; 3],
    b: &[[u8; 3]],
    clear_b: [u8; 3],
) -> Option<Vec<bool>> {
    (a.len() == b.len()).then(|| {
        a.iter()
            .zip(b)
            .map(|(pa, pb)| *pa != clear_a || *pb != clear_b)
            .collect()
    })
}

/// The rgb pixels of a lumen image.
#[must_use]
pub fn rgb_of_rgba(img: &RgbaImage) -> Vec<[u8; 3]> {
    img.pixels().map(|p| [p.0[0], p.0[1], p.0[2]]).collect()
}

/// The rgb pixels of a glref image.
#[must_use]
pub fn rgb_of_rgb(img: &RgbImage) -> Vec<[u8; 3]> {
    img.pixels().map(|p| p.0).collect()
}

/// A difference heat-map: identical pixels as a dimmed grey of glref's
/// image, off by 1 blue, by 2 green, by 3 to 8 yellow, more red; pixels
/// whose coverage differs (`coverage_diff[i]`) magenta.
#[must_use]
pub fn heatmap(lumen: &RgbaImage, glref: &RgbImage, coverage_diff: &[bool]) -> RgbImage {
    let (w, h) = glref.dimensions();
    let mut out = RgbImage::new(w, h);
    for (i, (x, y, px)) in out.enumerate_pixels_mut().enumerate() {
        let g = glref.get_pixel(x, y).0;
        let l = lumen
            .get_pixel_checked(x, y)
            .map_or([0, 0, 0, 255], |p| p.0);
        let d = pixel_diff(l, g);
        *px = if coverage_diff.get(i).copied().unwrap_or(false) {
            Rgb([255, 0, 255])
        } else {
            match d {
                0 => {
                    let grey = ((u16::from(g[0]) + u16::from(g[1]) + u16::from(g[2])) / 12) as u8;
                    Rgb([grey, grey, grey])
                }
                1 => Rgb([40, 80, 255]),
                2 => Rgb([0, 220, 0]),
                3..=8 => Rgb([255, 230, 0]),
                _ => Rgb([255, 0, 0]),
            }
        };
    }
    out
}
