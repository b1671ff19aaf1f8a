//! The lecture's vector operations: homogeneous points and directions, the
//! reflection and halfway vectors, barycentric coordinates, planes and face
//! normals.

use glam::{Vec3, Vec4};
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use crate::float::Float as _;

/// A point or a direction in homogeneous coordinates.
///
/// The lecture represents the location of a point light at `p0` as the column
/// `(x, y, z, 1)` and a distant light's direction as `(x, y, z, 0)`: `w = 1`
/// is a point, `w = 0` a direction ("a point at infinity"). Any other `w != 0`
/// is the point `(x/w, y/w, z/w)` (but see `lumen-light` for how OpenGL, and
/// Mesa in particular, treat lights with `w` other than 0 or 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Homogeneous(pub Vec4);

impl Homogeneous {
    /// The point `(x, y, z, 1)`.
    #[must_use]
    pub fn point(p: Vec3) -> Self {
        Self(p.extend(1.0))
    }

    /// The direction `(x, y, z, 0)`.
    #[must_use]
    pub fn direction(d: Vec3) -> Self {
        Self(d.extend(0.0))
    }

    /// True when `w == 0`: a direction, or a point at infinity.
    #[must_use]
    pub fn is_direction(self) -> bool {
        self.0.w == 0.0
    }

    /// The `xyz` part, unchanged (no division by `w`).
    #[must_use]
    pub fn xyz(self) -> Vec3 {
        self.0.truncate()
    }

    /// The Euclidean point `xyz / w`, or `None` for a direction (`w = 0`).
    #[must_use]
    pub fn to_point(self) -> Option<Vec3> {
        (!self.is_direction()).then(|| self.0.truncate() / self.0.w)
    }
}

/// Normalises `v`, or returns `fallback` when `v` is zero or not finite.
/// Never produces NaN from finite input, and the result is unit length for
/// every finite non-zero `v`.
///
/// Unlike [`Vec3::try_normalize`], `v` is first divided by its largest
/// absolute component, so that vectors whose squared length underflows
/// (components around `1e-20` and below) or overflows (around `1e19` and
/// above) still normalise to unit length. See [`try_normalize`] for the
/// `Option` form.
#[must_use]
#[inline]
pub fn normalize_or(v: Vec3, fallback: Vec3) -> Vec3 {
    try_normalize(v).unwrap_or(fallback)
}

/// `v / |v|`, or `None` when `v` is zero or not finite; robust to underflow
/// and overflow like [`normalize_or`].
#[must_use]
#[inline]
pub fn try_normalize(v: Vec3) -> Option<Vec3> {
    // Fast path: |v|^2 is a normal float, so 1/|v| is accurate.
    let l2 = v.length_squared();
    if (1e-30..=1e30).contains(&l2) {
        return Some(v * l2.sqrt().recip());
    }
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let s = v / m;
    let n = s / s.length();
    n.is_finite().then_some(n)
}

/// The mirror direction of `l` about `n`: `r = 2 (n.l) n - l`.
///
/// This is the lecture's reflection vector `r`, "the direction that a
/// perfectly reflected ray from `l` would take". `l` points from the surface
/// towards the light and `n` is the unit normal; then `r` is unit length
/// and points away from the surface. `n` must be unit length for `|r| = |l|`.
#[must_use]
#[inline]
pub fn reflect(l: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(l) * n - l
}

/// The halfway vector of Blinn's modified Phong model:
/// `h = (l + v) / |l + v|`.
///
/// `l` points towards the light and `v` towards the viewer, both unit length.
/// When `l = -v` the sum vanishes and `h` is undefined; this function then
/// returns the zero vector, so that `n.h = 0` and the specular term is 0
/// (the viewer looks exactly along the light: no highlight can be seen).
#[must_use]
#[inline]
pub fn halfway(l: Vec3, v: Vec3) -> Vec3 {
    try_normalize(l + v).unwrap_or(Vec3::ZERO)
}

/// Barycentric coordinates `(u, v, w)` of `p` with respect to the triangle
/// `(a, b, c)`, so that `p = u a + v b + w c` and `u + v + w = 1` (for `p` in
/// the triangle's plane).
///
/// Computed from areas: `v = area(a, p, c) / area(a, b, c)` and so on, by the
/// standard dot-product formulation. Returns `None` for a degenerate
/// (zero-area) triangle or non-finite input.
#[must_use]
pub fn barycentric(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    let v0 = b - a;
    let v1 = c - a;
    let v2 = p - a;
    let d00 = v0.dot(v0);
    let d01 = v0.dot(v1);
    let d11 = v1.dot(v1);
    let d20 = v2.dot(v0);
    let d21 = v2.dot(v1);
    let denom = d00 * d11 - d01 * d01;
    if denom == 0.0 || !denom.is_finite() {
        return None;
    }
    let v = (d11 * d20 - d01 * d21) / denom;
    let w = (d00 * d21 - d01 * d20) / denom;
    let r = Vec3::new(1.0 - v - w, v, w);
    r.is_finite().then_some(r)
}

