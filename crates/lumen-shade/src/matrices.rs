//! How the matrices of a draw are multiplied together: in `f64`, rounded
//! once (lumen's default, the most accurate), or as OpenGL does it, in `f32`
//! (Mesa's `matmul4`), which is what makes lumen's clip positions, eye-space
//! positions and hence vertex colours the very bits OpenGL computes.

use lumen_math::{Mat3, Mat4, Vec3};

/// The arithmetic of the products `M V = V M` (modelview) and
/// `P V M` (modelview-projection) of a draw.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum MatrixArithmetic {
    /// In `f64`, each product rounded once to `f32` at the end (default).
    #[default]
    F64,
    /// As OpenGL (Mesa) computes them: `MV = V x M`, then `MVP = P x MV`,
    /// each entry a left-to-right sum of four `f32` products
    /// ([`gl_matmul`]), and in eye space the normal matrix from Mesa's `f32`
    /// inverse of `MV` ([`gl_normal_matrix`]). With it, lumen's OpenGL preset reproduces Mesa's
    /// vertex positions bit for bit where the application gives OpenGL the
    /// same `V`, `M` and `P` (see the conformance suite).
    OpenGl,
}

/// The product `a b` of two `f32` matrices as Mesa's `matmul4`
/// (`src/mesa/math/m_matrix.c`) computes it: entry `(i, j)` is
///
/// ```text
/// p_ij = ((a_i0 b_0j + a_i1 b_1j) + a_i2 b_2j) + a_i3 b_3j
/// ```
///
/// every product and sum rounded to `f32` (no fused multiply-add: Mesa's
/// C code is compiled for the x86-64 baseline).
#[must_use]
pub fn gl_matmul(a: &Mat4, b: &Mat4) -> Mat4 {
    let (a, b) = (a.to_cols_array(), b.to_cols_array());
    // Column-major: entry (row i, column j) is at 4 j + i.
    let mut p = [0.0f32; 16];
    for i in 0..4 {
        for j in 0..4 {
            p[4 * j + i] = a[i] * b[4 * j]
                + a[4 + i] * b[4 * j + 1]
                + a[8 + i] * b[4 * j + 2]
                + a[12 + i] * b[4 * j + 3];
        }
    }
    Mat4::from_cols_array(&p)
}

/// The normal matrix of the modelview `mv` as OpenGL (Mesa) computes it:
/// the transpose of the upper 3x3 of Mesa's `f32` inverse of `mv`
/// (`m_matrix.c`), which first classifies the matrix from its entries
/// (`analyse_from_scratch`, as after `glLoadMatrix`) and then inverts it by
/// its class:
///
/// - identity: the identity;
/// - no rotation (a diagonal 3x3, `MATRIX_2D_NO_ROT`/`MATRIX_3D_NO_ROT`):
///   `1 / m_ii` on the diagonal;
/// - affine (`MATRIX_2D`, `MATRIX_3D`) with columns of equal length `s`
///   that are orthogonal (a rotation times a uniform scale): the transpose
///   divided by `s^2 = m_00^2 + m_01^2 + m_02^2`; orthonormal: the transpose;
/// - any other affine matrix (`invert_matrix_3d_general`): the adjugate
///   times `1 / det`, with `det` summed as its positive and negative
///   products apart (`pos + neg`);
/// - anything else (perspective or general 4x4, never a modelview in
///   practice): the `f64` inverse, rounded.
///
/// A singular matrix (`|det| < 1e-25`) has Mesa's identity inverse.
#[must_use]
pub fn gl_normal_matrix(mv: &Mat4) -> Mat3 {
    let inv = gl_inverse_3x3(&mv.to_cols_array());
    // The normal matrix is the inverse transposed: column j of the result
    // is row j of the inverse.
    let at = |r: usize, c: usize| inv[c * 3 + r];
    Mat3::from_cols(
        Vec3::new(at(0, 0), at(0, 1), at(0, 2)),
        Vec3::new(at(1, 0), at(1, 1), at(1, 2)),
        Vec3::new(at(2, 0), at(2, 1), at(2, 2)),
    )
}

