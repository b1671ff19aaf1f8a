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

/// The upper 3x3 of Mesa's inverse of the column-major `m`, column-major.
fn gl_inverse_3x3(m: &[f32; 16]) -> [f32; 9] {
    const IDENTITY: [f32; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let zero = |i: usize| m[i] == 0.0;
    let one = |i: usize| m[i] == 1.0;
    let affine = zero(3) && zero(7) && zero(11) && one(15);
    let mat = |r: usize, c: usize| m[c * 4 + r];
    let out = |e: [[f32; 3]; 3]| -> [f32; 9] {
        // e[r][c] -> column-major
        std::array::from_fn(|k| e[k % 3][k / 3])
    };
    if !affine {
        let inv = Mat4::from_cols_array(m).as_dmat4().inverse().as_mat4();
        let a = inv.to_cols_array();
        return [a[0], a[1], a[2], a[4], a[5], a[6], a[8], a[9], a[10]];
    }
    let identity =
        one(0) && one(5) && one(10) && [1, 2, 4, 6, 8, 9, 12, 13, 14].iter().all(|&i| zero(i));
    if identity {
        return IDENTITY;
    }
    let no_rot_2d = [1, 2, 4, 6, 8, 9, 14].iter().all(|&i| zero(i)) && one(10);
    let no_rot_3d = [1, 2, 4, 6, 8, 9].iter().all(|&i| zero(i));
    if no_rot_2d || no_rot_3d {
        // invert_matrix_2d_no_rot / invert_matrix_3d_no_rot.
        let diag = if no_rot_2d { 2 } else { 3 };
        if (0..diag).any(|i| mat(i, i) == 0.0) {
            return IDENTITY;
        }
        let mut e = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for (i, row) in e.iter_mut().enumerate().take(diag) {
            row[i] = 1.0 / mat(i, i);
        }
        return out(e);
    }
    // MATRIX_2D or MATRIX_3D: the flags of analyse_from_scratch.
    let is_2d = zero(8) && zero(9) && zero(2) && zero(6) && one(10) && zero(14);
    let dot2 = |a: usize, b: usize| m[a] * m[b] + m[a + 1] * m[b + 1];
    let dot3 = |a: usize, b: usize| m[a] * m[b] + m[a + 1] * m[b + 1] + m[a + 2] * m[b + 2];
    let sq = |x: f32| x * x;
    const TOL2: f64 = 1e-6 * 1e-6;
    let (uniform, rotation) = if is_2d {
        let (mm, m4m4, mm4) = (dot2(0, 0), dot2(4, 4), dot2(0, 4));
        // `SQ(mm - 1)`: `mm - 1` is an f32 minus an int, in f32.
        let general_scale = f64::from(sq(mm - 1.0)) > TOL2 || f64::from(sq(m4m4 - 1.0)) > TOL2;
        // MATRIX_2D never sets UNIFORM_SCALE: a scaled 2D matrix is general.
        let rotation = f64::from(sq(mm4)) <= TOL2;
        (false, rotation && !general_scale)
    } else {
        let (c1, c2, c3, d1) = (dot3(0, 0), dot3(4, 4), dot3(8, 8), dot3(0, 4));
        let (uniform, general_scale) =
            if f64::from(sq(c1 - c2)) < TOL2 && f64::from(sq(c1 - c3)) < TOL2 {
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
            (false, false)
        } else {
            (uniform, true)
        }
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
