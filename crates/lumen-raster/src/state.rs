//! Fixed-function raster state: culling, front face, depth test, blending, flat lanes, provoking vertex; draw statistics.

/// Which winding is the front face (OpenGL's `glFrontFace`).
///
/// The winding is that of the snapped triangle in OpenGL window coordinates
/// (y up); in the PNG layout of [`Target`](crate::Target) (y down) a
/// counter-clockwise triangle appears clockwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FrontFace {
    /// Counter-clockwise triangles face front (OpenGL's default, glTF).
    #[default]
    Ccw,
    /// Clockwise triangles face front (a mirrored model, Direct3D's
    /// default).
    Cw,
}

/// Which faces are discarded before rasterization.
///
/// A triangle is **front-facing** when its winding in OpenGL window
/// coordinates (y up) is the [`FrontFace`] of the [`RasterState`]
/// (counter-clockwise by default): the sign of its snapped area, which away
/// from slivers is that of `det[x y w]` of its clip-space vertices (also for
/// vertices behind the eye).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CullMode {
    /// Draw both faces (OpenGL's default: culling disabled).
    #[default]
    None,
    /// Discard back faces (clockwise in GL window coordinates).
    Back,
    /// Discard front faces (counter-clockwise in GL window coordinates).
    Front,
}

/// The depth comparison of OpenGL's `glDepthFunc`: a fragment passes when
/// `incoming OP stored` holds, with `incoming` its interpolated window depth
/// and `stored` the depth buffer's value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DepthFunc {
    /// Never passes.
    Never,
    /// `incoming < stored` (OpenGL's default function).
    #[default]
    Less,
    /// `incoming == stored`.
    Equal,
    /// `incoming <= stored`.
    LessEqual,
    /// `incoming > stored`.
    Greater,
    /// `incoming != stored`.
    NotEqual,
    /// `incoming >= stored`.
    GreaterEqual,
    /// Always passes (use with `depth_write: false` for OpenGL's "depth test
    /// disabled").
    Always,
}

impl DepthFunc {
    /// Whether a fragment at depth `incoming` passes against `stored`.
    /// Comparisons with NaN are false (so only `Always` and `NotEqual` pass).
    #[must_use]
    #[inline]
    pub fn test(self, incoming: f32, stored: f32) -> bool {
        match self {
            DepthFunc::Never => false,
            DepthFunc::Less => incoming < stored,
            DepthFunc::Equal => incoming == stored,
            DepthFunc::LessEqual => incoming <= stored,
            DepthFunc::Greater => incoming > stored,
            DepthFunc::NotEqual => incoming != stored,
            DepthFunc::GreaterEqual => incoming >= stored,
            DepthFunc::Always => true,
        }
    }
}

/// How a shaded fragment's colour is combined with the colour buffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum BlendMode {
    /// The fragment colour replaces the pixel: `c = quantize(src)`.
    #[default]
    Replace,
    /// "Over" with the source alpha, OpenGL's
    /// `glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA)` for all four
    /// channels (glTF `BLEND` materials): with `a = clamp(src.a, 0, 1)`,
    /// `c = quantize(clamp(src) * a + dst / 255 * (1 - a))`.
    SrcAlphaOver,
}

/// Which vertex of a triangle supplies its flat varyings (the **provoking
/// vertex**), counted in the order the triangle's indices are given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ProvokingVertex {
    /// The third vertex (OpenGL's default, `GL_LAST_VERTEX_CONVENTION`).
    #[default]
    Last,
    /// The first vertex (`GL_FIRST_VERTEX_CONVENTION`, Direct3D).
    First,
}

impl ProvokingVertex {
    /// The position (0, 1 or 2) of the provoking vertex within a triangle.
    #[must_use]
    pub fn index(self) -> usize {
        match self {
            ProvokingVertex::Last => 2,
            ProvokingVertex::First => 0,
        }
    }
}

/// Everything a draw call needs besides its vertices and shader.
///
/// The default is OpenGL's state with the depth test enabled: no culling,
/// [`DepthFunc::Less`] with depth writes, no blending, no flat lanes, last
/// provoking vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub struct RasterState {
    /// Face culling, by the sign of each triangle's snapped area; as in
    /// Mesa's llvmpipe, a triangle of a draw segment of 341 triangles with a
    /// vertex outside the view volume (and every piece of a clipped one) is
    /// first culled by the `f32` determinant of its window positions, which
    /// also drops it when that is 0.
    pub cull: CullMode,
    /// The depth comparison, done before shading (early depth test).
    pub depth_func: DepthFunc,
    /// Whether fragments that pass (and are not discarded) write their depth.
    pub depth_write: bool,
    /// Colour blending.
    pub blend: BlendMode,
    /// Bit `k` set: varying lane `k` is flat, i.e. taken unchanged from the
    /// provoking vertex instead of being interpolated. Lanes 64 and above are
    /// always interpolated.
    pub flat_mask: u64,
    /// The provoking vertex for flat lanes.
    pub provoking_vertex: ProvokingVertex,
    /// Which winding faces front (for [`CullMode`] and
    /// [`Fragment::front_facing`](crate::Fragment::front_facing)).
    pub front_face: FrontFace,
}

impl Default for RasterState {
    fn default() -> Self {
        Self {
            cull: CullMode::None,
            depth_func: DepthFunc::Less,
            depth_write: true,
            blend: BlendMode::Replace,
            flat_mask: 0,
            provoking_vertex: ProvokingVertex::Last,
            front_face: FrontFace::Ccw,
        }
    }
}

