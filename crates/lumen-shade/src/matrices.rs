//! How the matrices of a draw are multiplied together: in `f64`, rounded
//! once (lumen's default, the most accurate), or as OpenGL does it, in `f32`
//! (Mesa's `matmul4`), which is what makes lumen's clip positions, eye-space
//! positions and hence vertex colours the very bits OpenGL computes.

use lumen_math::Mat4;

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
    /// ([`gl_matmul`]). With it, lumen's OpenGL preset reproduces Mesa's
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
}
