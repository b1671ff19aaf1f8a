//! The draw calls: setup in parallel chunks, binning into 64x64 screen tiles,
//! and tiles rendered in parallel bands with no shared mutable state.

use crate::fragment::{FragmentShader, Vertex};
use crate::par::prelude::*;
use crate::raster::Band;
use crate::setup::{Edge, PreVertex, Setup, Viewport, prepare_vertices};
use crate::setup_pass::{Chunk, SetupInput, Tris, setup_range};
use crate::state::{DrawStats, RasterState};
use crate::target::Target;

pub use crate::setup_pass::TILE;

/// Triangles per setup chunk at least (smaller draws use fewer chunks).
const MIN_CHUNK: usize = 8192;

/// A reusable rasterizer: owns the tile bins and setup records (kept between
/// draws so that steady-state drawing allocates nothing) and the thread count.
///
/// Each draw call runs in two phases. **Setup**: the triangles are split into
/// contiguous chunks processed in parallel; each triangle is validated,
/// culled, clipped, snapped and its edge and interpolation planes computed
/// once, into a compact record that is appended to the bin of every 64x64
/// tile it may touch. **Rasterization**: each band of one tile row is one
/// task owning its rows of the colour and depth buffers; it walks its tiles
/// left to right and, per tile, the records of chunk 0, 1, ... in order, so
/// every pixel sees the triangles in submission order. The output is
/// therefore identical, bit for bit, for every thread count.
pub struct Renderer {
    threads: usize,
    #[cfg(feature = "rayon")]
    pool: Option<rayon::ThreadPool>,
    chunks: Vec<Chunk>,
    /// Per-vertex outcodes and snapped positions of the current draw.
    pre: Vec<PreVertex>,
    /// Use the AVX2 build of the traversal (only set when detected).
    simd: bool,
    /// Also use the AVX-512 kernels (only set when detected, with `simd`).
    avx512: bool,
    /// A clear the current draw does first, band by band.
    clear: Option<Clear>,
    /// The fill cap of [`Renderer::with_max_fill`].
    max_fill: Option<u64>,
    /// Where shading is deferred ([`Renderer::with_deferred_shading`]).
    deferral: Deferral,
}

/// Which tiles of a draw have their shading deferred (see
/// [`Renderer::with_deferred_shading`]); only draws whose shader batches
/// ([`FragmentShader::batches_triangles`]) without blending are deferred at
/// all.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Deferral {
    /// None: every fragment that passes the depth test is shaded.
    Never,
    /// The tiles whose triangles are expected to cover each pixel more than
    /// twice on average (from their coverage masks and bounding boxes, before
    /// the tile is drawn): where pixels are covered about once, shading
    /// every fragment in the traversal's rows is cheaper than interpolating
    /// the visible ones again.
    #[default]
    Overdrawn,
    /// Every tile.
    Always,
}

/// A clear of colour and depth, done by
/// [`Renderer::draw_indexed_after_clear`] and [`Renderer::clear`] as
/// [`Target::clear`] does it (the depth clamped to `[0, 1]`, NaN giving 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clear {
    /// The colour every pixel gets.
    pub rgba: [u8; 4],
    /// The depth every pixel gets (clamped to `[0, 1]`; NaN gives 1).
    pub depth: f32,
}

impl Default for Renderer {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("threads", &self.threads())
            .finish_non_exhaustive()
    }
}

impl Renderer {
    /// A renderer using rayon's global thread pool (all cores by default).
    #[must_use]
    pub fn new() -> Self {
        Self {
            threads: 0,
            #[cfg(feature = "rayon")]
            pool: None,
            chunks: Vec::new(),
            pre: Vec::new(),
            simd: avx2_detected(),
            avx512: avx2_detected() && avx512_detected(),
            clear: None,
            max_fill: None,
            deferral: Deferral::Overdrawn,
        }
    }