impl RasterState {
    /// The same state with another face culling.
    #[must_use]
    pub const fn with_cull(mut self, cull: CullMode) -> Self {
        self.cull = cull;
        self
    }

    /// The same state with another depth comparison.
    #[must_use]
    pub const fn with_depth_func(mut self, depth_func: DepthFunc) -> Self {
        self.depth_func = depth_func;
        self
    }

    /// The same state with another depth writes on or off.
    #[must_use]
    pub const fn with_depth_write(mut self, depth_write: bool) -> Self {
        self.depth_write = depth_write;
        self
    }

    /// The same state with another colour blending.
    #[must_use]
    pub const fn with_blend(mut self, blend: BlendMode) -> Self {
        self.blend = blend;
        self
    }

    /// The same state with another flat lanes (bit `k`: lane `k`).
    #[must_use]
    pub const fn with_flat_mask(mut self, flat_mask: u64) -> Self {
        self.flat_mask = flat_mask;
        self
    }

    /// The same state with another provoking vertex.
    #[must_use]
    pub const fn with_provoking_vertex(mut self, provoking_vertex: ProvokingVertex) -> Self {
        self.provoking_vertex = provoking_vertex;
        self
    }

    /// The same state with another front face.
    #[must_use]
    pub const fn with_front_face(mut self, front_face: FrontFace) -> Self {
        self.front_face = front_face;
        self
    }

    /// Whether clockwise triangles face front.
    pub(crate) const fn cw(&self) -> bool {
        matches!(self.front_face, FrontFace::Cw)
    }

    /// The culling by winding the setup applies: [`CullMode::Back`] culls
    /// the counter-clockwise triangles when clockwise ones face front.
    pub(crate) const fn winding_cull(&self) -> CullMode {
        match (self.cull, self.front_face) {
            (CullMode::Back, FrontFace::Cw) => CullMode::Front,
            (CullMode::Front, FrontFace::Cw) => CullMode::Back,
            (c, _) => c,
        }
    }
}

/// What happened to the triangles of one draw call.
///
/// Every input triangle lands in exactly one of `skipped_invalid`, `outside`,
/// `culled`, `empty` and `drawn`, so these five sum to `triangles_in`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct DrawStats {
    /// Triangles in the draw call (`indices.len() / 3`, or `vertices.len() / 3`).
    pub triangles_in: u64,
    /// Triangles with an index out of range or a non-finite clip position.
    pub skipped_invalid: u64,
    /// Triangles wholly outside one plane of the view volume (trivial reject).
    pub outside: u64,
    /// Triangles removed by [`CullMode`].
    pub culled: u64,
    /// Triangles that reached setup but can cover no pixel: zero area after
    /// snapping, no pixel centre within their bounding box, off screen, or a
    /// degenerate projection (`det[x y w] = 0`).
    pub empty: u64,
    /// Triangles handed to the rasterizer (they may still cover no pixel).
    pub drawn: u64,
    /// Triangles that needed clipping (near, far or guard band); each is also
    /// counted in one of the categories above.
    pub clipped: u64,
    /// Fragments that passed the depth test, which the shader shades
    /// (where shading is deferred, [`Renderer::with_deferred_shading`](crate::Renderer::with_deferred_shading),
    /// only the last of each pixel is given to it; the count is the same).
    pub pixels_shaded: u64,
    /// The area in pixels of the bounding boxes of every set-up triangle
    /// (each piece of a clipped one): an upper bound of the fragments the
    /// draw rasterizes, known before any is (see [`Renderer::with_max_fill`](crate::Renderer::with_max_fill)).
    /// Counted by the tiled renderer; the scanline reference leaves it 0.
    pub boxed_pixels: u64,
    /// Draws not rasterized because `boxed_pixels` passed the renderer's
    /// fill cap (their targets are left as they were).
    pub refused_fill: u64,
}

impl DrawStats {
    /// Adds the counts of `other` to `self`.
    pub fn accumulate(&mut self, other: &DrawStats) {
        self.triangles_in += other.triangles_in;
        self.skipped_invalid += other.skipped_invalid;
        self.outside += other.outside;
        self.culled += other.culled;
        self.empty += other.empty;
        self.drawn += other.drawn;
        self.clipped += other.clipped;
        self.pixels_shaded += other.pixels_shaded;
        self.boxed_pixels += other.boxed_pixels;
        self.refused_fill += other.refused_fill;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_funcs_follow_gl() {
        use DepthFunc::*;
        let cases = [
            (Never, [false, false, false]),
            (Less, [true, false, false]),
            (Equal, [false, true, false]),
            (LessEqual, [true, true, false]),
            (Greater, [false, false, true]),
            (NotEqual, [true, false, true]),
            (GreaterEqual, [false, true, true]),
            (Always, [true, true, true]),
        ];
        for (f, want) in cases {
            // incoming below, equal to, above stored 0.5
            let got = [f.test(0.25, 0.5), f.test(0.5, 0.5), f.test(0.75, 0.5)];
            assert_eq!(got, want, "{f:?}");
        }
        assert!(!Less.test(f32::NAN, 0.5));
        assert!(Always.test(f32::NAN, 0.5));
    }

    #[test]
    fn defaults_are_gl_with_depth_test() {
        let s = RasterState::default();
        assert_eq!(s.cull, CullMode::None);
        assert_eq!(s.depth_func, DepthFunc::Less);
        assert!(s.depth_write);
        assert_eq!(s.provoking_vertex.index(), 2);
        assert_eq!(ProvokingVertex::First.index(), 0);
    }
}
