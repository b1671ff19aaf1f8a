//! glTF 2.0 loading for lumen: `.gltf` files (with external `.bin` and
//! image files, or data URIs) and `.glb` files become a [`lumen_render::Scene`]
//! of objects and lights, the file's cameras and a default camera.
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! on the facade `lumen-render` (and its layers); the `lumen` command uses it.
//!
//! ```
//! use lumen_gltf::{LoadOptions, Warning, load_slice};
//!
//! // One triangle in the z = 0 plane, no normals, no material, no lights.
//! let gltf = br#"{
//!   "asset": {"version": "2.0"},
//!   "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
//!   "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
//!   "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
//!                  "min": [0, 0, 0], "max": [1, 1, 0]}],
//!   "bufferViews": [{"buffer": 0, "byteLength": 36}],
//!   "buffers": [{"byteLength": 36,
//!     "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
//! }"#;
//! let loaded = load_slice(gltf, None, "triangle.gltf", &LoadOptions::default()).unwrap();
//! assert_eq!(loaded.scene.triangle_count(), 1);
//! // No NORMAL: flat normals, as the glTF specification requires.
//! let mesh = &loaded.scene.objects[0].mesh;
//! assert!(mesh.normals.as_ref().unwrap().iter().all(|n| *n == lumen_gltf::render::math::Vec3::Z));
//! // No lights: the default rig, and the output says so.
//! assert!(loaded.used_default_lights);
//! assert!(loaded.warnings.contains(&Warning::DefaultLights));
//! // No camera: one framing the bounds, looking at their centre.
//! assert!(loaded.cameras.is_empty());
//! let eye = loaded.default_camera.position();
//! assert!(eye.z > 0.0);
//! println!("{}", loaded.info);
//!
//! // Bad input is an error naming the file, never a panic.
//! let err = load_slice(b"{ not json", None, "broken.gltf", &LoadOptions::default()).unwrap_err();
//! assert!(err.to_string().starts_with("broken.gltf: "));
//! ```
//!
//! # Scene graph
//!
//! The default scene is drawn (or the one chosen by
//! [`LoadOptions::scene`]; a file without scenes draws every root node).
//! Each node's world matrix is `parent_world * local`, the local matrix
//! being the node's `matrix` or `T * R * S` ([`local_matrix`]). Every
//! triangle primitive of every mesh node becomes one [`lumen_render::Object`]; a
//! mesh instanced by several nodes shares one `Arc<Mesh>` per primitive.
//!
//! A node whose world matrix mirrors space (negative determinant) gets its
//! own copy of the mesh, transformed to world space by
//! [`Mesh::transform`](lumen_render::math::Mesh::transform) (positions, normals by
//! the inverse transpose, and the winding of every triangle flipped) and
//! the identity as its model matrix. glTF says that the determinant decides
//! the winding of such a primitive; lumen's rasterizer decides facing from
//! the winding in window space, so baking the mirror keeps front faces
//! front and needs nothing of the renderer.
//!
//! # Primitives
//!
//! Triangles, strips and fans (converted to lists, keeping the winding:
//! [`strip_to_list`], [`fan_to_list`]); points and lines are skipped with
//! a warning. Indexed or not, `u8`/`u16`/`u32` indices, integer attributes
//! (normalised or, as `KHR_mesh_quantization` allows, not), sparse
//! accessors; every accessor is bound-checked. `POSITION`; `NORMAL` (when
//! missing: flat normals, i.e. unshared vertices with the face normal, as
//! the glTF specification requires, or area-weighted smooth normals with
//! [`LoadOptions::smooth_normals_when_missing`]); `COLOR_0` (RGB or RGBA,
//! linear; alpha dropped), which the renderer multiplies with the material;
//! the `TEXCOORD_n` set the base colour texture uses, with
//! `KHR_texture_transform` applied to it. Meshes are checked with
//! [`Mesh::validate`](lumen_render::math::Mesh::validate): an index out of range
//! or a NaN position is an error. Morph targets and skins are ignored (with
//! a warning): the base shape is drawn in its bind pose.
//!
//! # Materials
//!
//! Every primitive carries its material twice: as authored
//! ([`Object::pbr`](lumen_render::Object::pbr), drawn by
//! [`MaterialModel::Pbr`](lumen_render::MaterialModel::Pbr), the `lumen`
//! command's default for glTF) and mapped onto the lecture's Phong model
//! ([`Object::materials`](lumen_render::Object::materials), drawn by
//! [`MaterialModel::Phong`](lumen_render::MaterialModel::Phong),
//! `--material-model phong`).
//!
//! As authored: glTF 2.0's metallic-roughness BRDF per pixel
//! ([`lumen_render::light::pbr`]) with `baseColorTexture`,
//! `metallicRoughnessTexture`, `normalTexture` (tangents from `TANGENT`,
//! else generated with MikkTSpace by the `bevy_mikktspace` crate, as the
//! specification requires), `occlusionTexture` (on the global ambient),
//! `emissiveTexture` with `KHR_materials_emissive_strength`, texture
//! coordinate sets 0 and 1, `KHR_texture_transform` on each texture, the
//! samplers' wrap modes, `magFilter` and `minFilter` with mipmaps
//! (trilinear by default), `KHR_materials_ior` and the factors of
//! `KHR_materials_specular` (factors and textures). Each image is decoded once
//! however many textures use it, its size read from its header and checked
//! before decoding, and kept as RGBA8 with its mip chain. A primitive
//! without a material gets glTF's default material (white, metallic 1,
//! roughness 1).
//!
//! Mapped onto Phong: glTF's metallic-roughness material is physically
//! based; lumen's classic one is OpenGL's Phong material.
//! [`PbrMaterial::to_material`] documents the mapping: `diffuse = baseColor (1 - metallic)`, `ambient = baseColor`,
//! `specular = lerp(F0, baseColor, metallic)` (energy-normalised by
//! default, [`LoadOptions::normalize_specular`]) with `F0` from
//! `KHR_materials_specular` and `KHR_materials_ior` (0.04 by default),
//! `shininess = 2 / alpha^2 - 2` with `alpha = roughness^2`, emission
//! `emissiveFactor * emissiveStrength`, alpha from `baseColorFactor`. The
//! same material is used on both sides. `baseColorTexture` becomes the
//! object's texture (decoded from sRGB to linear, the sampler's wrap modes,
//! nearest or bilinear from `magFilter`), which the renderer multiplies
//! with the ambient and diffuse reflectances (in the Phong mapping). `doubleSided` becomes
//! [`Object::double_sided`](lumen_render::Object::double_sided) (single-sided
//! objects have their back faces culled); `alphaMode` becomes
//! [`AlphaMode`](lumen_render::shade::AlphaMode) `Mask(cutoff)` or `Blend` (the
//! renderer blends those after the opaque objects, sorted back to front by
//! the eye-space depth of each object's bounds' centre; the triangles of one
//! object are not sorted, nor are intersecting objects split). The Phong
//! mapping does not use the other textures (normal, occlusion; emissive and
//! metallic-roughness by their mean texel), and the output says so. In the
//! Phong mapping a primitive without a material is matte light grey
//! ([`default_material`]).
//!
//! For the traced renderer (`lumen render --renderer trace`; the
//! rasterizer ignores these fields and draws transmissive materials opaque,
//! which [`Warning::TransmissionNotRasterized`] says): `KHR_materials_transmission`'s
//! `transmissionFactor` becomes [`Material::transmission`](lumen_light::Material::transmission),
//! `KHR_materials_ior` its `ior`, `KHR_materials_volume`'s
//! `attenuationColor` and `attenuationDistance` its `absorption` and
//! `absorption_distance` (Beer-Lambert over the traced path; `thickness`
//! and the transmission and thickness textures are not used), and a
//! metal with `roughnessFactor = 0` a mirror:
//! `mirror = metallicFactor * baseColorFactor`.
//!
//! # Lights
//!
//! `KHR_lights_punctual` lights sit at their node's origin and shine down
//! its `-Z`. Their physical units (candela for point and spot lights, lux
//! for directional ones) become lumen colours through one exposure:
//! `L = color * intensity * exposure` ([`LoadOptions::exposure`], default
//! `1 / pi`), with the inverse-square law for point and spot lights
//! (`Attenuation { 0, 0, 1 }`), glTF's `range` window and spot cones
//! ([`Spot::Cone`](lumen_render::light::Spot::Cone)). The default `1 / pi` makes
//! OpenGL's diffuse term `k_d L cos(theta)` equal the glTF reference
//! renderer's `(k_d / pi) E cos(theta)` for the irradiance `E = intensity`
//! (lux) or `intensity / d^2`, with its exposure 1 and no tone mapping.
//!
//! A scene without lights gets a default rig ([`default_lights`]: a
//! headlight in [`Scene::camera_lights`](lumen_render::Scene::camera_lights) and a
//! key light from above left), [`Loaded::used_default_lights`] is set and a
//! warning says so.
//!
//! # Cameras
//!
//! Perspective and orthographic cameras of the scene's nodes, in document
//! order ([`Loaded::cameras`]): the view matrix is the inverse of the
//! node's world matrix without its scale; a missing `aspectRatio` leaves the
//! aspect to the output size and a missing `zfar` is an infinite far plane.
//! [`Loaded::default_camera`] is the first of them, or one framing the
//! scene's bounds ([`framing_camera`]).
//!
//! # Bad input
//!
//! Malformed JSON, a truncated or inconsistent GLB, missing buffer or image
//! files, URIs that would leave the model's folder (`..`, absolute paths,
//! other schemes, symbolic links out: refused, see the `source` module),
//! buffers shorter than their `byteLength`, accessors beyond their buffers,
//! indices out of range, NaN positions, cycles in the node hierarchy and
//! unsupported required extensions (the error names the extension; see
//! [`SUPPORTED_EXTENSIONS`]) are all errors ([`GltfError`]) that name the
//! file and the problem. Nothing panics: every index and length in the file
//! is checked before it is used.