    /// A renderer using `threads` threads: 1 draws on the calling thread
    /// only; `n > 1` builds its own pool of `n` threads; 0 uses rayon's global
    /// pool. If the pool cannot be built, the global pool is used. Without
    /// the `rayon` feature every renderer draws on the calling thread (the
    /// pixels are the same).
    #[cfg(not(feature = "rayon"))]
    #[must_use]
    pub fn with_threads(threads: usize) -> Self {
        let _ = threads;
        Self::new()
    }

    /// A renderer using `threads` threads: 1 draws on the calling thread
    /// only; `n > 1` builds its own pool of `n` threads; 0 uses rayon's global
    /// pool. If the pool cannot be built, the global pool is used. Without
    /// the `rayon` feature every renderer draws on the calling thread (the
    /// pixels are the same).
    #[cfg(feature = "rayon")]
    #[must_use]
    pub fn with_threads(threads: usize) -> Self {
        let pool = if threads > 1 {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .ok()
        } else {
            None
        };
        let threads = if threads > 1 && pool.is_none() {
            0
        } else {
            threads
        };
        Self {
            threads,
            pool,
            ..Self::new()
        }
    }

    /// This renderer with the SIMD builds allowed (`true`, the default:
    /// used when the CPU has AVX2, detected at run time) or not (`false`:
    /// the portable build). They cover the per-vertex pass and triangle
    /// setup (AVX2 with FMA where the CPU has it, used only where the fused
    /// result is the exactly rounded one the portable code computes), the
    /// traversal and the direct-colour kernels (see
    /// [`Renderer::with_avx512`]). All give the same pixels bit for bit;
    /// this is for testing that and for measuring.
    #[must_use]
    pub fn with_simd(mut self, simd: bool) -> Self {
        self.simd = simd && avx2_detected();
        self.avx512 = self.simd && avx512_detected();
        self
    }

    /// This renderer with a cap on the pixels each draw may fill: a draw
    /// whose set-up triangles' bounding boxes hold more than `max_fill`
    /// pixels in all ([`DrawStats::boxed_pixels`], an upper bound of its
    /// fragments, known after setup and before any pixel is touched) is
    /// not rasterized and reports [`DrawStats::refused_fill`]. `None` (the
    /// default): no cap. A file of a few kilobytes can fan one triangle
    /// over the screen thousands of times; this bounds its time by what
    /// setup costs.
    #[must_use]
    pub fn with_max_fill(mut self, max_fill: Option<u64>) -> Self {
        self.max_fill = max_fill;
        self
    }

    /// This renderer with deferred shading where `deferral` says
    /// ([`Deferral::Overdrawn`] by default). With a shader that batches
    /// ([`FragmentShader::batches_triangles`]) and no blending, the
    /// traversal of a deferred tile only tests and writes depth and
    /// remembers, per pixel, which triangle's fragment passed last; at the
    /// end of the tile each such pixel is interpolated again and shaded
    /// once. The pixels are the same bits whatever `deferral` is (tested);
    /// a scene with overdraw calls the shader for fewer fragments. This is
    /// for testing that and for measuring.
    #[must_use]
    pub fn with_deferred_shading(mut self, deferral: Deferral) -> Self {
        self.deferral = deferral;
        self
    }

    /// Sets the cap of [`Renderer::with_max_fill`] for the next draws.
    pub fn set_max_fill(&mut self, max_fill: Option<u64>) {
        self.max_fill = max_fill;
    }

    /// This renderer with the AVX-512 kernels allowed (`true`, the default:
    /// used where the CPU has AVX-512F and the SIMD build is on) or not
    /// (`false`: AVX2 only). The pixels are the same bits either way; this
    /// is for testing that and for measuring.
    #[must_use]
    pub fn with_avx512(mut self, avx512: bool) -> Self {
        self.avx512 = avx512 && self.simd && avx512_detected();
        self
    }

    /// Whether draws use the AVX-512 kernels.
    #[must_use]
    pub fn avx512(&self) -> bool {
        self.avx512
    }

    /// Whether draws use the AVX2 build of the traversal.
    #[must_use]
    pub fn simd(&self) -> bool {
        self.simd
    }

