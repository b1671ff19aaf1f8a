//! The depth buffer's number format: 24-bit unsigned normalised depth, as
//! OpenGL's usual default framebuffer (and glref's Mesa llvmpipe context,
//! `Z24`).
//!
//! A fragment's window depth `z_w` (already clamped to `[0, 1]`) is stored
//! and compared as the integer `D = round(z_w (2^24 - 1))`, the product taken
//! in `f32` and rounded half to even, which is how llvmpipe converts it
//! (`lp_build_clamped_float_to_unsigned_norm` for a destination of 24 bits,
//! the float's mantissa plus one: multiply by `2^24 - 1`, then `iround`).
//! Two fragments whose depths round to the same `D` tie, so under
//! [`DepthFunc::Less`](crate::DepthFunc::Less) the first one drawn keeps the
//! pixel, as on a GPU; with `f32` depths the later one would win or lose by
//! a difference the buffer cannot hold.
//!
//! lumen keeps the depth buffer in `f32` and stores `D / (2^24 - 1)`
//! ([`quantize_depth`]): for distinct `D` these quotients are distinct and in
//! the same order (their spacing, `1 / (2^24 - 1)`, is more than one `f32`
//! ulp below 1), `0` and `1` stay exact (a cleared buffer of 1 is the
//! largest depth, `D = 2^24 - 1`), and every depth test on them gives the
//! result of the integer test.
//!
//! The depth itself is interpolated as llvmpipe does: a plane set up in
//! `f32` from the window positions of each (clipped) triangle, relative to
//! pixel `(0, 0)` ([`llvmpipe_plane`]), evaluated with two fused
//! multiply-adds at the pixel ([`depth_at`]), so that a depth near a
//! rounding boundary of the 24-bit steps falls on the same side.

/// `2^24 - 1`, the largest 24-bit depth.
pub(crate) const DEPTH_MAX: f32 = 16_777_215.0;

/// The depth `z` (in `[0, 1]`, or NaN) as the 24-bit depth buffer holds it:
///
/// ```text
/// D = round_half_even(fl(z (2^24 - 1)));   quantize_depth(z) = fl(D / (2^24 - 1))
/// ```
///
/// The rounding is written as `(y + 2^23) - 2^23` below `2^23` (above it
/// every `f32` is an integer), two selects that vectorise. NaN stays NaN
/// and `-0` stays `-0`.
#[inline(always)]
pub(crate) fn quantize_depth(z: f32) -> f32 {
    const BIG: f32 = 8_388_608.0; // 2^23
    let y = z * DEPTH_MAX;
    // `copysign` keeps `-0` (as the hardware rounding does).
    let r = if y < BIG {
        ((y + BIG) - BIG).copysign(y)
    } else {
        y
    };
    r / DEPTH_MAX
}

/// [`quantize_depth`] of eight lanes (AVX2): the same operations, with the
/// hardware's round-to-nearest-even.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn quantize_depth_avx2(z: std::arch::x86_64::__m256) -> std::arch::x86_64::__m256 {
    use std::arch::x86_64::*;
    #[allow(unsafe_code)]
    // SAFETY: only called from the AVX2 kernels, which run when AVX2 was
    // detected.
    unsafe {
        let max = _mm256_set1_ps(DEPTH_MAX);
        let y = _mm256_mul_ps(z, max);
        let r = _mm256_round_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(y);
        _mm256_div_ps(r, max)
    }
}

/// [`quantize_depth`] of sixteen lanes (AVX-512).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn quantize_depth_avx512(z: std::arch::x86_64::__m512) -> std::arch::x86_64::__m512 {
    use std::arch::x86_64::*;
    #[allow(unsafe_code)]
    // SAFETY: only called from the AVX-512 kernels, which run when AVX-512F
    // was detected.
    unsafe {
        let max = _mm512_set1_ps(DEPTH_MAX);
        let y = _mm512_mul_ps(z, max);
        let r = _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(y);
        _mm512_div_ps(r, max)
    }
}

