//! The page's state: every parameter the page shows, as the JSON it sends,
//! checked before use, and written as a lumen scene file (the export).
//!
//! The server renders a state by writing it as scene-file TOML
//! (`docs/scene-format.md`) and reading that text back with the facade's
//! [`scene_file`](lumen_render::scene_file) module, so the exported file is
//! by construction what the page shows: `lumen render export.toml` draws the
//! same pixels.

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

/// The most lights a state may hold (OpenGL's guaranteed minimum).
pub const MAX_LIGHTS: usize = 8;
/// The largest frame side the server renders, in pixels.
pub const MAX_SIDE: u32 = 2048;
/// The most pixels a frame may take after supersampling
/// (`width * height * ssaa^2`): 1920 x 1080 at SSAA 2.
pub const MAX_INTERNAL_PIXELS: u64 = 1920 * 1080 * 4;
/// The most objects (scene-file `[[object]]` entries) a state may hold.
pub const MAX_OBJECTS: usize = 64;

/// Everything the page shows, sent with each change.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    /// What is drawn.
    pub model: Model,
    /// The orbiting camera.
    pub camera: Orbit,
    /// The illumination model.
    pub light_model: LightModelState,
    /// The lights, at most [`MAX_LIGHTS`].
    pub lights: Vec<LightState>,
    /// One entry per object of the model (a scene file's `[[object]]`s; one
    /// for a built-in shape or a glTF file): its front and back materials,
    /// or `None` to keep a model file's own materials.
    pub materials: Vec<Option<MaterialPair>>,
    /// Size, shading, supersampling, background.
    pub render: RenderState,
    /// How frames are sent.
    pub frame: FrameFormat,
    /// The traced renderer's switches (see [`TracerState`]).
    #[serde(default)]
    pub tracer: TracerState,
}

/// The model: a built-in shape, a file under `--root`, or the file given on
/// the command line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Model {
    /// A procedural mesh with its tessellation (the parameters that do not
    /// apply to the shape are ignored).
    Shape {
        /// Which shape.
        shape: ShapeKind,
        /// Sphere and cylinder slices.
        slices: u32,
        /// Sphere stacks.
        stacks: u32,
        /// Icosphere subdivision level.
        level: u32,
        /// Plane quads per side.
        n: u32,
        /// Torus segments around the ring.
        major_segments: u32,
        /// Torus segments around the tube.
        minor_segments: u32,
    },
    /// A `.toml` scene file or a `.gltf`/`.glb` model, relative to `--root`.
    File {
        /// The path relative to the root, `/`-separated.
        path: String,
    },
    /// The file given on the command line.
    Argument,
}

/// The built-in shapes (the scene file's procedural meshes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ShapeKind {
    Sphere,
    Icosphere,
    Plane,
    Cube,
    Cylinder,
    Torus,
}

/// An orbiting camera: the eye on a sphere around `target`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// The point looked at.
    pub target: [f64; 3],
    /// Rotation about `+y`, degrees (0: the eye on `+z`).
    pub yaw: f64,
    /// Elevation, degrees, within (-90, 90).
    pub pitch: f64,
    /// Distance from the target, > 0.
    pub distance: f64,
    /// Vertical field of view, degrees.
    pub fovy: f64,
    /// Near plane.
    pub near: f64,
    /// Far plane.
    pub far: f64,
}

impl Orbit {
    /// The eye: `target + distance (cos p sin y, sin p, cos p cos y)` with
    /// yaw `y` and pitch `p` (in `f64`).
    #[must_use]
    pub fn eye(&self) -> [f64; 3] {
        let (y, p) = (self.yaw.to_radians(), self.pitch.to_radians());
        let d = self.distance;
        [
            self.target[0] + d * p.cos() * y.sin(),
            self.target[1] + d * p.sin(),
            self.target[2] + d * p.cos() * y.cos(),
        ]
    }
}

