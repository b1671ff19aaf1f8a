//! Frame timing of lumen on a glref scene, the counterpart of glref's timing
//! loop (see `shared/glref/README.md`), for `benches/vs-llvmpipe.sh`.
//!
//! ```text
//! cargo run --release --example glref_frame -- \
//!     [-D "key values"]... [--threads N] [--frames N] [--no-avx512] [-q] SCENE MESH [OUT.png|-]
//! ```
//!
//! The scene and mesh are read with `lumen_suite::glscene` (the same reader
//! the conformance suite uses) and converted with `GlScene::to_lumen`. Each
//! `-D` line is applied after the scene file, as glref does; `--frames N`
//! overrides the scene's `frames` (glref's default is 10), `--threads N`
//! sets lumen's rasterizer threads (default: all cores) and `--no-avx512`
//! keeps the rasterizer to its AVX2 kernels on an AVX-512 CPU.
//!
//! Timing works like glref's: one warm-up frame, then N frames, each timed
//! with a monotonic clock around one [`lumen_render::FrameRenderer::render`] call,
//! which clears colour and depth, transforms and lights the vertices (or
//! prepares the per-pixel lighting) and rasterizes, reusing the buffers and
//! the thread pool of the previous frame. Not timed: reading the files,
//! converting the scene, resolving the target to an image and PNG encoding.
//! glref's frame also includes OSMesa's `glFinish` (about 4.6 ms of clear
//! and copy-out at 1920x1080 on llvmpipe); lumen's has no copy-out, its
//! colour buffer is the image.
//!
//! The output ends with a machine-readable line shaped like glref's:
//! `RESULT renderer="lumen" w= h= tris= shade= lights= cull= threads=
//! frames= median_ms= min_ms= mean_ms= max_ms= tri_per_s= simd=
//! allocs_per_frame= alloc_bytes_per_frame=` (`simd`: the kernels this CPU
//! runs, `avx512`, `avx2` or `portable`; the allocations, counted by a
//! counting global allocator over all threads, are the most any timed
//! frame made, reallocations included). The PNG of the
//! last frame is written as 8-bit RGB, row 0 at the top, like glref's; `-`
//! or no OUT skips it.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use lumen_render::{FrameRenderer, Scene};
use lumen_suite::alloc_count::{Counting, counters as allocated};
use lumen_suite::glscene::{GlScene, load_mesh};

/// Every allocation of every thread counted (reallocations included), so
/// that the RESULT line can say what a frame allocates after the first one
/// (`allocs_per_frame=`: the most any timed frame made).
#[global_allocator]
static GLOBAL: Counting = Counting;

/// The command line, parsed.
struct Args {
    overrides: Vec<String>,
    threads: Option<usize>,
    frames: Option<u32>,
    quiet: bool,
    no_avx512: bool,
    scene: PathBuf,
    mesh: PathBuf,
    out: Option<PathBuf>,
}

const USAGE: &str = "usage: glref_frame [-D \"key values\"]... [--threads N] [--frames N] [--no-avx512] [-q] \
                     SCENE MESH [OUT.png|-]\n  \
                     -D LINE      extra scene line, applied after SCENE (repeatable)\n  \
                     --threads N  rasterizer threads (default: all cores)\n  \
                     --frames N   timed frames after one warm-up (default: the scene's `frames`)\n  \
                     --no-avx512  the AVX2 kernels even on an AVX-512 CPU\n  \
                     -q           only print the RESULT line";

fn parse_args(argv: &[String]) -> Result<Args, String> {
    let mut overrides = Vec::new();
    let (mut threads, mut frames, mut quiet, mut no_avx512) = (None, None, false, false);
    let mut positional = Vec::new();
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{name} needs a value"))
        };
        match a.as_str() {
            "-D" => overrides.push(value("-D")?),
            "--threads" => {
                let v = value("--threads")?;
                threads = Some(
                    v.parse::<usize>()
                        .ok()
                        .filter(|&n| n >= 1)
                        .ok_or_else(|| format!("--threads: bad count '{v}' (1 or more)"))?,
                );
            }
            "--frames" => {
                let v = value("--frames")?;
                frames = Some(
                    v.parse::<u32>()
                        .map_err(|_| format!("--frames: bad count '{v}'"))?,
                );
            }
            "-q" => quiet = true,
            "--no-avx512" => no_avx512 = true,
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') && s != "-" => return Err(format!("unknown option '{s}'")),
            _ => positional.push(PathBuf::from(a)),
        }
    }
    let mut positional = positional.into_iter();
    let (Some(scene), Some(mesh)) = (positional.next(), positional.next()) else {
        return Err("SCENE and MESH are required".to_owned());
    };
    let out = positional.next().filter(|p| p.as_os_str() != "-");
    if positional.next().is_some() {
        return Err("too many arguments".to_owned());
    }
    Ok(Args {
        overrides,
        threads,
        frames,
        quiet,
        no_avx512,
        scene,
        mesh,
        out,
    })
}

