//! The command line: arguments (clap), and what each command does.

use std::ffi::OsString;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use lumen_render::light::LightModel;
use lumen_render::scene_file::{self, SceneFile};
use lumen_render::shade::{DebugView, Encoding, FlatSource, Shading, Term};
use lumen_render::{Camera, MAX_SIZE, Projection, RenderOptions, Scene};

use crate::figures::{GALLERY, Look, demo};
use crate::output::{OutputError, check_not_input, check_png_name, save_png, write_atomic};
use crate::process;
use lumen_render::math::budget::{self, Budget};

/// The demo's file name, written in the current directory by `lumen`.
pub const DEMO_FILE: &str = "lumen-demo.png";

/// Internal buffers above this many pixels get a progress spinner.
const LARGE_RENDER_PIXELS: u64 = 4 << 20;

/// lumen: a software renderer for the classic lighting-and-shading pipeline.
///
/// With no command, renders the built-in demo (a contact sheet of the
/// lecture's key figures) to lumen-demo.png in the current directory.
#[derive(Debug, Parser)]
#[command(name = "lumen", version, about, long_about)]
pub struct Cli {
    /// What to do (default: the demo).
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Print nothing but errors (no progress bar, no info lines).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The memory budget for loading and rendering, such as 512M or 4G
    /// (default: half the physical memory, at most 2 GiB). Every buffer
    /// whose size comes from the input is counted before it is allocated.
    #[arg(long, global = true, value_parser = budget::parse_size)]
    pub max_memory: Option<u64>,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene file (.toml) or a glTF model (.gltf, .glb) to PNG.
    Render(RenderArgs),
    /// Describe a scene file or a glTF model.
    Info {
        /// The .toml scene file or .gltf/.glb model.
        file: PathBuf,
    },
    /// Render every figure of the lecture as its own captioned PNG, with an
    /// index (README.md).
    Gallery(GalleryArgs),
    /// Render many models (files, directories, manifests), many views
    /// each, with depth, normals and ID masks on request, and a report.
    Batch(crate::batch::BatchArgs),
    /// Render the built-in demo contact sheet.
    Demo {
        /// Where to write it.
        #[arg(short, long, default_value = DEMO_FILE)]
        output: PathBuf,
        /// Size of one panel in pixels.
        #[arg(long, default_value_t = 200, value_parser = parse_tile)]
        tile: u32,
    },
    /// Serve the lecture as a live page: every parameter on a slider,
    /// rendered by lumen (see `lumen serve --help`).
    Serve(crate::serve::ServeArgs),
}

/// Arguments of `lumen render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The .toml scene file or .gltf/.glb model.
    pub scene: PathBuf,
    /// The PNG to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Shading strategy or debug view (default: the scene file's, or Phong).
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Output size, WIDTHxHEIGHT, each 1 to 16384.
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// The lighting equation's preset (keeps the scene's global ambient and
    /// two-sided setting).
    #[arg(long, value_enum)]
    pub light_model: Option<LightModelArg>,
    /// Supersampling per axis, 1 to 4.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4))]
    pub ssaa: Option<u32>,
    /// Which of a glTF file's cameras to use (0-based; default: the first,
    /// or one framing the model).
    #[arg(long)]
    pub camera: Option<usize>,
    /// Rendering threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Encode the output as sRGB (default for glTF).
    #[arg(long, conflicts_with = "linear")]
    pub srgb: bool,
    /// Write linear values, as OpenGL does (default for scene files unless
    /// their `[render]` section says otherwise).
    #[arg(long)]
    pub linear: bool,
    /// The renderer: the rasterizer, or the Whitted ray tracer (shadows,
    /// mirrors, glass).
    #[arg(long, value_enum)]
    pub renderer: Option<crate::traced::RendererArg>,
    /// The ray tracer's recursion depth (mirror and refracted rays), 0 to 64.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=64))]
    pub depth: Option<u32>,
    /// Hard shadows (one shadow ray per light per hit; the traced renderer).
    #[arg(long)]
    pub shadows: bool,
    /// `--material-model`, `--exposure`, `--tonemap`.
    #[command(flatten)]
    pub pbr: crate::pbr_args::PbrArgs,
    /// `--max-overdraw`.
    #[command(flatten)]
    pub guard: crate::guard_args::GuardArgs,
}

