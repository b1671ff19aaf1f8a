//! The optics: reflection, Snell's law, Fresnel, total internal reflection.

use lumen_math::Vec3;
use lumen_trace::optics::{
    brewster_angle, critical_angle, fresnel_dielectric_f64, fresnel_transmittance_f64, reflect,
    refract,
};
use proptest::prelude::*;

fn unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter_map("zero", |(x, y, z)| Vec3::new(x, y, z).try_normalize())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// 2000 cases: the angle of reflection equals the angle of incidence,
    /// and r, n, v lie in one plane (r + v is along n).
    #[test]
    fn reflection_angle_equals_incidence(n in unit(), v in unit()) {
        let r = reflect(v, n);
        prop_assert!((r.dot(n) - v.dot(n)).abs() < 1e-5);
        prop_assert!(((r + v).cross(n)).length() < 1e-5);
        prop_assert!((r.length() - 1.0).abs() < 1e-5);
    }

    /// 2000 cases: Snell's law n1 sin(theta_i) = n2 sin(theta_t), the
    /// refracted ray in the plane of incidence on the far side, and no
    /// refracted ray exactly when eta sin(theta_i) > 1.
    #[test]
    fn snell_holds(n in unit(), v in unit(), n1 in 1.0f32..2.5, n2 in 1.0f32..2.5) {
        let n = if n.dot(v) < 0.0 { -n } else { n };
        let eta = n1 / n2;
        let sin_i = n.cross(v).length();
        match refract(v, n, eta) {
            Some(t) => {
                let sin_t = n.cross(t).length();
                prop_assert!((f64::from(n1) * f64::from(sin_i) - f64::from(n2) * f64::from(sin_t)).abs() < 1e-5);
                prop_assert!(t.dot(n) <= 1e-6);
                prop_assert!((t.length() - 1.0).abs() < 1e-5);
                // The tangential part continues: opposite to v's (v points back).
                prop_assert!(t.cross(n).dot(v.cross(n)) <= 1e-6);
            }
            None => prop_assert!(f64::from(eta) * f64::from(sin_i) > 1.0 - 1e-6),
        }
    }

    /// 2000 cases: R + T = 1, with T from the transmitted amplitudes.
    #[test]
    fn fresnel_conserves_energy(cos_i in 0.0f64..=1.0, n1 in 1.0f64..3.0, n2 in 1.0f64..3.0) {
        let r = fresnel_dielectric_f64(cos_i, n1, n2);
        let t = fresnel_transmittance_f64(cos_i, n1, n2);
        prop_assert!((0.0..=1.0).contains(&r));
        if cos_i > 0.0 {
            prop_assert!((r + t - 1.0).abs() < 1e-12, "R {} T {}", r, t);
        }
    }

    /// 2000 cases: at normal incidence R = ((n1 - n2) / (n1 + n2))^2.
    #[test]
    fn fresnel_at_normal_incidence(n1 in 1.0f64..3.0, n2 in 1.0f64..3.0) {
        let want = ((n1 - n2) / (n1 + n2)).powi(2);
        prop_assert!((fresnel_dielectric_f64(1.0, n1, n2) - want).abs() < 1e-15);
        prop_assert!((fresnel_dielectric_f64(1.0, 1.0, n2) - ((n2 - 1.0) / (n2 + 1.0)).powi(2)).abs() < 1e-15);
    }

    /// 2000 cases: from inside a medium of index n > 1 into vacuum, total
    /// internal reflection happens exactly above asin(1/n): refraction just
    /// below it, none just above, and R = 1 above.
    #[test]
    fn total_internal_reflection_above_the_critical_angle(n in 1.01f64..3.0) {
        let crit = critical_angle(n, 1.0).unwrap();
        prop_assert!((crit - (1.0 / n).asin()).abs() < 1e-15);
        let dir = |a: f64| Vec3::new(a.sin() as f32, 0.0, a.cos() as f32);
        let below = crit * (1.0 - 1e-4);
        let above = crit * (1.0 + 1e-4);
        prop_assert!(refract(dir(below), Vec3::Z, n as f32).is_some());
        prop_assert!(refract(dir(above), Vec3::Z, n as f32).is_none());
        prop_assert_eq!(fresnel_dielectric_f64(above.cos(), n, 1.0), 1.0);
        prop_assert!(fresnel_dielectric_f64(below.cos(), n, 1.0) < 1.0);
        prop_assert!(fresnel_transmittance_f64(below.cos(), n, 1.0) > 0.0);
        // Into a denser medium there is no critical angle.
        prop_assert!(critical_angle(1.0, n).is_none());
    }
}

#[test]
fn brewster_angle_has_no_p_reflection() {
    for n in [1.33, 1.5] {
        let b = brewster_angle(1.0, n);
        let (ci, st) = (b.cos(), b.sin() / n);
        let ct = (1.0 - st * st).sqrt();
        let rs = (ci - n * ct) / (ci + n * ct);
        // At Brewster's angle R is the s-part alone.
        assert!((fresnel_dielectric_f64(ci, 1.0, n) - 0.5 * rs * rs).abs() < 1e-15);
    }
    assert!((fresnel_dielectric_f64(1.0, 1.0, 1.5) - 0.04).abs() < 1e-15);
    // Water and glass at normal incidence.
    assert!((fresnel_dielectric_f64(1.0, 1.0, 1.33) - 0.020_059_312).abs() < 1e-8);
    // Grazing incidence reflects everything.
    assert_eq!(fresnel_dielectric_f64(0.0, 1.0, 1.5), 1.0);
}
