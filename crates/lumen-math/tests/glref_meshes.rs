//! The UV sphere, icosphere and plane grid reproduce glref's `mkmesh.py`
//! output bit for bit: positions, normals and indices. The fixtures in
//! `tests/data/` were written by `/work/shared/glref/mkmesh.py` (the file
//! names give the arguments); its `%.9g` text round-trips `f32` exactly.

use lumen_math::{Mesh, Vec3, icosphere_with_radius, plane_grid, uv_sphere_with_radius};

/// Positions, normals and triangles of a glref mesh file.
fn read_glref(name: &str) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    let path = if name.starts_with('/') {
        name.to_string()
    } else {
        format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
    };
    let text = std::fs::read_to_string(&path).expect("fixture exists");
    let mut tok = text.split_ascii_whitespace();
    let nv: usize = tok.next().unwrap().parse().unwrap();
    let nt: usize = tok.next().unwrap().parse().unwrap();
    let mut f = || -> f32 { tok.next().unwrap().parse().unwrap() };
    let mut pos = Vec::with_capacity(nv);
    let mut nrm = Vec::with_capacity(nv);
    for _ in 0..nv {
        pos.push(Vec3::new(f(), f(), f()));
        nrm.push(Vec3::new(f(), f(), f()));
    }
    let idx: Vec<u32> = tok.map(|t| t.parse().unwrap()).collect();
    assert_eq!(idx.len(), 3 * nt);
    (pos, nrm, idx)
}

fn assert_same(m: &Mesh, name: &str) {
    let (pos, nrm, idx) = read_glref(name);
    assert_eq!(m.indices, idx, "{name}: indices");
    assert_eq!(m.positions.len(), pos.len(), "{name}: vertex count");
    let ours = m.normals.as_ref().unwrap();
    for v in 0..pos.len() {
        // `==` on f32: exact, with -0.0 equal to 0.0.
        assert!(
            m.positions[v] == pos[v],
            "{name}: position {v}: {} vs {}",
            m.positions[v],
            pos[v]
        );
        assert!(
            ours[v] == nrm[v],
            "{name}: normal {v}: {} vs {}",
            ours[v],
            nrm[v]
        );
    }
}

#[test]
fn uv_sphere_matches_mkmesh() {
    assert_same(&uv_sphere_with_radius(8, 5, 1.0), "uvsphere_8x5.mesh");
    assert_same(&uv_sphere_with_radius(7, 4, 0.7), "uvsphere_7x4_r0.7.mesh");
}

#[test]
fn icosphere_matches_mkmesh() {
    assert_same(&icosphere_with_radius(2, 1.0), "icosphere_2.mesh");
    assert_same(&icosphere_with_radius(1, 1.3), "icosphere_1_r1.3.mesh");
}

#[test]
fn plane_grid_matches_mkmesh() {
    assert_same(&plane_grid(3, 2.0), "plane_3.mesh");
    assert_same(&plane_grid(5, 3.7), "plane_5_s3.7.mesh");
}
