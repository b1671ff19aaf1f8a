//! The loader's error type: which file, and what is wrong with it.

use std::path::PathBuf;

use lumen_math::MeshError;

/// An error loading a glTF file. Its message names the file and the problem,
/// e.g. `models/lamp.gltf: buffer 0 ("lamp.bin") not found at models/lamp.bin: ...`.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {kind}")]
pub struct GltfError {
    /// The file, as given to [`load`](crate::load), or the name given to
    /// [`load_slice`](crate::load_slice) (`<memory>` by default).
    pub file: String,
    /// What is wrong.
    pub kind: ErrorKind,
}

/// What went wrong while loading (see [`GltfError`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file (or a file it refers to) could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The JSON or the GLB container is malformed (bad magic, truncated
    /// chunks, syntax errors, wrong types).
    #[error("not a valid glTF file: {0}")]
    Parse(String),
    /// `extensionsRequired` lists an extension lumen does not implement.
    #[error("requires the unsupported extension {0}")]
    UnsupportedExtension(String),
    /// The document breaks the glTF specification (reported by the
    /// validator of the `gltf` crate, see [`LoadOptions::validate`](crate::LoadOptions::validate)).
    #[error("invalid glTF: {}", .0.join("; "))]
    Validation(Vec<String>),
    /// A URI was refused: it leaves the model's folder (`..`, an absolute
    /// path, another scheme), or there is no folder to resolve it in.
    #[error("URI {uri:?} refused: {reason}")]
    UriRefused {
        /// The URI as written in the file.
        uri: String,
        /// Why it was refused.
        reason: String,
    },
    /// A buffer or image file the model refers to does not exist.
    #[error("{what} {uri:?} not found at {}: {source}", path.display())]
    MissingFile {
        /// `buffer N` or `image N`.
        what: String,
        /// The URI as written in the file.
        uri: String,
        /// Where it was looked for.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Binary data is inconsistent: a buffer shorter than its `byteLength`,
    /// an accessor or buffer view beyond its buffer, a wrong accessor type,
    /// attributes of different lengths, a bad data URI.
    #[error("{0}")]
    Data(String),
    /// A primitive's mesh is invalid (an index out of range, a NaN
    /// position), as found by [`Mesh::validate`](lumen_math::Mesh::validate).
    #[error("mesh {mesh} primitive {primitive}: {error}")]
    Mesh {
        /// The glTF mesh index.
        mesh: usize,
        /// The primitive index within the mesh.
        primitive: usize,
        /// The problem.
        error: MeshError,
    },
    /// An image could not be decoded.
    #[error("image {index}: {message}")]
    Image {
        /// The glTF image index.
        index: usize,
        /// The decoder's message.
        message: String,
    },
    /// The scene graph is unusable: a scene that does not exist, a cycle in
    /// the node hierarchy, a non-finite transform.
    #[error("{0}")]
    Scene(String),
}

impl ErrorKind {
    /// Wraps the problem with the file's name.
    pub(crate) fn in_file(self, file: &str) -> GltfError {
        GltfError {
            file: file.to_owned(),
            kind: self,
        }
    }
}

/// Shorthand for a [`ErrorKind::Data`] error.
pub(crate) fn data(msg: impl Into<String>) -> ErrorKind {
    ErrorKind::Data(msg.into())
}
