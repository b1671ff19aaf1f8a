//! Writing outputs safely: atomically (a temporary file in the destination's
//! directory, then a rename), and never over an input file.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use image::RgbaImage;

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The output is one of the inputs.
    #[error("{}: refusing to overwrite the input file {}", output.display(), input.display())]
    IsInput {
        /// The output path as given.
        output: PathBuf,
        /// The input it resolves to.
        input: PathBuf,
    },
    /// The output is not named `*.png`.
    #[error("{}: lumen writes PNG images only; name the output *.png", .0.display())]
    NotPng(PathBuf),
    /// The output path names a directory, or has no file name.
    #[error("{}: not a file name", .0.display())]
    NotAFile(PathBuf),
    /// Creating, writing or renaming the file failed.
    #[error("{}: cannot write: {source}", path.display())]
    Io {
        /// The output path.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The PNG encoder failed.
    #[error("{}: cannot encode the PNG: {source}", path.display())]
    Encode {
        /// The output path.
        path: PathBuf,
        /// The encoder's error.
        source: image::ImageError,
    },
}

/// The path `p` resolves to: canonicalised when it exists; otherwise its
/// canonicalised parent joined with its file name (so that `./out.png` and
/// `out.png` compare equal before the file exists). `None` when neither can
/// be resolved.
#[must_use]
pub fn resolve(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let name = p.file_name()?;
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(parent.canonicalize().ok()?.join(name))
}

/// Checks that `output` is not any of `inputs` (after resolving symbolic
/// links and relative components; see [`resolve`]).
///
/// # Errors
/// [`OutputError::IsInput`] naming the first input it matches.
pub fn check_not_input(output: &Path, inputs: &[PathBuf]) -> Result<(), OutputError> {
    let Some(out) = resolve(output) else {
        return Ok(());
    };
    for input in inputs {
        if resolve(input).is_some_and(|i| i == out) {
            return Err(OutputError::IsInput {
                output: output.to_path_buf(),
                input: input.clone(),
            });
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: into a temporary file in the same
/// directory, flushed, then renamed over `path`. On any failure `path` is
/// left as it was and the temporary file is removed.
///
/// # Errors
/// [`OutputError::NotAFile`] for a directory or a path without a file name;
/// [`OutputError::Io`] when the directory is missing or not writable.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    if path.file_name().is_none() || path.is_dir() {
        return Err(OutputError::NotAFile(path.to_path_buf()));
    }
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".lumen-").suffix(".tmp");
    // tempfile creates its files readable by the owner only; an output is an
    // ordinary file (rw-r--r--), or keeps the mode of the file it replaces.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode() & 0o7777);
        builder.permissions(std::fs::Permissions::from_mode(mode));
    }
    // Created and registered under the lock, so that a signal's cleanup
    // (crate::process) sees every temporary file that exists.
    let mut tmp = {
        let mut reg = TEMPORARIES
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let tmp = builder.tempfile_in(dir).map_err(io)?;
        reg.push(tmp.path().to_path_buf());
        tmp
    };
    let tmp_path = tmp.path().to_path_buf();
    let result = (|| {
        tmp.write_all(bytes).map_err(io)?;
        tmp.as_file().sync_all().map_err(io)?;
        tmp.persist(path).map_err(|e| io(e.error))?;
        Ok(())
    })();
    TEMPORARIES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .retain(|p| *p != tmp_path);
    result
}

/// Temporary outputs being written (see [`write_atomic`]).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes every temporary output still being written, for a signal
/// handler that is about to end the process. Holds the registry's lock
/// until the process exits, so that no new temporary file appears.
pub fn remove_temporaries() {
    let reg = TEMPORARIES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    for p in reg.iter() {
        let _ = std::fs::remove_file(p);
    }
    std::mem::forget(reg);
}

/// Checks that `path` names a PNG file (extension `.png`, any case): lumen
/// writes nothing else, and a PNG under another name would mislead.
///
/// # Errors
/// [`OutputError::NotPng`].
pub fn check_png_name(path: &Path) -> Result<(), OutputError> {
    let png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        Ok(())
    } else {
        Err(OutputError::NotPng(path.to_path_buf()))
    }
}

/// Encodes `img` as PNG.
///
/// # Errors
/// [`OutputError::Encode`] (naming `path`) if the encoder fails.
pub fn encode_png(img: &RgbaImage, path: &Path) -> Result<Vec<u8>, OutputError> {
    encode_png_buffer(img, path)
}

/// Encodes any image buffer the PNG encoder takes (8-bit RGBA, 16-bit
/// grey, ...) as PNG.
///
/// # Errors
/// [`OutputError::Encode`] (naming `path`) if the encoder fails.
pub(crate) fn encode_png_buffer<P>(
    img: &image::ImageBuffer<P, Vec<P::Subpixel>>,
    path: &Path,
) -> Result<Vec<u8>, OutputError>
where
    P: image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
{
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|source| OutputError::Encode {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(bytes)
}

/// Encodes `img` as PNG and writes it to `path` atomically
/// ([`write_atomic`]).
///
/// # Errors
/// [`OutputError::NotPng`] when `path` does not end in `.png` (checked
/// before encoding), and as [`encode_png`] and [`write_atomic`].
pub fn save_png(img: &RgbaImage, path: &Path) -> Result<(), OutputError> {
    check_png_name(path)?;
    let bytes = encode_png(img, path)?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_file_is_detected_through_dot_components() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("scene.toml");
        std::fs::write(&input, "x").unwrap();
        let alias = dir.path().join(".").join("scene.toml");
        assert!(matches!(
            check_not_input(&alias, std::slice::from_ref(&input)),
            Err(OutputError::IsInput { .. })
        ));
        let other = dir.path().join("out.png");
        assert!(check_not_input(&other, &[input]).is_ok());
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(entries.len(), 1);
    }

    #[test]
    fn only_png_names_are_written() {
        assert!(check_png_name(Path::new("a/b.PNG")).is_ok());
        for bad in ["a.jpg", "a", "a.png.txt", ""] {
            assert!(matches!(
                check_png_name(Path::new(bad)),
                Err(OutputError::NotPng(_))
            ));
        }
    }

    #[test]
    fn writing_into_a_missing_directory_fails_cleanly() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing").join("a.png");
        assert!(matches!(
            write_atomic(&path, b"x"),
            Err(OutputError::Io { .. })
        ));
        assert!(matches!(
            write_atomic(dir.path(), b"x"),
            Err(OutputError::NotAFile(_))
        ));
    }
}
