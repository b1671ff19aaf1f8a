//! Ray-casting timing of lumen-trace on a glref scene, the counterpart of
//! `shared/traceref` (Embree 3), for `benches/vs-embree.sh`.
//!
//! ```text
//! cargo run --release --example trace_frame -- \
//!     [-D "key values"]... [--threads N] [--frames N] [--builds N] [-q] SCENE MESH [OUT.png|-]
//! ```
//!
//! Same rays as traceref (see its README, "Ray generation (exact)"): pixel
//! `(x, r)`, GL row `y = H - 1 - r`, `u = (2x + 1) / W - 1`,
//! `v = (2y + 1) / H - 1`; with `C = V^-1` in `f64`, perspective
//! `org = float(C (0,0,0,1))`, `dir = float((d0 + v dy) + u dx)` on
//! `[near, far]` (dir not normalised), ortho likewise. The mesh is moved
//! to world space by the affine part of `model` in `f64`, rounded to `f32`;
//! the BVH is built over it ([`lumen_trace::Bvh::build`], timed over
//! `--builds` builds, default 5, median). Then 1 warm-up and N frames: a
//! primary pass (generation, closest hit, store of t and triangle) and a
//! shadow pass (hit point `org + t dir` in `f32`, one any-hit ray towards
//! light 0 on `[eps, dist]`, `eps = 1e-4 x` the world box diagonal, for
//! every hit, the store of the flag), each timed on its own. Work is split
//! into 8x8 tiles, in row-major order, shared dynamically by rayon on N
//! threads; each tile is traced as 8 packets of 4x2 rays
//! ([`lumen_trace::Bvh::closest_hit8`], [`lumen_trace::Bvh::any_hit8`],
//! lane `k` = pixel `(k mod 4, k div 4)`, as traceref's `rtcIntersect8`).
//!
//! Output: `RESULT renderer="lumen-trace" w= h= tris= build_ms= primary_ms=
//! primary_mrays= shadow_ms= shadow_mrays= threads= frames= build_min_ms=
//! primary_min_ms= shadow_min_ms= hits= occluded= simd=` (Mrays/s = rays /
//! median ms / 1000; primary rays = W H, shadow rays = hits). OUT is
//! traceref's `primid` image: `v = triangle + 1`, R = v & 255, G = v >> 8
//! & 255, B = v >> 16, black = no hit.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use glam::{DMat4, DVec3, DVec4, Vec3};
use lumen_suite::glscene::{GlProjection, GlScene, load_mesh};
use lumen_trace::{Bvh, Ray};
use rayon::prelude::*;

struct Args {
    overrides: Vec<String>,
    threads: usize,
    frames: Option<u32>,
    builds: usize,
    quiet: bool,
    scene: PathBuf,
    mesh: PathBuf,
    out: Option<PathBuf>,
}

const USAGE: &str = "usage: trace_frame [-D \"key values\"]... [--threads N] [--frames N] [--builds N] [-q] \
                     SCENE MESH [OUT.png|-]";

fn parse_args(argv: &[String]) -> Result<Args, String> {
    let mut a = Args {
        overrides: Vec::new(),
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        frames: None,
        builds: 5,
        quiet: false,
        scene: PathBuf::new(),
        mesh: PathBuf::new(),
        out: None,
    };
    let mut positional = Vec::new();
    let mut it = argv.iter();
    while let Some(s) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{name} needs a value"))
        };
        let count = |name: &str, v: String| {
            v.parse::<usize>()
                .map_err(|_| format!("{name}: bad count '{v}'"))
        };
        match s.as_str() {
            "-D" => a.overrides.push(value("-D")?),
            "--threads" => a.threads = count("--threads", value("--threads")?)?.max(1),
            "--frames" => a.frames = Some(count("--frames", value("--frames")?)? as u32),
            "--builds" => a.builds = count("--builds", value("--builds")?)?.max(1),
            "-q" => a.quiet = true,
            "-h" | "--help" => return Err(String::new()),
            s if s.starts_with('-') && s != "-" => return Err(format!("unknown option '{s}'")),
            _ => positional.push(PathBuf::from(s)),
        }
    }
    let mut p = positional.into_iter();
    let (Some(scene), Some(mesh)) = (p.next(), p.next()) else {
        return Err("SCENE and MESH are required".to_owned());
    };
    a.scene = scene;
    a.mesh = mesh;
    a.out = p.next().filter(|p| p.as_os_str() != "-");
    Ok(a)
}

