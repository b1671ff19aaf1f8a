//! The viewport of triangle setup: clip space to PNG window coordinates,
//! snapping, and the fast-path error bounds.

use super::*;

/// The viewport: maps clip space to PNG window coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Viewport {
    pub width: u32,
    pub height: u32,
    pub(super) half_w: f32,
    pub(super) half_h: f32,
    /// Guard band in NDC: `|x / w| <= gx` keeps `x_w` in the guard band.
    pub(super) gx: f32,
    pub(super) gy: f32,
    /// Bound `D` on the snapping error of a near vertex, and the margin `M`
    /// of the facing fast path (see [`facing_from_area`]); `D = 0` disables
    /// the fast path.
    pub(super) snap_err: i64,
    pub(super) det_margin: i64,
}

impl Viewport {
    pub fn new(width: u32, height: u32) -> Self {
        let g = 2.0 * GUARD_BAND as f64;
        let (hw, hh) = (width as f64 * 0.5, height as f64 * 0.5);
        // See `facing_from_area` for both bounds (slightly enlarged
        // constants cover the f64 rounding of these expressions).
        let s = hw.max(hh);
        let (snap_err, det_margin) = if s <= 65536.0 {
            let d = 0.5 + 256.0 * 13.02 * s * 2f64.powi(-24);
            let m = 65536.0 * hw * hh * 384.02 * 2f64.powi(-53);
            (d.ceil() as i64, (m.ceil() as i64).max(1))
        } else {
            (0, 0)
        };
        Self {
            width,
            height,
            half_w: width as f32 * 0.5,
            half_h: height as f32 * 0.5,
            // No guard band, as llvmpipe: a triangle crossing a side of
            // the view volume is clipped (see the `clip` module). `g`
            // still bounds what the fixed-point arithmetic can take.
            gx: (g / width as f64 - 1.0).min(1.0) as f32,
            gy: (g / height as f64 - 1.0).min(1.0) as f32,
            snap_err,
            det_margin,
        }
    }

    /// The unsnapped PNG window position (y down) of a clip-space point,
    /// in f64: `((x/w + 1) W/2, (1 - y/w) H/2)`.
    pub fn window_png(&self, c: [f32; 4]) -> [f64; 2] {
        let (x, y, w) = (c[0] as f64, c[1] as f64, c[3] as f64);
        [
            (x / w + 1.0) * self.half_w as f64,
            (1.0 - y / w) * self.half_h as f64,
        ]
    }

    /// The snapped fixed-point PNG position of a clip-space point with
    /// `w > 0`: `round(256 x_w)` and `round(256 (H - y_w))`, rounding to
    /// nearest with ties to even, clamped to the guard band.
    ///
    /// The window coordinates are evaluated in f32 exactly as llvmpipe's
    /// draw module does for a top-down framebuffer: `a = x * (1/w)`, then
    /// `x_w = fma(a, W/2, W/2)` and `H - y_w = fma(y * (1/w), -H/2, H/2)`,
    /// one rounding each (`lp_build_fmuladd`, fused on an FMA CPU; rounding
    /// the product first moved a vertex to another 1/256 pixel in glref's
    /// fill8 scene). (Computing `y_w` first and subtracting it from `H`
    /// rounds differently too.)
    #[inline]
    pub(super) fn snap(&self, c: [f32; 4]) -> [i32; 2] {
        self.snap_with::<false>(c)
    }

    /// [`Viewport::snap`]; with `FMA` the fused multiply-add and the rounding
    /// are the hardware instructions (`f32::mul_add`, `round_ties_even`; for
    /// code compiled with the `fma` target feature), which give the same
    /// bits as [`fused_viewport`] and [`round_even`].
    #[inline(always)]
    pub(super) fn snap_with<const FMA: bool>(&self, c: [f32; 4]) -> [i32; 2] {
        let iw = 1.0 / c[3];
        let (x, y) = if FMA {
            (
                (c[0] * iw).mul_add(self.half_w, self.half_w),
                (c[1] * iw).mul_add(-self.half_h, self.half_h),
            )
        } else {
            (
                fused_viewport(c[0] * iw, self.half_w),
                fused_viewport(c[1] * iw, -self.half_h),
            )
        };
        let round = |v: f32| {
            if FMA {
                v.round_ties_even()
            } else {
                round_even(v)
            }
        };
        let fx = (round(x * ONE as f32) as i32).clamp(-FIXED_LIMIT, FIXED_LIMIT);
        let fy = (round(y * ONE as f32) as i32).clamp(-FIXED_LIMIT, FIXED_LIMIT);
        [fx, fy]
    }
}

/// `fma(a, s, |s|)`, `a s + |s|` rounded once to f32, without a libm call
/// (`f32::mul_add` is a call to `fmaf` on x86-64's baseline).
///
/// `a s` is exact in f64 (24 + 15 significant bits, `|s| = W/2 <= 8192`
/// being a multiple of 1/2); the sum `a s + |s|` is rounded to odd in f64
/// (rounded to nearest, its error recovered exactly with Knuth's TwoSum,
/// and an inexact result replaced by its odd neighbour on the side of the
/// exact value), and rounding that to f32 gives the correctly rounded sum,
/// because 53 >= 24 + 2 (Boldo and Melquiond, "Emulation of FMA and
/// correctly rounded sums: proved algorithms using rounding to odd").
/// Non-finite input gives a non-finite result.
#[inline]
pub(super) fn fused_viewport(a: f32, s: f32) -> f32 {
    let p = f64::from(a) * f64::from(s);
    let h = f64::from(s.abs());
    let sum = p + h;
    if !sum.is_finite() {
        return sum as f32;
    }
    let bp = sum - h;
    let err = (p - bp) + (h - (sum - bp));
    let bits = sum.to_bits();
    let odd = if err != 0.0 && bits & 1 == 0 {
        // Step one f64 towards the exact value (magnitude up when the
        // error has the sum's sign).
        f64::from_bits(if (err > 0.0) == (sum > 0.0) {
            bits + 1
        } else {
            bits - 1
        })
    } else {
        sum
    };
    odd as f32
}

/// `v.round_ties_even()` without a libm call (x86-64's baseline has no
/// rounding instruction): below `2^23` in magnitude, adding and subtracting
/// `2^23` rounds to an integer with ties to even; above, every f32 is an
/// integer already. NaN stays NaN (and the cast then gives 0).
#[inline]
pub(super) fn round_even(v: f32) -> f32 {
    const BIG: f32 = 8_388_608.0; // 2^23
    if v.abs() < BIG {
        let m = BIG.copysign(v);
        (v + m) - m
    } else {
        v
    }
}
