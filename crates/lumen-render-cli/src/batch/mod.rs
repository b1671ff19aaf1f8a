//! `lumen batch`: many models, many views, one report.
//!
//! Inputs are files, directories (searched recursively for every extension
//! [`load_input`](crate::cli::load_input) reads) and manifests (`.txt`: a
//! path per line; `.jsonl`: a JSON object per line with per-file options,
//! see [`inputs::parse_json_line`]). Each model gets a directory
//! `OUTDIR/KEY/` (`KEY` its path relative to its input root) with, per view,
//! `NNN.png` and as requested `NNN.depth.npy` (eye-space depth, float32,
//! 0 = nothing), `NNN.depth.png` (16 bits over the range stated in the
//! report), `NNN.normals.png` (`0.5 n + 0.5`, eye space) and `NNN.ids.png`
//! (16 bits: object index + 1, 0 = nothing). Views follow the turntable
//! path of [`lumen_render::views::turntable`].
//!
//! The report (`OUTDIR/report.jsonl`, or `report-K-of-N.jsonl` for a shard)
//! has one line per output ([`report::Record`]). A bad file is an error line
//! and never stops the batch (a panic in one model is caught and reported
//! too). Every file is written atomically, and a view whose files all exist
//! and are newer than the input is skipped, so a killed batch resumes where
//! it stopped. `--shard K/N` keeps the inputs whose key hashes to `K`
//! ([`inputs::in_shard`]): the same command on N machines with no
//! coordination renders every input exactly once.
//!
//! Models run concurrently, one thread each; a model above
//! [`BatchConfig::large_triangles`] renders on every thread of the pool.

pub mod arrays;
pub mod inputs;
pub mod job;
pub mod report;

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use clap::{Args, ValueEnum};
use indicatif::ProgressStyle;
use lumen_render::shade::Encoding;
use rayon::prelude::*;

/// The progress bar type `run` takes (indicatif's), re-exported for callers.
pub use indicatif::ProgressBar;

use crate::cli::{CliError, ShadingArg, parse_size};
use inputs::{BadInput, Job, check_views, expand, in_shard, parse_shard};
use report::{Record, Report, Status};

/// `--depth`: how depth maps are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DepthFormat {
    /// 32-bit float eye-space depth, NumPy `.npy` (0 where nothing was drawn).
    Npy,
    /// 16-bit grey PNG over the covered range, stated per view in the report.
    Png16,
}

/// Arguments of `lumen batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Model files, directories (searched recursively) and manifests
    /// (.txt: one path per line; .jsonl: JSON lines with per-file options).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output size, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Views per model, on a turntable: azimuth steps of 360/N degrees.
    #[arg(long, default_value_t = 1, value_parser = |s: &str| s.parse::<u32>().map_err(|e| e.to_string()).and_then(check_views))]
    pub views: u32,
    /// Elevation of the views above the horizon, degrees (-90 to 90).
    #[arg(long, default_value_t = lumen_render::views::TURNTABLE_ELEVATION, allow_hyphen_values = true, value_parser = parse_elevation)]
    pub elevation: f32,
    /// Shading strategy or debug view (default: the input's, or Phong).
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Supersampling per axis, 1 to 4.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4))]
    pub ssaa: u32,
    /// Also write depth: npy (float32) or png16.
    #[arg(long, value_enum)]
    pub depth: Option<DepthFormat>,
    /// Also write eye-space normals as a PNG.
    #[arg(long)]
    pub normals: bool,
    /// Also write an object-ID mask (16-bit PNG, object index + 1).
    #[arg(long)]
    pub ids: bool,
    /// Render only shard K of N (0-based K): a stable hash of each input's
    /// relative path decides.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(u32, u32)>,
    /// Threads in all (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Models above this many triangles render on every thread, one at a
    /// time per free thread; smaller ones on one thread each.
    #[arg(long, default_value_t = 200_000)]
    pub large_triangles: usize,
    /// Render every view again even when its files are complete.
    #[arg(long)]
    pub overwrite: bool,
    /// Encode the output as sRGB (default for glTF).
    #[arg(long, conflicts_with = "linear")]
    pub srgb: bool,
    /// Write linear values.
    #[arg(long)]
    pub linear: bool,
    /// Where to write the report (default OUTDIR/report.jsonl, or
    /// OUTDIR/report-K-of-N.jsonl with --shard).
    #[arg(long)]
    pub report: Option<PathBuf>,
}

fn parse_elevation(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if (-90.0..=90.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is not -90 to 90 degrees"))
    }
}