fn median(t: &[f64]) -> (f64, f64) {
    if t.is_empty() {
        return (0.0, 0.0);
    }
    let mut t = t.to_vec();
    t.sort_by(f64::total_cmp);
    let n = t.len();
    let m = if n % 2 == 1 {
        t[n / 2]
    } else {
        0.5 * (t[n / 2 - 1] + t[n / 2])
    };
    (m, t[0])
}

fn rows(m: &[f64; 16]) -> DMat4 {
    DMat4::from_cols_array(m).transpose()
}

/// Per-row ray generator: `(origin, direction, t_near, t_far)` for pixel x.
struct Camera {
    w: u32,
    h: u32,
    perspective: bool,
    o0: DVec3,
    d0: DVec3,
    dx: DVec3,
    dy: DVec3,
    ox: DVec3,
    oy: DVec3,
    near: f32,
    far: f32,
}

impl Camera {
    fn new(gl: &GlScene) -> Result<Self, String> {
        let c = rows(&gl.view_matrix()).inverse();
        let v4 = |x: f64, y: f64, z: f64, w: f64| (c * DVec4::new(x, y, z, w)).truncate();
        let (w, h) = gl.size;
        let d0 = v4(0.0, 0.0, -1.0, 0.0);
        match gl.projection {
            GlProjection::Perspective {
                fovy_deg,
                aspect,
                near,
                far,
            } => {
                let a = if aspect > 0.0 {
                    aspect
                } else {
                    f64::from(w) / f64::from(h)
                };
                let f = 1.0 / (fovy_deg * std::f64::consts::PI / 360.0).tan();
                Ok(Self {
                    w,
                    h,
                    perspective: true,
                    o0: v4(0.0, 0.0, 0.0, 1.0),
                    d0,
                    dx: v4(a / f, 0.0, 0.0, 0.0),
                    dy: v4(0.0, 1.0 / f, 0.0, 0.0),
                    ox: DVec3::ZERO,
                    oy: DVec3::ZERO,
                    near: near as f32,
                    far: far as f32,
                })
            }
            GlProjection::Ortho([l, r, b, t, n, f]) => Ok(Self {
                w,
                h,
                perspective: false,
                o0: v4((r + l) / 2.0, (t + b) / 2.0, -n, 1.0),
                d0,
                dx: DVec3::ZERO,
                dy: DVec3::ZERO,
                ox: v4((r - l) / 2.0, 0.0, 0.0, 0.0),
                oy: v4(0.0, (t - b) / 2.0, 0.0, 0.0),
                near: 0.0,
                far: (f - n) as f32,
            }),
            GlProjection::Matrix(_) => {
                Err("projection (raw matrix) is not supported, as in traceref".into())
            }
        }
    }

    /// The per-frame tables of [`Rays`].
    fn tables(&self) -> Rays {
        let us = (0..self.w)
            .map(|x| (2.0 * f64::from(x) + 1.0) / f64::from(self.w) - 1.0)
            .collect();
        let rows = (0..self.h)
            .map(|row| {
                let y = f64::from(self.h - 1 - row);
                let v = (2.0 * y + 1.0) / f64::from(self.h) - 1.0;
                if self.perspective {
                    self.d0 + v * self.dy
                } else {
                    self.o0 + v * self.oy
                }
            })
            .collect();
        Rays {
            us,
            rows,
            perspective: self.perspective,
            o: self.o0.as_vec3(),
            d: self.d0.as_vec3(),
            step: if self.perspective { self.dx } else { self.ox },
            near: self.near,
            far: self.far,
        }
    }
}

/// The rays of [`Camera`], with traceref's brackets: `u` per column and
/// the bracket `d0 + v dy` (ortho: `o0 + v oy`) per row, made once per frame
/// (inside the timed pass, as traceref makes its row brackets); then
/// `dir = float(bracket + u dx)`, the same `f64` operations as computing
/// each pixel's ray alone.
struct Rays {
    us: Vec<f64>,
    rows: Vec<DVec3>,
    perspective: bool,
    o: Vec3,
    d: Vec3,
    step: DVec3,
    near: f32,
    far: f32,
}