/// The light model's switches.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightModelState {
    /// `opengl` or `textbook` (the three switches the page does not show:
    /// ambient attenuation, specular only where lit, shininess 0).
    pub preset: Preset,
    /// Global ambient `I_a`.
    pub ambient: [f64; 3],
    /// Local viewer (`v` towards the eye) or infinite viewer (`v = (0,0,1)`).
    pub local_viewer: bool,
    /// Two-sided lighting.
    pub two_sided: bool,
    /// Phong `(r.v)^a` or Blinn-Phong `(n.h)^b`.
    pub specular: Specular,
}

/// The light model preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum Preset {
    Opengl,
    Textbook,
}

/// The specular term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum Specular {
    Phong,
    BlinnPhong,
}

/// One light.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightState {
    /// Distant (`w = 0`), point or spot.
    pub kind: LightKind,
    /// World space, or eye space (moves with the camera).
    pub space: Space,
    /// A point or spot light's position; a distant light's direction
    /// towards the light.
    pub position: [f64; 3],
    /// The spot axis (where the light travels).
    pub direction: [f64; 3],
    /// `L_a`.
    pub ambient: [f64; 3],
    /// `L_d`.
    pub diffuse: [f64; 3],
    /// `L_s`.
    pub specular: [f64; 3],
    /// `[a, b, c]` of `1 / (a + b d + c d^2)` (point and spot lights).
    pub attenuation: [f64; 3],
    /// Spot cutoff, degrees, `[0, 90]` or 180.
    pub cutoff: f64,
    /// Spot exponent, `[0, 128]`.
    pub exponent: f64,
}

/// A light's type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum LightKind {
    Distant,
    Point,
    Spot,
}

/// The space a light is given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum Space {
    World,
    Eye,
}

/// Front and back material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialPair {
    /// Front faces.
    pub front: MaterialState,
    /// Back faces (used with two-sided lighting).
    pub back: MaterialState,
}

/// One side's material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialState {
    /// `k_a`.
    pub ambient: [f64; 3],
    /// `k_d`.
    pub diffuse: [f64; 3],
    /// `k_s`.
    pub specular: [f64; 3],
    /// Emitted colour.
    pub emission: [f64; 3],
    /// The specular exponent, `[0, 128]`.
    pub shininess: f64,
}

/// Size, shading and supersampling.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderState {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// The scene file's `shading` name (flat, flat-provoking, gouraud,
    /// phong, or a term view: ambient, diffuse, specular, emission,
    /// normals, depth).
    pub shading: ShadingKind,
    /// Supersampling per axis, 1 to 4.
    pub ssaa: u32,
    /// Background colour (linear).
    pub background: [f64; 3],
    /// Output encoding.
    pub encoding: EncodingKind,
}

/// The scene file's shading names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ShadingKind {
    Flat,
    FlatProvoking,
    Gouraud,
    Phong,
    Ambient,
    Diffuse,
    Specular,
    Emission,
    Normals,
    Depth,
}

/// The scene file's encodings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum EncodingKind {
    Linear,
    Srgb,
}

/// How a frame travels to the page.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameFormat {
    /// Raw RGBA (lossless, largest), PNG (lossless) or JPEG (lossy).
    pub format: ImageFormat,
    /// JPEG quality, 1 to 100.
    pub quality: u8,
}

/// The frame encodings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum ImageFormat {
    Raw,
    Png,
    Jpeg,
}

/// The traced renderer's switches: `renderer = raster | trace`, the
/// recursion `depth` and hard `shadows` (lumen-trace through the facade,
/// the scene file's `[render] renderer`, `depth` and `shadows`). Traced
/// frames are held to [`MAX_TRACED_PIXELS`] so the page stays interactive;
/// the page switches to a small size when the tracer is on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TracerState {
    /// `raster` (the default) or `trace`.
    pub renderer: RendererKind,
    /// Shadows (traced renderer only).
    pub shadows: bool,
    /// Mirror and refracted rays' recursion depth, 0 to
    /// [`MAX_TRACED_DEPTH`] (traced renderer only).
    #[serde(default = "default_depth")]
    pub depth: u32,
}

/// The traced renderer's default depth (the facade's).
fn default_depth() -> u32 {
    lumen_render::RenderOptions::default().depth
}

