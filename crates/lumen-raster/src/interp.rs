//! Attribute planes as Mesa's llvmpipe sets them up and interpolates them:
//! the window depth ([`crate::depth::llvmpipe_plane`]) and the colour of a
//! Gouraud-shaded triangle ([`ColorPlanes`]).
//!
//! llvmpipe's triangle setup (`lp_state_setup.c`: `init_args`, `calc_coef4`)
//! turns each attribute `a` of the three vertices into a plane
//! `a(x, y) = a0 + da/dx x + da/dy y` over integer pixel indices, extrapolated
//! to the centre of pixel `(0, 0)`, every operation in `f32`; its fragment
//! shader (`lp_bld_interp.c`, `interp_attrib_linear`) evaluates the plane at
//! the pixel with two fused multiply-adds. A perspective-correct attribute
//! is premultiplied by each vertex's `1/w` before the setup, and the value
//! at the pixel is divided by the interpolated `1/w` (a plane of its own,
//! the position's fourth component): `a = a(x, y) * (1 / oow(x, y))`.
//!
//! lumen's own interpolation (perspective weights from `f64`-derived planes
//! relative to the bounding-box corner, `Lanes`) is at least as accurate,
//! but rounds differently: a colour channel whose exact value lies near a
//! rounding boundary of the 8-bit output lands one level apart on a few
//! pixels in ten thousand. Gouraud colours are interpolated the llvmpipe way
//! so that the OpenGL preset matches Mesa to the last pixel, and so are
//! the varyings of a shader that asks for it
//! ([`FragmentShader::llvmpipe_varyings`](crate::FragmentShader::llvmpipe_varyings):
//! the OpenGL preset's Phong normals and positions, through the same
//! [`PlaneSetup`], `Lanes::set_llvmpipe_planes`); other varyings keep
//! lumen's weights. A piece of a triangle cut by the clipper gets the
//! planes of the piece's own vertices, as llvmpipe sets them up: the
//! clipper's new vertices with colours interpolated by the draw module's
//! `c_out + t (c_in - c_out)` and window positions computed unfused
//! ([`crate::clip::mesa_piece`]).

use crate::depth::{depth_at, window_position};

/// What every attribute plane of one triangle shares (llvmpipe's
/// `init_args`): the vertex positions `p_i` in the order llvmpipe takes
/// them, and the products of their differences with the reciprocal area.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaneSetup {
    dx01_ooa: f32,
    dy01_ooa: f32,
    dx20_ooa: f32,
    dy20_ooa: f32,
    /// `p_0 - 0.5`: the first vertex relative to pixel `(0, 0)`'s centre.
    x0_center: f32,
    y0_center: f32,
    /// Whether the first two vertices were swapped.
    swapped: bool,
}

impl PlaneSetup {
    /// The setup of the window positions `w` (in the order the draw module
    /// submits them) of a triangle. llvmpipe first orders the vertices
    /// counter-clockwise on the screen: when the snapped PNG area (twice
    /// signed) is positive, a back face in GL's terms, it swaps the first
    /// two (`swap`). Then, in `f32`:
    ///
    /// ```text
    /// (dx01, dy01) = p0 - p1;   (dx20, dy20) = p2 - p0
    /// ooa = 1 / (dx01 dy20 - dy01 dx20)
    /// ```
    #[inline(always)]
    pub fn new(w: [[f32; 3]; 3], swap: bool) -> Self {
        let swapped = swap;
        let [p0, p1, p2] = if swapped { [w[1], w[0], w[2]] } else { w };
        let (dx01, dy01) = (p0[0] - p1[0], p0[1] - p1[1]);
        let (dx20, dy20) = (p2[0] - p0[0], p2[1] - p0[1]);
        let e = dx01 * dy20;
        let f = dy01 * dx20;
        let ooa = 1.0 / (e - f);
        Self {
            dx01_ooa: dx01 * ooa,
            dy01_ooa: dy01 * ooa,
            dx20_ooa: dx20 * ooa,
            dy20_ooa: dy20 * ooa,
            x0_center: p0[0] - 0.5,
            y0_center: p0[1] - 0.5,
            swapped,
        }
    }

