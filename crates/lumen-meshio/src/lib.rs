//! OBJ (with MTL), PLY and STL loading for lumen: the formats most meshes
//! arrive in become a [`lumen_render::Scene`] with the lecture's Phong
//! materials, the default light rig and a framing camera, as glTF files do
//! (the rig and camera are the facade's, [`lumen_render::default_lights`]
//! and [`lumen_render::framing_camera`], shared with `lumen-gltf`).
//!
//! It sits beside `lumen-gltf` on the crate ladder: lumen-math, lumen-light
//! and lumen-render (the facade) below it, the `lumen` command above it.
//!
//! ```
//! use lumen_meshio::{Format, LoadOptions, load_slice};
//! use lumen_meshio::render::math::budget::Budget;
//!
//! let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
//! let loaded = load_slice(obj, Format::Obj, None, "square.obj", &LoadOptions::default(),
//!                         &Budget::default()).unwrap();
//! assert_eq!(loaded.scene.triangle_count(), 2); // the quad, as a fan
//! // No normals in the file: computed (area-weighted, 60 degree creases).
//! assert!(loaded.scene.objects[0].mesh.normals.is_some());
//! assert!(loaded.used_default_lights);
//! println!("{}", loaded.info);
//!
//! // Bad files: one line naming the file and where.
//! let err = load_slice(b"v 0 0 0\nf 1 2 3\n", Format::Obj, None, "bad.obj",
//!                      &LoadOptions::default(), &Budget::default()).unwrap_err();
//! assert!(err.to_string().starts_with("bad.obj: line 2: "), "{err}");
//! let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\n\
//!             property float x\nproperty float y\nproperty float z\nend_header\n";
//! let err = load_slice(ply, Format::Ply, None, "huge.ply", &LoadOptions::default(),
//!                      &Budget::default()).unwrap_err();
//! assert!(err.to_string().contains("promises 1099511627776"), "{err}");
//! ```
//!
//! # Crates, and why
//!
//! - OBJ and MTL: [`tobj`] (4.x), the most used OBJ reader, maintained, with
//!   MTL parsing and triangulation of polygons; lumen gives it its own MTL
//!   loader so that `mtllib` can only read files in the model's folder,
//!   under the budget.
//! - PLY: [`ply_rs_bw`], the maintained fork of `ply-rs` (the original has
//!   had no release since 2018): ASCII and both binary byte orders, line
//!   numbers in its errors, a capped pre-allocation, and elements read into
//!   lumen's own small structs.
//! - STL: [`stl_io`], maintained, ASCII and binary, streaming triangles.
//!
//! # What is read
//!
//! Positions, normals, texture coordinates (OBJ, PLY `u v`/`s t`) and
//! vertex colours (OBJ's `v x y z r g b`, PLY's `red green blue`, 8- or
//! 16-bit ones scaled to `[0, 1]`, taken as linear as glTF's `COLOR_0`) where
//! the format has them. Polygons become triangle fans. When a mesh has no
//! normals they are computed by lumen-math ([`Mesh::compute_normals`]:
//! area-weighted averages of the face normals, positions welded, split at
//! creases sharper than [`LoadOptions::crease_angle_deg`], 60 degrees by
//! default). STL's facet normals are replaced the same way.
//!
//! MTL materials map directly onto the lecture's material ([`obj::material`]):
//! `Ka` ambient, `Kd` diffuse, `Ks` specular reflectance, `Ns` shininess, `Ke`
//! emission, `d` (or `1 - Tr`) alpha (below 1: blended), and `map_Kd` the
//! diffuse texture (sRGB, repeating, bilinear), so that an OBJ renders with
//! the Phong model it was authored for. PLY and STL objects are matte light
//! grey (0.8).
//!
//! # Bad and hostile files
//!
//! Every error is one line naming the file and, where known, the line (text
//! formats) or byte offset (binary ones): [`MeshIoError`]. Counts and sizes
//! are checked before anything is allocated: OBJ's records are counted in
//! one pass before `tobj` runs; a PLY header's element counts must fit in
//! the bytes after it; a binary STL's triangle count must match its size.
//! Every buffer whose size comes from the file is counted against the
//! memory [`Budget`] first, and the triangle count against
//! [`LoadOptions::max_triangles`]. Files referred to (MTL, textures) must
//! be regular files inside the model's folder.
//!
//! [`Mesh::compute_normals`]: lumen_math::Mesh::compute_normals

mod error;
mod files;
pub mod obj;
mod ply;
mod scene;
mod stl;

