//! `render`: composes the camera, the scene's objects and lights and the
//! options into draw calls of `lumen-shade`, and resolves supersampling.

use image::RgbaImage;
use lumen_math::budget::{Budget, BudgetError};
use lumen_math::{Color, quantize};
use lumen_raster::{
    Clear, CullMode, DepthFunc, DrawStats, RasterError, RasterState, Renderer, Target,
};
use lumen_shade::{
    AlphaMode, DebugView, DrawCall, Encoding, PbrDraw, ShadeCache, Shading, draw_pbr, draw_with,
};

use crate::{Camera, Culling, MAX_SIZE, MaterialModel, Object, RenderMethod, RenderOptions, Scene};

/// Why a scene could not be rendered.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The output size is zero or above [`MAX_SIZE`] on a side.
    #[error("invalid output size {width}x{height}: each side must be 1 to {MAX_SIZE} pixels")]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// The supersampling factor is outside 1 to 4.
    #[error("invalid supersampling factor {0}: it must be 1 to 4")]
    InvalidSsaa(u32),
    /// The rasterizer refused the target.
    #[error(transparent)]
    Raster(#[from] RasterError),
    /// The traced renderer's depth is above [`MAX_DEPTH`](crate::MAX_DEPTH).
    #[error("invalid recursion depth {0}: it must be 0 to {max}", max = crate::MAX_DEPTH)]
    InvalidDepth(u32),
    /// The ray tracer refused the scene (its BVH would be too large).
    #[error(transparent)]
    Trace(lumen_trace::BuildError),
    /// The render's buffers do not fit in the memory budget.
    #[error(transparent)]
    Memory(#[from] BudgetError),
    /// The traced image needs more rays than
    /// [`lumen_trace::whitted::MAX_FRAME_RAYS`] (a ray tree that the path
    /// weight does not prune, at a large size).
    #[error(transparent)]
    TooManyRays(lumen_trace::whitted::TooManyRays),
    /// The system refused memory the budget allowed (an address-space
    /// limit, an overcommitted machine).
    #[error(
        "could not allocate {} for {what}: the system refused it",
        lumen_math::budget::human(*bytes)
    )]
    OutOfMemory {
        /// What needed it.
        what: String,
        /// How many bytes.
        bytes: u64,
    },
    /// The triangles would cover the frame more often than
    /// [`RenderOptions::max_overdraw`] allows (their screen boxes, counted
    /// by the rasterizer after setup and before drawing a pixel).
    #[error(
        "the triangles would cover the frame more than {max} times over (at least {overdraw:.0}, counted from their screen boxes before drawing); raise the limit with --max-overdraw (RenderOptions::max_overdraw)"
    )]
    Overdraw {
        /// The depth complexity counted so far (a lower bound of the
        /// whole: counting stops at the draw that passes the limit).
        overdraw: f64,
        /// The limit.
        max: f32,
    },
}

/// Counts a render's buffers against `budget` before any is allocated:
/// the supersampled colour and depth target (8 bytes a sample), the
/// resolved image (4 bytes a pixel), and the largest object's vertex stage
/// (96 bytes a vertex) and binned triangles (64 bytes each), which the
/// frame renderer reuses from object to object. A traced render
/// ([`RenderMethod::Trace`]) also counts its copy of every instance's
/// triangles in eye space ([`TRACED_BYTES_PER_TRIANGLE`]), the BVH over them
/// at its building peak ([`lumen_trace::Bvh::estimate_bytes`]) and a colour
/// a pixel.
///
/// # Errors
/// [`Error::Memory`] naming the buffer that does not fit.
pub fn charge_render(scene: &Scene, options: &RenderOptions, budget: &Budget) -> Result<(), Error> {
    if options.renderer == RenderMethod::Trace {
        let triangles = scene.triangle_count();
        budget.charge_items(
            format!("the tracer's copy of {triangles} triangles"),
            triangles as u64,
            TRACED_BYTES_PER_TRIANGLE,
        )?;
        budget.charge(
            format!("the BVH over {triangles} triangles"),
            lumen_trace::Bvh::estimate_bytes(triangles),
        )?;
        let s = u64::from(options.ssaa.clamp(1, 4));
        let (w, h) = (u64::from(options.width) * s, u64::from(options.height) * s);
        budget.charge_items(
            format!("the traced {w}x{h} colours"),
            w * h,
            std::mem::size_of::<Color>() as u64,
        )?;
    }
    let (w, h) = (u64::from(options.width), u64::from(options.height));
    let s = u64::from(options.ssaa.clamp(1, 4));
    let (iw, ih) = (w * s, h * s);
    budget.charge_items(format!("the {iw}x{ih} colour and depth target"), iw * ih, 8)?;
    budget.charge_items(format!("the {w}x{h} output image"), w * h, 4)?;
    let vertices = scene
        .objects
        .iter()
        .map(|o| o.mesh.vertex_count())
        .max()
        .unwrap_or(0);
    let triangles = scene
        .objects
        .iter()
        .map(|o| o.mesh.triangle_count())
        .max()
        .unwrap_or(0);
    budget.charge_items(
        format!("the vertex stage of {vertices} vertices"),
        vertices as u64,
        96,
    )?;
    budget.charge_items(
        format!("binning {triangles} triangles"),
        triangles as u64,
        64,
    )?;
    Ok(())
}

