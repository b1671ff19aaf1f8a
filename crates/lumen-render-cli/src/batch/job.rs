//! Rendering one model of a batch: its views, their outputs, their report
//! lines.

use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

use lumen_render::passes::{linear_depth, object_ids};
use lumen_render::shade::{DebugView, Shading};
use lumen_render::views::turntable;
use lumen_render::{FrameRenderer, RenderOptions, try_resolve};

use super::arrays::{depth_to_u16, encode_npy_f32, encode_png16};
use super::inputs::Job;
use super::report::{Record, Status};
use super::{BatchConfig, DepthFormat};
use crate::cli::{CliError, Input, check_size, load_input};
use crate::output::{OutputError, encode_png, write_atomic};

/// The files of view `view` of a model whose output directory is `dir`:
/// `NNN.png`, then `NNN.depth.npy` or `NNN.depth.png`, `NNN.normals.png`,
/// `NNN.ids.png` as requested (`NNN` the view, three digits or more).
#[must_use]
pub fn view_files(dir: &Path, view: u32, cfg: &BatchConfig) -> Vec<PathBuf> {
    let mut files = vec![dir.join(format!("{view:03}.png"))];
    match cfg.depth {
        Some(DepthFormat::Npy) => files.push(dir.join(format!("{view:03}.depth.npy"))),
        Some(DepthFormat::Png16) => files.push(dir.join(format!("{view:03}.depth.png"))),
        None => {}
    }
    if cfg.normals {
        files.push(dir.join(format!("{view:03}.normals.png")));
    }
    if cfg.ids {
        files.push(dir.join(format!("{view:03}.ids.png")));
    }
    files
}

/// Whether every file exists and is no older than the input (`None`:
/// the input's time is unknown, and existence is enough).
fn complete(files: &[PathBuf], input_time: Option<SystemTime>) -> bool {
    files.iter().all(|f| match std::fs::metadata(f) {
        Ok(m) if m.is_file() => match (input_time, m.modified()) {
            (Some(t), Ok(o)) => o >= t,
            _ => true,
        },
        _ => false,
    })
}

fn strings(files: &[PathBuf]) -> Vec<String> {
    files.iter().map(|f| f.display().to_string()).collect()
}

/// Renders the views of `job` that are not complete yet; one record per
/// view (or one with `view: None` when the model cannot be used at all).
pub fn run_job(job: &Job, cfg: &BatchConfig) -> Vec<Record> {
    let start = Instant::now();
    let views = job.overrides.views.unwrap_or(cfg.views).max(1);
    let dir = cfg.outdir.join(&job.key);
    let record = |view: Option<u32>, status, error: Option<String>, files: &[PathBuf]| Record {
        file: job.path.display().to_string(),
        key: job.key.clone(),
        view,
        status,
        error,
        triangles: None,
        milliseconds: 0.0,
        outputs: strings(files),
        depth_range: None,
    };
    let input_time = std::fs::metadata(&job.path).and_then(|m| m.modified()).ok();
    let todo: Vec<u32> = (0..views)
        .filter(|&v| cfg.overwrite || !complete(&view_files(&dir, v, cfg), input_time))
        .collect();
    if todo.is_empty() {
        return (0..views)
            .map(|v| record(Some(v), Status::Skipped, None, &view_files(&dir, v, cfg)))
            .collect();
    }
    let fail = |message: String| vec![record(None, Status::Error, Some(message), &[])];
    let input = match load_input(&job.path, &lumen_render::math::budget::Budget::default()) {
        Ok(i) => i,
        Err(e) => return fail(e.to_string()),
    };
    let options = match model_options(job, cfg, &input) {
        Ok(o) => o,
        Err(m) => return fail(format!("{}: {m}", job.path.display())),
    };
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return fail(format!(
            "{}: cannot create the directory: {e}",
            dir.display()
        ));
    }
    let triangles = input.scene.triangle_count();
    let mut frame = FrameRenderer::new();
    let mut records = Vec::with_capacity(views as usize);
    let mut clock = start;
    for view in 0..views {
        let files = view_files(&dir, view, cfg);
        if !todo.contains(&view) {
            records.push(record(Some(view), Status::Skipped, None, &files));
            continue;
        }
        let result = render_view(&input, &options, view, views, cfg, &mut frame, &files);
        let now = Instant::now();
        let mut r = record(Some(view), Status::Ok, None, &files);
        r.triangles = Some(triangles);
        r.milliseconds = (now - clock).as_secs_f64() * 1e3;
        clock = now;
        match result {
            Ok(range) => r.depth_range = range.map(|(a, b)| [a, b]),
            Err(e) => {
                r.status = Status::Error;
                r.error = Some(e);
            }
        }
        records.push(r);
    }
    records
}