/// The plane `a x + b y + c z + d = 0`, with `(a, b, c)` the unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// The unit normal `(a, b, c)`.
    pub normal: Vec3,
    /// The offset `d = -n.p0`.
    pub d: f32,
}

impl Plane {
    /// The plane through `p0`, `p1`, `p2` with normal
    /// `n = (p1 - p0) x (p2 - p0)` normalised, so that the points appear
    /// counter-clockwise seen from the side `n` points to (the front side, as
    /// in OpenGL and glTF). `None` when the points are collinear.
    #[must_use]
    pub fn from_points(p0: Vec3, p1: Vec3, p2: Vec3) -> Option<Self> {
        let n = face_normal(p0, p1, p2)?;
        Some(Self {
            normal: n,
            d: -n.dot(p0),
        })
    }

    /// The signed distance `a x + b y + c z + d` of `p` from the plane
    /// (positive on the front side).
    #[must_use]
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        self.normal.dot(p) + self.d
    }
}

/// The unnormalised face normal `(p1 - p0) x (p2 - p0)`.
///
/// Its length is twice the triangle's area. Winding convention:
/// counter-clockwise seen from the front (OpenGL's and glTF's default), so the
/// normal points out of the front face. The lecture writes the cross product
/// with the operands the other way round, `(p2 - p0) x (p1 - p0)`, which is
/// the same normal for clockwise-ordered points.
#[must_use]
#[inline]
pub fn face_normal_unnormalized(p0: Vec3, p1: Vec3, p2: Vec3) -> Vec3 {
    (p1 - p0).cross(p2 - p0)
}

/// The unit face normal of a counter-clockwise triangle (see
/// [`face_normal_unnormalized`]), or `None` when the triangle has zero area or
/// non-finite vertices.
#[must_use]
pub fn face_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Option<Vec3> {
    try_normalize(face_normal_unnormalized(p0, p1, p2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_mirrors_about_the_normal() {
        let n = Vec3::Y;
        let l = Vec3::new(1.0, 1.0, 0.0).normalize();
        let r = reflect(l, n);
        assert!((r - Vec3::new(-1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        assert!((r.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn normalize_or_survives_underflow_and_overflow() {
        // Shrunk by proptest: |v|^2 is subnormal here, and glam's
        // try_normalize gave a length of 0.99996.
        assert_eq!(
            normalize_or(Vec3::new(2.1095398e-21, 0.0, 0.0), Vec3::Z),
            Vec3::X
        );
        let n = normalize_or(Vec3::splat(1e30), Vec3::Z);
        assert!((n - Vec3::ONE.normalize()).length() < 1e-6);
        let n = normalize_or(Vec3::new(3e38, -3e38, 1.0), Vec3::Z);
        assert!((n.length() - 1.0).abs() < 1e-6);
        assert_eq!(normalize_or(Vec3::ZERO, Vec3::Y), Vec3::Y);
        assert_eq!(
            normalize_or(Vec3::new(f32::NAN, 1.0, 0.0), Vec3::Y),
            Vec3::Y
        );
        assert_eq!(try_normalize(Vec3::new(0.0, f32::INFINITY, 0.0)), None);
    }

    #[test]
    fn halfway_is_defined_for_opposite_vectors() {
        assert_eq!(halfway(Vec3::X, -Vec3::X), Vec3::ZERO);
        let h = halfway(Vec3::X, Vec3::Y);
        assert!((h - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
    }

    #[test]
    fn barycentric_reconstructs_the_point() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let p = Vec3::new(0.25, 0.5, 0.0);
        let w = barycentric(p, a, b, c).unwrap();
        assert!((w.x + w.y + w.z - 1.0).abs() < 1e-6);
        assert!((w.x * a + w.y * b + w.z * c - p).length() < 1e-6);
        assert!(barycentric(p, a, a, c).is_none());
    }

    #[test]
    fn ccw_triangle_faces_plus_z() {
        let n = face_normal(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        assert_eq!(n, Vec3::Z);
        assert!(face_normal(Vec3::ZERO, Vec3::X, Vec3::X * 2.0).is_none());
        let pl = Plane::from_points(Vec3::Z, Vec3::Z + Vec3::X, Vec3::Z + Vec3::Y).unwrap();
        assert!((pl.signed_distance(Vec3::new(3.0, 4.0, 2.0)) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn homogeneous_w_distinguishes_points_and_directions() {
        assert!(Homogeneous::direction(Vec3::X).is_direction());
        assert_eq!(Homogeneous::direction(Vec3::X).to_point(), None);
        assert_eq!(
            Homogeneous(Vec4::new(2.0, 4.0, 6.0, 2.0)).to_point(),
            Some(Vec3::new(1.0, 2.0, 3.0))
        );
    }
}
