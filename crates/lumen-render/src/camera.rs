//! Cameras: a view matrix and a projection.

use lumen_math::{Mat4, Vec3};

/// A projection, OpenGL style (clip-space z in `[-w, w]`).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Projection {
    /// `gluPerspective`: vertical field of view in degrees, near and far
    /// planes (`far = None`: an infinite far plane, as glTF allows), and an
    /// aspect ratio (`None`: the output's width / height).
    Perspective {
        /// Vertical field of view, degrees.
        fovy_deg: f32,
        /// Width / height; `None` takes the output's.
        aspect: Option<f32>,
        /// Near plane distance, > 0.
        near: f32,
        /// Far plane distance, > near, or `None` for infinity.
        far: Option<f32>,
    },
    /// `glOrtho` centred on the view axis: half the visible height, the half
    /// width following from the aspect ratio (`None`: the output's).
    Orthographic {
        /// Half the visible height (glTF `ymag`).
        half_height: f32,
        /// Width / height; `None` takes the output's.
        aspect: Option<f32>,
        /// Near plane distance.
        near: f32,
        /// Far plane distance.
        far: f32,
    },
    /// A raw projection matrix (glref's `projection`, `ortho`).
    Matrix(Mat4),
}

impl Projection {
    /// The projection matrix for an output of aspect ratio `output_aspect`
    /// (width / height). Perspective:
    /// `[f/a 0 0 0; 0 f 0 0; 0 0 (F+N)/(N-F) 2FN/(N-F); 0 0 -1 0]` with
    /// `f = 1 / tan(fovy / 2)` (and the limit `F -> inf` for an infinite far
    /// plane). Computed in `f64` and rounded once, as glref builds it.
    #[must_use]
    pub fn matrix(&self, output_aspect: f32) -> Mat4 {
        match *self {
            Projection::Perspective {
                fovy_deg,
                aspect,
                near,
                far,
            } => {
                let a = f64::from(aspect.unwrap_or(output_aspect));
                let f = 1.0 / (f64::from(fovy_deg).to_radians() / 2.0).tan();
                let n = f64::from(near);
                let (c, d) = match far {
                    Some(far) => {
                        let fa = f64::from(far);
                        ((fa + n) / (n - fa), 2.0 * fa * n / (n - fa))
                    }
                    None => (-1.0, -2.0 * n),
                };
                mat4_from_rows_f64([
                    [f / a, 0.0, 0.0, 0.0],
                    [0.0, f, 0.0, 0.0],
                    [0.0, 0.0, c, d],
                    [0.0, 0.0, -1.0, 0.0],
                ])
            }
            Projection::Orthographic {
                half_height,
                aspect,
                near,
                far,
            } => {
                let a = f64::from(aspect.unwrap_or(output_aspect));
                let t = f64::from(half_height);
                let r = t * a;
                let (n, fa) = (f64::from(near), f64::from(far));
                mat4_from_rows_f64([
                    [1.0 / r, 0.0, 0.0, 0.0],
                    [0.0, 1.0 / t, 0.0, 0.0],
                    [0.0, 0.0, -2.0 / (fa - n), -(fa + n) / (fa - n)],
                    [0.0, 0.0, 0.0, 1.0],
                ])
            }
            Projection::Matrix(m) => m,
        }
    }
}

/// Builds a matrix from rows given in `f64`, rounding each element once.
#[must_use]
pub fn mat4_from_rows_f64(rows: [[f64; 4]; 4]) -> Mat4 {
    let mut cols = [[0.0f32; 4]; 4];
    for (r, row) in rows.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            cols[c][r] = *v as f32;
        }
    }
    Mat4::from_cols_array_2d(&cols)
}

/// A camera: where it is (the view matrix, world to eye space) and what it
/// sees (the projection).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World space to eye space. The eye looks down its `-z` axis with `+y`
    /// up (OpenGL).
    pub view: Mat4,
    /// Eye space to clip space.
    pub projection: Projection,
}

impl Camera {
    /// `gluLookAt(eye, target, up)` with a perspective projection:
    /// `fw = normalize(target - eye)`, `s = normalize(fw x up)`, `u = s x fw`,
    /// `V = [s; u; -fw] T(-eye)` (computed in `f64`).
    #[must_use]
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, fovy_deg: f32) -> Self {
        Self {
            view: look_at(eye, target, up),
            projection: Projection::Perspective {
                fovy_deg,
                aspect: None,
                near: 0.1,
                far: Some(100.0),
            },
        }
    }

    /// The same camera with another projection.
    #[must_use]
    pub fn with_projection(mut self, projection: Projection) -> Self {
        self.projection = projection;
        self
    }

    /// The camera's position in world space (the inverse view applied to
    /// the origin).
    #[must_use]
    pub fn position(&self) -> Vec3 {
        self.view.inverse().transform_point3(Vec3::ZERO)
    }
}

/// The `gluLookAt` view matrix, computed in `f64` and rounded once. A
/// degenerate input (eye = target, or up parallel to the view direction)
/// falls back to another up vector; non-finite input gives the identity.
#[must_use]
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let e = eye.as_dvec3();
    let mut fw = (target.as_dvec3() - e).normalize_or_zero();
    if fw == glam::DVec3::ZERO || !fw.is_finite() {
        fw = glam::DVec3::NEG_Z;
    }
    let mut s = fw.cross(up.as_dvec3()).normalize_or_zero();
    if s == glam::DVec3::ZERO || !s.is_finite() {
        s = fw.cross(glam::DVec3::X).normalize_or_zero();
        if s == glam::DVec3::ZERO {
            s = fw.cross(glam::DVec3::Z).normalize();
        }
    }
    let u = s.cross(fw);
    if !e.is_finite() {
        return Mat4::IDENTITY;
    }
    mat4_from_rows_f64([
        [s.x, s.y, s.z, -s.dot(e)],
        [u.x, u.y, u.z, -u.dot(e)],
        [-fw.x, -fw.y, -fw.z, fw.dot(e)],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_puts_the_target_on_the_negative_z_axis() {
        let v = look_at(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y);
        let t = v.transform_point3(Vec3::ZERO);
        assert!((t - Vec3::new(0.0, 0.0, -3.0)).length() < 1e-6);
        let v = look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, 3.0), Vec3::Y);
        assert!(v.is_finite());
        let v = look_at(Vec3::Y, Vec3::ZERO, Vec3::Y);
        assert!(v.is_finite());
    }

    #[test]
    fn perspective_matches_glu() {
        let m = Projection::Perspective {
            fovy_deg: 90.0,
            aspect: None,
            near: 1.0,
            far: Some(3.0),
        }
        .matrix(2.0);
        // A point on the near plane maps to z = -w, on the far plane to z = w.
        let near = m * glam::Vec4::new(0.0, 0.0, -1.0, 1.0);
        let far = m * glam::Vec4::new(0.0, 0.0, -3.0, 1.0);
        assert!((near.z / near.w + 1.0).abs() < 1e-6);
        assert!((far.z / far.w - 1.0).abs() < 1e-6);
        assert!((m.x_axis.x - 0.5).abs() < 1e-6);
    }
}
