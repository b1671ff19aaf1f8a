//! Property tests of the procedural meshes: valid, documented triangle
//! counts, counter-clockwise outward faces and exact unit normals.

use lumen_math::{
    Mesh, Vec3, cube, cylinder, icosphere, plane_grid, sphere_normal, torus, uv_sphere_with_radius,
};
use proptest::prelude::*;

/// Every face normal points away from `inside(t)`, a point inside the
/// surface near triangle `t`; the face also agrees with its vertex normals.
fn outward(m: &Mesh, inside: impl Fn(usize) -> Vec3) -> Result<(), TestCaseError> {
    prop_assert_eq!(m.validate(), Ok(()));
    let normals = m.normals.as_ref().unwrap();
    for n in normals {
        prop_assert!((n.length() - 1.0).abs() < 1e-6);
    }
    for (t, f) in m.face_normals().iter().enumerate() {
        prop_assert!(*f != Vec3::ZERO, "triangle {} is degenerate", t);
        let tri = m.triangle(t);
        let c = tri.iter().map(|&i| m.positions[i as usize]).sum::<Vec3>() / 3.0;
        prop_assert!(f.dot(c - inside(t)) > 0.0, "triangle {} faces inward", t);
        for &i in &tri {
            prop_assert!(
                f.dot(normals[i as usize]) > 0.0,
                "triangle {} vs vertex {}",
                t,
                i
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn uv_sphere_is_outward_and_exact(slices in 3u32..64, stacks in 2u32..40, r in 0.1f32..10.0) {
        let m = uv_sphere_with_radius(slices, stacks, r);
        prop_assert_eq!(m.triangle_count(), (slices * (2 * stacks - 2)) as usize);
        outward(&m, |_| Vec3::ZERO)?;
        for (p, n) in m.positions.iter().zip(m.normals.as_ref().unwrap()) {
            prop_assert!((p.length() - r).abs() < 1e-5 * r);
            prop_assert!((sphere_normal(*p) - *n).length() < 1e-6);
        }
    }

    #[test]
    fn icosphere_is_outward_and_exact(level in 0u32..5) {
        let m = icosphere(level);
        prop_assert_eq!(m.triangle_count(), 20 * 4usize.pow(level));
        outward(&m, |_| Vec3::ZERO)?;
        for (p, n) in m.positions.iter().zip(m.normals.as_ref().unwrap()) {
            prop_assert!((sphere_normal(*p) - *n).length() < 1e-6);
        }
    }

    #[test]
    fn cylinder_is_outward(slices in 3u32..200) {
        let m = cylinder(slices);
        prop_assert_eq!(m.triangle_count(), 4 * slices as usize);
        outward(&m, |_| Vec3::ZERO)?;
    }

    #[test]
    fn torus_is_outward(big in 3u32..64, small in 3u32..32, rr in 0.5f32..3.0, frac in 0.05f32..0.95) {
        let r = rr * frac;
        let m = torus(big, small, rr, r);
        prop_assert_eq!(m.triangle_count(), 2 * (big * small) as usize);
        // Inside is the tube's centre line, a polygon: triangle t belongs to
        // quad (i, j) with i = t / 2 / small, between centre points i, i + 1.
        let centre = |i: u32| {
            let theta = 2.0 * std::f32::consts::PI * i as f32 / big as f32;
            rr * Vec3::new(theta.cos(), 0.0, -theta.sin())
        };
        outward(&m, |t| {
            let i = t as u32 / 2 / small;
            (centre(i) + centre(i + 1)) / 2.0
        })?;
    }

    #[test]
    fn plane_grid_faces_up(n in 1u32..40, size in 0.01f32..100.0) {
        let m = plane_grid(n, size);
        prop_assert_eq!(m.triangle_count(), 2 * (n * n) as usize);
        prop_assert_eq!(m.validate(), Ok(()));
        for f in m.face_normals() {
            prop_assert!((f - Vec3::Y).length() < 1e-6);
        }
        prop_assert!(m.normals.as_ref().unwrap().iter().all(|&v| v == Vec3::Y));
        let b = m.bounds().unwrap();
        prop_assert!((b.max.x - size / 2.0).abs() <= 1e-6 * size && (b.min.z + size / 2.0).abs() <= 1e-6 * size);
    }
}

#[test]
fn cube_is_outward() {
    let m = cube();
    proptest::test_runner::TestRunner::default()
        .run(&Just(()), |()| outward(&m, |_| Vec3::ZERO))
        .unwrap();
    assert_eq!(m.bounds().unwrap().max, Vec3::ONE);
}
