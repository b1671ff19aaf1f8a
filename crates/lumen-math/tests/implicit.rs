//! Property tests of implicit-surface normals: central differences agree
//! with the analytic gradients of a sphere, an ellipsoid and a torus.

use lumen_math::{DEFAULT_STEP, Vec3, gradient, gradient_normal, sphere_normal};
use proptest::prelude::*;

fn point() -> impl Strategy<Value = Vec3> {
    (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    #[test]
    fn sphere_gradient_matches_the_analytic_normal(p in point()) {
        prop_assume!(p.length() > 0.2);
        let f = |q: Vec3| q.dot(q) - 1.0;
        let n = gradient_normal(f, p, DEFAULT_STEP);
        prop_assert!((n - sphere_normal(p)).length() < 1e-4, "{} vs {}", n, sphere_normal(p));
        // The gradient itself is 2p (the lecture's n = p up to scale).
        prop_assert!((gradient(f, p, DEFAULT_STEP) - 2.0 * p).length() < 1e-3 * p.length().max(1.0));
    }

    #[test]
    fn ellipsoid_gradient_matches(p in point(), a in 0.5f32..3.0, b in 0.5f32..3.0, c in 0.5f32..3.0) {
        let r = Vec3::new(a, b, c);
        // f(p) = (x/a)^2 + (y/b)^2 + (z/c)^2 - 1, grad f = 2 (x/a^2, y/b^2, z/c^2).
        let f = |q: Vec3| (q / r).length_squared() - 1.0;
        let exact = 2.0 * p / (r * r);
        prop_assume!(exact.length() > 0.1);
        let n = gradient_normal(f, p, DEFAULT_STEP);
        prop_assert!((n - exact.normalize()).length() < 1e-3, "{} vs {}", n, exact.normalize());
    }

    #[test]
    fn torus_gradient_matches(theta in 0.0f32..6.3, phi in 0.0f32..6.3, rr in 1.0f32..3.0, r in 0.1f32..0.9, off in -0.05f32..0.05) {
        // f(p) = (sqrt(x^2 + z^2) - R)^2 + y^2 - r^2 around the Y axis; on and
        // near the surface the unit gradient is the direction from the
        // tube's centre circle.
        let f = |q: Vec3| {
            let d = Vec3::new(q.x, 0.0, q.z).length() - rr;
            d * d + q.y * q.y - r * r
        };
        let ring = Vec3::new(theta.cos(), 0.0, -theta.sin());
        let exact = phi.cos() * ring + phi.sin() * Vec3::Y;
        let p = rr * ring + (r + off) * exact;
        let n = gradient_normal(f, p, DEFAULT_STEP * r);
        prop_assert!((n - exact).length() < 2e-3, "{} vs {}", n, exact);
    }
}