/// What a traced render holds for each triangle of each instance besides
/// the BVH: its eye-space corners and shading normals (36 bytes each) and
/// its surface index (4 bytes), 76 bytes.
pub const TRACED_BYTES_PER_TRIANGLE: u64 = 76;

/// [`render`] with its buffers counted against `budget` first
/// ([`charge_render`]), which the loader of the scene may share.
///
/// # Errors
/// As [`render`], and [`Error::Memory`].
pub fn render_with_budget(
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    budget: &Budget,
) -> Result<RgbaImage, Error> {
    charge_render(scene, options, budget)?;
    render(scene, camera, options)
}

/// A reusable frame renderer: keeps the rasterizer's buffers, thread pool
/// and colour and depth buffers between frames (for animations and
/// benchmarks).
#[derive(Debug, Default)]
pub struct FrameRenderer {
    renderer: Option<(Option<usize>, Renderer)>,
    target: Option<Target>,
    /// The vertex stage's buffers, reused by every draw.
    cache: ShadeCache,
    stats: DrawStats,
    /// The rasterizer's AVX-512 kernels are not to be used (see
    /// [`FrameRenderer::with_avx512`]).
    no_avx512: bool,
}

impl FrameRenderer {
    /// A frame renderer with no buffers yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// This frame renderer with the rasterizer's AVX-512 kernels allowed
    /// (`true`, the default: used where the CPU has AVX-512F) or not
    /// (`false`: AVX2 only), as [`Renderer::with_avx512`]. The pixels are
    /// the same bits either way; this shows the AVX2 figure on an AVX-512
    /// machine.
    #[must_use]
    pub fn with_avx512(mut self, allowed: bool) -> Self {
        self.no_avx512 = !allowed;
        self.renderer = None;
        self
    }

    /// The statistics of the last frame, summed over its draw calls.
    #[must_use]
    pub fn stats(&self) -> DrawStats {
        self.stats
    }