    /// The plane `[a0, da/dx, da/dy]` of the attribute whose values at the
    /// three vertices (in submitted order) are `a` (llvmpipe's
    /// `calc_coef4`, in `f32`):
    ///
    /// ```text
    /// da01 = a0 - a1;   da20 = a2 - a0
    /// da/dx = da01 (dy20 ooa) - da20 (dy01 ooa)
    /// da/dy = da20 (dx01 ooa) - da01 (dx20 ooa)
    /// a0'   = a0 - (da/dx (x0 - 0.5) + da/dy (y0 - 0.5))
    /// ```
    #[inline(always)]
    pub fn plane(&self, a: [f32; 3]) -> [f32; 3] {
        let [a0, a1, a2] = if self.swapped { [a[1], a[0], a[2]] } else { a };
        let da01 = a0 - a1;
        let da20 = a2 - a0;
        let dadx = da01 * self.dy20_ooa - da20 * self.dy01_ooa;
        let dady = da20 * self.dx01_ooa - da01 * self.dx20_ooa;
        let at0 = a0 - (dadx * self.x0_center + dady * self.y0_center);
        [at0, dadx, dady]
    }
}

/// The plane setup of the triangle with clip positions `clip` (window
/// positions computed fused where `fused[i]`, see
/// [`crate::clip::mesa_piece`]) in a viewport of half sides `half`, and
/// its vertices' `oow_i = 1 / w_i` (llvmpipe's `apply_perspective_corr`);
/// `swap` as [`PlaneSetup::new`]. A perspective-correct attribute's plane
/// is `setup.plane([a_0 oow_0, a_1 oow_1, a_2 oow_2])`, that of `1/w`
/// `setup.plane(oow)`.
#[inline(always)]
pub(crate) fn perspective_setup(
    clip: [[f32; 4]; 3],
    fused: [bool; 3],
    half: [f32; 2],
    swap: bool,
) -> (PlaneSetup, [f32; 3]) {
    // Written out (no closures or `array::map`): this is inlined into the
    // AVX2+FMA kernels, where `mul_add` is one instruction; an out-of-line
    // copy would call the software `fmaf`.
    let (hw, hh) = (half[0], half[1]);
    let win = [
        window_position(clip[0], hw, hh, fused[0]),
        window_position(clip[1], hw, hh, fused[1]),
        window_position(clip[2], hw, hh, fused[2]),
    ];
    let oow = [1.0 / clip[0][3], 1.0 / clip[1][3], 1.0 / clip[2][3]];
    (PlaneSetup::new(win, swap), oow)
}

/// The planes of a Gouraud triangle's colour, as llvmpipe interpolates a
/// perspective-correct colour: `w` is the plane of `1/w` (the window
/// position's fourth component), `c[j]` that of channel `j` times `1/w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ColorPlanes {
    pub w: [f32; 3],
    pub c: [[f32; 3]; 3],
}

impl ColorPlanes {
    /// The planes of the triangle with clip positions `clip` (submitted
    /// order, none cut by the clipper) and colours `rgb` at its vertices, in
    /// a viewport of half sides `half = [W/2, H/2]`; `swap` as
    /// [`PlaneSetup::new`]. Per vertex (llvmpipe's
    /// `apply_perspective_corr`): `oow_i = 1 / w_i`, the channel premultiplied
    /// `c_i oow_i`.
    #[inline(always)]
    pub fn new(clip: [[f32; 4]; 3], half: [f32; 2], rgb: [[f32; 3]; 3], swap: bool) -> Self {
        Self::with_fused(clip, [true; 3], half, rgb, swap)
    }

