//! Property tests of vertex normals: never NaN, close to the analytic normals
//! of the procedural meshes, continuous across welded seams, hard across
//! crease angles.

use lumen_math::{
    Mesh, MeshError, NormalOptions, NormalWeighting, Vec3, cube, cylinder, icosphere, normalize_or,
    plane_grid, torus, uv_sphere,
};
use proptest::prelude::*;

const WEIGHTINGS: [NormalWeighting; 3] = [
    NormalWeighting::Uniform,
    NormalWeighting::Area,
    NormalWeighting::Angle,
];

fn weighting() -> impl Strategy<Value = NormalWeighting> {
    prop::sample::select(WEIGHTINGS.to_vec())
}

/// Finite coordinates of any magnitude, and often repeated values so that
/// degenerate (zero-area, collinear) triangles are common.
fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => -10.0f32..10.0,
        1 => prop::sample::select(vec![0.0f32, -0.0, 1.0, 1e-30, -1e-38, 1e30, -3e38, f32::MIN_POSITIVE]),
        1 => prop::num::f32::NORMAL,
    ]
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A mesh with finite positions (some repeated) and in-range indices.
fn finite_mesh() -> impl Strategy<Value = Mesh> {
    prop::collection::vec(vec3(), 1..24).prop_flat_map(|mut pos| {
        let n = pos.len();
        // Repeat some positions to make welds and degenerate triangles.
        if n > 2 {
            pos[n - 1] = pos[0];
        }
        prop::collection::vec(0..n as u32, 0..60).prop_map(move |mut idx| {
            idx.truncate(idx.len() / 3 * 3);
            Mesh::new(pos.clone(), idx)
        })
    })
}

fn unit_and_finite(normals: &[Vec3]) -> bool {
    normals
        .iter()
        .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-5)
}

/// The angle between two directions, robust near 0.
fn angle(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn normalize_or_never_gives_nan_from_finite_input(v in vec3()) {
        let n = normalize_or(v, Vec3::Z);
        prop_assert!(n.is_finite());
        prop_assert!((n.length() - 1.0).abs() < 1e-5, "{v} -> {n}");
    }

    #[test]
    fn vertex_normals_are_unit_and_never_nan(
        mut m in finite_mesh(),
        w in weighting(),
        weld in prop::option::of(prop::sample::select(vec![0.0f32, 1e-3, 0.5, 5.0])),
        crease in prop::option::of(0.0f32..4.0),
    ) {
        let before = m.clone();
        let mut opts = NormalOptions::new(w);
        opts.weld_epsilon = weld;
        opts.crease_angle = crease;
        m.compute_normals(&opts);
        prop_assert_eq!(m.validate(), Ok(()));
        prop_assert!(unit_and_finite(m.normals.as_ref().unwrap()));
        prop_assert_eq!(m.triangle_count(), before.triangle_count());
        // Splitting only appends copies of existing vertices.
        prop_assert!(m.vertex_count() >= before.vertex_count());
        prop_assert_eq!(&m.positions[..before.vertex_count()], &before.positions[..]);
        for (t, tri) in m.triangles().enumerate() {
            let orig = before.triangle(t);
            for k in 0..3 {
                prop_assert_eq!(m.positions[tri[k] as usize], before.positions[orig[k] as usize]);
            }
        }
        let flat = before.flat_shaded();
        prop_assert!(unit_and_finite(flat.normals.as_ref().unwrap()));
        prop_assert!(before.face_normals().iter().all(|n| n.is_finite()));
    }
}

