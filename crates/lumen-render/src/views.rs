//! Cameras that frame a scene: the turntable path of `lumen batch --views N`
//! and the Python package.

use lumen_math::Vec3;

use crate::{Camera, Projection, look_at};

/// The vertical field of view of [`turntable`] cameras, degrees.
pub const TURNTABLE_FOVY: f32 = 45.0;

/// The default elevation of [`turntable`] views above the horizon, degrees.
pub const TURNTABLE_ELEVATION: f32 = 20.0;

/// View `index` of `count` on a turntable around the bounds `(min, max)`
/// (the unit cube around the origin when `None`), for an output of aspect
/// ratio `aspect` (width / height).
///
/// The camera path: the target is the centre `c` of the bounds; `r` is the
/// radius of their bounding sphere (half the diagonal). The azimuth of view
/// `i` is `a_i = 360 i / count` degrees, measured around `+Y` from `+Z`
/// towards `+X` (view 0 looks from `+Z`, as glTF's front); the elevation
/// `e` is fixed. The eye is at `c + d (cos e sin a, sin e, cos e cos a)`,
/// looking at `c` with `+Y` up, at the distance `d = 1.1 r / sin(phi / 2)`
/// where `phi` is the smaller of the vertical field of view (45 degrees)
/// and the horizontal one, so the sphere fits with a margin of 10 % in
/// both directions. Near `max((d - r) / 2, d / 1000)`, far `d + 2 r`, as
/// lumen-gltf's framing camera.
#[must_use]
pub fn turntable(
    bounds: Option<(Vec3, Vec3)>,
    index: u32,
    count: u32,
    elevation_deg: f32,
    aspect: f32,
) -> Camera {
    let azimuth = 360.0 * index as f32 / count.max(1) as f32;
    orbit(bounds, azimuth, elevation_deg, aspect)
}

/// A camera on the sphere around the bounds at `azimuth_deg` and
/// `elevation_deg` (see [`turntable`] for the formulas).
#[must_use]
pub fn orbit(
    bounds: Option<(Vec3, Vec3)>,
    azimuth_deg: f32,
    elevation_deg: f32,
    aspect: f32,
) -> Camera {
    let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let c = (lo + hi) * 0.5;
    let c = if c.is_finite() { c } else { Vec3::ZERO };
    let mut r = (hi - lo).length() * 0.5;
    if !(r > 0.0 && r.is_finite()) {
        r = 1.0;
    }
    let half_v = (TURNTABLE_FOVY.to_radians() / 2.0).tan();
    let aspect = if aspect > 0.0 && aspect.is_finite() {
        aspect
    } else {
        1.0
    };
    // The smaller half-angle of the vertical and horizontal fields of view.
    let half = half_v.min(half_v * aspect).atan();
    let d = 1.1 * r / half.sin();
    let (a, e) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    let dir = Vec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos());
    let eye = c + dir * d;
    // Straight above or below, +Y is parallel to the view direction.
    let up = if dir.y.abs() > 0.999 {
        Vec3::NEG_Z
    } else {
        Vec3::Y
    };
    Camera {
        view: look_at(eye, c, up),
        projection: Projection::Perspective {
            fovy_deg: TURNTABLE_FOVY,
            aspect: None,
            near: ((d - r) * 0.5).max(d * 1e-3),
            far: Some(d + 2.0 * r),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_view_sees_the_centre_at_the_same_distance() {
        let b = Some((Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 2.0, 0.0)));
        let c = Vec3::new(1.0, 1.0, -1.0);
        let mut eyes = Vec::new();
        for i in 0..8 {
            let cam = turntable(b, i, 8, 20.0, 1.0);
            let t = cam.view.transform_point3(c);
            assert!(t.x.abs() < 1e-4 && t.y.abs() < 1e-4 && t.z < 0.0, "{t}");
            eyes.push(cam.position());
        }
        let d0 = (eyes[0] - c).length();
        for e in &eyes {
            assert!(((*e - c).length() - d0).abs() < 1e-3);
            // Fixed elevation: every eye at the same height.
            assert!((e.y - eyes[0].y).abs() < 1e-3);
        }
        // View 0 from +Z, view 2 (90 degrees) from +X.
        assert!(eyes[0].z > c.z && (eyes[0].x - c.x).abs() < 1e-3);
        assert!(eyes[2].x > c.x && (eyes[2].z - c.z).abs() < 1e-3);
    }

    #[test]
    fn degenerate_bounds_and_poles_give_finite_cameras() {
        for b in [
            None,
            Some((Vec3::ZERO, Vec3::ZERO)),
            Some((Vec3::splat(f32::NAN), Vec3::ONE)),
        ] {
            for e in [0.0, 90.0, -90.0] {
                let cam = orbit(b, 0.0, e, 0.0);
                assert!(cam.view.is_finite());
            }
        }
    }
}