/// Arguments of `lumen gallery`.
#[derive(Debug, Args)]
pub struct GalleryArgs {
    /// The directory to write the figures into (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Size of one rendered panel in pixels (16 to 4096).
    #[arg(long, default_value_t = 256, value_parser = parse_tile)]
    pub size: u32,
    /// Supersampling per axis, 1 to 4.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=4))]
    pub ssaa: u32,
}

/// `--shading`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShadingArg {
    /// One colour per triangle, lit at its centroid with the face normal.
    Flat,
    /// One colour per triangle, from its provoking (last) vertex, as
    /// OpenGL's GL_FLAT.
    FlatProvoking,
    /// Lit per vertex, colours interpolated.
    Gouraud,
    /// Normals interpolated, lit per pixel.
    Phong,
    /// The interpolated normal as a colour.
    Normals,
    /// Depth as grey.
    Depth,
    /// The ambient term only.
    Ambient,
    /// The diffuse term only.
    Diffuse,
    /// The specular term only.
    Specular,
    /// The emission term only.
    Emission,
}

impl ShadingArg {
    /// The renderer's shading strategy.
    #[must_use]
    pub fn shading(self) -> Shading {
        match self {
            ShadingArg::Flat => Shading::Flat(FlatSource::Centroid),
            ShadingArg::FlatProvoking => Shading::Flat(FlatSource::LastVertex),
            ShadingArg::Gouraud => Shading::Gouraud,
            ShadingArg::Phong => Shading::Phong,
            ShadingArg::Normals => Shading::Debug(DebugView::Normals),
            ShadingArg::Depth => Shading::Debug(DebugView::Depth),
            ShadingArg::Ambient => Shading::Debug(DebugView::Term(Term::Ambient)),
            ShadingArg::Diffuse => Shading::Debug(DebugView::Term(Term::Diffuse)),
            ShadingArg::Specular => Shading::Debug(DebugView::Term(Term::Specular)),
            ShadingArg::Emission => Shading::Debug(DebugView::Term(Term::Emission)),
        }
    }
}

/// `--light-model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LightModelArg {
    /// OpenGL 2.1's equation (Blinn-Phong, infinite viewer).
    Opengl,
    /// The lecture's combined formula (Phong's r.v, local viewer).
    Textbook,
}

impl LightModelArg {
    /// `base` with this preset's equation, keeping `base`'s global ambient,
    /// two-sided setting and clamping.
    #[must_use]
    pub fn apply(self, base: LightModel) -> LightModel {
        let preset = match self {
            LightModelArg::Opengl => LightModel::OPENGL,
            LightModelArg::Textbook => LightModel::TEXTBOOK,
        };
        let mut model = preset;
        model.ambient = base.ambient;
        model.two_sided = base.two_sided;
        model.clamp = base.clamp;
        model
    }
}

/// Parses `WIDTHxHEIGHT` (also `X`), each side 1 to 16384, for `--size`.
///
/// # Errors
/// A message saying what is wrong with the text.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT such as 640x480, got {s:?}"))?;
    let side = |t: &str, name: &str| -> Result<u32, String> {
        let v: u64 = t
            .trim()
            .parse()
            .map_err(|_| format!("the {name} {t:?} is not a whole number"))?;
        if v == 0 || v > u64::from(MAX_SIZE) {
            return Err(format!(
                "the {name} {v} is out of range: each side must be 1 to {MAX_SIZE} pixels"
            ));
        }
        Ok(v as u32)
    };
    Ok((side(w, "width")?, side(h, "height")?))
}