impl Default for TracerState {
    fn default() -> Self {
        Self {
            renderer: RendererKind::Raster,
            shadows: false,
            depth: default_depth(),
        }
    }
}

/// The most pixels (after supersampling) of a traced frame: 640 x 400.
pub const MAX_TRACED_PIXELS: u64 = 640 * 400;
/// The deepest recursion the server traces.
pub const MAX_TRACED_DEPTH: u32 = 16;

/// The renderers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[allow(missing_docs)]
pub enum RendererKind {
    #[default]
    Raster,
    Trace,
}

impl Default for MaterialState {
    /// A red plastic.
    fn default() -> Self {
        Self {
            ambient: [0.75, 0.1, 0.08],
            diffuse: [0.75, 0.1, 0.08],
            specular: [0.8; 3],
            emission: [0.0; 3],
            shininess: 30.0,
        }
    }
}

impl LightState {
    /// A white point light at `position`, no attenuation.
    #[must_use]
    pub fn point(position: [f64; 3]) -> Self {
        Self {
            kind: LightKind::Point,
            space: Space::World,
            position,
            direction: [0.0, -1.0, 0.0],
            ambient: [0.0; 3],
            diffuse: [1.0; 3],
            specular: [1.0; 3],
            attenuation: [1.0, 0.0, 0.0],
            cutoff: 30.0,
            exponent: 0.0,
        }
    }
}

impl Default for State {
    /// A 32 x 16 red plastic sphere under one point light, Phong shaded, at
    /// 640 x 400, sent as PNG.
    fn default() -> Self {
        Self {
            model: Model::Shape {
                shape: ShapeKind::Sphere,
                slices: 32,
                stacks: 16,
                level: 3,
                n: 8,
                major_segments: 48,
                minor_segments: 24,
            },
            camera: Orbit {
                target: [0.0; 3],
                yaw: 0.0,
                pitch: 10.0,
                distance: 4.0,
                fovy: 40.0,
                near: 0.1,
                far: 100.0,
            },
            light_model: LightModelState {
                preset: Preset::Opengl,
                ambient: [0.2; 3],
                local_viewer: false,
                two_sided: false,
                specular: Specular::BlinnPhong,
            },
            lights: vec![LightState::point([-3.0, 3.0, 3.0])],
            materials: vec![Some(MaterialPair {
                front: MaterialState::default(),
                back: MaterialState::default(),
            })],
            render: RenderState {
                width: 640,
                height: 400,
                shading: ShadingKind::Phong,
                ssaa: 1,
                background: [0.02, 0.02, 0.03],
                encoding: EncodingKind::Linear,
            },
            frame: FrameFormat {
                format: ImageFormat::Png,
                quality: 85,
            },
            tracer: TracerState::default(),
        }
    }
}

/// Why a state is refused (before anything is rendered).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct StateError(pub String);

fn bad(msg: impl Into<String>) -> StateError {
    StateError(msg.into())
}

fn finite3(name: &str, v: [f64; 3]) -> Result<(), StateError> {
    if v.iter().all(|x| x.is_finite() && x.abs() <= 1e6) {
        Ok(())
    } else {
        Err(bad(format!(
            "{name}: every number must be finite, at most 1e6 in size"
        )))
    }
}