/// Median (mean of the two middle values for an even count, as glref),
/// minimum, mean and maximum of `times`; zeros when empty.
fn summary(times: &[f64]) -> (f64, f64, f64, f64) {
    if times.is_empty() {
        return (0.0, 0.0, 0.0, 0.0);
    }
    let mut t = times.to_vec();
    t.sort_by(f64::total_cmp);
    let n = t.len();
    let median = if n % 2 == 1 {
        t[n / 2]
    } else {
        0.5 * (t[n / 2 - 1] + t[n / 2])
    };
    let mean = t.iter().sum::<f64>() / n as f64;
    (median, t[0], mean, t[n - 1])
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn run(args: &Args) -> Result<(), String> {
    let overrides: Vec<&str> = args.overrides.iter().map(String::as_str).collect();
    let gl = GlScene::load(&args.scene, &overrides).map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let mesh = load_mesh(&args.mesh).map_err(|e| e.to_string())?;
    let load_ms = ms_since(t0);
    let mut setup = gl.to_lumen(&mesh);
    drop(mesh);
    if !setup.depth_test {
        return Err(
            "depth_test 0 is not supported here (lumen_render::FrameRenderer always depth-tests)"
                .to_owned(),
        );
    }
    for note in &setup.notes {
        eprintln!("glref_frame: note: {note}");
    }
    if setup.draw_nothing {
        // cull front_and_back: GL draws only the clear colour.
        setup.scene = Scene {
            objects: Vec::new(),
            ..setup.scene
        };
    }
    setup.options.threads = args.threads;
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let frames = args.frames.unwrap_or(gl.frames) as usize;
    let tris = setup.scene.triangle_count();
    let vertices: usize = setup
        .scene
        .objects
        .iter()
        .map(|o| o.mesh.positions.len())
        .sum();
    let lights = gl.lights.iter().filter(|l| l.enabled).count();
    let (shade, cull) = (gl.shade.keyword(), gl.cull.keyword());
    let (w, h) = (setup.options.width, setup.options.height);

    // The image of the last frame (the warm-up frame when no frame is
    // timed), resolved after its time is taken.
    let want_png = args.out.is_some();
    let mut image = None;
    let mut frame = FrameRenderer::new().with_avx512(!args.no_avx512);
    let t = Instant::now();
    let target = frame
        .render(&setup.scene, &setup.camera, &setup.options)
        .map_err(|e| e.to_string())?;
    let warm_ms = ms_since(t);
    if want_png && frames == 0 {
        image = Some(lumen_render::resolve(
            target,
            setup.options.ssaa,
            setup.options.encoding,
        ));
    }
    let mut times = Vec::with_capacity(frames);
    let (mut frame_allocs, mut frame_bytes) = (0u64, 0u64);
    for i in 0..frames {
        let before = allocated();
        let t = Instant::now();
        let target = frame
            .render(&setup.scene, &setup.camera, &setup.options)
            .map_err(|e| e.to_string())?;
        let target = std::hint::black_box(target);
        times.push(ms_since(t));
        let after = allocated();
        frame_allocs = frame_allocs.max(after.0 - before.0);
        frame_bytes = frame_bytes.max(after.1 - before.1);
        if want_png && i + 1 == frames {
            image = Some(lumen_render::resolve(
                target,
                setup.options.ssaa,
                setup.options.encoding,
            ));
        }
    }
    let stats = frame.stats();
    let (median, min, mean, max) = summary(&times);
    let tri_per_s = if frames > 0 {
        tris as f64 / (median * 1e-3)
    } else {
        0.0
    };
    if !args.quiet {
        println!("renderer: lumen (FrameRenderer, {threads} thread(s))");
        println!(
            "image: {w}x{h}  triangles: {tris}  vertices: {vertices}  shade: {shade}  \
             lights: {lights}  cull: {cull}"
        );
        println!("mesh_load_ms: {load_ms:.1}  warmup_ms: {warm_ms:.2}");
        println!(
            "last frame: culled {}  outside {}  empty {}  drawn {}  clipped {}  pixels_shaded {}",
            stats.culled,
            stats.outside,
            stats.empty,
            stats.drawn,
            stats.clipped,
            stats.pixels_shaded
        );
        if frames > 0 {
            println!(
                "frames: {frames}  median_ms: {median:.3}  min_ms: {min:.3}  mean_ms: {mean:.3}  \
                 max_ms: {max:.3}"
            );
            println!(
                "triangles_per_s (median): {tri_per_s:.4e}  (min-frame: {:.4e})",
                tris as f64 / (min * 1e-3)
            );
        }
    }
    // The kernels a default renderer picks on this CPU (as the timed one).
    let probe = lumen_render::raster::Renderer::with_threads(1).with_avx512(!args.no_avx512);
    let simd = match (probe.simd(), probe.avx512()) {
        (true, true) => "avx512",
        (true, false) => "avx2",
        _ => "portable",
    };
    println!(
        "RESULT renderer=\"lumen\" w={w} h={h} tris={tris} shade={shade} lights={lights} \
         cull={cull} threads={threads} frames={frames} median_ms={median:.3} min_ms={min:.3} \
         mean_ms={mean:.3} max_ms={max:.3} tri_per_s={tri_per_s:.4e} simd={simd} \
         allocs_per_frame={frame_allocs} alloc_bytes_per_frame={frame_bytes}"
    );
    if let (Some(out), Some(image)) = (&args.out, image) {
        let rgb = image::DynamicImage::ImageRgba8(image).into_rgb8();
        rgb.save(out)
            .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse_args(&argv) {
        Ok(a) => a,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("glref_frame: {e}");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("glref_frame: {e}");
            ExitCode::FAILURE
        }
    }
}
