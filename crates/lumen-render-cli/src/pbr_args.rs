//! The metallic-roughness options of `lumen render`: the material model,
//! the camera exposure and the tone mapping.

use clap::{Args, ValueEnum};
use lumen_render::shade::ToneMap;
use lumen_render::{MaterialModel, RenderOptions};

/// `--material-model`, `--exposure`, `--tonemap`.
#[derive(Clone, Copy, Debug, Default, Args)]
pub struct PbrArgs {
    /// How glTF materials are shaded: `pbr` (glTF's metallic-roughness BRDF
    /// with every texture, per pixel; the default for glTF) or `phong`
    /// (the lecture's Phong model, with the mapping documented in
    /// lumen-gltf).
    #[arg(long, value_enum)]
    pub material_model: Option<MaterialModelArg>,
    /// Camera exposure in stops: colours are multiplied by 2^EV before tone
    /// mapping (default 0).
    #[arg(long, value_name = "EV", allow_hyphen_values = true, value_parser = parse_ev)]
    pub exposure: Option<f32>,
    /// Tone mapping before the sRGB encoding (default: pbr-neutral for
    /// glTF, none for scene files and with `--light-model opengl`).
    #[arg(long, value_enum)]
    pub tonemap: Option<ToneMapArg>,
}

/// `--material-model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MaterialModelArg {
    /// glTF metallic-roughness, per pixel.
    Pbr,
    /// The Phong mapping of glTF materials.
    Phong,
}

/// `--tonemap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ToneMapArg {
    /// Clamp to [0, 1].
    None,
    /// Khronos PBR Neutral.
    PbrNeutral,
    /// ACES filmic (Hill's fit, with three.js's 1/0.6 boost).
    Aces,
}

fn parse_ev(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && (-64.0..=64.0).contains(&v) => Ok(v),
        _ => Err(format!("{s:?} is not an exposure in stops from -64 to 64")),
    }
}

impl PbrArgs {
    /// Applies the options given; `opengl_preset` (`--light-model
    /// opengl`) turns tone mapping off unless `--tonemap` is given.
    pub fn apply(&self, options: &mut RenderOptions, opengl_preset: bool) {
        if let Some(m) = self.material_model {
            options.material_model = match m {
                MaterialModelArg::Pbr => MaterialModel::Pbr,
                MaterialModelArg::Phong => MaterialModel::Phong,
            };
        }
        if let Some(ev) = self.exposure {
            options.exposure.ev = ev;
        }
        if opengl_preset {
            options.exposure.tonemap = ToneMap::None;
        }
        if let Some(t) = self.tonemap {
            options.exposure.tonemap = match t {
                ToneMapArg::None => ToneMap::None,
                ToneMapArg::PbrNeutral => ToneMap::PbrNeutral,
                ToneMapArg::Aces => ToneMap::Aces,
            };
        }
    }
}

/// The defaults of a glTF model: metallic-roughness, PBR Neutral.
pub fn gltf_defaults(options: &mut RenderOptions) {
    options.material_model = MaterialModel::Pbr;
    options.exposure.tonemap = ToneMap::PbrNeutral;
}

/// A glTF file's warnings as lines naming `path`: those that hold whatever
/// the material model, and those that hold only for one
/// ([`lumen_gltf::Warning::material_model`]), shown once the model is known.
#[must_use]
pub fn gltf_warnings(
    path: &std::path::Path,
    warnings: &[lumen_gltf::Warning],
) -> (Vec<String>, Vec<(MaterialModel, String)>) {
    let line = |w: &lumen_gltf::Warning| format!("{}: {w}", path.display());
    let mut all = Vec::new();
    let mut per_model = Vec::new();
    for w in warnings {
        match w.material_model() {
            Some(m) => per_model.push((m, line(w))),
            None => all.push(line(w)),
        }
    }
    (all, per_model)
}