    /// Renders one frame at `options.ssaa` times the output size and returns
    /// the internal target (not yet downsampled; see [`resolve`]).
    ///
    /// # Errors
    /// [`Error::InvalidSize`], [`Error::InvalidSsaa`], or the rasterizer's
    /// refusal of the target, all before anything is allocated.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        options: &RenderOptions,
    ) -> Result<&Target, Error> {
        self.render_with_progress(scene, camera, options, &|_, _| {})
    }

    /// [`FrameRenderer::render`], calling `progress(done, total)` as the
    /// traced renderer finishes rows (the rasterizer calls it once, at the
    /// end).
    ///
    /// # Errors
    /// As [`FrameRenderer::render`], and [`Error::InvalidDepth`] or
    /// [`Error::Trace`] for the traced renderer, before anything is
    /// allocated.
    pub fn render_with_progress(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        options: &RenderOptions,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<&Target, Error> {
        let (w, h) = (options.width, options.height);
        if w == 0 || h == 0 || w > MAX_SIZE || h > MAX_SIZE {
            return Err(Error::InvalidSize {
                width: w,
                height: h,
            });
        }
        if !(1..=4).contains(&options.ssaa) {
            return Err(Error::InvalidSsaa(options.ssaa));
        }
        if options.renderer == RenderMethod::Trace && options.depth > crate::MAX_DEPTH {
            return Err(Error::InvalidDepth(options.depth));
        }
        let (iw, ih) = (w * options.ssaa, h * options.ssaa);
        let target = match self.target.take() {
            Some(t) if t.width() == iw && t.height() == ih => t,
            _ => Target::new(iw, ih)?,
        };
        let target = self.target.insert(target);
        if options.renderer == RenderMethod::Trace {
            crate::traced::trace_into(
                scene,
                camera,
                options,
                (iw, ih),
                target.color_mut(),
                progress,
            )?;
            self.stats = DrawStats::default();
            return Ok(target);
        }
        let renderer = match &mut self.renderer {
            Some((threads, r)) if *threads == options.threads => r,
            slot => {
                let r = match options.threads {
                    None => Renderer::new(),
                    Some(n) => Renderer::with_threads(n.max(1)),
                }
                .with_avx512(!self.no_avx512);
                &mut slot.insert((options.threads, r)).1
            }
        };
        // The first draw clears the target in its band tasks (each band's
        // rows are cleared just before they are drawn, on all threads).
        renderer.clear_before_next_draw(Clear {
            rgba: encode_rgba(scene.background, options.encoding),
            depth: 1.0,
        });
        let projection = camera.projection.matrix(w as f32 / h as f32);
        let mut stats = DrawStats::default();
        // Only the depth view needs the scene's depth range (a pass over
        // every vertex).
        let depth_range = match options.shading {
            Shading::Debug(DebugView::Depth) => depth_range(scene, camera),
            _ => None,
        };
        // Opaque and masked objects in order, then blended ones back to
        // front by the eye-space depth of their bounds' centre.
        let mut blended: Vec<(f32, &Object)> = scene
            .objects
            .iter()
            .filter(|o| o.alpha_mode == AlphaMode::Blend)
            .map(|o| {
                let z = o.world_bounds().map_or(0.0, |(lo, hi)| {
                    camera.view.transform_point3((lo + hi) * 0.5).z
                });
                (z, o)
            })
            .collect();
        blended.sort_by(|a, b| a.0.total_cmp(&b.0));
        let opaque = scene
            .objects
            .iter()
            .filter(|o| o.alpha_mode != AlphaMode::Blend);
        // The fill cap (`max_overdraw` times the target's samples): each
        // draw's set-up triangles' boxes are counted before it rasterizes
        // (`Renderer::with_max_fill`), so a scene over the cap costs its
        // vertex and setup work only, and nothing per frame is spent on the
        // estimate when it is under.
        let frame_samples = f64::from(target.width()) * f64::from(target.height());
        let fill_cap = options
            .max_overdraw
            .is_finite()
            .then(|| (f64::from(options.max_overdraw.max(0.0)) * frame_samples) as u64);
        let mut filled = 0u64;
        for object in opaque.chain(blended.into_iter().map(|(_, o)| o)) {
            renderer.set_max_fill(fill_cap.map(|c| c.saturating_sub(filled)));
            let mut raster = RasterState::default();
            raster.cull = cull_mode(options.culling, object);
            raster.front_face = object.front_face;
            raster.depth_func = DepthFunc::Less;
            raster.depth_write = object.alpha_mode != AlphaMode::Blend;
            let call = DrawCall::new(&object.mesh, &object.materials)
                .with_matrices(object.transform, camera.view, projection)
                .with_texture(object.texture.as_deref())
                .with_lights(&scene.lights)
                .with_camera_lights(&scene.camera_lights)
                .with_light_model(&options.light_model)
                .with_shading(options.shading)
                .with_space(options.lighting_space)
                .with_encoding(options.encoding)
                .with_alpha_mode(object.alpha_mode)
                .with_depth_range(depth_range)
                .with_raster(raster)
                .with_matrix_arithmetic(options.matrix_arithmetic)
                .with_normalize(options.normalize);
            let pbr = match (&object.pbr, options.material_model, options.shading) {
                (Some(p), MaterialModel::Pbr, Shading::Phong) => Some(PbrDraw {
                    surface: &p.surface,
                    vertices: &p.vertices,
                    exposure: options.exposure,
                }),
                _ => None,
            };
            let s = match pbr {
                Some(p) => draw_pbr(renderer, target, &call, &p, &mut self.cache),
                None => draw_with(renderer, target, &call, &mut self.cache),
            };
            stats.accumulate(&s);
            filled = filled.saturating_add(s.boxed_pixels);
            if s.refused_fill > 0 {
                renderer.set_max_fill(None);
                self.stats = stats;
                return Err(Error::Overdraw {
                    overdraw: filled as f64 / frame_samples.max(1.0),
                    max: options.max_overdraw,
                });
            }
        }
        renderer.set_max_fill(None);
        renderer.finish_clear(target);
        self.stats = stats;
        progress(1, 1);
        Ok(target)
    }
}

/// The eye-space distances of the nearest and farthest corner of the
/// scene's bounds (for the depth view), never closer than 0.
fn depth_range(scene: &Scene, camera: &Camera) -> Option<(f32, f32)> {
    let (lo, hi) = scene.bounds()?;
    let mut range = (f32::INFINITY, f32::NEG_INFINITY);
    for i in 0..8 {
        let corner = lumen_math::Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let d = -camera.view.transform_point3(corner).z;
        range = (range.0.min(d), range.1.max(d));
    }
    Some((range.0.max(0.0), range.1.max(0.0)))
}