/// Checks recomputed normals against the mesh's analytic ones: each is
/// within the cone of the face normals around its vertex (a positive
/// weighted average cannot leave it), and within `tol` radians.
fn check_recomputed(mesh: &Mesh, options: &NormalOptions, tol: f32) -> Result<(), TestCaseError> {
    let exact = mesh.normals.clone().unwrap();
    let mut m = mesh.clone();
    m.normals = None;
    m.compute_normals(options);
    prop_assert_eq!(m.vertex_count(), mesh.vertex_count(), "no vertex was split");
    let got = m.normals.as_ref().unwrap();
    let faces = m.face_normals();
    let mut cone = vec![0.0f32; m.vertex_count()];
    let groups = m.position_groups(options.weld_epsilon.unwrap_or(0.0));
    let mut members: std::collections::HashMap<u32, Vec<usize>> = Default::default();
    for (u, &g) in groups.iter().enumerate() {
        members.entry(g).or_default().push(u);
    }
    let cos = options.crease_angle.map_or(-1.0, f32::cos);
    for (t, tri) in m.triangles().enumerate() {
        for &v in &tri {
            // Any vertex of the same position group whose normal this face
            // may influence (same smooth group, see the crease angle).
            for &u in &members[&groups[v as usize]] {
                if faces[t].dot(exact[u]) >= cos {
                    cone[u] = cone[u].max(angle(faces[t], exact[u]));
                }
            }
        }
    }
    for v in 0..m.vertex_count() {
        let a = angle(got[v], exact[v]);
        prop_assert!(
            a <= cone[v] + 1e-3,
            "vertex {}: {} vs {} ({} > cone {})",
            v,
            got[v],
            exact[v],
            a,
            cone[v]
        );
        prop_assert!(
            a <= tol,
            "vertex {}: {} vs {} ({} > {})",
            v,
            got[v],
            exact[v],
            a,
            tol
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn recomputed_uv_sphere_normals_approximate_the_sphere(
        slices in 6u32..40, stacks in 4u32..24, w in weighting(),
    ) {
        let step = 2.0 * std::f32::consts::PI / slices as f32 + std::f32::consts::PI / stacks as f32;
        check_recomputed(&uv_sphere(slices, stacks), &NormalOptions::new(w).welded(1e-6), step)?;
    }

    #[test]
    fn recomputed_icosphere_normals_approximate_the_sphere(level in 0u32..4, w in weighting()) {
        // The icosahedron's edges subtend 1.1 rad; each level halves that.
        let tol = 1.2 / (1u32 << level) as f32;
        check_recomputed(&icosphere(level), &NormalOptions::new(w), tol)?;
    }

    #[test]
    fn recomputed_torus_normals_approximate_the_torus(
        big in 8u32..40, small in 6u32..20, rr in 1.0f32..3.0, r in 0.1f32..0.9, w in weighting(),
    ) {
        let step = 2.0 * std::f32::consts::PI * (1.0 / big as f32 + 1.0 / small as f32);
        check_recomputed(&torus(big, small, rr, r), &NormalOptions::new(w).welded(1e-5), step)?;
    }

    #[test]
    fn recomputed_cylinder_normals_keep_the_caps_hard(slices in 8u32..64, w in weighting()) {
        let opts = NormalOptions::new(w).welded(1e-6).with_crease_angle(1.2);
        check_recomputed(&cylinder(slices), &opts, 2.0 * std::f32::consts::PI / slices as f32)?;
    }

    #[test]
    fn recomputed_flat_meshes_are_exact(n in 1u32..12, size in 0.1f32..10.0, w in weighting(), crease in 0.01f32..1.5) {
        check_recomputed(&plane_grid(n, size), &NormalOptions::new(w).welded(1e-6), 1e-5)?;
        // The cube's faces meet at 90 degrees: any crease angle below keeps
        // every edge hard, even with its corners welded.
        check_recomputed(&cube(), &NormalOptions::new(w).welded(1e-6).with_crease_angle(crease), 1e-5)?;
    }

    #[test]
    fn welding_makes_the_uv_sphere_seam_continuous(slices in 3u32..48, stacks in 2u32..24, w in weighting()) {
        let mut m = uv_sphere(slices, stacks);
        m.compute_normals(&NormalOptions::new(w).welded(1e-6));
        let n = m.normals.as_ref().unwrap();
        let row = slices as usize + 1;
        for i in 0..=stacks as usize {
            // The duplicated seam vertices get the very same normal...
            prop_assert_eq!(n[i * row], n[i * row + row - 1], "row {}", i);
            // ...and so do the repeated pole vertices.
            if i == 0 || i == stacks as usize {
                for j in 0..row {
                    prop_assert_eq!(n[i * row + j], n[i * row]);
                }
            }
        }
        prop_assert!((n[0] - Vec3::Y).length() < 1e-6);
        prop_assert!((n[n.len() - 1] + Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn crease_angle_splits_the_cube_into_its_faces(crease in 0.0f32..1.5, w in weighting()) {
        // Weld the cube into 8 shared corners, then split it again.
        let mut m = cube().weld(1e-6);
        prop_assert_eq!(m.vertex_count(), 8);
        m.compute_normals(&NormalOptions::new(w).with_crease_angle(crease));
        prop_assert_eq!(m.vertex_count(), 24);
        let faces = m.face_normals();
        let n = m.normals.as_ref().unwrap();
        for (t, tri) in m.triangles().enumerate() {
            for v in tri {
                prop_assert!((n[v as usize] - faces[t]).length() < 1e-6);
            }
        }
        // Above 90 degrees the corners are smooth: angle weighting gives
        // each of the three faces 90 degrees, so the diagonal.
        let mut s = cube().weld(1e-6);
        s.compute_normals(&NormalOptions::new(NormalWeighting::Angle).with_crease_angle(1.6 + crease));
        prop_assert_eq!(s.vertex_count(), 8);
        for (p, n) in s.positions.iter().zip(s.normals.as_ref().unwrap()) {
            prop_assert!((*n - p.normalize()).length() < 1e-5);
        }
    }

    #[test]
    fn validation_catches_out_of_range_indices(
        n in 1usize..20,
        idx in prop::collection::vec(0u32..30, 0..40),
        w in weighting(),
    ) {
        let idx: Vec<u32> = idx[..idx.len() / 3 * 3].to_vec();
        let mut m = Mesh::new(vec![Vec3::X; n], idx.clone());
        match idx.iter().position(|&i| i as usize >= n) {
            Some(k) => prop_assert_eq!(
                m.validate(),
                Err(MeshError::IndexOutOfRange { triangle: k / 3, index: idx[k], vertex_count: n })
            ),
            None => prop_assert_eq!(m.validate(), Ok(())),
        }
        // Invalid meshes never panic and still get one finite normal per vertex.
        m.compute_normals(&NormalOptions::new(w).welded(0.1).with_crease_angle(0.5));
        prop_assert!(m.vertex_count() >= n);
        prop_assert!(unit_and_finite(m.normals.as_ref().unwrap()));
        let f = m.flat_shaded();
        prop_assert_eq!(f.validate(), Ok(()));
        prop_assert_eq!(m.weld(0.0).validate(), Ok(()));
    }
}

#[test]
fn without_welding_the_seam_is_visible() {
    let mut m = uv_sphere(8, 6);
    m.compute_vertex_normals(NormalWeighting::Uniform);
    let n = m.normals.as_ref().unwrap();
    let row = 9;
    // Row 3 is the equator: the seam vertices see only one side each.
    assert!(angle(n[3 * row], n[3 * row + 8]) > 0.3);
    for w in WEIGHTINGS {
        m.compute_normals(&NormalOptions::new(w).welded(1e-6));
        let n = m.normals.as_ref().unwrap();
        assert!((n[3 * row] - Vec3::X).length() < 1e-5);
    }
}

#[test]
fn fine_meshes_converge_to_the_exact_normals() {
    for (mesh, opts) in [
        (
            uv_sphere(128, 64),
            NormalOptions::new(NormalWeighting::Angle).welded(1e-6),
        ),
        (icosphere(5), NormalOptions::new(NormalWeighting::Area)),
        (
            torus(128, 64, 1.0, 0.4),
            NormalOptions::new(NormalWeighting::Uniform).welded(1e-6),
        ),
    ] {
        let exact = mesh.normals.clone().unwrap();
        let mut m = mesh;
        m.compute_normals(&opts);
        let worst = m
            .normals
            .unwrap()
            .iter()
            .zip(&exact)
            .map(|(a, b)| angle(*a, *b))
            .fold(0.0, f32::max);
        assert!(worst < 0.01, "{worst}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn position_groups_match_a_brute_force_search(
        pts in prop::collection::vec((0u8..6, 0u8..6, 0u8..3), 1..60),
        eps in prop::sample::select(vec![0.0f32, 0.05, 0.1, 0.25, 0.7, 3.0]),
        jitter in prop::collection::vec(-0.02f32..0.02, 60),
    ) {
        // Points on a coarse lattice (spacing 0.25) with a little jitter, so
        // that many pairs are near the epsilon boundary and the grid cells.
        let pos: Vec<Vec3> = pts
            .iter()
            .enumerate()
            .map(|(k, &(x, y, z))| {
                Vec3::new(x as f32, y as f32, z as f32) * 0.25 + Vec3::splat(jitter[k] * (k % 2) as f32)
            })
            .collect();
        let m = Mesh::new(pos.clone(), vec![]);
        let got = m.position_groups(eps);
        let mut want: Vec<u32> = Vec::new();
        for (i, p) in pos.iter().enumerate() {
            let r = (0..i)
                .filter(|&r| want[r] == r as u32)
                .find(|&r| if eps > 0.0 { (pos[r] - *p).length_squared() <= eps * eps } else { pos[r] == *p });
            want.push(r.map_or(i as u32, |r| r as u32));
        }
        prop_assert_eq!(got, want);
    }
}