impl Rays {
    /// The ray of the bracket `b` (of the pixel's row) and the column's
    /// `u`; `P`: the camera is perspective.
    #[inline(always)]
    fn ray_of<const P: bool>(&self, b: DVec3, u: f64) -> Ray {
        let b = (b + u * self.step).as_vec3();
        if P {
            Ray::new(self.o, b).with_range(self.near, self.far)
        } else {
            Ray::new(b, self.d).with_range(self.near, self.far)
        }
    }

    #[inline]
    fn ray(&self, x: u32, row: u32) -> Ray {
        let (b, u) = (self.rows[row as usize], self.us[x as usize]);
        if self.perspective {
            self.ray_of::<true>(b, u)
        } else {
            self.ray_of::<false>(b, u)
        }
    }

    /// The 4x2 packet at `(px, py)`: lane `k` = pixel `(px + k mod 4,
    /// py + k div 4)`, each ray [`Rays::ray`]'s; lanes outside the image
    /// (not in the returned mask) repeat pixel `first`.
    #[inline(always)]
    fn packet(
        &self,
        (px, py): (u32, u32),
        (w, h): (u32, u32),
        first: (u32, u32),
    ) -> ([Ray; 8], u32) {
        if px + 4 <= w && py + 2 <= h {
            let (x, y) = (px as usize, py as usize);
            let (us, rows) = (&self.us[x..x + 4], &self.rows[y..y + 2]);
            let rays = if self.perspective {
                core::array::from_fn(|k| self.ray_of::<true>(rows[k / 4], us[k % 4]))
            } else {
                core::array::from_fn(|k| self.ray_of::<false>(rows[k / 4], us[k % 4]))
            };
            return (rays, 0xff);
        }
        let mut rays = [self.ray(first.0, first.1); 8];
        let mut inside = 0;
        for (k, ray) in rays.iter_mut().enumerate() {
            let (x, y) = (px + k as u32 % 4, py + k as u32 / 4);
            if x < w && y < h {
                inside |= 1 << k;
                *ray = self.ray(x, y);
            }
        }
        (rays, inside)
    }
}

const TILE: u32 = 8;

/// The 8 packets of 4x2 pixels of the tile at `(bx, by)`, lane `k` =
/// pixel `(k mod 4, k div 4)`, as traceref's rtcIntersect8; lanes outside
/// the image repeat the tile's first pixel and are not stored.
#[inline(never)]
fn primary_tile(
    bvh: &Bvh,
    rays_of: &Rays,
    size: (u32, u32),
    (bx, by): (u32, u32),
    out: &mut [(f32, u32); 64],
) {
    for p in 0..8u32 {
        let (px, py) = (bx + (p % 2) * 4, by + (p / 2) * 2);
        let (rays, inside) = rays_of.packet((px, py), size, (bx, by));
        let hits = bvh.closest_hit8(&rays);
        let base = ((py - by) * TILE + px - bx) as usize;
        let rows = &mut out[base..base + TILE as usize + 4];
        for (k, hit) in hits.iter().enumerate() {
            if inside & (1 << k) != 0 {
                rows[(k / 4) * TILE as usize + k % 4] = match hit {
                    Some(hit) => (hit.t, hit.prim),
                    None => (f32::NAN, u32::MAX),
                };
            }
        }
    }
}

/// Light 0 and the shadow rays' `t_min`.
struct Shadow {
    light: [f32; 4],
    dir: Vec3,
    eps: f32,
}

impl Shadow {
    /// The shadow ray from the hit at `t` on `primary`; `D`: light 0 is
    /// distant (`w = 0`).
    #[inline(always)]
    fn ray<const D: bool>(&self, primary: &Ray, t: f32) -> Ray {
        let p = primary.origin + t * primary.direction;
        let (d, t_far) = if D {
            (self.dir, f32::INFINITY)
        } else {
            let d = Vec3::new(self.light[0], self.light[1], self.light[2]) - p;
            (d.normalize(), d.length())
        };
        Ray::new(p, d).with_range(self.eps, t_far)
    }