/// Mesa's classification of a matrix from its entries
/// (`analyse_from_scratch` in `m_matrix.c`, as after `glLoadMatrix`): its
/// type and the geometry flags that decide how it is inverted and whether
/// it preserves lengths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum GlMatrixType {
    /// `MATRIX_IDENTITY`.
    Identity,
    /// `MATRIX_2D_NO_ROT` (`scaled`: `m_00 != 1` or `m_11 != 1`,
    /// `MAT_FLAG_GENERAL_SCALE`) or `MATRIX_3D_NO_ROT` (`scaled`: the
    /// diagonal is not `1` within `1e-6`, a uniform or general scale): a
    /// diagonal 3x3; `diag` is 2 or 3.
    NoRotation { diag: usize, scaled: bool },
    /// `MATRIX_2D` or `MATRIX_3D`: an affine matrix. `rotation`: no
    /// general scale and orthogonal columns (`MAT_FLAG_ROTATION` without
    /// `MAT_FLAG_GENERAL_SCALE`, so angle preserving); `uniform`: with
    /// that, columns of a common length other than 1
    /// (`MAT_FLAG_UNIFORM_SCALE`).
    Affine { rotation: bool, uniform: bool },
    /// `MATRIX_PERSPECTIVE` (any non-affine matrix).
    General,
}

/// [`GlMatrixType`] of the column-major `m`.
fn gl_analyse(m: &[f32; 16]) -> GlMatrixType {
    let zero = |i: usize| m[i] == 0.0;
    let one = |i: usize| m[i] == 1.0;
    if !(zero(3) && zero(7) && zero(11) && one(15)) {
        return GlMatrixType::General;
    }
    if one(0) && one(5) && one(10) && [1, 2, 4, 6, 8, 9, 12, 13, 14].iter().all(|&i| zero(i)) {
        return GlMatrixType::Identity;
    }
    let sq = |x: f32| x * x;
    const TOL2: f64 = 1e-6 * 1e-6;
    if [1, 2, 4, 6, 8, 9, 14].iter().all(|&i| zero(i)) && one(10) {
        return GlMatrixType::NoRotation {
            diag: 2,
            scaled: !(one(0) && one(5)),
        };
    }
    if [1, 2, 4, 6, 8, 9].iter().all(|&i| zero(i)) {
        let same = f64::from(sq(m[0] - m[5])) < TOL2 && f64::from(sq(m[0] - m[10])) < TOL2;
        return GlMatrixType::NoRotation {
            diag: 3,
            scaled: !same || f64::from(sq(m[0] - 1.0)) > TOL2,
        };
    }
    let is_2d = zero(8) && zero(9) && zero(2) && zero(6) && one(10) && zero(14);
    let dot2 = |a: usize, b: usize| m[a] * m[b] + m[a + 1] * m[b + 1];
    let dot3 = |a: usize, b: usize| m[a] * m[b] + m[a + 1] * m[b + 1] + m[a + 2] * m[b + 2];
    if is_2d {
        let (mm, m4m4, mm4) = (dot2(0, 0), dot2(4, 4), dot2(0, 4));
        // `SQ(mm - 1)`: `mm - 1` is an f32 minus an int, in f32.
        let general_scale = f64::from(sq(mm - 1.0)) > TOL2 || f64::from(sq(m4m4 - 1.0)) > TOL2;
        // MATRIX_2D never sets UNIFORM_SCALE: a scaled 2D matrix is general.
        let rotation = f64::from(sq(mm4)) <= TOL2;
        return GlMatrixType::Affine {
            rotation: rotation && !general_scale,
            uniform: false,
        };
    }
    let (c1, c2, c3, d1) = (dot3(0, 0), dot3(4, 4), dot3(8, 8), dot3(0, 4));
    let (uniform, general_scale) = if f64::from(sq(c1 - c2)) < TOL2 && f64::from(sq(c1 - c3)) < TOL2
    {
        // `SQ(c1 - 1.0)`: a double.
        ((f64::from(c1) - 1.0).powi(2) > TOL2, false)
    } else {
        (false, true)
    };
    let rotation = if f64::from(sq(d1)) < TOL2 {
        let cp = [
            m[1] * m[6] - m[2] * m[5],
            m[2] * m[4] - m[0] * m[6],
            m[0] * m[5] - m[1] * m[4],
        ];
        let d = [cp[0] - m[8], cp[1] - m[9], cp[2] - m[10]];
        f64::from(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) < TOL2
    } else {
        false
    };
    if general_scale || !rotation {
        GlMatrixType::Affine {
            rotation: false,
            uniform: false,
        }
    } else {
        GlMatrixType::Affine {
            rotation: true,
            uniform,
        }
    }
}

