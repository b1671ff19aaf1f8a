//! Post-transform vertices, fragments, and the fragment-shader trait.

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
    /// window space and clamped to `[0, 1]`; the value the depth test used.
    pub depth: f32,
    /// The perspective-correct varyings: `sum_i b_i a_i` with `b` =
    /// [`Fragment::barycentric`], except flat lanes, which hold the provoking
    /// vertex's value.
    pub varyings: [f32; N],
    /// Perspective-correct barycentric weights of the triangle's three
    /// vertices in index order (they sum to 1, up to rounding). They refer to
    /// the triangle as submitted, also when it was clipped.
    pub barycentric: [f32; 3],
    /// Whether the triangle is front-facing (counter-clockwise in OpenGL
    /// window coordinates); two-sided lighting flips the normal when false.
    pub front_facing: bool,
    /// The triangle's index in the draw call (`indices[3 p..3 p + 3]`).
    pub primitive: u32,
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

    /// Shades a batch of fragments of one triangle (distinct pixels of one
    /// rectangle of at most 8x8 pixels, at most [`BATCH`](crate::BATCH)), writing `out[i]` for
    /// `frags[i]`; `out.len() == frags.len()`. The default calls
    /// [`FragmentShader::shade`] for each. Override it to shade several pixels
    /// at once (SIMD); the results must equal `shade`'s to keep the traversals
    /// and thread counts in agreement.
    fn shade_batch(&self, frags: &[Fragment<N>], out: &mut [Option<[f32; 4]>]) {
        for (f, o) in frags.iter().zip(out.iter_mut()) {
            *o = self.shade(f);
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