fn parse_tile(s: &str) -> Result<u32, String> {
    let v: u32 = s
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number"))?;
    if (Look::MIN_TILE..=Look::MAX_TILE).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{v} is out of range: a panel is {} to {} pixels",
            Look::MIN_TILE,
            Look::MAX_TILE
        ))
    }
}

/// An error of a command: always names the file and what is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// The scene file is invalid (its message names the file, key and line).
    #[error(transparent)]
    SceneFile(#[from] scene_file::SceneFileError),
    /// The glTF file is invalid (its message names the file).
    #[error(transparent)]
    Gltf(#[from] lumen_gltf::GltfError),
    /// The OBJ, PLY or STL file is invalid (its message names the file and
    /// the line or byte).
    #[error(transparent)]
    Mesh(#[from] lumen_meshio::MeshIoError),
    /// Standard output could not be written (a broken pipe ends the command
    /// quietly with [`process::BROKEN_PIPE_STATUS`]).
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    /// Writing an output failed, or would overwrite an input.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Any other problem with a file.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The renderer refused the options.
    #[error("{}: {source}", path.display())]
    Render {
        /// The input being rendered.
        path: PathBuf,
        /// The renderer's error.
        source: lumen_render::Error,
    },
}

impl CliError {
    fn file(path: &Path, message: impl Into<String>) -> Self {
        CliError::File {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

/// Runs the command line `args` (the first item is the program name).
/// Usage errors, `--help` and `--version` are handled by clap (which prints
/// and exits); the result is the process exit code.
pub fn main_with_args<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    process::install_signal_cleanup();
    match run(&cli) {
        Ok(()) => 0,
        Err(CliError::Stdout(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            process::BROKEN_PIPE_STATUS
        }
        Err(e) => {
            process::err(&format!("lumen: error: {e}"));
            1
        }
    }
}

/// What a command prints: info lines on stdout and a progress bar on stderr
/// (when stderr is a terminal), both off with `--quiet`.
#[derive(Clone, Copy, Debug)]
struct Reporter {
    quiet: bool,
    terminal: bool,
}

impl Reporter {
    fn info(&self, line: impl AsRef<str>) -> Result<(), CliError> {
        if !self.quiet {
            process::out(line.as_ref()).map_err(CliError::Stdout)?;
        }
        Ok(())
    }

    fn warn(&self, line: impl AsRef<str>) {
        if !self.quiet {
            process::err(&format!("lumen: {}", line.as_ref()));
        }
    }

    fn bar(&self, len: u64) -> ProgressBar {
        if self.quiet || !self.terminal {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new(len);
        if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}") {
            bar.set_style(style);
        }
        bar
    }

    fn spinner(&self, message: String) -> ProgressBar {
        if self.quiet || !self.terminal {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new_spinner();
        bar.set_message(message);
        bar.enable_steady_tick(Duration::from_millis(120));
        bar
    }
}

/// Runs a parsed command line.
///
/// # Errors
/// A [`CliError`] naming the file and what is wrong.
pub fn run(cli: &Cli) -> Result<(), CliError> {
    let rep = Reporter {
        quiet: cli.quiet,
        terminal: std::io::stderr().is_terminal(),
    };
    let budget = Budget::new(cli.max_memory.unwrap_or_else(budget::default_limit));
    match &cli.command {
        None => run_demo(&rep, Path::new(DEMO_FILE), 200),
        Some(Command::Demo { output, tile }) => run_demo(&rep, output, *tile),
        Some(Command::Render(args)) => run_render(&rep, args, &budget),
        Some(Command::Info { file }) => run_info(file, &budget),
        Some(Command::Gallery(args)) => run_gallery(&rep, args),
        Some(Command::Batch(args)) => crate::batch::run_cli(args, rep.quiet, rep.terminal),
        Some(Command::Serve(args)) => crate::serve::run(args),
    }
}

fn run_demo(rep: &Reporter, output: &Path, tile: u32) -> Result<(), CliError> {
    check_png_name(output)?;
    let spinner = rep.spinner("rendering the demo".into());
    let img = demo(&Look::new(tile, 2)).map_err(|source| CliError::Render {
        path: output.to_path_buf(),
        source,
    })?;
    save_png(&img, output)?;
    spinner.finish_and_clear();
    let shown = output
        .canonicalize()
        .unwrap_or_else(|_| output.to_path_buf());
    rep.info(format!(
        "wrote the demo ({}x{}) to {}",
        img.width(),
        img.height(),
        shown.display()
    ))?;
    Ok(())
}

/// What kind of input a path is, by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum InputKind {
    SceneFile,
    Gltf,
    Mesh(lumen_meshio::Format),
}

pub(crate) fn input_kind(path: &Path) -> Result<InputKind, CliError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => Ok(InputKind::SceneFile),
        Some("gltf" | "glb") => Ok(InputKind::Gltf),
        _ => match lumen_meshio::Format::from_path(path) {
            Some(f) => Ok(InputKind::Mesh(f)),
            None => Err(CliError::file(
                path,
                "unknown input type: expected a .toml scene file, a .gltf/.glb model or an \
                 .obj/.ply/.stl mesh",
            )),
        },
    }
}

/// Every file extension [`load_input`] reads (lower case, without the dot):
/// what `lumen batch` searches directories for. A new format is added here
/// and in [`input_kind`].
pub const INPUT_EXTENSIONS: &[&str] = &["toml", "gltf", "glb", "obj", "ply", "stl"];

/// A loaded input: what to render, and every file it was read from.
#[derive(Debug)]
pub struct Input {
    /// The scene.
    pub scene: Scene,
    /// The input's own camera (a scene file's, a glTF file's first, or one
    /// framing the model).
    pub camera: Camera,
    /// The input's render options (a scene file's `[render]` section; for
    /// models 800x600, sRGB).
    pub options: RenderOptions,
    /// Every file it was read from (the input and any model it refers to).
    pub files: Vec<PathBuf>,
    /// Warnings, each naming its file.
    pub warnings: Vec<String>,
    /// Warnings that hold only when drawing with one material model (the
    /// Phong mapping's ignored and averaged glTF textures), each naming its
    /// file: shown once the render options are known.
    pub model_warnings: Vec<(lumen_render::MaterialModel, String)>,
    /// How many cameras the input defines.
    pub cameras: usize,
    /// The glTF model, when the input is one.
    pub gltf: Option<lumen_gltf::Loaded>,
    /// What an OBJ, PLY or STL file holds, for `lumen info`.
    pub mesh_info: Option<lumen_meshio::Info>,
}

fn load_scene_file(path: &Path, budget: &Budget) -> Result<Input, CliError> {
    let mut files = vec![path.to_path_buf()];
    let mut warnings = Vec::new();
    let mut model_warnings = Vec::new();
    let mut loader = |model: &Path| -> Result<Vec<lumen_render::Object>, String> {
        files.push(model.to_path_buf());
        match input_kind(model) {
            Ok(InputKind::Gltf) => {}
            Ok(InputKind::Mesh(_)) => {
                let loaded = crate::meshes::load_model(model, budget)?;
                warnings.extend(loaded.1);
                return Ok(loaded.0);
            }
            _ => {
                return Err(format!(
                    "{}: not a .gltf/.glb, .obj, .ply or .stl model",
                    model.display()
                ));
            }
        }
        let load_options = lumen_gltf::LoadOptions::default().with_default_lights(false);
        let loaded = lumen_gltf::load_with_budget(model, &load_options, budget)
            .map_err(|e| e.to_string())?;
        let (all, per_model) = crate::pbr_args::gltf_warnings(model, &loaded.warnings);
        warnings.extend(all);
        model_warnings.extend(per_model);
        Ok(loaded.scene.objects)
    };
    let SceneFile {
        scene,
        camera,
        options,
    } = scene_file::load_with_budget(path, &mut loader, budget)?;
    Ok(Input {
        scene,
        camera,
        options,
        files,
        warnings,
        model_warnings,
        cameras: 1,
        gltf: None,
        mesh_info: None,
    })
}

fn load_gltf(path: &Path, budget: &Budget) -> Result<Input, CliError> {
    let loaded = lumen_gltf::load_with_budget(path, &lumen_gltf::LoadOptions::default(), budget)?;
    let mut options = RenderOptions::default()
        .with_size(800, 600)
        .with_encoding(Encoding::Srgb);
    crate::pbr_args::gltf_defaults(&mut options);
    let (mut warnings, model_warnings) = crate::pbr_args::gltf_warnings(path, &loaded.warnings);
    if loaded.used_default_lights
        && !loaded
            .warnings
            .contains(&lumen_gltf::Warning::DefaultLights)
    {
        warnings.push(format!(
            "{}: the model has no lights; using the default light rig",
            path.display()
        ));
    }
    Ok(Input {
        scene: loaded.scene.clone(),
        camera: loaded.default_camera,
        options,
        files: vec![path.to_path_buf()],
        warnings,
        model_warnings,
        cameras: loaded.cameras.len(),
        gltf: Some(loaded),
        mesh_info: None,
    })
}

/// Loads any input lumen reads, chosen by its extension
/// ([`INPUT_EXTENSIONS`]): the one place that dispatches on the format
/// (`render`, `info`, `batch` and the Python package all call it).
///
/// # Errors
/// A [`CliError`] naming the file: an unknown extension, a missing file, a
/// path that is not a regular file, the budget exceeded, or the loader's error.
pub fn load_input(path: &Path, budget: &Budget) -> Result<Input, CliError> {
    let kind = input_kind(path)?;
    // A FIFO, device or directory is refused before it is opened.
    lumen_render::input::check_regular_file(path).map_err(|m| CliError::file(path, m))?;
    match kind {
        InputKind::SceneFile => load_scene_file(path, budget),
        InputKind::Gltf => load_gltf(path, budget),
        InputKind::Mesh(_) => {
            let loaded = lumen_meshio::load_with_budget(
                path,
                &lumen_meshio::LoadOptions::default(),
                budget,
            )?;
            let mut options = RenderOptions::default().with_size(800, 600);
            options.encoding = Encoding::Srgb;
            Ok(Input {
                scene: loaded.scene,
                camera: loaded.default_camera,
                options,
                files: vec![path.to_path_buf()],
                warnings: loaded
                    .warnings
                    .iter()
                    .map(|w| format!("{}: {w}", path.display()))
                    .collect(),
                model_warnings: Vec::new(),
                cameras: 1,
                gltf: None,
                mesh_info: Some(loaded.info),
            })
        }
    }
}

/// The options after the command-line overrides, checked before anything
/// is allocated.
fn render_options(args: &RenderArgs, mut options: RenderOptions) -> Result<RenderOptions, String> {
    if let Some(s) = args.shading {
        options.shading = s.shading();
    }
    if let Some((w, h)) = args.size {
        options.width = w;
        options.height = h;
    }
    if let Some(m) = args.light_model {
        options.light_model = m.apply(options.light_model);
    }
    if let Some(s) = args.ssaa {
        options.ssaa = s;
    }
    if let Some(t) = args.threads {
        options.threads = Some(t as usize);
    }
    if args.srgb {
        options.encoding = Encoding::Srgb;
    }
    if args.linear {
        options.encoding = Encoding::Linear;
    }
    crate::traced::apply_args(args, &mut options);
    let opengl = args.light_model == Some(LightModelArg::Opengl);
    args.pbr.apply(&mut options, opengl);
    args.guard.apply(&mut options);
    check_size(options.width, options.height, options.ssaa)?;
    Ok(options)
}

/// Refuses sizes the renderer cannot allocate: a zero side, a side above
/// 16384 pixels, or a supersampled buffer above 16384 pixels a side.
///
/// # Errors
/// A message naming the size and the limit.
pub fn check_size(width: u32, height: u32, ssaa: u32) -> Result<(), String> {
    if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
        return Err(format!(
            "output size {width}x{height} is out of range: each side must be 1 to {MAX_SIZE} pixels"
        ));
    }
    if !(1..=4).contains(&ssaa) {
        return Err(format!("supersampling {ssaa} is out of range: 1 to 4"));
    }
    let (iw, ih) = (
        u64::from(width) * u64::from(ssaa),
        u64::from(height) * u64::from(ssaa),
    );
    if iw > u64::from(MAX_SIZE) || ih > u64::from(MAX_SIZE) {
        return Err(format!(
            "output size {width}x{height} with supersampling {ssaa} needs a {iw}x{ih} buffer; \
             the largest is {MAX_SIZE} pixels a side"
        ));
    }
    Ok(())
}

fn run_render(rep: &Reporter, args: &RenderArgs, budget: &Budget) -> Result<(), CliError> {
    // Refuse a bad output name, or to overwrite the input, before reading
    // anything.
    check_not_input(&args.output, std::slice::from_ref(&args.scene))?;
    check_png_name(&args.output)?;
    let input = load_input(&args.scene, budget)?;
    // ... and any model file the scene refers to.
    check_not_input(&args.output, &input.files)?;
    for w in &input.warnings {
        rep.warn(w);
    }
    let camera = match (args.camera, &input.gltf) {
        (None, _) => input.camera,
        (Some(i), Some(loaded)) => *loaded.camera(i).ok_or_else(|| {
            CliError::file(
                &args.scene,
                format!(
                    "--camera {i}: the model has {} camera{} (0-based)",
                    input.cameras,
                    if input.cameras == 1 { "" } else { "s" }
                ),
            )
        })?,
        (Some(0), None) => input.camera,
        (Some(i), None) => {
            return Err(CliError::file(
                &args.scene,
                format!("--camera {i}: a scene file has one camera (0)"),
            ));
        }
    };
    // A glTF camera's aspectRatio describes the viewport it was authored
    // for; lumen keeps its vertical field of view and takes the output's
    // aspect ratio, so that the picture is never stretched.
    let camera = if input.gltf.is_some() {
        output_aspect(camera)
    } else {
        camera
    };
    let options =
        render_options(args, input.options).map_err(|m| CliError::file(&args.scene, m))?;
    for (_, w) in input
        .model_warnings
        .iter()
        .filter(|(m, _)| *m == options.material_model)
    {
        rep.warn(w);
    }
    let internal =
        u64::from(options.width * options.ssaa) * u64::from(options.height * options.ssaa);
    let spinner = if internal >= LARGE_RENDER_PIXELS {
        rep.spinner(format!(
            "rendering {}x{} (ssaa {})",
            options.width, options.height, options.ssaa
        ))
    } else {
        ProgressBar::hidden()
    };
    lumen_render::charge_render(&input.scene, &options, budget).map_err(|source| {
        CliError::Render {
            path: args.scene.clone(),
            source,
        }
    })?;
    let bar = crate::traced::progress_bar(&options, || rep.bar(u64::from(options.height)));
    let progress = |done: usize, _total: usize| bar.set_position(done as u64);
    let img = lumen_render::render_with_progress(&input.scene, &camera, &options, &progress)
        .map_err(|source| CliError::Render {
            path: args.scene.clone(),
            source,
        })?;
    bar.finish_and_clear();
    spinner.finish_and_clear();
    save_png(&img, &args.output)?;
    rep.info(format!(
        "wrote {} ({}x{}, {} triangles)",
        args.output.display(),
        img.width(),
        img.height(),
        input.scene.triangle_count()
    ))?;
    Ok(())
}

fn run_info(path: &Path, budget: &Budget) -> Result<(), CliError> {
    let input = load_input(path, budget)?;
    let text = if let Some(loaded) = &input.gltf {
        loaded.info.to_string()
    } else if let Some(info) = &input.mesh_info {
        info.to_string()
    } else {
        describe_scene_file(path, &input).trim_end().to_owned()
    };
    let surfaces = crate::traced::describe_surfaces(&input.scene);
    let text = format!("{text}\n{}", surfaces.trim_end());
    process::out(text.trim_end()).map_err(CliError::Stdout)
}

fn describe_scene_file(path: &Path, input: &Input) -> String {
    let mut s = String::new();
    let scene = &input.scene;
    let o = &input.options;
    let _ = writeln!(s, "{}: lumen scene file", path.display());
    let _ = writeln!(
        s,
        "  objects: {}, triangles: {}",
        scene.objects.len(),
        scene.triangle_count()
    );
    for obj in &scene.objects {
        let _ = writeln!(
            s,
            "    {} ({} triangles)",
            obj.name,
            obj.mesh.triangle_count()
        );
    }
    let lights = scene.lights.iter().chain(&scene.camera_lights);
    let (mut dir, mut point, mut spot) = (0, 0, 0);
    for l in lights {
        if l.is_directional() {
            dir += 1;
        } else if l.spot.is_cone() {
            spot += 1;
        } else {
            point += 1;
        }
    }
    let _ = writeln!(
        s,
        "  lights: {} ({dir} directional, {point} point, {spot} spot; {} move with the camera)",
        dir + point + spot,
        scene.camera_lights.len()
    );
    let eye = input.camera.position();
    let _ = writeln!(
        s,
        "  camera: eye at ({:.3}, {:.3}, {:.3})",
        eye.x, eye.y, eye.z
    );
    let _ = writeln!(
        s,
        "  render: {}x{}, shading {:?}, ssaa {}, {:?} output",
        o.width, o.height, o.shading, o.ssaa, o.encoding
    );
    let m = &o.light_model;
    let _ = writeln!(
        s,
        "  light model: specular {:?}, local viewer {}, two-sided {}, global ambient ({:.3}, {:.3}, {:.3})",
        m.specular, m.local_viewer, m.two_sided, m.ambient.r, m.ambient.g, m.ambient.b
    );
    s
}

fn run_gallery(rep: &Reporter, args: &GalleryArgs) -> Result<(), CliError> {
    let dir = &args.output;
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::file(dir, "exists and is not a directory"));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::file(dir, format!("cannot create the directory: {e}")))?;
    let look = Look::new(args.size, args.ssaa);
    let bar = rep.bar(GALLERY.len() as u64);
    for fig in GALLERY {
        bar.set_message(fig.file);
        let path = dir.join(fig.file);
        let img = fig.render(&look).map_err(|source| CliError::Render {
            path: path.clone(),
            source,
        })?;
        save_png(&img, &path)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    let index = dir.join("README.md");
    write_atomic(&index, gallery_index(&look).as_bytes())?;
    rep.info(format!(
        "wrote {} figures and their index {} to {}",
        GALLERY.len(),
        index.display(),
        dir.display()
    ))?;
    Ok(())
}

/// The gallery's index (README.md): every file with its title and caption.
#[must_use]
pub fn gallery_index(look: &Look) -> String {
    let mut s = String::from(
        "# lumen gallery\n\n\
         The figures of the lighting and shading lecture, drawn by `lumen gallery` \
         (OpenGL's lighting model, linear output).\n\n",
    );
    let _ = writeln!(
        s,
        "Panels of {} x {} pixels, {}x{} supersampling.\n",
        look.tile, look.tile, look.ssaa, look.ssaa
    );
    for fig in GALLERY {
        let _ = writeln!(
            s,
            "## {}\n\n![{}]({})\n\n`{}`: {}\n",
            fig.title, fig.title, fig.file, fig.file, fig.caption
        );
    }
    s
}

/// The camera with its projection's own aspect ratio dropped, so that the
/// output's width / height is used.
fn output_aspect(mut camera: Camera) -> Camera {
    match &mut camera.projection {
        Projection::Perspective { aspect, .. } | Projection::Orthographic { aspect, .. } => {
            *aspect = None;
        }
        _ => {}
    }
    camera
}

#[cfg(test)]
mod tests;