/// Whether Mesa takes the modelview `mv` for length preserving
/// (`_math_matrix_is_length_preserving`: only translation and rotation
/// flags, by [`gl_analyse`]'s classification with its `1e-6` tolerances):
/// the identity, a translation, a rotation (a 2D reflection counts, a 3D
/// one does not), none of them scaled.
#[must_use]
pub(crate) fn gl_is_length_preserving(mv: &Mat4) -> bool {
    match gl_analyse(&mv.to_cols_array()) {
        GlMatrixType::Identity => true,
        GlMatrixType::NoRotation { scaled, .. } => !scaled,
        GlMatrixType::Affine { rotation, uniform } => rotation && !uniform,
        GlMatrixType::General => false,
    }
}

/// The upper 3x3 of Mesa's `f32` inverse of the modelview `mv` (see
/// [`gl_normal_matrix`]), with no translation: what Mesa transforms a
/// distant light's eye-space position by when it lights in object space.
#[must_use]
pub(crate) fn gl_inverse_linear(mv: &Mat4) -> Mat4 {
    let a = gl_inverse_3x3(&mv.to_cols_array());
    Mat4::from_mat3(Mat3::from_cols_array(&a))
}

/// The upper 3x3 of Mesa's inverse of the column-major `m`, column-major.
fn gl_inverse_3x3(m: &[f32; 16]) -> [f32; 9] {
    const IDENTITY: [f32; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mat = |r: usize, c: usize| m[c * 4 + r];
    let out = |e: [[f32; 3]; 3]| -> [f32; 9] {
        // e[r][c] -> column-major
        std::array::from_fn(|k| e[k % 3][k / 3])
    };
    let (rotation, uniform) = match gl_analyse(m) {
        GlMatrixType::General => {
            let inv = Mat4::from_cols_array(m).as_dmat4().inverse().as_mat4();
            let a = inv.to_cols_array();
            return [a[0], a[1], a[2], a[4], a[5], a[6], a[8], a[9], a[10]];
        }
        GlMatrixType::Identity => return IDENTITY,
        GlMatrixType::NoRotation { diag, .. } => {
            // invert_matrix_2d_no_rot / invert_matrix_3d_no_rot.
            if (0..diag).any(|i| mat(i, i) == 0.0) {
                return IDENTITY;
            }
            let mut e = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            for (i, row) in e.iter_mut().enumerate().take(diag) {
                row[i] = 1.0 / mat(i, i);
            }
            return out(e);
        }
        GlMatrixType::Affine { rotation, uniform } => (rotation, uniform),
    };
    if rotation {
        // invert_matrix_3d, angle preserving: the transpose, scaled.
        let mut e = [[0.0f32; 3]; 3];
        let scale = if uniform {
            let s = mat(0, 0) * mat(0, 0) + mat(0, 1) * mat(0, 1) + mat(0, 2) * mat(0, 2);
            if s == 0.0 {
                return IDENTITY;
            }
            Some(1.0 / s)
        } else {
            None
        };
        for (r, row) in e.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = match scale {
                    Some(s) => s * mat(c, r),
                    None => mat(c, r),
                };
            }
        }
        return out(e);
    }
    // invert_matrix_3d_general.
    let mut pos = 0.0f32;
    let mut neg = 0.0f32;
    for t in [
        mat(0, 0) * mat(1, 1) * mat(2, 2),
        mat(1, 0) * mat(2, 1) * mat(0, 2),
        mat(2, 0) * mat(0, 1) * mat(1, 2),
        -mat(2, 0) * mat(1, 1) * mat(0, 2),
        -mat(1, 0) * mat(0, 1) * mat(2, 2),
        -mat(0, 0) * mat(2, 1) * mat(1, 2),
    ] {
        if t >= 0.0 {
            pos += t;
        } else {
            neg += t;
        }
    }
    let det = pos + neg;
    if f64::from(det.abs()) < 1e-25 {
        return IDENTITY;
    }
    let det = 1.0 / det;
    out([
        [
            (mat(1, 1) * mat(2, 2) - mat(2, 1) * mat(1, 2)) * det,
            -(mat(0, 1) * mat(2, 2) - mat(2, 1) * mat(0, 2)) * det,
            (mat(0, 1) * mat(1, 2) - mat(1, 1) * mat(0, 2)) * det,
        ],
        [
            -(mat(1, 0) * mat(2, 2) - mat(2, 0) * mat(1, 2)) * det,
            (mat(0, 0) * mat(2, 2) - mat(2, 0) * mat(0, 2)) * det,
            -(mat(0, 0) * mat(1, 2) - mat(1, 0) * mat(0, 2)) * det,
        ],
        [
            (mat(1, 0) * mat(2, 1) - mat(2, 0) * mat(1, 1)) * det,
            -(mat(0, 0) * mat(2, 1) - mat(2, 0) * mat(0, 1)) * det,
            (mat(0, 0) * mat(1, 1) - mat(1, 0) * mat(0, 1)) * det,
        ],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gl_matmul_is_the_f32_product() {
        let a = Mat4::from_cols_array(&std::array::from_fn(|k| (k as f32 * 0.37).sin()));
        let b = Mat4::from_cols_array(&std::array::from_fn(|k| (k as f32 * 0.61).cos()));
        let p = gl_matmul(&a, &b);
        // Within rounding of the exact product, and the identity is exact.
        let exact = a.as_dmat4() * b.as_dmat4();
        for (x, y) in p.to_cols_array().iter().zip(exact.to_cols_array()) {
            assert!((f64::from(*x) - y).abs() < 1e-6, "{x} {y}");
        }
        assert_eq!(gl_matmul(&Mat4::IDENTITY, &a), a);
        assert_eq!(gl_matmul(&a, &Mat4::IDENTITY), a);
        // Left to right in f32: the sum of the first two products rounds first.
        let e = Mat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let v = Mat4::from_cols_array(&[
            1.0, 1e-8, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        // Row 0 of e is (1, 1, 1, 0); column 0 of v is (1, 1e-8, -1, 0):
        // (1 + 1e-8) rounds to 1, then 1 - 1 = 0 (f64 would give 1e-8).
        assert_eq!(gl_matmul(&e, &v).x_axis.x, 0.0);
    }

    #[test]
    fn length_preserving_as_mesa_classifies() {
        let t = Mat4::from_translation(Vec3::new(0.3, -2.0, 5.0));
        let r = Mat4::from_rotation_x(0.3) * Mat4::from_rotation_z(1.1);
        let yes = [
            Mat4::IDENTITY,
            t,
            t * r,
            Mat4::from_rotation_z(0.4),
            // A 2D reflection has orthonormal columns: MAT_FLAG_ROTATION.
            Mat4::from_cols_array(&[
                0.6, 0.8, 0.0, 0.0, 0.8, -0.6, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ]),
            // Within Mesa's 1e-6 of unit columns.
            Mat4::from_scale(Vec3::splat(1.0 + 1e-7)),
        ];
        for m in yes {
            assert!(gl_is_length_preserving(&m), "{m:?}");
        }
        let no = [
            Mat4::from_scale(Vec3::splat(2.0)),
            Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0)),
            r * Mat4::from_scale(Vec3::splat(0.005)),
            // A 3D reflection: the third column is minus the cross product.
            r * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
            // A projection (not affine).
            Mat4::from_cols_array(&[
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0, -0.2, 0.0,
            ]),
        ];
        for m in no {
            assert!(!gl_is_length_preserving(&m), "{m:?}");
        }
        // The inverse of a rotation is its transpose, exactly.
        let inv = gl_inverse_linear(&(t * r));
        assert_eq!(Mat3::from_mat4(inv), Mat3::from_mat4(r).transpose());
        assert_eq!(inv.w_axis, lumen_math::Vec4::W);
    }

    #[test]
    fn gl_normal_matrix_is_the_inverse_transpose() {
        let cases = [
            Mat4::IDENTITY,
            Mat4::from_scale(Vec3::new(2.0, 0.5, 4.0)),
            Mat4::from_rotation_y(0.7) * Mat4::from_scale(Vec3::splat(0.005)),
            Mat4::from_rotation_x(0.3) * Mat4::from_rotation_z(1.1),
            Mat4::from_cols_array(&[
                1.37, 0.2, -0.1, 0.0, 0.1, 0.92, 0.3, 0.0, -0.2, 0.05, 0.86, 0.0, 0.3, -0.4, -3.0,
                1.0,
            ]),
        ];
        for m in cases {
            let want = m.as_dmat4().inverse().transpose();
            let got = gl_normal_matrix(&m);
            let scale = want
                .to_cols_array()
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()));
            for (c, col) in got.to_cols_array_2d().iter().enumerate() {
                for (r, v) in col.iter().enumerate() {
                    let w = want.col(c)[r];
                    assert!(
                        (f64::from(*v) - w).abs() <= 1e-6 * scale,
                        "{m:?} {c} {r}: {v} {w}"
                    );
                }
            }
        }
        // Singular: Mesa's identity.
        assert_eq!(
            gl_normal_matrix(&Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0))),
            Mat3::IDENTITY
        );
    }
}