mod accessor;
mod build;
mod error;
mod glb;
mod info;
mod material;
mod pbr;
mod primitive;
mod source;
mod traced;
mod warning;

use std::path::Path;

use gltf::json;
use lumen_render::math::budget::Budget;
use lumen_render::{Camera, Scene};

pub use build::{
    HEADLIGHT, KEY_DIRECTION, KEY_LIGHT, SUPPORTED_EXTENSIONS, default_lights, framing_camera,
    local_matrix,
};
pub use error::{ErrorKind, GltfError};
pub use info::{CameraCounts, Info, LightCounts};
pub use material::{PbrMaterial, SHININESS_RANGE, default_material, texture_transform};
pub use primitive::{fan_to_list, strip_to_list};
pub use warning::Warning;

/// The facade whose [`Scene`](lumen_render::Scene) and
/// [`Camera`](lumen_render::Camera) the loader returns, re-exported so that
/// a user depending only on lumen-gltf can render what it loads.
pub use lumen_render as render;

/// Which scene of the file to draw.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SceneSelector {
    /// The scene with this index.
    Index(usize),
    /// The first scene with this name.
    Name(String),
}

/// How to load a file.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct LoadOptions {
    /// The scene to draw; `None` is the file's default scene (or scene 0).
    pub scene: Option<SceneSelector>,
    /// When a primitive has no normals: `false` (the default) gives flat
    /// normals as glTF requires; `true` computes area-weighted smooth
    /// vertex normals (lumen-math's `NormalWeighting::Area`).
    pub smooth_normals_when_missing: bool,
    /// The factor from glTF light intensities (candela, lux) to lumen
    /// light colours: `L = color * intensity * exposure`. Default `1 / pi`
    /// (see the crate docs for why).
    pub exposure: f32,
    /// Whether a scene without lights gets the default rig
    /// ([`default_lights`]). Default `true`.
    pub default_lights: bool,
    /// Whether the `gltf` crate's validator also checks the document
    /// against the specification (missing `POSITION` bounds, invalid enum
    /// values, dangling indices...). Default `true`. Without it, lumen's
    /// own checks still guard every index and length it uses.
    pub validate: bool,
    /// Whether specular reflectances are energy-normalised by
    /// `(shininess + 8) / 8` (see [`PbrMaterial::to_material`]). Default
    /// `true`.
    pub normalize_specular: bool,
    /// The memory budget in bytes for [`load`] and [`load_slice`] (which
    /// make their own [`Budget`]; [`load_with_budget`] takes the caller's).
    /// Default [`lumen_render::math::budget::default_limit`]:
    /// `min(2 GiB, half of physical memory)`.
    pub max_memory: u64,
    /// The most nodes a file may have. Default [`MAX_NODES`].
    pub max_nodes: usize,
    /// The most objects (primitive instances) a scene may have. Default
    /// [`MAX_OBJECTS`].
    pub max_objects: usize,
    /// The most triangles over all instances. Default [`MAX_TRIANGLES`].
    pub max_triangles: usize,
    /// The most lights. Default [`MAX_LIGHTS`].
    pub max_lights: usize,
}

