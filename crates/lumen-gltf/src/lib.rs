//! glTF 2.0 loading for lumen: `.gltf` files (with external `.bin` and
//! image files, or data URIs) and `.glb` files become a [`lumen_render::Scene`]
//! of objects and lights, the file's cameras and a default camera.
//!
//! ```
//! use lumen_gltf::{LoadOptions, load_slice};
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
//! assert!(mesh.normals.as_ref().unwrap().iter().all(|n| *n == lumen_render::math::Vec3::Z));
//! // No lights: the default rig, and the output says so.
//! assert!(loaded.used_default_lights);
//! assert!(loaded.warnings.iter().any(|w| w.contains("default rig")));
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

use std::path::Path;

use gltf::json;
use lumen_render::{Camera, Scene};

pub use build::{
    HEADLIGHT, KEY_DIRECTION, KEY_LIGHT, SUPPORTED_EXTENSIONS, default_lights, framing_camera,
    local_matrix,
};
pub use error::{ErrorKind, GltfError};
pub use info::{CameraCounts, Info, LightCounts};
pub use material::{PbrMaterial, SHININESS_RANGE, default_material, texture_transform};
pub use primitive::{fan_to_list, strip_to_list};

/// Which scene of the file to draw.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneSelector {
    /// The scene with this index.
    Index(usize),
    /// The first scene with this name.
    Name(String),
}

/// How to load a file.
#[derive(Clone, Debug, PartialEq)]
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
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            scene: None,
            smooth_normals_when_missing: false,
            exposure: std::f32::consts::FRAC_1_PI,
            default_lights: true,
            validate: true,
            normalize_specular: true,
        }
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
    pub warnings: Vec<String>,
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
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| {
        ErrorKind::Io {
            path: path.to_owned(),
            source,
        }
        .in_file(&name)
    })?;
    let base = path.parent().map(|p| {
        if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        }
    });
    load_slice(&bytes, base, &name, opts)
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
    load_inner(bytes, base_dir, name, opts).map_err(|k| k.in_file(name))
}

fn load_inner(
    bytes: &[u8],
    base: Option<&Path>,
    name: &str,
    opts: &LoadOptions,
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
            warnings.push(format!(
                "extension {ext} is not implemented by lumen and is ignored"
            ));
        }
    }
    let buffers = source::load_buffers(&root, blob.map(<[u8]>::to_vec), base)?;
    // Image files must exist even when lumen does not use them.
    for (i, img) in root.images.iter().enumerate() {
        if let Some(uri) = &img.uri
            && source::decode_data_uri(uri).is_none()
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
    build::Builder::new(&root, &buffers, base, opts, warnings).build(name)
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