impl State {
    /// Checks what the scene file cannot: sizes the server is willing to
    /// allocate, numbers it can write, the number of lights and objects, and
    /// the traced renderer's size and depth. Ranges the scene file checks (spot
    /// cutoff, shininess, colours `>= 0`, tessellation) are left to it, so
    /// its error messages name the key.
    ///
    /// # Errors
    /// A [`StateError`] saying what is out of bounds.
    pub fn check(&self) -> Result<(), StateError> {
        let r = &self.render;
        if r.width == 0 || r.height == 0 || r.width > MAX_SIDE || r.height > MAX_SIDE {
            return Err(bad(format!(
                "render size {}x{}: each side must be 1 to {MAX_SIDE}",
                r.width, r.height
            )));
        }
        if !(1..=4).contains(&r.ssaa) {
            return Err(bad(format!("ssaa {}: it must be 1 to 4", r.ssaa)));
        }
        let internal = u64::from(r.width) * u64::from(r.height) * u64::from(r.ssaa * r.ssaa);
        if internal > MAX_INTERNAL_PIXELS {
            return Err(bad(format!(
                "{}x{} at ssaa {} is {internal} pixels; the server renders at most \
                 {MAX_INTERNAL_PIXELS}",
                r.width, r.height, r.ssaa
            )));
        }
        finite3("render.background", r.background)?;
        if self.lights.len() > MAX_LIGHTS {
            return Err(bad(format!(
                "{} lights: at most {MAX_LIGHTS}",
                self.lights.len()
            )));
        }
        if self.materials.len() > MAX_OBJECTS {
            return Err(bad(format!(
                "{} materials: at most {MAX_OBJECTS} objects",
                self.materials.len()
            )));
        }
        let c = &self.camera;
        finite3("camera.target", c.target)?;
        for (name, v) in [
            ("camera.yaw", c.yaw),
            ("camera.pitch", c.pitch),
            ("camera.distance", c.distance),
            ("camera.fovy", c.fovy),
            ("camera.near", c.near),
            ("camera.far", c.far),
        ] {
            if !v.is_finite() {
                return Err(bad(format!("{name} must be finite")));
            }
        }
        if c.pitch.abs() >= 90.0 {
            return Err(bad("camera.pitch must be within (-90, 90) degrees"));
        }
        if !(1e-3..=1e5).contains(&c.distance) {
            return Err(bad("camera.distance must be 0.001 to 100000"));
        }
        finite3("light_model.ambient", self.light_model.ambient)?;
        for (i, l) in self.lights.iter().enumerate() {
            for (k, v) in [
                ("position", l.position),
                ("direction", l.direction),
                ("ambient", l.ambient),
                ("diffuse", l.diffuse),
                ("specular", l.specular),
                ("attenuation", l.attenuation),
            ] {
                finite3(&format!("lights[{i}].{k}"), v)?;
            }
            if !l.cutoff.is_finite() || !l.exponent.is_finite() {
                return Err(bad(format!(
                    "lights[{i}]: cutoff and exponent must be finite"
                )));
            }
        }
        for (i, m) in self.materials.iter().enumerate() {
            let Some(m) = m else { continue };
            for (side, s) in [("front", &m.front), ("back", &m.back)] {
                for (k, v) in [
                    ("ambient", s.ambient),
                    ("diffuse", s.diffuse),
                    ("specular", s.specular),
                    ("emission", s.emission),
                ] {
                    finite3(&format!("materials[{i}].{side}.{k}"), v)?;
                }
                if !s.shininess.is_finite() {
                    return Err(bad(format!(
                        "materials[{i}].{side}.shininess must be finite"
                    )));
                }
            }
        }
        if !(1..=100).contains(&self.frame.quality) {
            return Err(bad("frame.quality must be 1 to 100"));
        }
        if self.tracer.renderer == RendererKind::Trace {
            if internal > MAX_TRACED_PIXELS {
                return Err(bad(format!(
                    "{}x{} at ssaa {} is {internal} pixels; the server traces at most \
                     {MAX_TRACED_PIXELS} (640x400) to stay interactive",
                    r.width, r.height, r.ssaa
                )));
            }
            if self.tracer.depth > MAX_TRACED_DEPTH {
                return Err(bad(format!(
                    "tracer.depth {}: it must be 0 to {MAX_TRACED_DEPTH}",
                    self.tracer.depth
                )));
            }
        }
        Ok(())
    }