    /// The number of threads draws use.
    #[must_use]
    pub fn threads(&self) -> usize {
        #[cfg(not(feature = "rayon"))]
        {
            let _ = self.threads;
            1
        }
        #[cfg(feature = "rayon")]
        match (self.threads, &self.pool) {
            (_, Some(p)) => p.current_num_threads(),
            (0, None) => rayon::current_num_threads(),
            (n, None) => n,
        }
    }

    /// Draws the triangles `indices[3t], indices[3t + 1], indices[3t + 2]`
    /// (a trailing incomplete triangle is ignored) of post-transform
    /// `vertices` into `target`, calling `shader` for each covered pixel that
    /// passes the depth test.
    ///
    /// Triangles with an out-of-range index or a non-finite clip position are
    /// skipped (counted in [`DrawStats::skipped_invalid`]); nothing panics and
    /// nothing is written outside the target.
    pub fn draw_indexed<const N: usize, S: FragmentShader<N>>(
        &mut self,
        target: &mut Target,
        state: &RasterState,
        vertices: &[Vertex<N>],
        indices: &[u32],
        shader: &S,
    ) -> DrawStats {
        self.run(target, state, vertices, Tris::Indexed(indices), shader)
    }

    /// Clears `target` like [`Target::clear`], then draws like
    /// [`Renderer::draw_indexed`]; the same pixels as the two calls, faster:
    /// each band task clears its own rows just before drawing into them, so
    /// the clear runs on all threads and its rows are still in cache when
    /// they are drawn.
    pub fn draw_indexed_after_clear<const N: usize, S: FragmentShader<N>>(
        &mut self,
        target: &mut Target,
        clear: Clear,
        state: &RasterState,
        vertices: &[Vertex<N>],
        indices: &[u32],
        shader: &S,
    ) -> DrawStats {
        self.clear = Some(clear);
        self.run(target, state, vertices, Tris::Indexed(indices), shader)
    }

    /// Schedules `clear` for the next draw call of this renderer (any of
    /// [`Renderer::draw`], [`Renderer::draw_indexed`],
    /// [`Renderer::draw_indexed_after_clear`]): that call clears its target
    /// first, band by band, as [`Renderer::draw_indexed_after_clear`] does.
    /// For a frame of several draws whose first draw is not known in
    /// advance (a scene of objects, some of which may draw nothing); call
    /// [`Renderer::finish_clear`] after the last draw so that the clear
    /// happens even when no draw was made. A later schedule replaces an
    /// earlier one.
    pub fn clear_before_next_draw(&mut self, clear: Clear) {
        self.clear = Some(clear);
    }

    /// Performs the clear scheduled by [`Renderer::clear_before_next_draw`]
    /// on `target` if no draw call has taken it yet; otherwise does nothing.
    pub fn finish_clear(&mut self, target: &mut Target) {
        if let Some(c) = self.clear.take() {
            self.clear(target, c);
        }
    }

    /// Clears `target` like [`Target::clear`], with this renderer's threads
    /// (one band of rows per task).
    pub fn clear(&mut self, target: &mut Target, clear: Clear) {
        self.clear = Some(clear);
        self.run::<0, _>(
            target,
            &RasterState::default(),
            &[],
            Tris::Sequential(0),
            &|_: &crate::Fragment<0>| None,
        );
    }

    /// Draws the triangles `vertices[3t..3t + 3]` (a trailing incomplete
    /// triangle is ignored); otherwise as [`Renderer::draw_indexed`].
    pub fn draw<const N: usize, S: FragmentShader<N>>(
        &mut self,
        target: &mut Target,
        state: &RasterState,
        vertices: &[Vertex<N>],
        shader: &S,
    ) -> DrawStats {
        self.run(
            target,
            state,
            vertices,
            Tris::Sequential(vertices.len()),
            shader,
        )
    }