fn cull_mode(culling: Culling, object: &Object) -> CullMode {
    match culling {
        Culling::PerObject if object.double_sided => CullMode::None,
        Culling::PerObject => CullMode::Back,
        Culling::None => CullMode::None,
        Culling::Back => CullMode::Back,
        Culling::Front => CullMode::Front,
    }
}

fn encode_rgba(c: Color, encoding: Encoding) -> [u8; 4] {
    let c = c.map(|v| encoding.encode(v));
    let [r, g, b] = c.to_rgb8();
    [r, g, b, 255]
}

/// Renders `scene` as seen by `camera` and returns the image (row 0 at the
/// top).
///
/// With `options.ssaa = s > 1` the scene is rendered at `s` times the size
/// per axis and each output pixel is the mean of its `s x s` samples,
/// averaged in linear light (sRGB samples are decoded first).
///
/// # Errors
/// See [`FrameRenderer::render`].
pub fn render(scene: &Scene, camera: &Camera, options: &RenderOptions) -> Result<RgbaImage, Error> {
    render_with_progress(scene, camera, options, &|_, _| {})
}

/// [`render`], calling `progress(done, total)` while it works (rows of the
/// traced renderer; once at the end for the rasterizer).
///
/// # Errors
/// See [`FrameRenderer::render_with_progress`].
pub fn render_with_progress(
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RgbaImage, Error> {
    let mut frame = FrameRenderer::new();
    let target = frame.render_with_progress(scene, camera, options, progress)?;
    try_resolve(target, options.ssaa, options.encoding)
}

/// Box-filters a target rendered at `ssaa` times the output size down to the
/// output image, averaging in linear light.
///
/// Aborts when the system cannot give the image's memory; [`try_resolve`]
/// is the fallible form.
#[must_use]
pub fn resolve(target: &Target, ssaa: u32, encoding: Encoding) -> RgbaImage {
    let s = ssaa.max(1);
    let (w, h) = (target.width() / s, target.height() / s);
    try_resolve(target, ssaa, encoding).unwrap_or_else(|_| RgbaImage::new(w, h))
}

/// [`resolve`] with the output image allocated fallibly
/// (`try_reserve_exact`): when the system refuses its `4 w h` bytes (a
/// 16384 x 16384 render under an address-space limit) the result is a
/// [`Error::OutOfMemory`] naming the image, never an abort.
///
/// # Errors
/// [`Error::OutOfMemory`] when the image's memory cannot be had.
pub fn try_resolve(target: &Target, ssaa: u32, encoding: Encoding) -> Result<RgbaImage, Error> {
    let s = ssaa.max(1);
    let (w, h) = (target.width() / s, target.height() / s);
    let bytes = 4 * w as usize * h as usize;
    let refused = || Error::OutOfMemory {
        what: format!("the {w}x{h} output image"),
        bytes: bytes as u64,
    };
    let mut raw: Vec<u8> = Vec::new();
    raw.try_reserve_exact(bytes).map_err(|_| refused())?;
    if s == 1 {
        raw.extend_from_slice(&target.color_bytes()[..bytes]);
        return RgbaImage::from_raw(w, h, raw).ok_or_else(refused);
    }
    raw.resize(bytes, 0);
    let mut out = RgbaImage::from_raw(w, h, raw).ok_or_else(refused)?;
    // The decoded value of each stored byte.
    let decode: Vec<f32> = (0..=255u8)
        .map(|v| encoding.decode(f32::from(v) / 255.0))
        .collect();
    let decode = |v: u8| decode[v as usize];
    let encode = |v: f32| quantize(encoding.encode(v));
    let color = target.color();
    let tw = target.width() as usize;
    let n = (s * s) as f32;
    for (x, y, px) in out.enumerate_pixels_mut() {
        let mut acc = [0.0f32; 4];
        for dy in 0..s {
            for dx in 0..s {
                let c = color[(y * s + dy) as usize * tw + (x * s + dx) as usize];
                for k in 0..3 {
                    acc[k] += decode(c[k]);
                }
                acc[3] += f32::from(c[3]) / 255.0;
            }
        }
        *px = image::Rgba([
            encode(acc[0] / n),
            encode(acc[1] / n),
            encode(acc[2] / n),
            quantize(acc[3] / n),
        ]);
    }
    Ok(out)
}