/// What a batch does (the command line's options as data; the Python
/// package fills it too).
#[derive(Clone, Debug)]
pub struct BatchConfig {
    /// The output directory.
    pub outdir: PathBuf,
    /// Output size.
    pub size: (u32, u32),
    /// Views per model.
    pub views: u32,
    /// Elevation of the turntable, degrees.
    pub elevation: f32,
    /// Shading (default: the input's).
    pub shading: Option<ShadingArg>,
    /// Supersampling per axis.
    pub ssaa: u32,
    /// Depth maps, if any.
    pub depth: Option<DepthFormat>,
    /// Normal maps.
    pub normals: bool,
    /// Object-ID masks.
    pub ids: bool,
    /// `(K, N)`: only shard K of N.
    pub shard: Option<(u32, u32)>,
    /// Threads in all (`None`: one per core).
    pub threads: Option<usize>,
    /// Models above this many triangles use every thread.
    pub large_triangles: usize,
    /// Re-render complete views.
    pub overwrite: bool,
    /// Output encoding (default: the input's).
    pub encoding: Option<Encoding>,
    /// The report file (`None`: the default name in `outdir`).
    pub report: Option<PathBuf>,
}

impl BatchConfig {
    /// A batch into `outdir` with the command line's defaults.
    #[must_use]
    pub fn new(outdir: impl Into<PathBuf>) -> Self {
        Self {
            outdir: outdir.into(),
            size: (512, 512),
            views: 1,
            elevation: lumen_render::views::TURNTABLE_ELEVATION,
            shading: None,
            ssaa: 1,
            depth: None,
            normals: false,
            ids: false,
            shard: None,
            threads: None,
            large_triangles: 200_000,
            overwrite: false,
            encoding: None,
            report: None,
        }
    }

    /// The report's path.
    #[must_use]
    pub fn report_path(&self) -> PathBuf {
        match (&self.report, self.shard) {
            (Some(p), _) => p.clone(),
            (None, Some((k, n))) => self.outdir.join(format!("report-{k}-of-{n}.jsonl")),
            (None, None) => self.outdir.join("report.jsonl"),
        }
    }

    fn from_args(a: &BatchArgs) -> Self {
        let mut c = Self::new(&a.output);
        c.size = a.size;
        c.views = a.views;
        c.elevation = a.elevation;
        c.shading = a.shading;
        c.ssaa = a.ssaa;
        c.depth = a.depth;
        c.normals = a.normals;
        c.ids = a.ids;
        c.shard = a.shard;
        c.threads = a.threads.map(|t| t as usize);
        c.large_triangles = a.large_triangles;
        c.overwrite = a.overwrite;
        c.encoding = if a.srgb {
            Some(Encoding::Srgb)
        } else if a.linear {
            Some(Encoding::Linear)
        } else {
            None
        };
        c.report = a.report.clone();
        c
    }
}

/// The outcome of a batch.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Every report line, in input order.
    pub records: Vec<Record>,
    /// Models (inputs) in this shard.
    pub models: usize,
}

impl Summary {
    /// Report lines with [`Status::Error`].
    #[must_use]
    pub fn failed(&self) -> usize {
        self.count(Status::Error)
    }

    /// Report lines with this status.
    #[must_use]
    pub fn count(&self, status: Status) -> usize {
        self.records.iter().filter(|r| r.status == status).count()
    }
}

/// The jobs of this shard and the inputs that failed to expand, with
/// duplicate keys (two inputs that would share an output directory) turned
/// into errors.
#[must_use]
pub fn plan(inputs: &[PathBuf], shard: Option<(u32, u32)>) -> (Vec<Job>, Vec<BadInput>) {
    let (jobs, mut bad) = expand(inputs);
    let mut seen = HashSet::new();
    let mut kept = Vec::new();
    for job in jobs {
        if seen.insert(job.key.clone()) {
            kept.push(job);
        } else {
            bad.push(BadInput {
                message: format!(
                    "{}: another input has the same output name {:?}; skipped",
                    job.path.display(),
                    job.key
                ),
                path: job.path,
                key: job.key,
            });
        }
    }
    let (k, n) = shard.unwrap_or((0, 1));
    kept.retain(|j| in_shard(&j.key, k, n));
    bad.retain(|b| in_shard(&b.key, k, n));
    (kept, bad)
}

