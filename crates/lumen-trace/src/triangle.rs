//! The watertight ray-triangle test of Woop, Benthin and Wald ("Watertight
//! Ray/Triangle Intersection", JCGT 2013).

use glam::{DVec3, Vec3};

use crate::Ray;

/// A ray prepared for the watertight test: the axis permutation and the
/// shear that turn the ray into the `+z` axis of its own frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ShearedRay {
    pub origin: Vec3,
    pub kx: usize,
    pub ky: usize,
    pub kz: usize,
    pub sx: f32,
    pub sy: f32,
    pub sz: f32,
}

impl ShearedRay {
    /// `kz` is the axis of the largest `|d|`, `kx = kz + 1`, `ky = kx + 1`
    /// (mod 3), swapped when `d_kz < 0` to keep the winding;
    /// `S = (d_kx / d_kz, d_ky / d_kz, 1 / d_kz)`.
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            core::mem::swap(&mut kx, &mut ky);
        }
        Self {
            origin: ray.origin,
            kx,
            ky,
            kz,
            sx: d[kx] / d[kz],
            sy: d[ky] / d[kz],
            sz: 1.0 / d[kz],
        }
    }

    /// Intersects the triangle `(v0, v1, v2)` (either facing) on
    /// `[t_min, t_max]`. Returns `(t, b1, b2)` with the hit point
    /// `(1 - b1 - b2) v0 + b1 v1 + b2 v2`.
    ///
    /// In the ray's sheared frame, with `A = v0 - o` etc.:
    ///
    /// ```text
    /// A_x' = A_kx - S_x A_kz,  A_y' = A_ky - S_y A_kz   (same for B, C)
    /// U = C_x' B_y' - C_y' B_x'
    /// V = A_x' C_y' - A_y' C_x'
    /// W = B_x' A_y' - B_y' A_x'
    /// ```
    ///
    /// (recomputed in `f64` when one of them is exactly 0, so an edge shared
    /// by two triangles is decided the same way by both); the ray misses when
    /// `U, V, W` have mixed signs or `det = U + V + W = 0` (degenerate and
    /// edge-on triangles); otherwise `T = U S_z A_kz + V S_z B_kz + W S_z C_kz`
    /// and `t = T / det`, `b1 = V / det`, `b2 = W / det`.
    #[inline(always)]
    pub fn intersect(
        &self,
        v0: Vec3,
        v1: Vec3,
        v2: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<(f32, f32, f32)> {
        let a = v0 - self.origin;
        let b = v1 - self.origin;
        let c = v2 - self.origin;
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let (ax, ay, bx, by, cx, cy) = (
                f64::from(ax),
                f64::from(ay),
                f64::from(bx),
                f64::from(by),
                f64::from(cx),
                f64::from(cy),
            );
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || det.is_nan() {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let tt = u * az + v * bz + w * cz;
        let inv = 1.0 / det;
        let t = tt * inv;
        if t >= t_min && t <= t_max {
            Some((t, v * inv, w * inv))
        } else {
            None
        }
    }
}

/// The plain (not watertight) double-precision reference: the ray-plane
/// distance and the barycentric test, for tests.
#[must_use]
pub fn intersect_reference(ray: &Ray, v: [Vec3; 3]) -> Option<f64> {
    let o = ray.origin.as_dvec3();
    let d = ray.direction.as_dvec3();
    let [p0, p1, p2]: [DVec3; 3] = v.map(|p| p.as_dvec3());
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 {
        return None;
    }
    let tv = o - p0;
    let u = tv.dot(pv) / det;
    let q = tv.cross(e1);
    let w = d.dot(q) / det;
    let t = e2.dot(q) / det;
    (u >= 0.0 && w >= 0.0 && u + w <= 1.0).then_some(t)
}

/// Intersects one triangle with a ray (either facing): the `t` and the
/// barycentric weights `(b1, b2)` of `v1` and `v2`, or `None`.
/// See the watertight test's formulas on [`crate::Bvh`]'s docs.
#[must_use]
pub fn intersect_triangle(ray: &Ray, v: [Vec3; 3]) -> Option<(f32, f32, f32)> {
    if !ray.is_valid() {
        return None;
    }
    ShearedRay::new(ray).intersect(v[0], v[1], v[2], ray.t_min, ray.t_max)
}
