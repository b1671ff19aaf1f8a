//! The interpolation planes of a triangle (perspective-correct barycentrics
//! over `w`), in `f64` and with AVX2.

use super::*;

/// The planes of a triangle, computed when its first piece turns out to cover
/// a pixel centre's bounding box (most tiny triangles never need them).
pub(super) struct LazyPlanes {
    pub(super) clip: [Vec4; 3],
    pub(super) planes: Option<Option<Planes>>,
}

impl LazyPlanes {
    #[inline]
    pub(super) fn get(&mut self, vp: &Viewport) -> Option<&Planes> {
        self.planes
            .get_or_insert_with(|| Planes::new(vp, &self.clip))
            .as_ref()
    }
}

/// The interpolation planes of a submitted triangle in PNG window coordinates.
///
/// With the homogeneous window positions `c_i = (X_i, Y_i, w_i)`,
/// `X_i = (x_i + w_i) W/2`, `Y_i = (w_i - y_i) H/2` (so the pixel position is
/// `(X_i / w_i, Y_i / w_i)`), the matrix `M = [c_0 c_1 c_2]` maps the
/// perspective-correct barycentrics `b` scaled by `1/w` to the pixel:
/// `M (b / w) = (x, y, 1)`. So `f_i(x, y) = b_i / w` is the `i`-th row of
/// `M^-1 = [c_1 x c_2; c_2 x c_0; c_0 x c_1] / det M` applied to `(x, y, 1)`:
/// linear in the pixel position, set up once per triangle, valid for vertices
/// behind the eye, and unchanged by clipping. Then `1/w = sum f_i`,
/// `b_i = f_i / sum f`, and the window depth `z_w = (1 + sum f_i z_i) / 2`
/// is linear in window space.
pub(super) struct Planes {
    pub(super) rows: [[f64; 3]; 3],
    pub(super) z: [f64; 3],
}

impl Planes {
    /// `None` when `det M` is zero or not finite (the triangle's plane passes
    /// through the eye, or the coordinates overflow f64).
    #[inline(always)]
    pub(super) fn new(vp: &Viewport, c: &[Vec4; 3]) -> Option<Self> {
        let hw = vp.width as f64 * 0.5;
        let hh = vp.height as f64 * 0.5;
        let m: [[f64; 3]; 3] = std::array::from_fn(|i| {
            let (x, y, w) = (c[i].x as f64, c[i].y as f64, c[i].w as f64);
            [(x + w) * hw, (w - y) * hh, w]
        });
        let r0 = cross(m[1], m[2]);
        let r1 = cross(m[2], m[0]);
        let r2 = cross(m[0], m[1]);
        let det = dot(m[0], r0);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let rows = [r0, r1, r2].map(|r| r.map(|v| v * inv));
        if !rows.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        let zc = [c[0].z as f64, c[1].z as f64, c[2].z as f64];
        let z = std::array::from_fn(|k| {
            let s = 0.5 * (zc[0] * rows[0][k] + zc[1] * rows[1][k] + zc[2] * rows[2][k]);
            if k == 2 { s + 0.5 } else { s }
        });
        Some(Self { rows, z })
    }

    /// The planes relative to the pixel centre `(rx, ry)`, in f32.
    #[inline(always)]
    pub(super) fn at(&self, rx: f64, ry: f64) -> ([[f32; 3]; 3], [f32; 3]) {
        let rel = |r: &[f64; 3]| {
            [
                (r[0] * rx + r[1] * ry + r[2]) as f32,
                r[0] as f32,
                r[1] as f32,
            ]
        };
        (
            [rel(&self.rows[0]), rel(&self.rows[1]), rel(&self.rows[2])],
            rel(&self.z),
        )
    }
}

