//! Post-transform vertices, fragments, and the fragment-shader trait.

use crate::raster::BATCH;
use glam::Vec4;

/// A post-transform vertex: its clip-space position and `N` varying lanes.
///
/// The caller transforms (and, for Gouraud shading, lights) each unique vertex
/// once and passes the results; the rasterizer interpolates the lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex<const N: usize> {
    /// Clip-space position `(x, y, z, w)`; visible when `-w <= x, y, z <= w`.
    pub clip: Vec4,
    /// Per-vertex values interpolated perspective-correctly across the
    /// triangle (or taken from the provoking vertex for flat lanes).
    pub varyings: [f32; N],
}

impl<const N: usize> Vertex<N> {
    /// A vertex from its clip position and varyings.
    #[must_use]
    pub const fn new(clip: Vec4, varyings: [f32; N]) -> Self {
        Self { clip, varyings }
    }
}

/// One covered pixel of one triangle, handed to a [`FragmentShader`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fragment<const N: usize> {
    /// Pixel column, 0 at the left.
    pub x: u32,
    /// Pixel row in the target's layout: **0 at the top** (PNG order). The
    /// OpenGL window row is `height - 1 - y`.
    pub y: u32,
    /// Window-space depth `z_w = (z/w + 1) / 2`, interpolated linearly in
    /// window space, clamped to `[0, 1]` and quantised to the 24-bit depth
    /// buffer's steps (`round(z_w (2^24 - 1)) / (2^24 - 1)`); the value the
    /// depth test used.
    pub depth: f32,
    /// The perspective-correct varyings: `sum_i b_i a_i` with `b` =
    /// [`Fragment::barycentric`], except flat lanes, which hold the provoking
    /// vertex's value.
    pub varyings: [f32; N],
    /// Perspective-correct barycentric weights of the triangle's three
    /// vertices in index order (they sum to 1, up to rounding). They refer to
    /// the triangle as submitted, also when it was clipped. Zeros for a
    /// shader that takes llvmpipe's varyings
    /// ([`FragmentShader::llvmpipe_varyings`]).
    pub barycentric: [f32; 3],
    /// Whether the triangle is front-facing (counter-clockwise in OpenGL
    /// window coordinates); two-sided lighting flips the normal when false.
    pub front_facing: bool,
    /// The triangle's index in the draw call (`indices[3 p..3 p + 3]`).
    pub primitive: u32,
}

/// Up to [`BATCH`] (= 64) fragments of one triangle inside one rectangle of
/// at most 8x8 pixels (one block of the traversal, or the whole of a small
/// triangle), in structure-of-arrays layout, handed to
/// [`FragmentShader::shade_block`].
///
/// Entries `0..len` are valid, in row-major order within the block. Entries
/// `len..BATCH` are unspecified but hold values the rasterizer wrote for
/// earlier fragments (or the zeros of [`FragmentBlock::default`]), so a SIMD
/// shader may process whole groups of 8 and ignore the tail.
#[derive(Clone, Debug, PartialEq)]
pub struct FragmentBlock<const N: usize> {
    /// The number of valid entries, at most [`BATCH`].
    pub len: usize,
    /// Pixel columns ([`Fragment::x`]).
    pub x: [u32; BATCH],
    /// Pixel rows, 0 at the top (PNG order, [`Fragment::y`]).
    pub y: [u32; BATCH],
    /// Window depths, the values the depth test used ([`Fragment::depth`]).
    pub depth: [f32; BATCH],
    /// `varyings[k][i]` is lane `k` of fragment `i`: perspective-correct, or
    /// the provoking vertex's value for flat lanes ([`Fragment::varyings`]).
    pub varyings: [[f32; BATCH]; N],
    /// `barycentric[j][i]` is the perspective-correct weight of vertex `j`
    /// for fragment `i` ([`Fragment::barycentric`]). Filled so that
    /// [`FragmentBlock::fragment`] and the default
    /// [`FragmentShader::shade_block`] reproduce the fragments exactly; a
    /// block shader that needs barycentrics should use
    /// [`FragmentShader::shade`] instead.
    pub barycentric: [[f32; BATCH]; 3],
    /// Whether the triangle is front-facing ([`Fragment::front_facing`]).
    pub front_facing: bool,
    /// The triangle's index in the draw call ([`Fragment::primitive`]).
    pub primitive: u32,
}