    /// The shadow rays of a packet: lane `k` from `primary[src[k]]` and
    /// its hit at `t[src[k]]`.
    #[inline(always)]
    fn packet(&self, primary: &[Ray; 8], t: &[f32; 8], src: &[usize; 8]) -> [Ray; 8] {
        let mut rays = *primary;
        if self.light[3] == 0.0 {
            for (ray, &s) in rays.iter_mut().zip(src) {
                *ray = self.ray::<true>(&primary[s & 7], t[s & 7]);
            }
        } else {
            for (ray, &s) in rays.iter_mut().zip(src) {
                *ray = self.ray::<false>(&primary[s & 7], t[s & 7]);
            }
        }
        rays
    }
}

/// The same 4x2 packets of the tile with only the lanes that hit; the
/// others repeat a lane that hit and are not stored (a packet without a
/// hit is skipped).
#[inline(never)]
fn shadow_tile(
    bvh: &Bvh,
    rays_of: &Rays,
    shadow: &Shadow,
    size: (u32, u32),
    (bx, by): (u32, u32),
    hit: &[(f32, u32); 64],
    occ: &mut [bool; 64],
) {
    for p in 0..8u32 {
        let (px, py) = (bx + (p % 2) * 4, by + (p / 2) * 2);
        let base = ((py - by) * TILE + px - bx) as usize;
        let hit = &hit[base..base + TILE as usize + 4];
        let occ = &mut occ[base..base + TILE as usize + 4];
        let slot = |k: usize| (k / 4) * TILE as usize + k % 4;
        let t: [f32; 8] = core::array::from_fn(|k| hit[slot(k)].0);
        let inside = if px + 4 <= size.0 && py + 2 <= size.1 {
            0xff
        } else {
            (0..8u32).fold(0, |m, k| {
                m | (u32::from(px + k % 4 < size.0 && py + k / 4 < size.1) << k)
            })
        };
        let mut lit = 0u32;
        for (k, t) in t.iter().enumerate() {
            lit |= u32::from(!t.is_nan()) << k;
        }
        lit &= inside;
        if lit == 0 {
            for k in 0..8 {
                if inside & (1 << k) != 0 {
                    occ[slot(k)] = false;
                }
            }
            continue;
        }
        let (primary, _) = rays_of.packet((px, py), size, (bx, by));
        let first = lit.trailing_zeros() as usize;
        let mut src = [first; 8];
        for (k, s) in src.iter_mut().enumerate() {
            if lit & (1 << k) != 0 {
                *s = k;
            }
        }
        let rays = shadow.packet(&primary, &t, &src);
        let mask = u32::from(bvh.any_hit8(&rays));
        for k in 0..8 {
            if inside & (1 << k) != 0 {
                occ[slot(k)] = lit & mask & (1 << k) != 0;
            }
        }
    }
}

