//! Files a model refers to (an OBJ's `mtllib`, an MTL's `map_Kd`): resolved
//! in the model's folder only, read under the budget, and images decoded
//! with their size counted before the pixels are allocated.

use std::io::Cursor;
use std::path::{Component, Path, PathBuf};

use lumen_math::budget::Budget;
use lumen_render::shade::{Sampler, Texture};

/// `rel` inside `base`: relative, without `..`, and (after following
/// symbolic links) still inside `base`.
///
/// # Errors
/// Why the reference is refused.
pub(crate) fn resolve(base: &Path, rel: &str) -> Result<PathBuf, String> {
    let p = Path::new(rel);
    if rel.is_empty() || rel.contains('\0') {
        return Err(format!("{rel:?} is not a file name"));
    }
    for c in p.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            _ => {
                return Err(format!(
                    "{rel:?} leaves the model's folder (only relative paths without .. are read)"
                ));
            }
        }
    }
    let joined = base.join(p);
    let (Ok(canon), Ok(cbase)) = (joined.canonicalize(), base.canonicalize()) else {
        return Err(format!("{rel:?}: no such file"));
    };
    if !canon.starts_with(&cbase) {
        return Err(format!("{rel:?} is a link that leaves the model's folder"));
    }
    Ok(canon)
}

/// Decodes the image file `path` as an sRGB texture (repeat, bilinear),
/// counting its decoded size against `budget` before decoding.
///
/// # Errors
/// A message: the file, the budget, or the decoder.
pub(crate) fn load_texture(path: &Path, budget: &Budget) -> Result<Texture, TextureError> {
    let shown = path.display().to_string();
    let bytes = lumen_render::input::read_file(path, budget, &format!("the texture {shown}"))
        .map_err(TextureError::Other)?;
    let reader = image::ImageReader::new(Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| TextureError::Other(e.to_string()))?;
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| TextureError::Other(format!("cannot decode: {e}")))?;
    let texels = u64::from(w) * u64::from(h);
    // The decoded image, its RGBA copy and the linear float texture.
    let per_texel = 4 + 4 + 16;
    budget
        .charge_items(
            format!("the texture {shown} ({w} x {h} texels)"),
            texels,
            per_texel,
        )
        .map_err(|e| TextureError::Budget(e.to_string()))?;
    let mut reader = image::ImageReader::new(Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|e| TextureError::Other(e.to_string()))?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(texels.saturating_mul(8).max(1 << 20));
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| TextureError::Other(format!("cannot decode: {e}")))?
        .to_rgba8();
    Texture::from_rgba8(
        img.width(),
        img.height(),
        img.as_raw(),
        true,
        Sampler::default(),
    )
    .ok_or_else(|| TextureError::Other("the image is empty".into()))
}

/// Why a texture was not loaded.
#[derive(Debug)]
pub(crate) enum TextureError {
    /// The budget refused it: an error of the whole load.
    Budget(String),
    /// Anything else: the texture is dropped with a warning.
    Other(String),
}
