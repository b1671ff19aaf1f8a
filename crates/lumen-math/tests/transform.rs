//! Property tests of the normal matrix: the inverse transpose keeps normals
//! perpendicular to transformed tangents, and mirrors flip the winding so
//! that face normals still point outward.

use lumen_math::{
    Mat3, Mat4, Mesh, Vec3, cube, flips_winding, gradient_normal, icosphere, normal_matrix,
    transform_normal, uv_sphere,
};
use proptest::prelude::*;

fn unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("not too short", |(x, y, z)| {
            Vec3::new(*x, *y, *z).length() > 0.1
        })
        .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize())
}

/// A non-uniform scale with factors in [0.1, 10], each sign random.
fn scale() -> impl Strategy<Value = Vec3> {
    let f = || (0.1f32..10.0, any::<bool>()).prop_map(|(s, neg)| if neg { -s } else { s });
    (f(), f(), f()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A model matrix: rotation * scale * rotation, then a translation.
fn model() -> impl Strategy<Value = Mat4> {
    (
        unit(),
        -3.0f32..3.0,
        scale(),
        unit(),
        -3.0f32..3.0,
        -5.0f32..5.0,
    )
        .prop_map(|(a1, r1, s, a2, r2, t)| {
            Mat4::from_translation(Vec3::splat(t))
                * Mat4::from_axis_angle(a1, r1)
                * Mat4::from_scale(s)
                * Mat4::from_axis_angle(a2, r2)
        })
}

/// Face normals point away from the centre `c`, for a convex mesh. (Vertex
/// normals of a coarse sphere squashed 100:1 may legitimately differ from
/// its face normals by more than 90 degrees, so they are compared only for
/// the cube, below.)
fn outward(m: &Mesh, c: Vec3) -> Result<(), TestCaseError> {
    for (t, n) in m.face_normals().iter().enumerate() {
        let tri = m.triangle(t);
        let centroid = tri.iter().map(|&i| m.positions[i as usize]).sum::<Vec3>() / 3.0;
        prop_assert!(
            n.dot(centroid - c) > 0.0,
            "triangle {} faces inward: {}",
            t,
            n
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    #[test]
    fn inverse_transpose_keeps_normals_perpendicular(n in unit(), r in unit(), m in model()) {
        prop_assume!(n.cross(r).length() > 0.1);
        let t = n.cross(r).normalize(); // a tangent: t . n = 0
        let mt = (Mat3::from_mat4(m) * t).normalize();
        let mn = transform_normal(&normal_matrix(&m), n);
        prop_assert!((mn.length() - 1.0).abs() < 1e-5);
        prop_assert!(mn.dot(mt).abs() < 2e-4, "{} . {} = {}", mn, mt, mn.dot(mt));
    }

    #[test]
    fn transformed_sphere_normals_are_the_ellipsoid_gradient(s in scale(), n in unit()) {
        // The unit sphere scaled by S is the ellipsoid f(p) = |S^-1 p|^2 - 1,
        // whose normal at S n is grad f / |grad f| = S^-2 (S n) normalised.
        let m = Mat4::from_scale(s);
        let p = s * n;
        let ellipsoid = |q: Vec3| (q / s).length_squared() - 1.0;
        let h = 1e-3 * s.abs().min_element();
        let g = gradient_normal(ellipsoid, p, h);
        let mn = transform_normal(&normal_matrix(&m), n);
        prop_assert!((g - mn).length() < 2e-3, "{} vs {}", g, mn);
        prop_assert!((mn - (n / s).normalize()).length() < 1e-5);
    }

    #[test]
    fn transformed_meshes_stay_outward(m in model(), which in 0usize..3) {
        let mesh = match which {
            0 => uv_sphere(12, 7),
            1 => icosphere(1),
            _ => cube(),
        };
        let centre = m.transform_point3(Vec3::ZERO);
        let out = mesh.transformed(&m);
        // Winding is reversed exactly when the determinant is negative.
        prop_assert_eq!(out.indices != mesh.indices, flips_winding(&m));
        prop_assert_eq!(flips_winding(&m), Mat3::from_mat4(m).determinant() < 0.0);
        outward(&out, centre)?;
        // The transformed vertex normals are perpendicular to the edges
        // around them on flat faces (the cube), and unit length everywhere.
        for n in out.normals.as_ref().unwrap() {
            prop_assert!((n.length() - 1.0).abs() < 1e-5);
        }
        if which == 2 {
            for (t, f) in out.face_normals().iter().enumerate() {
                let [a, _, _] = out.triangle(t);
                let vn = out.normals.as_ref().unwrap()[a as usize];
                prop_assert!((vn - *f).length() < 1e-3, "{} vs {}", vn, f);
            }
        }
    }
}

#[test]
fn a_mirror_alone_flips_winding_and_keeps_normals_outward() {
    for s in [
        Vec3::new(-1.0, 1.0, 1.0),
        Vec3::new(1.0, -2.0, 1.0),
        Vec3::new(-1.0, -1.0, -3.0),
    ] {
        let m = Mat4::from_scale(s);
        let mesh = icosphere(2).transformed(&m);
        assert!(flips_winding(&m));
        assert_eq!(mesh.triangle(0), {
            let [a, b, c] = icosphere(2).triangle(0);
            [a, c, b]
        });
        outward(&mesh, Vec3::ZERO).unwrap();
    }
}