    /// As [`ColorPlanes::new`], for vertices whose window positions are
    /// computed fused (`fused[i]`: llvmpipe's own vertices) or not (the
    /// clipper's new vertices, see [`crate::clip::mesa_piece`]).
    #[inline(always)]
    pub fn with_fused(
        clip: [[f32; 4]; 3],
        fused: [bool; 3],
        half: [f32; 2],
        rgb: [[f32; 3]; 3],
        swap: bool,
    ) -> Self {
        let (setup, oow) = perspective_setup(clip, fused, half, swap);
        let mut c = [[0.0; 3]; 3];
        for (j, cj) in c.iter_mut().enumerate() {
            *cj = setup.plane([rgb[0][j] * oow[0], rgb[1][j] * oow[1], rgb[2][j] * oow[2]]);
        }
        Self {
            w: setup.plane(oow),
            c,
        }
    }

    /// The colour at pixel `(x, y)` (integer pixel indices, PNG rows), as
    /// llvmpipe's fragment shader computes it:
    ///
    /// ```text
    /// oow = fma(dw/dy, y, fma(dw/dx, x, w0))
    /// c_j = fma(dc_j/dy, y, fma(dc_j/dx, x, c_j0)) * (1 / oow)
    /// ```
    #[inline(always)]
    pub fn at(&self, x: f32, y: f32) -> [f32; 3] {
        let inv = 1.0 / depth_at(&self.w, x, y);
        [
            depth_at(&self.c[0], x, y) * inv,
            depth_at(&self.c[1], x, y) * inv,
            depth_at(&self.c[2], x, y) * inv,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_interpolate_perspective_correct_colours() {
        // A triangle with different w at its vertices.
        let clip = [
            [-0.5f32, -0.4, 0.1, 1.0],
            [1.2, -0.2, 0.5, 2.0],
            [0.1, 1.5, 0.9, 3.0],
        ];
        let rgb = [[1.0f32, 0.0, 0.25], [0.0, 1.0, 0.5], [0.0, 0.0, 1.0]];
        let half = [64.0f32, 48.0];
        let win = clip.map(|c| window_position(c, half[0], half[1], true));
        let png_area = {
            let (ux, uy) = (win[1][0] - win[0][0], win[1][1] - win[0][1]);
            let (vx, vy) = (win[2][0] - win[0][0], win[2][1] - win[0][1]);
            ((ux * vy - uy * vx) * 65536.0) as i64
        };
        let p = ColorPlanes::new(clip, half, rgb, png_area > 0);
        // The exact perspective-correct colour at a pixel centre, in f64.
        let exact = |x: f64, y: f64| -> [f64; 3] {
            let v = win.map(|v| v.map(f64::from));
            let d = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1])
                - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
            let l1 =
                ((x - v[0][0]) * (v[2][1] - v[0][1]) - (y - v[0][1]) * (v[2][0] - v[0][0])) / d;
            let l2 =
                ((v[1][0] - v[0][0]) * (y - v[0][1]) - (v[1][1] - v[0][1]) * (x - v[0][0])) / d;
            let l = [1.0 - l1 - l2, l1, l2];
            let q: [f64; 3] = std::array::from_fn(|i| l[i] / f64::from(clip[i][3]));
            let s = q[0] + q[1] + q[2];
            std::array::from_fn(|j| (0..3).map(|i| q[i] * f64::from(rgb[i][j])).sum::<f64>() / s)
        };
        for (x, y) in [(50, 40), (60, 30), (70, 20), (45, 25)] {
            let got = p.at(x as f32, y as f32);
            let want = exact(x as f64 + 0.5, y as f64 + 0.5);
            for j in 0..3 {
                assert!(
                    (f64::from(got[j]) - want[j]).abs() < 1e-5,
                    "{x} {y} {j}: {got:?} {want:?}"
                );
            }
        }
        // Either winding, llvmpipe's order: the same planes.
        let swapped = [clip[1], clip[0], clip[2]];
        let rgb_s = [rgb[1], rgb[0], rgb[2]];
        assert_eq!(ColorPlanes::new(swapped, half, rgb_s, png_area < 0), p);
    }
}