/// The model's render options: the input's, then the command line's, then
/// the manifest's; small models on one thread, large ones on all.
fn model_options(job: &Job, cfg: &BatchConfig, input: &Input) -> Result<RenderOptions, String> {
    let mut o = input.options;
    let (w, h) = job.overrides.size.unwrap_or(cfg.size);
    o.width = w;
    o.height = h;
    if let Some(s) = job.overrides.shading.or(cfg.shading) {
        o.shading = s.shading();
    }
    o.ssaa = job.overrides.ssaa.unwrap_or(cfg.ssaa);
    if let Some(e) = cfg.encoding {
        o.encoding = e;
    }
    o.threads = if input.scene.triangle_count() > cfg.large_triangles {
        None
    } else {
        Some(1)
    };
    check_size(o.width, o.height, o.ssaa)?;
    Ok(o)
}

/// Renders and writes one view; returns the depth range of a 16-bit depth
/// PNG.
fn render_view(
    input: &Input,
    options: &RenderOptions,
    view: u32,
    views: u32,
    cfg: &BatchConfig,
    frame: &mut FrameRenderer,
    files: &[PathBuf],
) -> Result<Option<(f32, f32)>, String> {
    let path = &files[0];
    let err = |e: CliError| e.to_string();
    let aspect = options.width as f32 / options.height as f32;
    let elevation = cfg.elevation;
    let camera = turntable(input.scene.bounds(), view, views, elevation, aspect);
    let render_err = |source| {
        err(CliError::Render {
            path: path.clone(),
            source,
        })
    };
    let out_err = |e: OutputError| err(e.into());
    let mut range = None;
    let mut next = 1;
    {
        let target = frame
            .render(&input.scene, &camera, options)
            .map_err(render_err)?;
        let img = try_resolve(target, options.ssaa, options.encoding).map_err(render_err)?;
        write_atomic(path, &encode_png(&img, path).map_err(out_err)?).map_err(out_err)?;
        if let Some(format) = cfg.depth {
            let depth = linear_depth(target, &camera, options);
            let dpath = &files[next];
            next += 1;
            let bytes = match format {
                DepthFormat::Npy => encode_npy_f32(options.width, options.height, &depth),
                DepthFormat::Png16 => {
                    let (values, r) = depth_to_u16(&depth);
                    range = r;
                    encode_png16(options.width, options.height, values, dpath).map_err(out_err)?
                }
            };
            write_atomic(dpath, &bytes).map_err(out_err)?;
        }
    }
    if cfg.normals {
        let npath = &files[next];
        next += 1;
        let mut o = *options;
        o.shading = Shading::Debug(DebugView::Normals);
        let target = frame
            .render(&input.scene, &camera, &o)
            .map_err(render_err)?;
        let img = try_resolve(target, o.ssaa, o.encoding).map_err(render_err)?;
        write_atomic(npath, &encode_png(&img, npath).map_err(out_err)?).map_err(out_err)?;
    }
    if cfg.ids {
        let ipath = &files[next];
        if input.scene.objects.len() > usize::from(u16::MAX) {
            return Err(format!(
                "{}: {} objects do not fit a 16-bit ID mask (at most 65535)",
                ipath.display(),
                input.scene.objects.len()
            ));
        }
        let ids = object_ids(&input.scene, &camera, options).map_err(render_err)?;
        let values = ids.iter().map(|&i| i as u16).collect();
        let bytes = encode_png16(options.width, options.height, values, ipath).map_err(out_err)?;
        write_atomic(ipath, &bytes).map_err(out_err)?;
    }
    Ok(range)
}