    fn run<const N: usize, S: FragmentShader<N>>(
        &mut self,
        target: &mut Target,
        state: &RasterState,
        vertices: &[Vertex<N>],
        tris: Tris<'_>,
        shader: &S,
    ) -> DrawStats {
        let threads = self.threads();
        #[cfg(not(feature = "rayon"))]
        return self.run_in(target, state, vertices, tris, shader, threads);
        #[cfg(feature = "rayon")]
        match self.pool.take() {
            Some(pool) => {
                let s =
                    pool.install(|| self.run_in(target, state, vertices, tris, shader, threads));
                self.pool = Some(pool);
                s
            }
            None => self.run_in(target, state, vertices, tris, shader, threads),
        }
    }

    fn run_in<const N: usize, S: FragmentShader<N>>(
        &mut self,
        target: &mut Target,
        state: &RasterState,
        vertices: &[Vertex<N>],
        tris: Tris<'_>,
        shader: &S,
        threads: usize,
    ) -> DrawStats {
        let (w, h) = (target.width(), target.height());
        let vp = Viewport::new(w, h);
        let tiles_x = w.div_ceil(TILE) as usize;
        let tiles_y = h.div_ceil(TILE) as usize;
        let ntiles = tiles_x * tiles_y;
        let count = tris.count();
        let parallel = threads > 1;
        let nchunks = if parallel {
            (count / MIN_CHUNK).clamp(1, 4 * threads)
        } else {
            1
        };
        self.chunks.resize_with(nchunks, Chunk::default);
        let per = count.div_ceil(nchunks);

        // Each vertex's outcode and snapped position, once.
        self.pre.clear();
        self.pre.resize(vertices.len(), PreVertex::default());
        let simd = self.simd;
        let avx512 = self.avx512;
        let prepare = |(pre, vs): (&mut [PreVertex], &[Vertex<N>])| {
            prepare_vertices(&vp, pre, vs, simd);
        };
        const VCHUNK: usize = 16384;
        if parallel {
            self.pre
                .par_chunks_mut(VCHUNK)
                .zip(vertices.par_chunks(VCHUNK))
                .for_each(prepare);
        } else {
            prepare((&mut self.pre, vertices));
        }
        let pre = &self.pre;

        // Setup and binning.
        let setup_chunk = |(ci, chunk): (usize, &mut Chunk)| {
            chunk.records.clear();
            chunk.bins.resize_with(ntiles, Vec::new);
            chunk.bins.iter_mut().for_each(Vec::clear);
            let start = (ci * per).min(count);
            let end = ((ci + 1) * per).min(count);
            let input = SetupInput {
                vp: &vp,
                state,
                vertices,
                pre,
                tris,
                tiles_x,
            };
            chunk.stats = setup_range(&input, start..end, chunk, simd);
        };
        if parallel {
            self.chunks.par_iter_mut().enumerate().for_each(setup_chunk);
        } else {
            self.chunks.iter_mut().enumerate().for_each(setup_chunk);
        }
        // The fill cap: the records' boxes bound the fragments; above the
        // cap nothing is rasterized (the pending clear stays pending).
        if let Some(cap) = self.max_fill {
            let boxed: u64 = self.chunks.iter().map(|c| c.stats.boxed_pixels).sum();
            if boxed > cap {
                let mut stats = DrawStats::default();
                for c in &self.chunks {
                    stats.accumulate(&c.stats);
                }
                stats.triangles_in = count as u64;
                stats.refused_fill = 1;
                return stats;
            }
        }

        // Rasterization: one task per tile row, or per half tile row when
        // the tiles hold few records (large triangles: little is repeated
        // by the two halves, and twice as many tasks balance the threads
        // better).
        let chunks = &self.chunks;
        let width = w as usize;
        let records: usize = chunks.iter().map(|c| c.records.len()).sum();
        let band_rows = if parallel && records < HALF_BAND_RECORDS * ntiles {
            TILE / 2
        } else {
            TILE
        };
        let band_len = width * band_rows as usize;
        let (color, depth) = target.buffers_mut();
        let deferral = self.deferral;
        let clear = self
            .clear
            .take()
            .map(|c| (c.rgba, Target::clear_depth_value(c.depth)));
        let band_task = |(bi, (color, depth)): (usize, (&mut [[u8; 4]], &mut [f32]))| -> u64 {
            let y0 = bi as u32 * band_rows;
            let y1 = y0 + (color.len() / width) as u32 - 1;
            let ty = (y0 / TILE) as usize;
            crate::scratch::with::<N, _>(|scratch| {
                let mut band = Band::new(state, vertices, shader, width, y0, color, depth, scratch);
                band.simd = simd;
                band.avx512 = avx512;
                band.half = Some([w as f32 * 0.5, h as f32 * 0.5]);
                // Each tile is cleared just before it is drawn (then in cache).
                band.clear = clear;
                // Shading deferred to the end of each tile (when the shader
                // batches; see the traversal's `deferred` module), so that
                // each pixel is shaded once.
                if deferral != Deferral::Never {
                    band.defer_shading();
                }
                let job = BandJob {
                    chunks,
                    deferral,
                    ty,
                    tiles_x,
                    width: w,
                    y0,
                    y1,
                };
                raster_band(&mut band, &job, simd);
                band.shaded
            })
        };
        let shaded: u64 = if parallel {
            color
                .par_chunks_mut(band_len)
                .zip(depth.par_chunks_mut(band_len))
                .enumerate()
                .map(band_task)
                .sum()
        } else {
            color
                .chunks_mut(band_len)
                .zip(depth.chunks_mut(band_len))
                .enumerate()
                .map(band_task)
                .sum()
        };

        let mut stats = DrawStats::default();
        for c in &self.chunks {
            stats.accumulate(&c.stats);
        }
        stats.triangles_in = count as u64;
        stats.pixels_shaded = shaded;
        stats
    }
}