/// `Planes::new(vp, c)?.at(rx, ry)` with AVX2, four f64 lanes at a time:
/// the same operations on the same values in the same order (products and
/// sums are commutative in IEEE arithmetic, and lanes that keep a value are
/// blended rather than given `+ 0`), so the same bits.
///
/// Lanes hold the components `(X, Y, w)` of `M`'s columns; the cofactor rows
/// are `c_a.yzx c_b.zxy - c_a.zxy c_b.yzx`, and the four planes (three
/// `f_i` and `z`) are transposed to lanes for the evaluation at `(rx, ry)`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn planes_at_avx2(
    vp: &Viewport,
    c: [Vec4; 3],
    rx: f64,
    ry: f64,
) -> Option<([[f32; 3]; 3], [f32; 3])> {
    use std::arch::x86_64::*;
    let hw = vp.width as f64 * 0.5;
    let hh = vp.height as f64 * 0.5;
    let scale = _mm256_setr_pd(hw, hh, 1.0, 1.0);
    let sign = _mm256_setr_pd(1.0, -1.0, 1.0, 1.0);
    // (x + w) hw, (w - y) hh, w (and w in the unused lane).
    let column = |v: Vec4| {
        let p = _mm256_cvtps_pd(_mm_setr_ps(v.x, v.y, v.w, v.w));
        let w = _mm256_set1_pd(v.w as f64);
        let sum = _mm256_add_pd(_mm256_mul_pd(p, sign), w);
        _mm256_mul_pd(_mm256_blend_pd::<0b1100>(sum, p), scale)
    };
    let m = [column(c[0]), column(c[1]), column(c[2])];
    let yzx = |a: __m256d| _mm256_permute4x64_pd::<0b11_00_10_01>(a);
    let zxy = |a: __m256d| _mm256_permute4x64_pd::<0b11_01_00_10>(a);
    let cross = |a: __m256d, b: __m256d| {
        _mm256_sub_pd(_mm256_mul_pd(yzx(a), zxy(b)), _mm256_mul_pd(zxy(a), yzx(b)))
    };
    let r = [cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])];
    let p = _mm256_mul_pd(m[0], r[0]);
    let det = lane(p, 0) + lane(p, 1) + lane(p, 2);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = _mm256_set1_pd(1.0 / det);
    let rows = [
        _mm256_mul_pd(r[0], inv),
        _mm256_mul_pd(r[1], inv),
        _mm256_mul_pd(r[2], inv),
    ];
    let inf = _mm256_set1_pd(f64::INFINITY);
    let abs = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
    let mut finite = 0b111;
    for row in rows {
        let ok = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_and_pd(row, abs), inf);
        finite &= _mm256_movemask_pd(ok);
    }
    if finite != 0b111 {
        return None;
    }
    let zc = |i: usize| _mm256_set1_pd(c[i].z as f64);
    let zs = _mm256_mul_pd(
        _mm256_set1_pd(0.5),
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(zc(0), rows[0]), _mm256_mul_pd(zc(1), rows[1])),
            _mm256_mul_pd(zc(2), rows[2]),
        ),
    );
    let z = _mm256_blend_pd::<0b0100>(zs, _mm256_add_pd(zs, _mm256_set1_pd(0.5)));
    // Transpose rows (r0, r1, r2, z) x components into components x planes.
    let t0 = _mm256_unpacklo_pd(rows[0], rows[1]); // r0.0 r1.0 r0.2 r1.2
    let t1 = _mm256_unpackhi_pd(rows[0], rows[1]); // r0.1 r1.1 r0.3 r1.3
    let t2 = _mm256_unpacklo_pd(rows[2], z); // r2.0 z.0 r2.2 z.2
    let t3 = _mm256_unpackhi_pd(rows[2], z); // r2.1 z.1 ...
    let c0 = _mm256_permute2f128_pd::<0x20>(t0, t2);
    let c1 = _mm256_permute2f128_pd::<0x20>(t1, t3);
    let c2 = _mm256_permute2f128_pd::<0x31>(t0, t2);
    let at = _mm256_add_pd(
        _mm256_add_pd(
            _mm256_mul_pd(c0, _mm256_set1_pd(rx)),
            _mm256_mul_pd(c1, _mm256_set1_pd(ry)),
        ),
        c2,
    );
    let (a, dx, dy) = (
        to_array_f32(_mm256_cvtpd_ps(at)),
        to_array_f32(_mm256_cvtpd_ps(c0)),
        to_array_f32(_mm256_cvtpd_ps(c1)),
    );
    let plane = |i: usize| [a[i], dx[i], dy[i]];
    Some(([plane(0), plane(1), plane(2)], plane(3)))
}

/// Lane `i` of an f64 vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
pub(super) fn lane(v: std::arch::x86_64::__m256d, i: usize) -> f64 {
    use std::arch::x86_64::*;
    let half = if i < 2 {
        _mm256_castpd256_pd128(v)
    } else {
        _mm256_extractf128_pd::<1>(v)
    };
    if i.is_multiple_of(2) {
        _mm_cvtsd_f64(half)
    } else {
        _mm_cvtsd_f64(_mm_unpackhi_pd(half, half))
    }
}

/// The four lanes of an f32 vector.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
pub(super) fn to_array_f32(v: std::arch::x86_64::__m128) -> [f32; 4] {
    use std::arch::x86_64::*;
    [
        _mm_cvtss_f32(v),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b01_01_01_01>(v, v)),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b10_10_10_10>(v, v)),
        _mm_cvtss_f32(_mm_shuffle_ps::<0b11_11_11_11>(v, v)),
    ]
}