/// The window position `(x_w, y_w, z_w)` of clip position `c` as Mesa's
/// draw module computes it (PNG rows: `y` down), for llvmpipe's depth plane
/// ([`llvmpipe_plane`]): `1/w` once, `x_w = fma(x/w, W/2, W/2)` and
/// `y_w = fma(y/w, -H/2, H/2)` for a vertex of the submitted triangle
/// (`fused`, the LLVM vertex path), or a multiply and an add for a vertex the
/// clipper made (its C code); `z_w = (z/w) 0.5 + 0.5`, the same either way
/// (the product by 0.5 is exact).
#[inline(always)]
pub(crate) fn window_position(c: [f32; 4], half_w: f32, half_h: f32, fused: bool) -> [f32; 3] {
    let iw = 1.0 / c[3];
    let (x, y, z) = (c[0] * iw, c[1] * iw, c[2] * iw);
    let zw = z * 0.5 + 0.5;
    if fused {
        [x.mul_add(half_w, half_w), y.mul_add(-half_h, half_h), zw]
    } else {
        [x * half_w + half_w, y * -half_h + half_h, zw]
    }
}

/// The depth plane `[a0, dz/dx, dz/dy]` of a triangle as llvmpipe's triangle
/// setup computes it (`lp_state_setup.c`, `init_args` and `emit_coef4`),
/// from the window positions `w` of its vertices in the order the draw
/// module submits them. llvmpipe first orders them counter-clockwise on the
/// screen: when the (twice signed) PNG area `png_area` of the snapped
/// positions is positive it swaps the first two (`triangle_both` with the
/// last vertex provoking). Then, every operation in `f32`:
///
/// ```text
/// (dx01, dy01) = p0 - p1;   (dx20, dy20) = p2 - p0
/// ooa = 1 / (dx01 dy20 - dy01 dx20)
/// dz01 = z0 - z1;   dz20 = z2 - z0
/// dz/dx = dz01 (dy20 ooa) - dz20 (dy01 ooa)
/// dz/dy = dz20 (dx01 ooa) - dz01 (dx20 ooa)
/// a0 = z0 - (dz/dx (x0 - 0.5) + dz/dy (y0 - 0.5))
/// ```
///
/// `a0` is the depth at the centre of pixel `(0, 0)`, extrapolated from
/// the triangle, and [`depth_at`] evaluates the plane at a pixel as the
/// fragment shader does. Reproducing these roundings is what makes two
/// surfaces that meet or overlap tie or win as on Mesa (the 24-bit depths,
/// [`quantize_depth`], differ by a unit or two from the exact ones at the
/// far side of a 1920-pixel image).
#[inline]
pub(crate) fn llvmpipe_plane(w: [[f32; 3]; 3], png_area: i64) -> [f32; 3] {
    let [p0, p1, p2] = if png_area > 0 { [w[1], w[0], w[2]] } else { w };
    let (dx01, dy01) = (p0[0] - p1[0], p0[1] - p1[1]);
    let (dx20, dy20) = (p2[0] - p0[0], p2[1] - p0[1]);
    let e = dx01 * dy20;
    let f = dy01 * dx20;
    let ooa = 1.0 / (e - f);
    let (dx20_ooa, dy20_ooa) = (dx20 * ooa, dy20 * ooa);
    let (dx01_ooa, dy01_ooa) = (dx01 * ooa, dy01 * ooa);
    let dz01 = p0[2] - p1[2];
    let dz20 = p2[2] - p0[2];
    let dzdx = dz01 * dy20_ooa - dz20 * dy01_ooa;
    let dzdy = dz20 * dx01_ooa - dz01 * dx20_ooa;
    let a0 = p0[2] - (dzdx * (p0[0] - 0.5) + dzdy * (p0[1] - 0.5));
    [a0, dzdx, dzdy]
}

