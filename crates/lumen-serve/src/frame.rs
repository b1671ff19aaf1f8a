//! One client's renderer: a state to scene-file TOML, the TOML to a frame,
//! the frame to bytes.
//!
//! Every frame is rendered from the scene-file text that
//! [`scene_toml`] writes (what "Export" downloads), read by the facade's
//! [`scene_file`] module, so `lumen render` of the export draws the same
//! pixels. Building meshes is the slow part of reading a scene (a
//! 1M-triangle sphere takes longer than drawing it), so the session keeps
//! the objects of the last scene and, while the `[[object]]` entries are
//! unchanged, reads only the other sections (with each object replaced by
//! a cube that carries its material) and puts those materials on the kept
//! objects: the same values the full read gives them.

use std::ops::Range;
use std::path::Path;
use std::time::{Duration, Instant};

use image::RgbaImage;
use lumen_render::scene_file::{self, SceneFile};
use lumen_render::{FrameRenderer, Object, try_resolve};
use toml::{Table, Value};

use crate::files::Files;
use crate::model::{self, Entries};
use crate::state::{ImageFormat, Model, State, material_table};

/// The scene-file text of `state` over the model's `entries`, and the text
/// of its `[[object]]` entries alone (the geometry key).
///
/// # Errors
/// The state gives a different number of materials than the model has
/// objects.
pub fn scene_toml(state: &State, entries: &Entries) -> Result<(String, String), String> {
    if state.materials.len() != entries.tables.len() {
        return Err(format!(
            "the model has {} object{}, the state gives {} material{}",
            entries.tables.len(),
            if entries.tables.len() == 1 { "" } else { "s" },
            state.materials.len(),
            if state.materials.len() == 1 { "" } else { "s" },
        ));
    }
    let mut doc = state.params_table();
    let mut objects = Vec::new();
    for (t, m) in entries.tables.iter().zip(&state.materials) {
        let mut t = t.clone();
        if let Some(m) = m {
            t.insert("material".into(), Value::Table(material_table(m)));
        }
        objects.push(Value::Table(t));
    }
    let geometry: Table = [(
        "object".to_owned(),
        Value::Array(entries.tables.iter().cloned().map(Value::Table).collect()),
    )]
    .into_iter()
    .collect();
    doc.insert("object".into(), Value::Array(objects));
    let text = toml::to_string(&doc).map_err(|e| e.to_string())?;
    let key = toml::to_string(&geometry).map_err(|e| e.to_string())?;
    Ok((
        format!(
            "# A lumen scene exported by `lumen serve`.\n\
             # Render it with: lumen render THIS_FILE.toml -o out.png\n\n{text}"
        ),
        key,
    ))
}

/// A rendered, encoded frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The encoding of `bytes`.
    pub format: ImageFormat,
    /// RGBA rows (raw), or a PNG or JPEG file.
    pub bytes: Vec<u8>,
    /// Reading the scene and drawing it.
    pub render: Duration,
    /// Encoding the image.
    pub encode: Duration,
    /// Triangles drawn.
    pub triangles: usize,
}

struct Kept {
    model: Model,
    entries: Entries,
    key: Option<String>,
    objects: Vec<Object>,
    /// The objects each `[[object]]` entry became.
    ranges: Vec<Range<usize>>,
}

/// One client's renderer: its frame buffers and its last scene's objects.
pub struct Session {
    files: Files,
    frame: FrameRenderer,
    kept: Option<Kept>,
}

impl Session {
    /// A session reading files through `files`.
    #[must_use]
    pub fn new(files: Files) -> Self {
        Self {
            files,
            frame: FrameRenderer::new(),
            kept: None,
        }
    }

    /// Where the session reads files from.
    #[must_use]
    pub fn files(&self) -> &Files {
        &self.files
    }

    /// The model's entries, kept while the model is unchanged.
    fn entries(&mut self, model: &Model) -> Result<&mut Kept, String> {
        if self.kept.as_ref().is_none_or(|k| &k.model != model) {
            let entries = model::entries(&self.files, model)?;
            self.kept = Some(Kept {
                model: model.clone(),
                entries,
                key: None,
                objects: Vec::new(),
                ranges: Vec::new(),
            });
        }
        self.kept.as_mut().ok_or_else(|| "no model".to_owned())
    }

    /// The scene-file text of `state` (what "Export" gives).
    ///
    /// # Errors
    /// The state is refused or its model cannot be read.
    pub fn export(&mut self, state: &State) -> Result<String, String> {
        state.check().map_err(|e| e.0)?;
        let kept = self.entries(&state.model)?;
        scene_toml(state, &kept.entries).map(|(text, _)| text)
    }