/// What one band task rasterizes: pixel rows `y0..=y1` of tile row `ty`.
struct BandJob<'a> {
    chunks: &'a [Chunk],
    deferral: Deferral,
    ty: usize,
    tiles_x: usize,
    width: u32,
    y0: u32,
    y1: u32,
}

/// Below this many records per tile on average (and with several threads)
/// the bands are half a tile row high.
const HALF_BAND_RECORDS: usize = 64;

/// The band's tiles left to right; per tile, the records of chunk 0, 1, ...
/// in submission order.
#[inline(always)]
fn raster_band_body<const N: usize, S: FragmentShader<N>>(
    band: &mut Band<'_, N, S>,
    job: &BandJob<'_>,
) {
    let y0 = job.y0;
    for tx in 0..job.tiles_x {
        let x0 = tx as u32 * TILE;
        let rect = [x0, y0, (x0 + TILE - 1).min(job.width - 1), job.y1];
        band.clear_columns(rect[0], rect[2]);
        let tile = job.ty * job.tiles_x + tx;
        let defer = band.may_defer()
            && (job.deferral == Deferral::Always || overdrawn(job.chunks, tile, rect));
        band.begin_tile(rect, defer);
        for chunk in job.chunks {
            for &ri in &chunk.bins[tile] {
                band.raster(&chunk.records[ri as usize], rect);
            }
        }
        band.end_tile();
    }
    band.finish();
}