use std::path::Path;

use lumen_math::budget::Budget;
use lumen_render::{Camera, Scene};

pub use error::{At, MeshIoError};
pub use scene::Info;

/// The facade whose `Scene` and `Camera` a load returns, re-exported so
/// that a user depending only on lumen-meshio can name them.
pub use lumen_render as render;

/// The most triangles a file may make, by default: 2^24 (about 16.8
/// million; some 800 MB of mesh).
pub const MAX_TRIANGLES: usize = 1 << 24;

/// The formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Wavefront OBJ (with MTL materials).
    Obj,
    /// PLY (Stanford polygon format), ASCII or binary.
    Ply,
    /// STL (stereolithography), ASCII or binary.
    Stl,
}

impl Format {
    /// The format of `path` by its extension (`.obj`, `.ply`, `.stl`, any
    /// case), or `None`.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(Format::Obj),
            "ply" => Some(Format::Ply),
            "stl" => Some(Format::Stl),
            _ => None,
        }
    }
}

/// How to load a file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOptions {
    /// Crease angle in degrees for computed normals (faces meeting at a
    /// sharper angle keep a hard edge); `None` averages across every edge.
    /// Default `Some(60.0)`.
    pub crease_angle_deg: Option<f32>,
    /// Whether the scene gets the default light rig (these formats carry
    /// no lights). Default `true`.
    pub default_lights: bool,
    /// The most triangles accepted. Default [`MAX_TRIANGLES`].
    pub max_triangles: usize,
    /// The memory budget in bytes for [`load`] (which makes its own
    /// [`Budget`]); [`load_with_budget`] uses the caller's. Default
    /// [`lumen_math::budget::default_limit`].
    pub max_memory: u64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            crease_angle_deg: Some(60.0),
            default_lights: true,
            max_triangles: MAX_TRIANGLES,
            max_memory: lumen_math::budget::default_limit(),
        }
    }
}

/// A loaded file.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The objects and lights.
    pub scene: Scene,
    /// A camera framing the scene's bounds.
    pub default_camera: Camera,
    /// Whether the default rig was added.
    pub used_default_lights: bool,
    /// What was ignored or replaced, one line each.
    pub warnings: Vec<String>,
    /// Counts, for `lumen info`.
    pub info: Info,
}

/// Loads `path` (format by extension) under a budget of
/// [`LoadOptions::max_memory`].
///
/// # Errors
/// A [`MeshIoError`] naming the file.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded, MeshIoError> {
    load_with_budget(path, opts, &Budget::new(opts.max_memory))
}

/// Loads `path` counting its memory against `budget` (shared with the
/// render that follows). Only a regular file is read (a FIFO or device is
/// refused before it is opened).
///
/// # Errors
/// A [`MeshIoError`] naming the file.
pub fn load_with_budget(
    path: &Path,
    opts: &LoadOptions,
    budget: &Budget,
) -> Result<Loaded, MeshIoError> {
    let name = path.display().to_string();
    let fail = |m: String| error::Problem::new(m).in_file(&name);
    let format =
        Format::from_path(path).ok_or_else(|| fail("not a .obj, .ply or .stl file".into()))?;
    let bytes =
        lumen_render::input::read_file(path, budget, &format!("reading {name}")).map_err(fail)?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    load_slice(&bytes, format, Some(base), &name, opts, budget)
}

/// Loads the bytes of a file of `format`; `base` is the folder other files
/// (MTL, textures) are read from (`None`: none are read), `name` the file's
/// name for messages.
///
/// # Errors
/// A [`MeshIoError`] naming `name`.
pub fn load_slice(
    bytes: &[u8],
    format: Format,
    base: Option<&Path>,
    name: &str,
    opts: &LoadOptions,
    budget: &Budget,
) -> Result<Loaded, MeshIoError> {
    let mut warnings = Vec::new();
    let parsed = match format {
        Format::Obj => obj::parse(bytes, base, opts, budget, &mut warnings)
            .map(|(p, m)| (p, "OBJ".to_owned(), m)),
        Format::Ply => ply::parse(bytes, base, opts, budget, &mut warnings).map(|(p, v)| (p, v, 0)),
        Format::Stl => stl::parse(bytes, opts, budget).map(|(p, v)| (p, v, 0)),
    };
    let (parts, variant, materials) = parsed.map_err(|p| p.in_file(name))?;
    scene::assemble(
        parts,
        (format, variant, materials),
        name,
        opts,
        budget,
        warnings,
    )
    .map_err(|p| p.in_file(name))
}