    /// Renders `state` and encodes the frame.
    ///
    /// # Errors
    /// The state is refused, its model cannot be read, or the scene file it
    /// becomes is invalid (the message names the key).
    pub fn render(&mut self, state: &State) -> Result<Frame, String> {
        let t0 = Instant::now();
        let image = self.image(state)?;
        let render = t0.elapsed();
        let t1 = Instant::now();
        let bytes = encode(&image, state.frame.format, state.frame.quality)?;
        Ok(Frame {
            width: image.width(),
            height: image.height(),
            format: state.frame.format,
            bytes,
            render,
            encode: t1.elapsed(),
            triangles: self.kept.as_ref().map_or(0, |k| {
                k.objects.iter().map(|o| o.mesh.triangle_count()).sum()
            }),
        })
    }

    /// Renders `state` to an image, exactly as `lumen render` draws its
    /// scene-file text.
    ///
    /// # Errors
    /// See [`Session::render`].
    pub fn image(&mut self, state: &State) -> Result<RgbaImage, String> {
        state.check().map_err(|e| e.0)?;
        let files = self.files.clone();
        let kept = self.entries(&state.model)?;
        let (text, key) = scene_toml(state, &kept.entries)?;
        let SceneFile {
            mut scene,
            camera,
            options,
        } = if kept.key.as_deref() == Some(key.as_str()) {
            // Only the materials, lights, camera and options changed.
            let mut doc: Table = toml::from_str(&text).map_err(|e| e.to_string())?;
            let cubes: Vec<Value> = state
                .materials
                .iter()
                .map(|m| {
                    let mut t = Table::new();
                    t.insert("mesh".into(), Value::String("cube".into()));
                    if let Some(m) = m {
                        t.insert("material".into(), Value::Table(material_table(m)));
                    }
                    Value::Table(t)
                })
                .collect();
            doc.insert("object".into(), Value::Array(cubes));
            let cheap = toml::to_string(&doc).map_err(|e| e.to_string())?;
            let mut sf = scene_file::parse(&cheap, Path::new("/"), &mut scene_file::refuse_models)
                .map_err(|e| e.to_string())?;
            let mut objects = kept.objects.clone();
            for (i, range) in kept.ranges.iter().enumerate() {
                if state.materials[i].is_some() {
                    let m = sf.scene.objects[i].materials;
                    for o in &mut objects[range.clone()] {
                        o.materials = m;
                    }
                }
            }
            sf.scene.objects = objects;
            sf
        } else {
            let mut counts = Vec::new();
            let sf = {
                let mut load = model::loader(&files, &mut counts);
                scene_file::parse(&text, Path::new("/"), &mut load).map_err(|e| e.to_string())?
            };
            let mut ranges = Vec::new();
            let mut start = 0;
            let mut file_counts = counts.iter();
            for t in &kept.entries.tables {
                let n = if t.contains_key("file") {
                    *file_counts.next().unwrap_or(&0)
                } else {
                    1
                };
                ranges.push(start..start + n);
                start += n;
            }
            kept.key = Some(key);
            kept.objects = sf.scene.objects.clone();
            kept.ranges = ranges;
            sf
        };
        scene.objects.shrink_to_fit();
        let target = self
            .frame
            .render(&scene, &camera, &options)
            .map_err(|e| e.to_string())?;
        try_resolve(target, options.ssaa, options.encoding).map_err(|e| e.to_string())
    }
}

/// The image as raw RGBA rows, a PNG (fast compression) or a JPEG of
/// `quality` (the alpha channel dropped; frames are opaque).
///
/// # Errors
/// The encoder failed (a message).
pub fn encode(image: &RgbaImage, format: ImageFormat, quality: u8) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let (w, h) = image.dimensions();
    match format {
        ImageFormat::Raw => Ok(image.as_raw().clone()),
        ImageFormat::Png => {
            let mut out = Vec::new();
            image::codecs::png::PngEncoder::new_with_quality(
                &mut out,
                image::codecs::png::CompressionType::Fast,
                image::codecs::png::FilterType::Sub,
            )
            .write_image(image.as_raw(), w, h, image::ExtendedColorType::Rgba8)
            .map_err(|e| e.to_string())?;
            Ok(out)
        }
        ImageFormat::Jpeg => {
            let rgb: Vec<u8> = image
                .as_raw()
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            let mut out = Vec::new();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality.clamp(1, 100))
                .write_image(&rgb, w, h, image::ExtendedColorType::Rgb8)
                .map_err(|e| e.to_string())?;
            Ok(out)
        }
    }
}