fn run(args: &Args) -> Result<(), String> {
    let overrides: Vec<&str> = args.overrides.iter().map(String::as_str).collect();
    let gl = GlScene::load(&args.scene, &overrides).map_err(|e| e.to_string())?;
    let mesh = load_mesh(&args.mesh).map_err(|e| e.to_string())?;
    let model = rows(&gl.model);
    let world: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| model.transform_point3(p.as_dvec3()).as_vec3())
        .collect();
    let tris: Vec<[Vec3; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            [
                world[t[0] as usize],
                world[t[1] as usize],
                world[t[2] as usize],
            ]
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .map_err(|e| e.to_string())?;
    let mut build_ms = Vec::new();
    let mut bvh = None;
    for _ in 0..args.builds {
        let t = Instant::now();
        let b = pool
            .install(|| Bvh::build(&tris))
            .map_err(|e| e.to_string())?;
        build_ms.push(t.elapsed().as_secs_f64() * 1e3);
        bvh = Some(b);
    }
    let bvh = bvh.ok_or("no build")?;
    let (lo, hi) = bvh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
    let eps = 1e-4 * (hi - lo).length();
    let cam = Camera::new(&gl)?;
    let (w, h) = (cam.w, cam.h);
    let light = gl.lights[0].position;
    let light = if gl.lightspace_eye {
        let c = rows(&gl.view_matrix()).inverse();
        let p = c * DVec4::new(
            f64::from(light[0]),
            f64::from(light[1]),
            f64::from(light[2]),
            f64::from(light[3]),
        );
        [p.x as f32, p.y as f32, p.z as f32, light[3]]
    } else {
        light
    };
    let tiles_x = w.div_ceil(TILE);
    let tiles = (tiles_x * h.div_ceil(TILE)) as usize;
    // Per tile: t (NaN = miss) and triangle, then the shadow flag.
    let mut hits: Vec<[(f32, u32); 64]> = vec![[(f32::NAN, u32::MAX); 64]; tiles];
    let mut occluded: Vec<[bool; 64]> = vec![[false; 64]; tiles];
    let frames = args.frames.unwrap_or(gl.frames) as usize;
    let (mut prim_ms, mut shad_ms) = (Vec::new(), Vec::new());
    let shadow = Shadow {
        light,
        // Light 0's direction for w = 0 (traceref normalises it once too).
        dir: Vec3::new(light[0], light[1], light[2]).normalize(),
        eps,
    };
    for frame in 0..=frames {
        let t = Instant::now();
        let rays_of = cam.tables();
        pool.install(|| {
            hits.par_iter_mut()
                .with_max_len(1)
                .enumerate()
                .for_each(|(i, out)| {
                    let (bx, by) = ((i as u32 % tiles_x) * TILE, (i as u32 / tiles_x) * TILE);
                    primary_tile(&bvh, &rays_of, (w, h), (bx, by), out);
                });
        });
        let pm = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let rays_of = cam.tables();
        pool.install(|| {
            occluded
                .par_iter_mut()
                .with_max_len(1)
                .zip(hits.par_iter())
                .enumerate()
                .for_each(|(i, (occ, hit))| {
                    let (bx, by) = ((i as u32 % tiles_x) * TILE, (i as u32 / tiles_x) * TILE);
                    shadow_tile(&bvh, &rays_of, &shadow, (w, h), (bx, by), hit, occ);
                });
        });
        let sm = t.elapsed().as_secs_f64() * 1e3;
        if frame > 0 {
            prim_ms.push(pm);
            shad_ms.push(sm);
        }
    }
    let n_hits = hits.iter().flatten().filter(|(t, _)| !t.is_nan()).count();
    let n_occ = occluded
        .iter()
        .zip(&hits)
        .flat_map(|(o, h)| o.iter().zip(h))
        .filter(|(o, h)| **o && !h.0.is_nan())
        .count();
    if let Some(out) = &args.out {
        let mut img = image::RgbImage::new(w, h);
        for (x, y, px) in img.enumerate_pixels_mut() {
            let i = ((y / TILE) * tiles_x + x / TILE) as usize;
            let (t, prim) = hits[i][((y % TILE) * TILE + x % TILE) as usize];
            let v = if t.is_nan() { 0 } else { prim + 1 };
            *px = image::Rgb([(v & 255) as u8, ((v >> 8) & 255) as u8, (v >> 16) as u8]);
        }
        img.save(out).map_err(|e| e.to_string())?;
    }
    let (bm, bmin) = median(&build_ms);
    let (pm, pmin) = median(&prim_ms);
    let (sm, smin) = median(&shad_ms);
    let rays = f64::from(w) * f64::from(h);
    let mr = |n: f64, ms: f64| if ms > 0.0 { n / ms / 1000.0 } else { 0.0 };
    if !args.quiet {
        println!(
            "lumen-trace: {} triangles, {} nodes, {:.1} MB",
            tris.len(),
            bvh.node_count(),
            bvh.memory_bytes() as f64 / 1e6
        );
    }
    println!(
        "RESULT renderer=\"lumen-trace\" w={w} h={h} tris={} build_ms={bm:.2} primary_ms={pm:.2} primary_mrays={:.2} \
         shadow_ms={sm:.2} shadow_mrays={:.2} threads={} frames={frames} build_min_ms={bmin:.2} primary_min_ms={pmin:.2} \
         shadow_min_ms={smin:.2} hits={n_hits} occluded={n_occ} simd={}",
        tris.len(),
        mr(rays, pm),
        mr(n_hits as f64, sm),
        args.threads,
        bvh.simd().name(),
    );
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    match parse_args(&argv).and_then(|a| run(&a)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_empty() => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("trace_frame: {e}\n{USAGE}");
            ExitCode::FAILURE
        }
    }
}