/// The default [`LoadOptions::max_nodes`]: 2^20.
pub const MAX_NODES: usize = 1 << 20;
/// The default [`LoadOptions::max_objects`]: 2^16 (65 536).
pub const MAX_OBJECTS: usize = 1 << 16;
/// The default [`LoadOptions::max_triangles`]: 2^24 (about 16.8 million).
pub const MAX_TRIANGLES: usize = 1 << 24;
/// The default [`LoadOptions::max_lights`]: 256 (every light is evaluated
/// at every shaded point).
pub const MAX_LIGHTS: usize = 256;

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            scene: None,
            smooth_normals_when_missing: false,
            exposure: std::f32::consts::FRAC_1_PI,
            default_lights: true,
            validate: true,
            normalize_specular: true,
            max_memory: lumen_render::math::budget::default_limit(),
            max_nodes: MAX_NODES,
            max_objects: MAX_OBJECTS,
            max_triangles: MAX_TRIANGLES,
            max_lights: MAX_LIGHTS,
        }
    }
}

impl LoadOptions {
    /// The same options with another scene (see [`LoadOptions::scene`]).
    #[must_use]
    pub fn with_scene(mut self, scene: Option<SceneSelector>) -> Self {
        self.scene = scene;
        self
    }

    /// The same options with smooth (`true`) or flat normals where a primitive has none.
    #[must_use]
    pub fn with_smooth_normals_when_missing(mut self, smooth_normals_when_missing: bool) -> Self {
        self.smooth_normals_when_missing = smooth_normals_when_missing;
        self
    }

