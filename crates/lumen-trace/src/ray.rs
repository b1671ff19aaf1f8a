//! Rays, and the robust offset of a ray's origin off a surface.

use glam::Vec3;

/// A ray `p(t) = origin + t direction`, alive on `t` in `[t_min, t_max]`.
///
/// `direction` need not be unit length; `t` is in units of its length.
/// The layout is `repr(C)`, 8 floats (origin, direction, `t_min`, `t_max`),
/// so 8 rays load as an 8 x 8 block into the packet traversal's lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Ray {
    /// The origin.
    pub origin: Vec3,
    /// The direction (not necessarily normalised, never required to be).
    pub direction: Vec3,
    /// The smallest accepted `t`.
    pub t_min: f32,
    /// The largest accepted `t` (may be infinite).
    pub t_max: f32,
}

impl Ray {
    /// A ray on `[0, inf)`.
    #[must_use]
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self {
            origin,
            direction,
            t_min: 0.0,
            t_max: f32::INFINITY,
        }
    }

    /// The same ray on `[t_min, t_max]`.
    #[must_use]
    pub fn with_range(mut self, t_min: f32, t_max: f32) -> Self {
        self.t_min = t_min;
        self.t_max = t_max;
        self
    }

    /// The point at parameter `t`.
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }

    /// True when the ray can hit anything: finite origin and direction, a
    /// non-zero direction, and a non-empty range (`t_min <= t_max`, neither
    /// NaN). Rays that fail this hit nothing (the defined result for NaN and
    /// infinite rays).
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.origin.is_finite()
            && self.direction.is_finite()
            && self.direction != Vec3::ZERO
            && self.t_min <= self.t_max
            && !self.t_min.is_nan()
    }
}

/// Moves a point `p` computed on a surface off it along the surface's
/// geometric normal `n` (unit length, pointing to the side the new ray
/// leaves towards), so that the new ray does not hit the surface it starts
/// on ("A Fast and Robust Method for Avoiding Self-Intersection", Wächter
/// and Binder, Ray Tracing Gems, chapter 6).
///
/// Far from the origin each coordinate is moved by a fixed number of units
/// in the last place, `int_scale * n` (so the offset grows with the
/// magnitude of `p` exactly as its rounding error does); near the origin
/// (|p_i| < 1/32), where ulps become tiny, by a fixed float distance
/// `float_scale * n`:
///
/// ```text
/// origin = 1/32, float_scale = 1/65536, int_scale = 256
/// of_i  = int(int_scale * n_i)
/// p_i'  = bits_to_float(float_to_bits(p_i) + (p_i < 0 ? -of_i : of_i))
/// p_i'' = |p_i| < origin ? p_i + float_scale * n_i : p_i'
/// ```
///
/// Non-finite input is returned unchanged.
#[must_use]
pub fn offset_ray_origin(p: Vec3, n: Vec3) -> Vec3 {
    const ORIGIN: f32 = 1.0 / 32.0;
    const FLOAT_SCALE: f32 = 1.0 / 65536.0;
    const INT_SCALE: f32 = 256.0;
    if !p.is_finite() || !n.is_finite() {
        return p;
    }
    let one = |p: f32, n: f32| -> f32 {
        if p.abs() < ORIGIN {
            return p + FLOAT_SCALE * n;
        }
        let of = (INT_SCALE * n) as i32;
        let bits = p.to_bits() as i32;
        let moved = if p < 0.0 {
            bits.wrapping_sub(of)
        } else {
            bits.wrapping_add(of)
        };
        let q = f32::from_bits(moved as u32);
        if q.is_finite() { q } else { p }
    };
    Vec3::new(one(p.x, n.x), one(p.y, n.y), one(p.z, n.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_normal_side() {
        for p in [
            Vec3::ZERO,
            Vec3::splat(1000.0),
            Vec3::splat(-3.5),
            Vec3::new(0.01, -7.0, 1e6),
        ] {
            for n in [Vec3::X, -Vec3::Y, Vec3::new(1.0, 1.0, 1.0).normalize()] {
                let q = offset_ray_origin(p, n);
                assert!((q - p).dot(n) > 0.0, "{p} {n} {q}");
            }
        }
        assert!(offset_ray_origin(Vec3::NAN, Vec3::X).is_nan());
    }

    #[test]
    fn invalid_rays() {
        assert!(Ray::new(Vec3::ZERO, Vec3::X).is_valid());
        assert!(!Ray::new(Vec3::NAN, Vec3::X).is_valid());
        assert!(!Ray::new(Vec3::ZERO, Vec3::ZERO).is_valid());
        assert!(!Ray::new(Vec3::ZERO, Vec3::splat(f32::INFINITY)).is_valid());
        assert!(
            !Ray::new(Vec3::ZERO, Vec3::X)
                .with_range(1.0, 0.0)
                .is_valid()
        );
    }
}
