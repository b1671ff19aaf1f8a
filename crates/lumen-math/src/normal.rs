//! Transforming normals: the inverse transpose of the model matrix's 3x3.

use glam::{Mat3, Mat4, Vec3};

/// The matrix that transforms normals for the model matrix `model`:
/// `N = (M^-1)^T`, the inverse transpose of the upper-left 3x3 `M` of `model`.
///
/// Why: a tangent `t` of the surface transforms as `M t`; the normal must stay
/// perpendicular to every transformed tangent, `(N n) . (M t) = n^T N^T M t`,
/// which is `n . t = 0` for all `t` exactly when `N^T M = I`, i.e.
/// `N = (M^-1)^T`. For a rotation `N = M`; for a uniform scale `s`, `N = M / s^2`
/// (the same direction); for a non-uniform scale `N != M`, which is why normals
/// cannot simply be multiplied by the model matrix. The translation column
/// does not act on directions and is ignored. Renormalise after transforming
/// (see [`transform_normal`]).
///
/// A negative determinant (a mirror) also reverses the winding of every
/// triangle; see [`flips_winding`] and [`Mesh::transform`](crate::Mesh::transform).
///
/// Singular matrices (`det M = 0`, e.g. a scale of 0 along one axis, or a
/// determinant too small for the inverse to be finite) and non-finite ones
/// have no inverse. For those this returns the cofactor matrix
/// `cof M = det(M) (M^-1)^T` extended to singular `M` (its entries are the 2x2
/// minors of `M` with the checkerboard signs, always finite for finite `M`).
/// It maps every normal to the normal of the flattened image (for
/// `M = diag(1, 1, 0)`, `cof M = diag(0, 0, 1)`: the squashed surface lies in
/// the plane `z = 0` and faces `±z`), or to zero where no normal exists.
/// Non-finite entries in `model` give a matrix with non-finite entries, which
/// [`transform_normal`] turns into the zero vector.
#[must_use]
pub fn normal_matrix(model: &Mat4) -> Mat3 {
    let m = Mat3::from_mat4(*model);
    let det = m.determinant();
    if det != 0.0 && det.is_finite() {
        let n = m.inverse().transpose();
        if n.is_finite() {
            return n;
        }
    }
    cofactor(&m)
}

/// The cofactor matrix of `m`: entry `(i, j)` is `(-1)^(i+j)` times the
/// determinant of `m` without row `i` and column `j`. It equals
/// `det(m) (m^-1)^T` when `m` is invertible, and exists for every `m`.
///
/// Column-wise, with `m = [c0 c1 c2]`: `cof m = [c1 x c2, c2 x c0, c0 x c1]`,
/// which is also why `(m a) x (m b) = (cof m) (a x b)`: the face normal of a
/// transformed triangle is the cofactor matrix applied to its original face
/// normal.
#[must_use]
pub fn cofactor(m: &Mat3) -> Mat3 {
    Mat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    )
}

/// Transforms the normal `n` by a normal matrix (from [`normal_matrix`]) and
/// renormalises: `n' = N n / |N n|`.
///
/// Returns the zero vector when `N n` is zero or not finite (a singular
/// transform that annihilates this normal, or non-finite input); never NaN.
/// With `n` unit length and `N` finite and invertible the result is unit
/// length.
#[must_use]
#[inline]
pub fn transform_normal(normal_matrix: &Mat3, n: Vec3) -> Vec3 {
    crate::try_normalize(*normal_matrix * n).unwrap_or(Vec3::ZERO)
}

/// True when `model` mirrors space (the determinant of its 3x3 is negative),
/// so that triangles wound counter-clockwise become clockwise and must have
/// their winding reversed to keep the front face in front.
#[must_use]
pub fn flips_winding(model: &Mat4) -> bool {
    Mat3::from_mat4(*model).determinant() < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).length() <= tol
    }

    #[test]
    fn rotation_is_its_own_normal_matrix() {
        let r = Mat4::from_rotation_y(0.7) * Mat4::from_rotation_x(-1.2);
        let n = normal_matrix(&(Mat4::from_translation(Vec3::new(5.0, -2.0, 1.0)) * r));
        let n3 = Mat3::from_mat4(r);
        for c in 0..3 {
            assert!(close(n.col(c), n3.col(c), 1e-5));
        }
    }

    #[test]
    fn non_uniform_scale_keeps_normals_perpendicular() {
        // The plane x + y = 0 has normal (1, 1, 0)/sqrt2 and tangent (1, -1, 0).
        let m = Mat4::from_scale(Vec3::new(4.0, 1.0, 1.0));
        let t = Mat3::from_mat4(m) * Vec3::new(1.0, -1.0, 0.0);
        let n = transform_normal(&normal_matrix(&m), Vec3::new(1.0, 1.0, 0.0).normalize());
        assert!(n.dot(t).abs() < 1e-6);
        assert!((n.length() - 1.0).abs() < 1e-6);
        // Multiplying by the model matrix instead would be wrong:
        let wrong = (Mat3::from_mat4(m) * Vec3::new(1.0, 1.0, 0.0)).normalize();
        assert!(wrong.dot(t).abs() > 0.5);
        assert!(close(n, Vec3::new(0.25, 1.0, 0.0).normalize(), 1e-6));
    }

    #[test]
    fn singular_matrix_gives_the_normal_of_the_flattened_image() {
        let m = Mat4::from_scale(Vec3::new(2.0, 3.0, 0.0));
        let nm = normal_matrix(&m);
        assert!(nm.is_finite());
        let n = transform_normal(&nm, Vec3::new(0.3, 0.4, 0.5).normalize());
        assert!(close(n, Vec3::Z, 1e-6), "{n}");
        // A normal lying in the squashed plane has no image.
        assert_eq!(transform_normal(&nm, Vec3::X), Vec3::ZERO);
        assert_eq!(normal_matrix(&Mat4::ZERO), Mat3::ZERO);
    }

    #[test]
    fn non_finite_input_gives_zero_not_nan() {
        let m = Mat4::from_scale(Vec3::new(f32::NAN, 1.0, 1.0));
        assert_eq!(transform_normal(&normal_matrix(&m), Vec3::Y), Vec3::ZERO);
        assert_eq!(transform_normal(&Mat3::IDENTITY, Vec3::ZERO), Vec3::ZERO);
    }

    #[test]
    fn cofactor_is_det_times_inverse_transpose() {
        let m = Mat3::from_cols(
            Vec3::new(1.0, 2.0, 0.5),
            Vec3::new(-1.0, 0.5, 2.0),
            Vec3::new(0.3, -2.0, 1.0),
        );
        let a = cofactor(&m);
        let b = m.inverse().transpose() * m.determinant();
        for c in 0..3 {
            assert!(close(a.col(c), b.col(c), 1e-5));
        }
    }

    #[test]
    fn mirror_flips_winding() {
        assert!(flips_winding(&Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))));
        assert!(!flips_winding(&Mat4::from_scale(Vec3::new(
            -1.0, -1.0, 1.0
        ))));
        assert!(!flips_winding(&Mat4::IDENTITY));
    }
}