    /// The same options with another factor from glTF light units to lumen colours.
    #[must_use]
    pub fn with_exposure(mut self, exposure: f32) -> Self {
        self.exposure = exposure;
        self
    }

    /// The same options with the default rig for files without lights on or off.
    #[must_use]
    pub fn with_default_lights(mut self, default_lights: bool) -> Self {
        self.default_lights = default_lights;
        self
    }

    /// The same options with the `gltf` crate's validator on or off.
    #[must_use]
    pub fn with_validate(mut self, validate: bool) -> Self {
        self.validate = validate;
        self
    }

    /// The same options with energy-normalised specular reflectances on or off.
    #[must_use]
    pub fn with_normalize_specular(mut self, normalize_specular: bool) -> Self {
        self.normalize_specular = normalize_specular;
        self
    }
}

/// A loaded file: the scene and its cameras.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The objects and lights.
    pub scene: Scene,
    /// The cameras of the scene's nodes, in document order, named after
    /// the node (or the camera, or `camera N`).
    pub cameras: Vec<(String, Camera)>,
    /// The first camera, or one framing the scene's bounds when there is
    /// none ([`framing_camera`]).
    pub default_camera: Camera,
    /// Whether the scene had no lights and got the default rig.
    pub used_default_lights: bool,
    /// What was ignored or replaced (skipped primitives, unused textures,
    /// unknown extensions, default lights...), one line each.
    pub warnings: Vec<Warning>,
    /// Counts and extensions, for `lumen info`.
    pub info: Info,
}

impl Loaded {
    /// Camera `index` of [`Loaded::cameras`], or `None`.
    #[must_use]
    pub fn camera(&self, index: usize) -> Option<&Camera> {
        self.cameras.get(index).map(|(_, c)| c)
    }
}

/// Loads a `.gltf` or `.glb` file; external files are looked up in its
/// folder. The error names `path`.
///
/// # Errors
///
/// Any problem with the file or the files it refers to (see the crate
/// docs, "Bad input").
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded, GltfError> {
    load_with_budget(path, opts, &Budget::new(opts.max_memory))
}