/// The depth plane `z` ([`llvmpipe_plane`]) at pixel `(x, y)` (integer
/// pixel indices, PNG rows), as llvmpipe's fragment shader interpolates it
/// (`lp_bld_interp.c`, two fused multiply-adds):
/// `z_w = fma(dz/dy, y, fma(dz/dx, x, a0))`.
#[inline(always)]
pub(crate) fn depth_at(z: &[f32; 3], x: f32, y: f32) -> f32 {
    z[2].mul_add(y, z[1].mul_add(x, z[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integer llvmpipe stores.
    fn d24(z: f32) -> u32 {
        (z * DEPTH_MAX).round_ties_even() as u32
    }

    #[test]
    fn ends_stay_exact() {
        assert_eq!(quantize_depth(0.0), 0.0);
        assert_eq!(quantize_depth(1.0), 1.0);
        assert!(quantize_depth(f32::NAN).is_nan());
    }

    #[test]
    fn ties_and_order_are_the_integer_ones() {
        // Near 1 (the densest f32 values against the 24-bit steps), near 0.5
        // (where the rounding of the product changes) and near 0.
        let mut zs = Vec::new();
        for base in [1.0f32, 0.5, 0.25, 1e-3, 0.999_9] {
            let mut z = base;
            for _ in 0..2000 {
                zs.push(z);
                z = f32::from_bits(z.to_bits() - 1);
            }
        }
        for w in zs.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (qa, qb) = (quantize_depth(a), quantize_depth(b));
            assert_eq!(qa == qb, d24(a) == d24(b), "{a} {b}");
            assert_eq!(qa < qb, d24(a) < d24(b), "{a} {b}");
            assert_eq!(qa, d24(a) as f32 / DEPTH_MAX);
        }
    }

    #[test]
    fn llvmpipe_plane_interpolates_the_window_depth() {
        // A triangle in PNG window coordinates (x, y, z_w).
        let w = [[10.25, 3.5, 0.25], [90.75, 20.0, 0.75], [30.0, 70.5, 0.5]];
        let area = |w: &[[f32; 3]; 3]| {
            let (ux, uy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            let (vx, vy) = (w[2][0] - w[0][0], w[2][1] - w[0][1]);
            ((ux * vy - uy * vx) * 65536.0) as i64
        };
        let z = llvmpipe_plane(w, area(&w));
        // The exact plane through the three vertices, at pixel centres.
        let exact = |x: f64, y: f64| {
            let p = w.map(|v| v.map(f64::from));
            let d = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
            let b1 =
                ((x - p[0][0]) * (p[2][1] - p[0][1]) - (y - p[0][1]) * (p[2][0] - p[0][0])) / d;
            let b2 =
                ((p[1][0] - p[0][0]) * (y - p[0][1]) - (p[1][1] - p[0][1]) * (x - p[0][0])) / d;
            p[0][2] + b1 * (p[1][2] - p[0][2]) + b2 * (p[2][2] - p[0][2])
        };
        for (x, y) in [(10, 3), (50, 30), (89, 20), (30, 69), (0, 0)] {
            let got = f64::from(depth_at(&z, x as f32, y as f32));
            assert!(
                (got - exact(x as f64 + 0.5, y as f64 + 0.5)).abs() < 1e-6,
                "{x} {y}"
            );
        }
        // Either winding gives llvmpipe's counter-clockwise order.
        let swapped = [w[1], w[0], w[2]];
        assert_eq!(llvmpipe_plane(swapped, area(&swapped)), z);
    }

    #[test]
    fn window_position_is_the_draw_modules() {
        let c = [0.3f32, -0.7, 0.2, 1.7];
        let [x, y, z] = window_position(c, 960.0, 540.0, true);
        let iw = 1.0 / 1.7f32;
        assert_eq!(x, (0.3 * iw).mul_add(960.0, 960.0));
        assert_eq!(y, (-0.7 * iw).mul_add(-540.0, 540.0));
        assert_eq!(z, (0.2 * iw).mul_add(0.5, 0.5));
        let [xu, yu, zu] = window_position(c, 960.0, 540.0, false);
        assert_eq!(xu, 0.3 * iw * 960.0 + 960.0);
        assert_eq!(yu, -0.7 * iw * -540.0 + 540.0);
        assert_eq!(zu, z);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_is_the_scalar() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        use std::arch::x86_64::*;
        let zs = [0.0f32, 1.0, 0.5, 0.123_456_78, 0.999_999_9, 1e-7, -0.0, 0.3];
        let mut out = [0.0f32; 8];
        #[allow(unsafe_code)]
        // SAFETY: AVX2 was detected above; the arrays hold eight lanes.
        unsafe {
            let v = quantize_depth_avx2(_mm256_loadu_ps(zs.as_ptr()));
            _mm256_storeu_ps(out.as_mut_ptr(), v);
        }
        for (z, o) in zs.iter().zip(out) {
            assert_eq!(o.to_bits(), quantize_depth(*z).to_bits(), "{z}");
        }
    }
}