impl<const N: usize> Default for FragmentBlock<N> {
    /// An empty block (`len = 0`) with every entry zero.
    fn default() -> Self {
        Self {
            len: 0,
            x: [0; BATCH],
            y: [0; BATCH],
            depth: [0.0; BATCH],
            varyings: [[0.0; BATCH]; N],
            barycentric: [[0.0; BATCH]; 3],
            front_facing: true,
            primitive: 0,
        }
    }
}

impl<const N: usize> FragmentBlock<N> {
    /// Entry `i` as a [`Fragment`] (`i < BATCH`; entries at `len` and above
    /// are unspecified).
    ///
    /// # Panics
    /// If `i >= BATCH`.
    #[must_use]
    #[inline]
    pub fn fragment(&self, i: usize) -> Fragment<N> {
        Fragment {
            x: self.x[i],
            y: self.y[i],
            depth: self.depth[i],
            varyings: std::array::from_fn(|k| self.varyings[k][i]),
            barycentric: [
                self.barycentric[0][i],
                self.barycentric[1][i],
                self.barycentric[2][i],
            ],
            front_facing: self.front_facing,
            primitive: self.primitive,
        }
    }
}

/// What [`FragmentShader::shade_block`] writes for a [`FragmentBlock`]: the
/// colours in structure-of-arrays layout and which fragments are kept.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockOutput {
    /// `rgba[c][i]` is channel `c` (red, green, blue, alpha) of fragment
    /// `i`, linear; clamped to `[0, 1]` and quantised by the rasterizer with
    /// `floor(255 v + 0.5)` ([`lumen_math::quantize`]), or blended.
    pub rgba: [[f32; BATCH]; 4],
    /// `keep[i]`: fragment `i` is written; `false` discards it (no colour
    /// and no depth write), like [`FragmentShader::shade`] returning `None`.
    pub keep: [bool; BATCH],
}

impl Default for BlockOutput {
    /// All zeros, nothing kept.
    fn default() -> Self {
        Self {
            rgba: [[0.0; BATCH]; 4],
            keep: [false; BATCH],
        }
    }
}

/// How the fragments of one triangle get their colour, as a shader declares
/// it with [`FragmentShader::block_color`]: by the shader, or by one of the
/// rasterizer's specialised loops, which skip gathering fragments into a
/// [`FragmentBlock`] (the fast paths of Gouraud and flat shading).
///
/// The specialised forms must give exactly what the shader's
/// [`FragmentShader::shade`] gives for every fragment of the triangle
/// (after quantisation); they are used only with [`BlendMode::Replace`].
///
/// [`BlendMode::Replace`]: crate::BlendMode::Replace
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum BlockColor {
    /// Call [`FragmentShader::shade_block`].
    Shader,
    /// Every fragment is kept, with the colour
    /// `(v[k], v[k + 1], v[k + 2], 1)` of its interpolated varyings `v`
    /// (quantised with [`lumen_math::quantize`], which clamps): Gouraud
    /// shading, the colour interpolated from the vertices. `k + 3 <= N` is
    /// required; a larger `k` falls back to [`BlockColor::Shader`].
    Varyings(usize),
    /// Every fragment is kept, with this colour (quantised): one colour per
    /// polygon, flat shading.
    Constant([f32; 4]),
}

/// The per-fragment stage supplied by the caller, monomorphised into the
/// rasterizer's inner loop.
///
/// `Sync` because tiles are shaded on several threads at once. Fragments of
/// one tile arrive in submission order; across tiles the order is unspecified.
pub trait FragmentShader<const N: usize>: Sync {
    /// The linear RGBA colour of `frag`, or `None` to discard it (no colour and
    /// no depth write). Channels are clamped to `[0, 1]` and quantised with
    /// `floor(255 v + 0.5)` ([`lumen_math::quantize`]).
    fn shade(&self, frag: &Fragment<N>) -> Option<[f32; 4]>;

