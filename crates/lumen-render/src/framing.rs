//! The default camera and light rig for models that bring none (glTF, OBJ,
//! PLY, STL): one place, used by every loader.

use lumen_light::Light;
use lumen_math::{Color, Vec3};

use crate::{Camera, Projection};

/// The default rig's eye-space headlight: a white directional light of
/// this colour from the viewer (`(0, 0, 1, 0)` in eye space).
pub const HEADLIGHT: f32 = 0.5;
/// The default rig's world-space key light: a directional light of this
/// colour from above, left and front ([`KEY_DIRECTION`]).
pub const KEY_LIGHT: f32 = 0.5;
/// The direction towards the default key light, world space (glTF is
/// `+Y` up, and the default camera looks from `+Z`).
pub const KEY_DIRECTION: Vec3 = Vec3::new(-0.5, 1.0, 0.7);

/// The default light rig for a file without lights: a headlight in
/// `camera_lights` and a key light in `lights`, both directional and
/// white (no ambient: the light model's global ambient supplies it).
#[must_use]
pub fn default_lights() -> (Vec<Light>, Vec<Light>) {
    let key = Light::directional(KEY_DIRECTION.normalize(), Color::splat(KEY_LIGHT));
    let head = Light::directional(Vec3::Z, Color::splat(HEADLIGHT));
    (vec![key], vec![head])
}

/// A camera that frames the bounds `(min, max)` (or the unit cube around
/// the origin for an empty scene): perspective, 45 degrees vertical field
/// of view, looking at the centre from `+Z` and 20 degrees above, at the
/// distance `d = 1.1 r / sin(22.5 deg)` where the bounding sphere of radius
/// `r` (half the diagonal) fits the view; near `max(d - r, 0) / 2` (at least
/// `d / 1000`), far `d + 2 r`.
#[must_use]
pub fn framing_camera(bounds: Option<(Vec3, Vec3)>) -> Camera {
    let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let c = (lo + hi) * 0.5;
    let mut r = (hi - lo).length() * 0.5;
    if !(r > 0.0 && r.is_finite()) {
        r = 1.0;
    }
    let fov = 45.0f32;
    let d = 1.1 * r / (fov.to_radians() / 2.0).sin();
    let elev = 20f32.to_radians();
    let dir = Vec3::new(0.0, elev.sin(), elev.cos());
    let eye = c + dir * d;
    let near = ((d - r) * 0.5).max(d * 1e-3);
    Camera {
        view: crate::look_at(eye, c, Vec3::Y),
        projection: Projection::Perspective {
            fovy_deg: fov,
            aspect: None,
            near,
            far: Some(d + 2.0 * r),
        },
    }
}
