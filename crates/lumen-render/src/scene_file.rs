//! lumen's native scene file: a TOML description of a camera, lights, a
//! light model, named materials, objects and render options, read into a
//! [`Scene`], a [`Camera`] and [`RenderOptions`].
//!
//! The format is documented, with an example per feature, in
//! `docs/scene-format.md`. In short:
//!
//! ```
//! use std::path::Path;
//! use lumen_render::scene_file::{self, refuse_models};
//!
//! let text = r#"
//! [camera]
//! eye = [0, 0, 4]
//! fovy = 40
//!
//! [[light]]
//! position = [-3, 3, 3, 1]      # homogeneous: w = 1 is a point light
//! color = [1, 1, 1]
//!
//! [materials.red]
//! diffuse = [0.8, 0.1, 0.1]
//! specular = 1
//! shininess = 50
//!
//! [[object]]
//! mesh = "sphere"
//! slices = 24
//! stacks = 12
//! material = "red"
//!
//! [render]
//! size = [64, 48]
//! shading = "gouraud"
//! "#;
//! let file = scene_file::parse(text, Path::new("."), &mut refuse_models).unwrap();
//! assert_eq!(file.scene.objects.len(), 1);
//! assert_eq!(file.scene.lights[0].position.w, 1.0);
//! assert_eq!((file.options.width, file.options.height), (64, 48));
//!
//! // Errors name the key and its line.
//! let err = scene_file::parse("[render]\nssaa = 9\n", Path::new("."), &mut refuse_models)
//!     .unwrap_err();
//! assert_eq!(err.key.as_deref(), Some("render.ssaa"));
//! assert_eq!(err.line, Some(2));
//! ```
//!
//! # Errors
//!
//! Nothing in the text can make [`parse`] panic or allocate without bound:
//! unknown keys, values of the wrong type, values out of range (each range
//! is in the format's documentation), contradictory keys and undefined
//! material names are [`SceneFileError`]s that name the key (as a TOML path
//! such as `light[1].cutoff`) and its line and column, and [`load`] adds the
//! file. Tessellation parameters are bounded, and a scene of more than
//! [`MAX_TRIANGLES`] triangles is refused before it is built.
//!
//! # Model files
//!
//! The facade does not read glTF. An object `file = "model.glb"` is handed,
//! resolved against the scene file's directory, to the `load_model` callback
//! that the caller supplies (the `lumen` command passes lumen-gltf's
//! loader); [`refuse_models`] is a callback that refuses every file.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

use lumen_math::budget::Budget;
use toml::de::DeTable;

use crate::{Camera, Object, RenderOptions, Scene};

mod build;
mod locate;
mod raw;

/// The largest number of triangles a scene file may describe over all its
/// objects, `2^22` (4,194,304): with flat normals (three vertices of their
/// own per triangle) such a scene takes about 450 MB. Procedural meshes are
/// refused before they are built; model files are counted once loaded.
pub const MAX_TRIANGLES: usize = 1 << 22;

/// What [`parse_with_budget`] counts for each triangle of a procedural mesh
/// before building it: 144 bytes, a bound of what the mesh holds with flat
/// normals (three vertices of its own, 12-byte position and normal and
/// 8-byte uv: 96 bytes, and 12 bytes of indices) plus the shared mesh it is
/// flattened from, which lives until then (at most 36 bytes a triangle).
pub const MESH_BYTES_PER_TRIANGLE: u64 = 144;

/// The largest scene file [`load`] and [`parse`] accept, 16 MiB.
pub const MAX_FILE_BYTES: usize = 16 << 20;

/// The model-loading callback: the resolved path of a `file =` object to the
/// objects it holds, or a message saying why it cannot.
pub type ModelLoader<'a> = &'a mut dyn FnMut(&Path) -> Result<Vec<Object>, String>;

/// A scene file read into lumen's types.
#[derive(Clone, Debug)]
pub struct SceneFile {
    /// The objects, the lights (`space = "world"` in `lights`, `"eye"` in
    /// `camera_lights`) and the background (`[render] background`).
    pub scene: Scene,
    /// The camera (`[camera]`).
    pub camera: Camera,
    /// The render options (`[render]`), with the light model
    /// (`[light_model]`).
    pub options: RenderOptions,
}

/// What kind of problem a [`SceneFileError`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read (missing, not UTF-8, larger than
    /// [`MAX_FILE_BYTES`]).
    Io,
    /// The text is not valid TOML.
    Syntax,
    /// A key the format does not have.
    UnknownKey,
    /// A value of the wrong type, an unknown name for a choice (such as
    /// `shading = "phnog"`), or a missing required key.
    WrongType,
    /// A value out of range, keys that contradict each other, an undefined
    /// material, or a scene too large.
    Value,
    /// The model loader refused or failed to load a `file =` object.
    Model,
}

/// An error in a scene file, with where it is.
///
/// Displayed as `FILE:LINE:COLUMN: KEY: MESSAGE` (the parts that are known;
/// [`parse`] does not know the file name, [`load`] does).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneFileError {
    /// What kind of problem it is.
    pub kind: ErrorKind,
    /// The scene file, when read by [`load`].
    pub file: Option<PathBuf>,
    /// The key the problem is at, as a TOML path (`light[1].cutoff`,
    /// `materials.red.back.shininess`), when there is one.
    pub key: Option<String>,
    /// The 1-based line of the key's value (or of the table it is about).
    pub line: Option<usize>,
    /// The 1-based column, in characters.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl SceneFileError {
    fn io(file: &Path, message: String) -> Self {
        Self {
            kind: ErrorKind::Io,
            file: Some(file.to_path_buf()),
            key: None,
            line: None,
            column: None,
            message,
        }
    }
}

