//! A watertight, tiled, perspective-correct triangle rasterizer with a z-buffer.
//!
//! Where it sits on the crate ladder (`lumen-math` <- `lumen-light`, `lumen-raster` <- `lumen-shade` <- `lumen-render` <- `lumen-gltf` <- `lumen-render-cli`):
//! on `lumen-math` only (no lighting); `lumen-shade` drives it.
//!
//! `lumen-raster` turns triangles in clip space into pixels. It knows nothing
//! of lights or materials: the caller transforms (and for Gouraud shading,
//! lights) each unique vertex once, hands over post-transform [`Vertex`]es
//! with `N` varying lanes, and a [`FragmentShader`] that turns each covered
//! [`Fragment`] into a colour. The rasterizer clips, culls, snaps, bins the
//! triangles into 64x64 tiles, walks them in 8x8 blocks, interpolates the
//! varyings perspective-correctly, runs the depth test before shading, and
//! writes RGBA8 colour and f32 depth into a [`Target`].
//!
//! ```
//! use lumen_raster::{Fragment, RasterState, Renderer, Target, Vec4, Vertex};
//!
//! let mut target = Target::new(64, 64)?;
//! target.clear([0, 0, 0, 255], 1.0);
//! // One triangle with a colour per vertex (three varying lanes).
//! let vertices = [
//!     Vertex::new(Vec4::new(-1.0, -1.0, 0.0, 1.0), [1.0, 0.0, 0.0]),
//!     Vertex::new(Vec4::new(1.0, -1.0, 0.0, 1.0), [0.0, 1.0, 0.0]),
//!     Vertex::new(Vec4::new(-1.0, 1.0, 0.0, 1.0), [0.0, 0.0, 1.0]),
//! ];
//! let shader = |f: &Fragment<3>| Some([f.varyings[0], f.varyings[1], f.varyings[2], 1.0]);
//! let mut renderer = Renderer::new();
//! let stats = renderer.draw_indexed(&mut target, &RasterState::default(), &vertices, &[0, 1, 2], &shader);
//! assert_eq!(stats.drawn, 1);
//! // The lower-left half is covered; row 0 is the top of the image.
//! assert_eq!(target.pixel(0, 63).unwrap()[3], 255);
//! assert!(target.pixel(0, 63).unwrap()[0] > 200); // near the red vertex (-1, -1)
//! assert_eq!(target.pixel(63, 0), Some([0, 0, 0, 255])); // upper right: empty
//! # Ok::<(), lumen_raster::RasterError>(())
//! ```
//!
//! # Conventions
//!
//! These are OpenGL's, as implemented by Mesa's llvmpipe and measured in
//! `shared/glref/README.md` ("Rasterization conventions"); a PNG written from
//! a [`Target`] matches the PNG glref writes for the same triangles.
//!
//! - **Clip space**: the visible volume is `-w <= x, y, z <= w`.
//! - **Window coordinates** (OpenGL, y up): `x_w = (x/w + 1) W/2`,
//!   `y_w = (y/w + 1) H/2`, depth `z_w = (z/w + 1)/2` in `[0, 1]`.
//! - **Image layout**: [`Target`] rows are stored **top row first** (PNG
//!   order); PNG row `r` is GL window row `H - 1 - r`, and
//!   [`Fragment::y`] is the PNG row. Pixel `(x, r)` has its centre at PNG
//!   window position `(x + 0.5, r + 0.5)`, i.e. GL `(x + 0.5, H - r - 0.5)`.
//! - **Snapping**: vertex positions are snapped to 1/256 pixel
//!   ([`SUBPIXEL_BITS`] = 8), rounding `256 x_w` and `256 y_w` to nearest
//!   (ties to even), and coverage is decided exactly with integer edge
//!   functions.
//! - **Fill rule**: a pixel is covered when its centre is strictly inside the
//!   snapped triangle, or exactly on an edge that is a **left** edge or a
//!   **bottom** edge in GL window coordinates (y up) — llvmpipe's rule. In the
//!   PNG image that is the left edges and the horizontal edges at the
//!   bottom of the triangle as seen. Triangles sharing an edge cover each pixel
//!   along it exactly once, and a mesh covers every pixel inside its outline
//!   exactly once.
//! - **Range**: after clipping, window coordinates are confined to the guard
//!   band `[-2^20, 2^20]` pixels ([`GUARD_BAND`]), so fixed-point coordinates
//!   are at most `2^28`, edge vectors `2^29`, and every edge function and area
//!   fits in an `i64` with no overflow. Targets are at most
//!   [`Target::MAX_SIDE`] = 16384 pixels a side.
//! - **Facing**: front = counter-clockwise in GL window coordinates (or
//!   clockwise, [`FrontFace::Cw`]; the vertices are processed in the order
//!   given either way), decided by the sign of the snapped (fixed-point)
//!   area of what is rasterized, as llvmpipe decides it: a sliver that
//!   snapping turns over is drawn as the other face, and a piece of zero
//!   snapped area is empty. Away from such
//!   slivers it is the sign of `det[x y w]` of the clip positions.
//!   [`CullMode`] culls by it and [`Fragment::front_facing`] reports it
//!   (two-sided lighting).
//! - **Clipping**: triangles wholly outside one plane of the view volume are
//!   rejected early. Triangles reaching beyond any plane of the view volume
//!   (`x, y, z` outside `[-w, w]`) are clipped in homogeneous space (no
//!   division by `w <= 0`) exactly as Mesa's llvmpipe clips them (its draw
//!   module, no guard band: plane order, `f32` interpolation from the end
//!   nearer the plane, unfused window transform of the new vertices), and
//!   cut into a fan; the new vertices are snapped like any other, so the
//!   pixels along a clipped edge are llvmpipe's. All others, the usual case,
//!   are rasterized as they are.
//! - **Interpolation**: per triangle, plane equations of `f_i = b_i / w`
//!   are set up once from the clip positions (see the setup module); per pixel
//!   they give `1/w = sum f_i`, the perspective-correct barycentrics
//!   `b_i = f_i / sum f` (one reciprocal) and each varying
//!   `a = a_0 + b_1 (a_1 - a_0) + b_2 (a_2 - a_0)` (multiply-adds). Clipping
//!   changes only coverage, never these values. Flat lanes
//!   ([`RasterState::flat_mask`]) take the **provoking vertex**'s value
//!   ([`ProvokingVertex::Last`], OpenGL's default, or `First`).
//! - **Precision**: the planes are computed in f64 once per triangle and
//!   evaluated per pixel in f32 relative to the triangle's bounding-box
//!   corner, so a value is off by about `2^-24 |gradient| distance`; linear
//!   varyings are reproduced within `1e-4` (relative to `max(1, |value|)`)
//!   under random perspective projections, and the scanline reference agrees
//!   within the tolerances stated in its tests.
//! - **Depth**: `z_w` is interpolated linearly in window space, as Mesa's
//!   llvmpipe does it (an `f32` plane set up from the window positions of
//!   each clipped triangle relative to pixel `(0, 0)`, evaluated with two
//!   fused multiply-adds), clamped to
//!   `[0, 1]`, quantised to the 24-bit depth buffer's steps
//!   (`round(z_w (2^24 - 1))`, as OpenGL's default framebuffer and Mesa's
//!   llvmpipe hold it; see the `depth` module), tested with the
//!   [`DepthFunc`] **before** shading (early depth test) against the depth
//!   buffer, and written when
//!   [`RasterState::depth_write`] is set and the shader did not discard.
//! - **Colour**: the shader's `[f32; 4]` is clamped and quantised to RGBA8 by
//!   `floor(255 v + 0.5)` ([`lumen_math::quantize`]), or blended
//!   ([`BlendMode::SrcAlphaOver`]).
//! - **Order and threads**: within each pixel, triangles are processed in
//!   submission order; the output is identical, bit for bit, for any number
//!   of threads and equals the single-threaded run.
//! - **Bad input**: out-of-range indices and non-finite clip positions skip the
//!   triangle ([`DrawStats::skipped_invalid`]); nothing panics and nothing is
//!   written outside the target.
//!
//! # Traversals
//!
//! [`Renderer`] (and the one-shot [`draw_indexed`] / [`draw`]) is the fast
//! path: each vertex's outcode and snapped position computed once per draw,
//! setup once per triangle into a compact record, binning into 64x64 tiles,
//! tiles rendered in parallel bands (each band cleared just before it is
//! drawn), each triangle walked in 8x8 blocks with whole-block reject and
//! accept (a triangle smaller than a block is one batch), fragments handed
//! to [`FragmentShader::shade_block`] a block at a time, no allocation per
//! triangle or pixel. Two specialisations, each declared by the shader and
//! giving the same pixels:
//!
//! - **Direct colour** ([`FragmentShader::block_color`], [`BlockColor`]):
//!   a shader whose colour is three interpolated varyings (Gouraud) or one
//!   colour per triangle (flat) lets the rasterizer write the colour
//!   itself. With AVX2 (or AVX-512) each row of the triangle is walked in
//!   8- (or 16-) lane chunks from its first covered pixel: edge functions,
//!   depth test, perspective weights, colour, quantisation and masked
//!   stores in registers, no fragment block at all.
//! - **Batching** ([`FragmentShader::batches_triangles`]): a shader that
//!   never discards lets the rasterizer gather the fragments of several
//!   small triangles into one block, so a SIMD shader (per-pixel Phong)
//!   works on full lanes; depth is then written at the depth test.
//! - **Deferred shading** ([`Renderer::with_deferred_shading`], by default
//!   in tiles whose triangles cover each pixel more than twice on average,
//!   [`Deferral`]): with a batching shader and no blending, the traversal
//!   of a tile only tests and writes depth and keeps, per pixel, the
//!   triangle whose fragment passed last (a visibility buffer); at the end
//!   of the tile those fragments are interpolated again, exactly as the
//!   traversal does, and shaded once each, so overdraw costs no shading.
//!
//! The per-vertex pass, setup and traversal are compiled a second time with
//! AVX2 (and FMA where only the correctly rounded fused result is wanted),
//! chosen at run time ([`Renderer::with_simd`], [`Renderer::with_avx512`]);
//! every build gives the same bits (tested).
//! [`draw_indexed_scanline`] is the lecture's scanline algorithm (values
//! interpolated along the edges, then along each span), kept as a readable
//! reference: it covers exactly the same pixels and gives the same values up
//! to f32 rounding.

mod clip;
mod depth;
mod fragment;
mod interp;
#[cfg(target_arch = "x86_64")]
mod kernels;
#[doc(hidden)]
pub mod par;
mod raster;
mod renderer;
mod scanline;
mod scratch;
mod segments;
mod setup;
mod setup_pass;
mod state;
mod target;

pub use fragment::{BlockColor, BlockOutput, Fragment, FragmentBlock, FragmentShader, Vertex};
pub use raster::BATCH;
pub use renderer::{Clear, Deferral, Renderer, TILE, draw, draw_indexed};
pub use scanline::draw_indexed_scanline;
pub use setup::{GUARD_BAND, SUBPIXEL_BITS};
pub use state::{
    BlendMode, CullMode, DepthFunc, DrawStats, FrontFace, ProvokingVertex, RasterState,
};
pub use target::{RasterError, Target};

/// The whole of lumen-math (vectors, colours, meshes).
pub use lumen_math as math;
/// The lumen-math types in this crate's signatures, re-exported so that a
/// user depending only on lumen-raster can name them.
pub use lumen_math::{Color, Mat4, Vec2, Vec3, Vec4};
