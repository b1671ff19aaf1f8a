//! The command line's part of the traced renderer: `--renderer`, `--depth`
//! and `--shadows`, the progress bar, and what `lumen info` says about
//! mirrors and glass.

use std::fmt::Write as _;

use clap::ValueEnum;
use indicatif::ProgressBar;
use lumen_render::{RenderMethod, RenderOptions, Scene};

use crate::cli::RenderArgs;

/// `--renderer`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RendererArg {
    /// The rasterizer (flat, Gouraud, Phong shading).
    Raster,
    /// The Whitted ray tracer (shadows, mirrors, glass).
    Trace,
}

/// Applies `--renderer`, `--depth` and `--shadows` to `options`.
pub(crate) fn apply_args(args: &RenderArgs, options: &mut RenderOptions) {
    match args.renderer {
        Some(RendererArg::Raster) => options.renderer = RenderMethod::Raster,
        Some(RendererArg::Trace) => options.renderer = RenderMethod::Trace,
        None => {}
    }
    if let Some(d) = args.depth {
        options.depth = d;
    }
    if args.shadows {
        options.shadows = true;
    }
}

/// A progress bar over the rows of a traced image (hidden for the
/// rasterizer, which is fast enough for the spinner).
pub(crate) fn progress_bar(
    options: &RenderOptions,
    bar: impl FnOnce() -> ProgressBar,
) -> ProgressBar {
    if options.renderer == RenderMethod::Trace {
        let b = bar();
        b.set_length(u64::from(options.height * options.ssaa.max(1)));
        b
    } else {
        ProgressBar::hidden()
    }
}

/// The lines of `lumen info` that name the mirrors and the glass: surfaces
/// whose front or back material has a mirror reflectance or a transmission
/// weight (drawn as such only by the traced renderer).
#[must_use]
pub fn describe_surfaces(scene: &Scene) -> String {
    let mut s = String::new();
    let mut mirrors = Vec::new();
    let mut glass = Vec::new();
    for o in &scene.objects {
        let m = [o.materials.front, o.materials.back];
        if m.iter().any(|m| m.is_mirror()) {
            mirrors.push(o.name.as_str());
        }
        if m.iter().any(|m| m.is_transmissive()) {
            let f = &o.materials.front;
            glass.push(format!(
                "{} (transmission {}, ior {})",
                o.name, f.transmission, f.ior
            ));
        }
    }
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let mirrors: Vec<String> = mirrors.iter().map(|s| (*s).to_string()).collect();
    let _ = writeln!(s, "  mirrors (traced renderer): {}", list(&mirrors));
    let _ = writeln!(s, "  glass (traced renderer): {}", list(&glass));
    s
}