/// Runs a batch: renders every job of the shard, writes the report, and
/// returns every record. `progress` advances once per model.
///
/// # Errors
/// Only what stops the whole batch: the output directory or the report
/// cannot be created, or the thread pool cannot start. Everything about one
/// input is a record.
pub fn run(
    inputs: &[PathBuf],
    cfg: &BatchConfig,
    progress: &ProgressBar,
) -> Result<Summary, CliError> {
    let dir = &cfg.outdir;
    let file_err = |path: &std::path::Path, m: String| CliError::File {
        path: path.to_path_buf(),
        message: m,
    };
    std::fs::create_dir_all(dir)
        .map_err(|e| file_err(dir, format!("cannot create the directory: {e}")))?;
    let report_path = cfg.report_path();
    let report = Report::create(&report_path)
        .map_err(|e| file_err(&report_path, format!("cannot write the report: {e}")))?;
    let (jobs, bad) = plan(inputs, cfg.shard);
    let mut records: Vec<Record> = bad
        .iter()
        .map(|b| Record {
            file: b.path.display().to_string(),
            key: b.key.clone(),
            view: None,
            status: Status::Error,
            error: Some(b.message.clone()),
            triangles: None,
            milliseconds: 0.0,
            outputs: Vec::new(),
            depth_range: None,
        })
        .collect();
    for r in &records {
        report
            .write(r)
            .map_err(|e| file_err(&report_path, format!("cannot write the report: {e}")))?;
    }
    progress.set_length((jobs.len() + bad.len()) as u64);
    progress.inc(bad.len() as u64);
    let failures = AtomicUsize::new(bad.len());
    progress.set_message(format!("{} failed", bad.len()));
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = cfg.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder
        .build()
        .map_err(|e| file_err(dir, format!("cannot start the threads: {e}")))?;
    let report_failed = AtomicUsize::new(0);
    let per_job: Vec<Vec<Record>> = pool.install(|| {
        jobs.par_iter()
            .with_max_len(1)
            .map(|job| {
                let recs =
                    std::panic::catch_unwind(|| job::run_job(job, cfg)).unwrap_or_else(|p| {
                        let msg = p
                            .downcast_ref::<&str>()
                            .map(|s| (*s).to_owned())
                            .or_else(|| p.downcast_ref::<String>().cloned())
                            .unwrap_or_else(|| "unknown panic".to_owned());
                        vec![Record {
                            file: job.path.display().to_string(),
                            key: job.key.clone(),
                            view: None,
                            status: Status::Error,
                            error: Some(format!("{}: internal error: {msg}", job.path.display())),
                            triangles: None,
                            milliseconds: 0.0,
                            outputs: Vec::new(),
                            depth_range: None,
                        }]
                    });
                for r in &recs {
                    if report.write(r).is_err() {
                        report_failed.fetch_add(1, Ordering::Relaxed);
                    }
                }
                if recs.iter().any(|r| r.status == Status::Error) {
                    let f = failures.fetch_add(1, Ordering::Relaxed) + 1;
                    progress.set_message(format!("{f} failed"));
                }
                progress.inc(1);
                recs
            })
            .collect()
    });
    if report_failed.load(Ordering::Relaxed) > 0 {
        return Err(file_err(&report_path, "cannot write the report".into()));
    }
    records.extend(per_job.into_iter().flatten());
    Ok(Summary {
        records,
        models: jobs.len() + bad.len(),
    })
}

/// `lumen batch` on the command line: a progress bar on a terminal (models
/// done, failures, time left), a summary line, and an error (exit status 1)
/// when any output failed.
///
/// # Errors
/// As [`run`], and one naming the report when any output failed.
pub fn run_cli(args: &BatchArgs, quiet: bool, terminal: bool) -> Result<(), CliError> {
    let cfg = BatchConfig::from_args(args);
    let bar = if quiet || !terminal {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(0);
        if let Ok(style) =
            ProgressStyle::with_template("{bar:30} {pos}/{len} models, {msg}, {eta} left")
        {
            bar.set_style(style);
        }
        bar
    };
    let summary = run(&args.inputs, &cfg, &bar)?;
    bar.finish_and_clear();
    let report = cfg.report_path();
    if !quiet {
        println!(
            "batch: {} models, {} outputs: {} written, {} skipped, {} failed; report {}",
            summary.models,
            summary.records.len(),
            summary.count(Status::Ok),
            summary.count(Status::Skipped),
            summary.failed(),
            report.display()
        );
    }
    if summary.failed() > 0 {
        return Err(CliError::File {
            path: report,
            message: format!("{} of the batch's outputs failed", summary.failed()),
        });
    }
    Ok(())
}