impl fmt::Display for SceneFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(l)) => {
                write!(f, "{}:{l}:{}: ", file.display(), self.column.unwrap_or(1))?
            }
            (Some(file), None) => write!(f, "{}: ", file.display())?,
            (None, Some(l)) => write!(f, "line {l}, column {}: ", self.column.unwrap_or(1))?,
            (None, None) => {}
        }
        if let Some(k) = &self.key {
            write!(f, "{k}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for SceneFileError {}

/// A model loader that refuses every file, for callers that cannot read
/// models: a `file =` object then fails with a clear error.
///
/// # Errors
///
/// Always.
pub fn refuse_models(_path: &Path) -> Result<Vec<Object>, String> {
    Err(
        "model files are not supported here (no model loader was given; the `lumen` \
         command reads glTF)"
            .to_owned(),
    )
}

/// Reads a scene from `text`. Model files (`file = ...`) are resolved
/// relative to `base_dir` and loaded with `load_model`.
///
/// # Errors
///
/// A [`SceneFileError`] naming the key and line of the first problem; see
/// the module documentation. `file` is `None` in the error (see [`load`]).
pub fn parse(
    text: &str,
    base_dir: &Path,
    load_model: ModelLoader<'_>,
) -> Result<SceneFile, SceneFileError> {
    parse_with_budget(text, base_dir, load_model, &Budget::unlimited())
}

/// [`parse`] with every procedural mesh counted against `budget` before it
/// is built ([`MESH_BYTES_PER_TRIANGLE`] a triangle); models are counted
/// by `load_model`, which may share the budget.
///
/// # Errors
///
/// As [`parse`]; a mesh the budget refuses is an [`ErrorKind::Value`] error
/// at its object that says how much it asked for.
pub fn parse_with_budget(
    text: &str,
    base_dir: &Path,
    load_model: ModelLoader<'_>,
    budget: &Budget,
) -> Result<SceneFile, SceneFileError> {
    if text.len() > MAX_FILE_BYTES {
        return Err(SceneFileError {
            kind: ErrorKind::Io,
            file: None,
            key: None,
            line: None,
            column: None,
            message: format!("the scene file is larger than {MAX_FILE_BYTES} bytes"),
        });
    }
    let doc = DeTable::parse(text).map_err(|e| syntax_error(text, &e))?;
    let raw: raw::RawFile = toml::from_str(text).map_err(|e| schema_error(text, &doc, &e))?;
    build::Ctx {
        text,
        doc: &doc,
        budget,
    }
    .build(&raw, base_dir, load_model)
}

/// Reads the scene file at `path` (model files are resolved relative to its
/// directory) and parses it as [`parse`] does.
///
/// # Errors
///
/// A [`SceneFileError`] with `file` set: the file cannot be read, is not
/// UTF-8 or is larger than [`MAX_FILE_BYTES`], or [`parse`] fails.
pub fn load(
    path: impl AsRef<Path>,
    load_model: ModelLoader<'_>,
) -> Result<SceneFile, SceneFileError> {
    load_with_budget(path, load_model, &Budget::unlimited())
}

/// [`load`] with the procedural meshes counted against `budget`, as
/// [`parse_with_budget`] does.
///
/// # Errors
///
/// As [`load`] and [`parse_with_budget`].
pub fn load_with_budget(
    path: impl AsRef<Path>,
    load_model: ModelLoader<'_>,
    budget: &Budget,
) -> Result<SceneFile, SceneFileError> {
    let path = path.as_ref();
    // A FIFO or device would block or never end: refuse it before opening.
    crate::input::check_regular_file(path).map_err(|m| SceneFileError::io(path, m))?;
    let file = std::fs::File::open(path)
        .map_err(|e| SceneFileError::io(path, format!("cannot open: {e}")))?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| SceneFileError::io(path, format!("cannot read: {e}")))?;
    if bytes.len() > MAX_FILE_BYTES {
        return Err(SceneFileError::io(
            path,
            format!("the scene file is larger than {MAX_FILE_BYTES} bytes"),
        ));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        SceneFileError::io(
            path,
            format!("not UTF-8 text (at byte {})", e.utf8_error().valid_up_to()),
        )
    })?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    parse_with_budget(&text, base, load_model, budget).map_err(|mut e| {
        e.file = Some(path.to_path_buf());
        e
    })
}

fn located(text: &str, span: Option<std::ops::Range<usize>>) -> (Option<usize>, Option<usize>) {
    span.map(|s| locate::line_col(text, s.start)).unzip()
}

fn syntax_error(text: &str, e: &toml::de::Error) -> SceneFileError {
    let (line, column) = located(text, e.span());
    SceneFileError {
        kind: ErrorKind::Syntax,
        file: None,
        key: None,
        line,
        column,
        message: format!("invalid TOML: {}", e.message().trim_end()),
    }
}

fn schema_error(
    text: &str,
    doc: &toml::Spanned<DeTable<'_>>,
    e: &toml::de::Error,
) -> SceneFileError {
    let span = e.span();
    let key = span
        .as_ref()
        .and_then(|s| locate::path_at(doc, s))
        .map(|p| p.to_string());
    let (line, column) = located(text, span);
    let message = e
        .message()
        .trim_end()
        .replace("expected f64", "expected a number")
        .replace("expected i64", "expected an integer");
    let kind = if message.starts_with("unknown field") {
        ErrorKind::UnknownKey
    } else if message.starts_with("invalid TOML") || message.contains("duplicate key") {
        ErrorKind::Syntax
    } else {
        ErrorKind::WrongType
    };
    SceneFileError {
        kind,
        file: None,
        key,
        line,
        column,
        message,
    }
}