    /// The scene file's sections other than `[[object]]`: `[camera]`,
    /// `[[light]]`, `[light_model]` and `[render]`.
    #[must_use]
    pub fn params_table(&self) -> Table {
        let mut doc = Table::new();
        let c = &self.camera;
        let mut cam = Table::new();
        cam.insert("eye".into(), arr3(c.eye()));
        cam.insert("target".into(), arr3(c.target));
        cam.insert("up".into(), arr3([0.0, 1.0, 0.0]));
        cam.insert("fovy".into(), Value::Float(c.fovy));
        cam.insert("near".into(), Value::Float(c.near));
        cam.insert("far".into(), Value::Float(c.far));
        doc.insert("camera".into(), Value::Table(cam));
        let lights: Vec<Value> = self
            .lights
            .iter()
            .map(|l| Value::Table(light_table(l)))
            .collect();
        doc.insert("light".into(), Value::Array(lights));
        let m = &self.light_model;
        let mut lm = Table::new();
        lm.insert(
            "preset".into(),
            Value::String(
                match m.preset {
                    Preset::Opengl => "opengl",
                    Preset::Textbook => "textbook",
                }
                .into(),
            ),
        );
        lm.insert("ambient".into(), arr3(m.ambient));
        lm.insert("local_viewer".into(), Value::Boolean(m.local_viewer));
        lm.insert("two_sided".into(), Value::Boolean(m.two_sided));
        lm.insert(
            "specular".into(),
            Value::String(
                match m.specular {
                    Specular::Phong => "phong",
                    Specular::BlinnPhong => "blinn-phong",
                }
                .into(),
            ),
        );
        doc.insert("light_model".into(), Value::Table(lm));
        let r = &self.render;
        let mut rt = Table::new();
        rt.insert(
            "size".into(),
            Value::Array(vec![
                Value::Integer(r.width.into()),
                Value::Integer(r.height.into()),
            ]),
        );
        rt.insert("shading".into(), Value::String(kebab(&r.shading)));
        rt.insert("ssaa".into(), Value::Integer(r.ssaa.into()));
        rt.insert("background".into(), arr3(r.background));
        rt.insert("encoding".into(), Value::String(kebab(&r.encoding)));
        if self.tracer.renderer == RendererKind::Trace {
            rt.insert("renderer".into(), Value::String("trace".into()));
            rt.insert("depth".into(), Value::Integer(self.tracer.depth.into()));
            rt.insert("shadows".into(), Value::Boolean(self.tracer.shadows));
        }
        doc.insert("render".into(), Value::Table(rt));
        doc
    }
}

/// The serde name of a unit enum variant (`"flat-provoking"`).
fn kebab<T: Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// `[x, y, z]` as a TOML array of floats.
#[must_use]
pub fn arr3(v: [f64; 3]) -> Value {
    Value::Array(v.iter().map(|&x| Value::Float(x)).collect())
}

fn light_table(l: &LightState) -> Table {
    let mut t = Table::new();
    let [x, y, z] = l.position;
    let w = if l.kind == LightKind::Distant {
        0.0
    } else {
        1.0
    };
    t.insert(
        "position".into(),
        Value::Array([x, y, z, w].iter().map(|&v| Value::Float(v)).collect()),
    );
    t.insert("ambient".into(), arr3(l.ambient));
    t.insert("diffuse".into(), arr3(l.diffuse));
    t.insert("specular".into(), arr3(l.specular));
    if l.kind != LightKind::Distant {
        t.insert("attenuation".into(), arr3(l.attenuation));
    }
    if l.kind == LightKind::Spot {
        t.insert("direction".into(), arr3(l.direction));
        t.insert("cutoff".into(), Value::Float(l.cutoff));
        t.insert("exponent".into(), Value::Float(l.exponent));
    }
    if l.space == Space::Eye {
        t.insert("space".into(), Value::String("eye".into()));
    }
    t
}

/// A material pair as an inline scene-file material table (front keys, and
/// `back` when it differs).
#[must_use]
pub fn material_table(m: &MaterialPair) -> Table {
    fn side(s: &MaterialState) -> Table {
        let mut t = Table::new();
        t.insert("ambient".into(), arr3(s.ambient));
        t.insert("diffuse".into(), arr3(s.diffuse));
        t.insert("specular".into(), arr3(s.specular));
        t.insert("emission".into(), arr3(s.emission));
        t.insert("shininess".into(), Value::Float(s.shininess));
        t
    }
    let mut t = side(&m.front);
    if m.back != m.front {
        t.insert("back".into(), Value::Table(side(&m.back)));
    }
    t
}