/// Whether the records of `tile` (pixel rectangle `rect`) are expected to
/// cover its pixels more than [`DEFER_DEPTH`] times on average, the tiles
/// whose shading is deferred (see the traversal's `deferred` module): where
/// each pixel is covered about once, shading every fragment in the
/// traversal's 8-lane rows is cheaper than interpolating them again.
///
/// The fragments are estimated from each record: a small triangle's
/// coverage mask gives them exactly (counted whole, also where it reaches
/// into another tile); a larger one covers the whole tile when the tile's
/// corners are inside it, else at most half its bounding box (clipped to
/// the tile), which is the estimate.
#[inline(always)]
fn overdrawn(chunks: &[Chunk], tile: usize, rect: [u32; 4]) -> bool {
    let area = (rect[2] - rect[0] + 1) as u64 * (rect[3] - rect[1] + 1) as u64;
    // Twice the estimated fragments, against twice the bar.
    let bar = 2 * DEFER_DEPTH * area;
    let mut twice = 0u64;
    for chunk in chunks {
        for &ri in &chunk.bins[tile] {
            let s = &chunk.records[ri as usize];
            twice += if s.mask != 0 {
                2 * u64::from(s.mask.count_ones())
            } else if inside(s, rect) {
                // The whole rectangle is covered.
                2 * area
            } else {
                // (A record of the tile may miss a half-tile band: 0.)
                let w = (s.bbox[2] as u32).min(rect[2]) + 1;
                let h = (s.bbox[3] as u32).min(rect[3]) + 1;
                let w = w.saturating_sub((s.bbox[0] as u32).max(rect[0]));
                let h = h.saturating_sub((s.bbox[1] as u32).max(rect[1]));
                u64::from(w) * u64::from(h)
            };
            if twice > bar {
                return true;
            }
        }
    }
    false
}

/// Whether every pixel of the rectangle `r` (`[x0, y0, x1, y1]`) is inside
/// the triangle of `s`: every edge function positive at its four corners.
#[inline(always)]
fn inside(s: &Setup, r: [u32; 4]) -> bool {
    if s.bbox[0] as u32 > r[0]
        || s.bbox[1] as u32 > r[1]
        || (s.bbox[2] as u32) < r[2]
        || (s.bbox[3] as u32) < r[3]
    {
        return false;
    }
    let (x0, y0, x1, y1) = (r[0] as i64, r[1] as i64, r[2] as i64, r[3] as i64);
    Edge::triangle(&s.v).iter().all(|e| {
        [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
            .iter()
            .all(|&(x, y)| e.eval(x, y) > 0)
    })
}

/// Tiles whose records are expected to cover each pixel more than this many
/// times on average have their shading deferred ([`overdrawn`]).
const DEFER_DEPTH: u64 = 2;

/// [`raster_band_body`] compiled with AVX2 and FMA (the same operations in
/// the same order, so the same bits: only the explicit `mul_add`s of the
/// depth plane, `depth::depth_at`, are fused multiply-adds, in both builds).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn raster_band_avx2<const N: usize, S: FragmentShader<N>>(
    band: &mut Band<'_, N, S>,
    job: &BandJob<'_>,
) {
    raster_band_body(band, job);
}

/// Runs the band with the AVX2 build of the traversal when `simd` says the
/// CPU has it, else the portable build.
#[allow(unsafe_code)]
fn raster_band<const N: usize, S: FragmentShader<N>>(
    band: &mut Band<'_, N, S>,
    job: &BandJob<'_>,
    simd: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: `simd` is only true when `is_x86_feature_detected!` found
        // AVX2 and FMA (see `Renderer::with_simd`), so the CPU supports every
        // instruction of the AVX2 build.
        unsafe { raster_band_avx2(band, job) };
        return;
    }
    let _ = simd;
    raster_band_body(band, job);
}

/// Whether this CPU has AVX-512F (for the AVX-512 kernels).
fn avx512_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether this CPU runs the AVX2 build of the traversal (AVX2 and FMA).
fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Draws indexed triangles on the calling thread with a temporary
/// [`Renderer`] (its buffers are allocated per call; keep a `Renderer` to
/// reuse them). See [`Renderer::draw_indexed`].
pub fn draw_indexed<const N: usize, S: FragmentShader<N>>(
    target: &mut Target,
    state: &RasterState,
    vertices: &[Vertex<N>],
    indices: &[u32],
    shader: &S,
) -> DrawStats {
    Renderer::with_threads(1).draw_indexed(target, state, vertices, indices, shader)
}

/// Draws non-indexed triangles on the calling thread; see [`Renderer::draw`].
pub fn draw<const N: usize, S: FragmentShader<N>>(
    target: &mut Target,
    state: &RasterState,
    vertices: &[Vertex<N>],
    shader: &S,
) -> DrawStats {
    Renderer::with_threads(1).draw(target, state, vertices, shader)
}
