//! Tests of `mesh`.

use super::*;

fn quad() -> Mesh {
    // Two triangles of the unit square in z = 0, facing +Z.
    Mesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        vec![0, 1, 2, 0, 2, 3],
    )
}

/// The unit cube with 8 shared corners, CCW outward.
fn shared_cube() -> Mesh {
    let p = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    #[rustfmt::skip]
    let idx = vec![
        0, 2, 3, 0, 3, 1, // z = 0, -Z
        4, 5, 7, 4, 7, 6, // z = 1, +Z
        0, 1, 5, 0, 5, 4, // y = 0, -Y
        2, 6, 7, 2, 7, 3, // y = 1, +Y
        0, 4, 6, 0, 6, 2, // x = 0, -X
        1, 3, 7, 1, 7, 5, // x = 1, +X
    ];
    Mesh::new(p, idx)
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

#[test]
fn counts_and_triangles() {
    let mut m = quad();
    assert_eq!(m.triangle_count(), 2);
    assert_eq!(m.triangle(1), [0, 2, 3]);
    assert_eq!(m.get_triangle(2), None);
    m.indices.push(7);
    assert_eq!(m.triangle_count(), 2);
    assert_eq!(m.triangles().count(), 2);
}

#[test]
fn validate_reports_each_problem() {
    assert_eq!(quad().validate(), Ok(()));
    let mut m = quad();
    m.uvs = Some(vec![Vec2::ZERO; 3]);
    assert_eq!(
        m.validate(),
        Err(MeshError::AttributeLength {
            attribute: "uvs",
            expected: 4,
            found: 3
        })
    );
    let mut m = quad();
    m.indices.pop();
    assert_eq!(m.validate(), Err(MeshError::IndexCount { count: 5 }));
    let mut m = quad();
    m.indices[4] = 9;
    let e = m.validate().unwrap_err();
    assert_eq!(
        e,
        MeshError::IndexOutOfRange {
            triangle: 1,
            index: 9,
            vertex_count: 4
        }
    );
    assert!(e.to_string().contains("vertex 9"));
    let mut m = quad();
    m.positions[3].y = f32::NAN;
    assert_eq!(
        m.validate(),
        Err(MeshError::NonFinitePosition { vertex: 3 })
    );
}

#[test]
fn face_normals_follow_the_winding() {
    let mut m = quad();
    m.indices.extend_from_slice(&[0, 1, 1]); // degenerate
    m.indices.extend_from_slice(&[0, 1, 99]); // out of range
    let f = m.face_normals();
    assert_eq!(f, vec![Vec3::Z, Vec3::Z, Vec3::ZERO, Vec3::ZERO]);
    m.flip_winding();
    assert_eq!(m.face_normals()[0], -Vec3::Z);
}

#[test]
fn vertex_normals_of_a_cube_corner_depend_on_the_weighting() {
    let mut m = shared_cube();
    // Corner 0 touches 2 triangles of -Z, 2 of -Y and 2 of -X:
    // uniform gives (-1,-1,-1)/sqrt3 by symmetry.
    m.compute_vertex_normals(NormalWeighting::Uniform);
    let n0 = m.normals.as_ref().unwrap()[0];
    assert!(close(n0, -Vec3::ONE.normalize()), "{n0}");
    // Corner 1 touches 1 triangle of -Z, 1 of -Y and 2 of +X...
    let n1 = m.normals.as_ref().unwrap()[1];
    assert!(close(n1, Vec3::new(2.0, -1.0, -1.0).normalize()), "{n1}");
    // ...but angle weighting gives each face 90 degrees in total.
    m.compute_vertex_normals(NormalWeighting::Angle);
    let n1 = m.normals.as_ref().unwrap()[1];
    assert!(close(n1, Vec3::new(1.0, -1.0, -1.0).normalize()), "{n1}");
    // Area: the triangles at corner 1 have areas 0.5, 0.5 and 2 x 0.5.
    m.compute_vertex_normals(NormalWeighting::Area);
    let n1 = m.normals.as_ref().unwrap()[1];
    assert!(close(n1, Vec3::new(2.0, -1.0, -1.0).normalize()), "{n1}");
}

#[test]
fn tiny_and_huge_triangles_still_have_unit_normals() {
    for s in [1e-30f32, 1e-20, 1e20, 1e30] {
        let mut m = quad();
        for p in &mut m.positions {
            *p *= s;
        }
        assert_eq!(m.face_normals(), vec![Vec3::Z; 2], "scale {s}");
        for w in [
            NormalWeighting::Uniform,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            m.compute_vertex_normals(w);
            assert_eq!(m.normals.as_ref().unwrap(), &vec![Vec3::Z; 4], "scale {s}");
        }
    }
}

#[test]
fn degenerate_and_unused_vertices_get_the_fallback() {
    let mut m = Mesh::new(
        vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::X * 2.0,
            Vec3::splat(f32::NAN),
            Vec3::Y,
        ],
        vec![0, 1, 2, 0, 1, 3],
    );
    for w in [
        NormalWeighting::Uniform,
        NormalWeighting::Area,
        NormalWeighting::Angle,
    ] {
        m.compute_vertex_normals(w);
        assert_eq!(m.normals.as_ref().unwrap(), &vec![Mesh::FALLBACK_NORMAL; 5]);
    }
}