    /// How the fragments of triangle `primitive` (front-facing or not) are
    /// coloured: [`BlockColor::Shader`] (the default) calls
    /// [`FragmentShader::shade_block`]; the other forms let the rasterizer
    /// write the colour itself. Called once per triangle (per tile).
    #[inline]
    fn block_color(&self, front_facing: bool, primitive: u32) -> BlockColor {
        let _ = (front_facing, primitive);
        BlockColor::Shader
    }

    /// `true` promises that [`FragmentShader::shade_block`] keeps every
    /// fragment (`out.keep[i] = true`) and does not read
    /// [`FragmentBlock::primitive`]. The rasterizer may then gather the
    /// fragments of several small triangles of the same facing into one
    /// block (so that a SIMD shader works on full lanes), writing each
    /// fragment's depth as soon as it passes the depth test (which is
    /// exact, since no fragment is discarded). The pixels are the same as
    /// with `false` (the default). A block may then hold the same pixel
    /// twice; its entries are written in order.
    #[inline]
    fn batches_triangles(&self) -> bool {
        false
    }

    /// `true` asks for the varyings of [`FragmentBlock`] (and
    /// [`Fragment`]) interpolated as Mesa's llvmpipe interpolates a
    /// perspective-correct attribute, for a shader that reproduces
    /// llvmpipe's fragment shaders to the bit (lumen's OpenGL preset): per
    /// triangle the `f32` planes of `a / w` and of `1 / w` relative to
    /// pixel `(0, 0)` (`lp_state_setup.c`), per pixel
    /// `a = plane_a(x, y) * (1 / plane_w(x, y))` with fused multiply-adds
    /// (`lp_bld_interp.c`), as the Gouraud colours of
    /// [`BlockColor::Varyings`] always are. Flat lanes are unaffected.
    /// The perspective-correct weights are then not computed (up to 64
    /// lanes): [`Fragment::barycentric`] and [`FragmentBlock::barycentric`]
    /// hold zeros. The default `false`
    /// keeps lumen's interpolation (perspective weights from planes
    /// relative to each triangle's bounding box, more accurate far from
    /// the origin).
    #[inline]
    fn llvmpipe_varyings(&self) -> bool {
        false
    }

    /// Shades the fragments `0..block.len` of one triangle inside one
    /// rectangle of at most 8x8 pixels (distinct pixels that passed the
    /// depth test; fragments of several triangles when
    /// [`FragmentShader::batches_triangles`] allows it), writing
    /// `out.rgba[c][i]` and `out.keep[i]` for each `i < block.len` (entries
    /// above `len` are ignored). The rasterizer calls this (never `shade`)
    /// unless [`FragmentShader::block_color`] lets it colour the triangle
    /// itself; the default
    /// builds each [`Fragment`] ([`FragmentBlock::fragment`]) and calls
    /// [`FragmentShader::shade`]. Override it to shade several pixels at once
    /// (SIMD); the results must equal `shade`'s to keep the traversals and
    /// thread counts in agreement.
    #[inline]
    fn shade_block(&self, block: &FragmentBlock<N>, out: &mut BlockOutput) {
        for i in 0..block.len.min(BATCH) {
            match self.shade(&block.fragment(i)) {
                Some(c) => {
                    for (ch, v) in out.rgba.iter_mut().zip(c) {
                        ch[i] = v;
                    }
                    out.keep[i] = true;
                }
                None => out.keep[i] = false,
            }
        }
    }
}

impl<const N: usize, F> FragmentShader<N> for F
where
    F: Fn(&Fragment<N>) -> Option<[f32; 4]> + Sync,
{
    #[inline]
    fn shade(&self, frag: &Fragment<N>) -> Option<[f32; 4]> {
        self(frag)
    }
}