/// [`load`] counting every allocation whose size comes from the file
/// against `budget` (shared with the render that follows). Only a regular
/// file is read: a FIFO, device or directory is refused before it is
/// opened.
///
/// # Errors
/// As [`load`]; the budget's refusal names what asked for how much.
pub fn load_with_budget(
    path: &Path,
    opts: &LoadOptions,
    budget: &Budget,
) -> Result<Loaded, GltfError> {
    let name = path.display().to_string();
    if let Err(source) = std::fs::metadata(path) {
        return Err(ErrorKind::Io {
            path: path.to_owned(),
            source,
        }
        .in_file(&name));
    }
    let bytes = lumen_render::input::read_file(path, budget, &format!("reading {name}"))
        .map_err(|m| ErrorKind::Data(m).in_file(&name))?;
    let base = path.parent().map(|p| {
        if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        }
    });
    load_inner(&bytes, base, &name, opts, budget).map_err(|k| k.in_file(&name))
}

/// Loads glTF (JSON) or GLB bytes. External files are resolved in
/// `base_dir`; without one, only data URIs and the GLB chunk can be used.
/// `name` is the file's name for messages.
///
/// # Errors
///
/// As [`load`].
pub fn load_slice(
    bytes: &[u8],
    base_dir: Option<&Path>,
    name: &str,
    opts: &LoadOptions,
) -> Result<Loaded, GltfError> {
    load_inner(bytes, base_dir, name, opts, &Budget::new(opts.max_memory))
        .map_err(|k| k.in_file(name))
}

fn load_inner(
    bytes: &[u8],
    base: Option<&Path>,
    name: &str,
    opts: &LoadOptions,
    budget: &Budget,
) -> Result<Loaded, ErrorKind> {
    let (json_bytes, blob) = if glb::is_glb(bytes) {
        glb::split(bytes)?
    } else {
        (bytes, None)
    };
    let root: json::Root =
        json::deserialize::from_slice(json_bytes).map_err(|e| ErrorKind::Parse(e.to_string()))?;
    for ext in &root.extensions_required {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(ErrorKind::UnsupportedExtension(ext.clone()));
        }
    }
    if opts.validate {
        validate(&root)?;
    }
    let mut warnings = Vec::new();
    for ext in &root.extensions_used {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            warnings.push(Warning::UnsupportedExtension(ext.clone()));
        }
    }
    let blob = match blob {
        Some(b) => {
            // The GLB binary chunk is copied out of the file's bytes.
            budget
                .charge("the GLB binary chunk", b.len() as u64)
                .map_err(|e| error::data(e.to_string()))?;
            Some(b.to_vec())
        }
        None => None,
    };
    let buffers = source::load_buffers(&root, blob, base, budget)?;
    // Image files must exist even when lumen does not use them.
    for (i, img) in root.images.iter().enumerate() {
        if let Some(uri) = &img.uri
            && !source::is_data_uri(uri)
        {
            let path = source::resolve_relative(uri, base)?;
            if let Err(e) = std::fs::metadata(&path) {
                return Err(ErrorKind::MissingFile {
                    what: format!("image {i}"),
                    uri: uri.clone(),
                    path,
                    source: e,
                });
            }
        }
    }
    build::Builder::new(&root, &buffers, base, opts, warnings, budget).build(name)
}

/// Runs the `gltf` crate's validator. Its `POSITION` check indexes the
/// accessor list without a bound check, so dangling `POSITION` indices are
/// reported here first; its "unsupported extension" errors are dropped
/// (lumen decides that itself, see [`SUPPORTED_EXTENSIONS`]).
fn validate(root: &json::Root) -> Result<(), ErrorKind> {
    use json::validation::Validate;
    let mut errors = Vec::new();
    for (mi, m) in root.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            for (sem, acc) in &p.attributes {
                if acc.value() >= root.accessors.len() {
                    errors.push(format!(
                        "meshes[{mi}].primitives[{pi}].attributes[{}]: accessor {} does not exist",
                        match sem {
                            json::validation::Checked::Valid(s) => s.to_string(),
                            json::validation::Checked::Invalid => "?".into(),
                        },
                        acc.value()
                    ));
                }
            }
        }
    }
    if errors.is_empty() {
        root.validate(root, json::Path::new, &mut |path, err| {
            if err != json::validation::Error::Unsupported {
                errors.push(format!("{}: {err}", path().as_str()));
            }
        });
    }
    if errors.is_empty() {
        Ok(())
    } else {
        errors.truncate(8);
        Err(ErrorKind::Validation(errors))
    }
}