#[test]
fn welding_averages_across_a_split_edge() {
    // A roof: two faces at 90 degrees meeting at x = 0, with the ridge
    // vertices duplicated.
    let mut m = Mesh::new(
        vec![
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
        ],
        vec![0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7],
    );
    m.compute_vertex_normals(NormalWeighting::Angle);
    let left = Vec3::new(-1.0, 1.0, 0.0).normalize();
    assert!(close(m.normals.as_ref().unwrap()[1], left));
    // Angle weighting: each face has 90 degrees at each ridge vertex.
    m.compute_normals(&NormalOptions::new(NormalWeighting::Angle).welded(1e-6));
    let nn = m.normals.as_ref().unwrap();
    assert!(close(nn[1], Vec3::Y) && close(nn[4], Vec3::Y) && close(nn[7], Vec3::Y));
    assert!(close(nn[0], left));
    assert_eq!(m.vertex_count(), 8);
    // A crease angle below 90 degrees keeps the ridge hard even welded.
    m.compute_normals(
        &NormalOptions::new(NormalWeighting::Area)
            .welded(1e-6)
            .with_crease_angle(1.0),
    );
    assert!(close(m.normals.as_ref().unwrap()[1], left));
    assert_eq!(m.vertex_count(), 8);
}

#[test]
fn crease_angle_splits_a_shared_cube_into_24_vertices() {
    let mut m = shared_cube();
    m.uvs = Some((0..8).map(|i| Vec2::splat(i as f32)).collect());
    m.compute_normals(&NormalOptions::new(NormalWeighting::Angle).with_crease_angle(0.5));
    assert_eq!(m.vertex_count(), 24);
    assert_eq!(m.triangle_count(), 12);
    assert_eq!(m.validate(), Ok(()));
    let fnorm = m.face_normals();
    let nn = m.normals.as_ref().unwrap();
    for (t, tri) in m.triangles().enumerate() {
        for v in tri {
            assert!(close(nn[v as usize], fnorm[t]), "triangle {t}");
        }
    }
    // Copies keep their UVs (the UV is the original vertex number).
    let uv = m.uvs.as_ref().unwrap();
    for (p, uv) in m.positions.iter().zip(uv) {
        assert_eq!(*p, shared_cube().positions[uv.x as usize]);
    }
    // A crease angle above 90 degrees smooths everything.
    let mut s = shared_cube();
    s.compute_normals(&NormalOptions::new(NormalWeighting::Uniform).with_crease_angle(2.0));
    assert_eq!(s.vertex_count(), 8);
    let mut plain = shared_cube();
    plain.compute_vertex_normals(NormalWeighting::Uniform);
    assert_eq!(s.normals, plain.normals);
    // NaN means no creases.
    let mut s = shared_cube();
    s.compute_normals(&NormalOptions::new(NormalWeighting::Uniform).with_crease_angle(f32::NAN));
    assert_eq!(s.vertex_count(), 8);
}

#[test]
fn weld_merges_and_drops_collapsed_triangles() {
    let m = Mesh::new(
        vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(1.0, 1e-7, 0.0),
            Vec3::new(-0.0, 0.0, 0.0),
        ],
        vec![0, 1, 2, 1, 3, 2, 4, 3, 2],
    );
    let w = m.weld(0.0);
    assert_eq!(w.vertex_count(), 4); // -0.0 == 0.0
    assert_eq!(w.indices, vec![0, 1, 2, 1, 3, 2, 0, 3, 2]);
    let w = m.weld(1e-3);
    assert_eq!(w.vertex_count(), 3);
    assert_eq!(w.indices, vec![0, 1, 2, 0, 1, 2]);
    assert_eq!(m.position_groups(1e-3), vec![0, 1, 2, 1, 0]);
}

#[test]
fn flat_shading_unshares_vertices() {
    let mut m = shared_cube();
    m.colors = Some(vec![Color::WHITE; 8]);
    m.uvs = Some(vec![Vec2::ZERO; 3]); // wrong length: dropped
    let f = m.flat_shaded();
    assert_eq!(f.vertex_count(), 36);
    assert_eq!(f.indices, (0..36).collect::<Vec<u32>>());
    assert!(f.uvs.is_none());
    assert_eq!(f.colors.as_ref().unwrap().len(), 36);
    let fnorm = m.face_normals();
    for (c, n) in f.normals.as_ref().unwrap().iter().enumerate() {
        assert_eq!(*n, fnorm[c / 3]);
    }
}

#[test]
fn mirror_transform_flips_winding_and_normals() {
    let mut m = quad();
    m.compute_vertex_normals(NormalWeighting::Uniform);
    let mirror = Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0));
    m.transform(&mirror);
    assert_eq!(m.triangle(0), [0, 2, 1]);
    assert_eq!(m.normals.as_ref().unwrap()[0], -Vec3::Z);
    assert_eq!(m.face_normals()[0], -Vec3::Z);
    // Squashing to a line: normals fall back to +Z, never NaN.
    let mut m = quad();
    m.compute_vertex_normals(NormalWeighting::Uniform);
    m.transform(&Mat4::from_scale(Vec3::new(1.0, 0.0, 0.0)));
    assert!(m.normals.unwrap().iter().all(|n| n.is_finite()));
}

#[test]
fn bounds_ignore_non_finite_positions() {
    let mut m = quad();
    m.positions.push(Vec3::new(f32::INFINITY, 0.0, 0.0));
    let b = m.bounds().unwrap();
    assert_eq!(b.min, Vec3::ZERO);
    assert_eq!(b.max, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(b.center(), Vec3::new(0.5, 0.5, 0.0));
    assert!(b.contains(Vec3::new(0.5, 1.0, 0.0)));
    assert_eq!(Mesh::default().bounds(), None);
}
