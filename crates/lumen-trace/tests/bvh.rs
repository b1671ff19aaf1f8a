//! The BVH's answers: equal to brute force, watertight on closed meshes,
//! defined on NaN and infinite input, independent of the thread count, and
//! refused before allocating when too large.

use lumen_math::{Mat4, Mesh, Vec3, cube, icosphere, uv_sphere};
use lumen_trace::{BinaryBvh, BuildError, BuildOptions, Bvh, Ray, Simd, closest_hit_brute_force};
use proptest::prelude::*;

fn v3(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A triangle: ordinary, tiny, huge, degenerate (a repeated or collinear
/// vertex) or with a non-finite vertex.
fn triangle() -> impl Strategy<Value = [Vec3; 3]> {
    (0u8..10, v3(10.0), v3(2.0), v3(2.0), v3(1e6)).prop_map(|(kind, c, a, b, huge)| match kind {
        0 => [c, c, c + a],                                        // repeated vertex
        1 => [c, c + a, c + 2.0 * a],                              // collinear
        2 => [c, c + huge, c - Vec3::new(huge.y, huge.z, huge.x)], // huge
        3 => [c, c + a * 1e-4, c + b * 1e-4],                      // tiny
        4 => [c, Vec3::NAN, c + b],                                // NaN vertex
        5 => [c, c + a, Vec3::splat(f32::INFINITY)],
        _ => [c, c + a, c + b],
    })
}

fn scene() -> impl Strategy<Value = Vec<[Vec3; 3]>> {
    prop::collection::vec(triangle(), 0..300)
}

/// A ray: random, or aimed at a triangle's corner, edge midpoint or centroid
/// (so that many rays hit, some exactly on edges), with the occasional NaN
/// or infinite component and bounded ranges.
fn rays(n: usize) -> impl Strategy<Value = Vec<(u8, Vec3, Vec3, usize, f32)>> {
    prop::collection::vec((0u8..12, v3(30.0), v3(1.0), any::<usize>(), 0.0f32..1.0), n)
}

fn make_ray(tris: &[[Vec3; 3]], (kind, o, d, pick, s): (u8, Vec3, Vec3, usize, f32)) -> Ray {
    let target = if tris.is_empty() {
        d
    } else {
        let t = tris[pick % tris.len()];
        match kind % 4 {
            0 => t[pick % 3],
            1 => (t[0] + t[1]) * 0.5,
            2 => (t[0] + t[1] + t[2]) / 3.0,
            _ => o + d,
        }
    };
    let mut ray = Ray::new(o, target - o);
    match kind {
        8 => ray.origin.x = f32::NAN,
        9 => ray.direction.y = f32::INFINITY,
        10 => ray = ray.with_range(s, s * 2.0),
        11 => ray = ray.with_range(f32::NAN, 1.0),
        _ => {}
    }
    ray
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// 256 scenes of up to 300 triangles (degenerate, tiny, huge, NaN and
    /// infinite ones among them), 64 rays each: the wide BVH's closest hit,
    /// at the best SIMD level of this CPU and with the portable kernel, and
    /// the binary BVH's are exactly the brute-force answer (t, triangle,
    /// barycentrics), and any hit agrees with it at every level.
    #[test]
    fn closest_hit_equals_brute_force(tris in scene(), rays in rays(64)) {
        let bvh = Bvh::build(&tris).unwrap();
        let portable = bvh.clone().with_simd(Simd::Portable);
        prop_assert_eq!(portable.simd(), Simd::Portable);
        let binary = BinaryBvh::build(&tris).unwrap();
        for r in rays {
            let ray = make_ray(&tris, r);
            let want = closest_hit_brute_force(&tris, &ray);
            prop_assert_eq!(bvh.closest_hit(&ray), want, "ray {:?} at {:?}", ray, bvh.simd());
            prop_assert_eq!(portable.closest_hit(&ray), want, "ray {:?}, portable", ray);
            prop_assert_eq!(binary.closest_hit(&ray), want, "ray {:?}, binary", ray);
            prop_assert_eq!(bvh.any_hit(&ray), want.is_some());
            prop_assert_eq!(portable.any_hit(&ray), want.is_some());
            prop_assert_eq!(binary.any_hit(&ray), want.is_some());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// 64 meshes of 200 to 3000 triangles with coincident and shared
    /// vertices (a jittered grid, so many rays cross edges and ties in t
    /// occur), 256 rays each aimed at vertices and edges: the wide BVH at
    /// each SIMD level, the binary BVH and brute force give the same bits
    /// (t, triangle and barycentrics; `Hit` compares them exactly). So do
    /// the 8-ray packets (`closest_hit8`, `any_hit8`): coherent ones from
    /// one origin towards 8 points of one triangle, its corners and edges
    /// among them (most take the AVX2 packet path; some on a range that
    /// ends just before the surface), and the random rays in eights.
    #[test]
    fn wide_equals_binary_equals_brute_force_on_meshes(
        n in 10usize..40, jitter in 0.0f32..0.3, seed in any::<u64>(), rays in rays(256),
    ) {
        let tris = grid(n, jitter, seed);
        let bvh = Bvh::build(&tris).unwrap();
        let portable = bvh.clone().with_simd(Simd::Portable);
        let binary = BinaryBvh::build(&tris).unwrap();
        for r in rays.clone() {
            let ray = make_ray(&tris, r);
            let want = closest_hit_brute_force(&tris, &ray);
            let wide = bvh.closest_hit(&ray);
            prop_assert_eq!(wide.map(|h| h.t.to_bits()), want.map(|h| h.t.to_bits()));
            prop_assert_eq!(wide, want, "ray {:?} at {:?}", ray, bvh.simd());
            prop_assert_eq!(portable.closest_hit(&ray), want);
            prop_assert_eq!(binary.closest_hit(&ray), want);
            prop_assert_eq!(bvh.any_hit(&ray), want.is_some());
            prop_assert_eq!(portable.any_hit(&ray), want.is_some());
        }
        // Packets of 8 coherent rays (one origin, 8 neighbouring targets:
        // the packet path) and of 8 random rays (mostly the fallback).
        let o = Vec3::new(h_of(seed, 1), h_of(seed, 2), 100.0);
        const AB: [(f32, f32); 8] = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.5, 0.0), (0.5, 0.5), (0.0, 0.5), (1.0 / 3.0, 1.0 / 3.0), (0.25, 0.25)];
        let mut packets: Vec<[Ray; 8]> = (0..tris.len())
            .step_by(7)
            .map(|p| core::array::from_fn(|k| {
                let t = tris[p];
                let (a, b) = AB[k];
                let target = t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b;
                Ray::new(o, target - o).with_range(0.0, if p % 5 == 0 { 0.99 } else { f32::INFINITY })
            }))
            .collect();
        let coherent = packets.len();
        let as_packets = packets.iter().filter(|p| bvh.traces_as_packet(p)).count();
        prop_assert!(bvh.simd() == Simd::Portable || as_packets * 2 >= coherent, "{} of {}", as_packets, coherent);
        packets.extend(rays.chunks_exact(8).map(|c| core::array::from_fn(|k| make_ray(&tris, c[k]))));
        prop_assert!(!portable.traces_as_packet(&packets[0]));
        for p in &packets {
            let got = bvh.closest_hit8(p);
            let any = bvh.any_hit8(p);
            prop_assert_eq!(portable.closest_hit8(p), got);
            prop_assert_eq!(portable.any_hit8(p), any);
            for k in 0..8 {
                let want = closest_hit_brute_force(&tris, &p[k]);
                prop_assert_eq!(got[k], want, "packet lane {} ray {:?}", k, p[k]);
                prop_assert_eq!(any & (1 << k) != 0, want.is_some());
            }
        }
    }

    /// 128 random rotations and offsets of closed meshes (a cube, an
    /// icosphere, a UV sphere): rays from an inside point towards every
    /// vertex, every edge's midpoint and random directions all hit, one by
    /// one and in packets of 8; none slips through a shared edge or vertex.
    #[test]
    fn rays_from_inside_a_closed_mesh_always_hit(
        axis in v3(1.0), angle in 0.0f32..6.3, offset in v3(100.0), inside in v3(0.3), dirs in prop::collection::vec(v3(1.0), 16),
    ) {
        let m = Mat4::from_translation(offset) * Mat4::from_axis_angle(axis.try_normalize().unwrap_or(Vec3::Z), angle);
        for mesh in [cube(), icosphere(2), uv_sphere(24, 12)] {
            let tris = soup(&mesh, m);
            let bvh = Bvh::build(&tris).unwrap();
            let o = m.transform_point3(inside);
            let mut targets: Vec<Vec3> = Vec::new();
            for t in &tris {
                targets.extend_from_slice(t);
                targets.push((t[0] + t[1]) * 0.5);
                targets.push((t[1] + t[2]) * 0.5);
            }
            for d in &dirs {
                targets.push(o + *d);
            }
            let rays: Vec<Ray> = targets
                .iter()
                .map(|p| Ray::new(o, *p - o))
                .filter(|r| r.direction != Vec3::ZERO)
                .collect();
            for ray in &rays {
                prop_assert!(bvh.closest_hit(ray).is_some(), "ray {:?} slipped through", ray);
                prop_assert!(bvh.any_hit(ray));
            }
            // The same rays as packets of 8 (those of one octant go as AVX2
            // packets): none slips through either.
            for c in rays.chunks_exact(8) {
                let p: [Ray; 8] = core::array::from_fn(|k| c[k]);
                prop_assert!(bvh.closest_hit8(&p).iter().all(Option::is_some), "packet {:?}", p);
                prop_assert_eq!(bvh.any_hit8(&p), 0xff);
            }
        }
    }
}

fn h_of(seed: u64, k: u64) -> f32 {
    let x = (seed ^ k.wrapping_mul(0xA24B_AED4_963E_E407)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    ((x >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 20.0
}

/// A folded `n x n` grid of quads (two triangles each) in a box of 20,
/// its vertices jittered by a hash of `seed`; every triangle appears twice
/// (once with reversed winding) so equal `t`s are common.
fn grid(n: usize, jitter: f32, seed: u64) -> Vec<[Vec3; 3]> {
    let h = |i: usize, k: u64| {
        let x = (i as u64 ^ seed.rotate_left(k as u32 * 7)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        ((x >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * jitter
    };
    let p = |i: usize, j: usize| {
        let k = i * (n + 1) + j;
        let (x, y) = (
            i as f32 / n as f32 * 20.0 - 10.0,
            j as f32 / n as f32 * 20.0 - 10.0,
        );
        Vec3::new(x + h(k, 1), y + h(k, 2), (x * 0.3).sin() * 4.0 + h(k, 3))
    };
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
            if (i + j) % 3 == 0 {
                tris.push([a, c, b]);
            }
        }
    }
    tris
}

fn soup(mesh: &Mesh, m: Mat4) -> Vec<[Vec3; 3]> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| m.transform_point3(mesh.positions[t[k] as usize])))
        .collect()
}

#[test]
fn invalid_rays_and_scenes_have_defined_results() {
    let tris = soup(&icosphere(1), Mat4::IDENTITY);
    let bvh = Bvh::build(&tris).unwrap();
    for ray in [
        Ray::new(Vec3::NAN, Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::NAN),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
        Ray::new(Vec3::splat(f32::INFINITY), Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::X).with_range(2.0, 1.0),
    ] {
        assert_eq!(bvh.closest_hit(&ray), None);
        assert!(!bvh.any_hit(&ray));
    }
    // A scene of only non-finite triangles builds and hits nothing.
    let bad = vec![
        [Vec3::NAN; 3],
        [Vec3::ZERO, Vec3::X, Vec3::splat(f32::INFINITY)],
    ];
    let bvh = Bvh::build(&bad).unwrap();
    assert_eq!(bvh.len(), 2);
    assert_eq!(bvh.node_count(), 0);
    assert_eq!(
        bvh.closest_hit(&Ray::new(Vec3::splat(-1.0), Vec3::ONE)),
        None
    );
    // Zero-area triangles are never hit, even by rays along them.
    let flat = vec![[Vec3::ZERO, Vec3::X, Vec3::X * 2.0]];
    let bvh = Bvh::build(&flat).unwrap();
    assert_eq!(
        bvh.closest_hit(&Ray::new(Vec3::new(-1.0, 0.0, 0.0), Vec3::X)),
        None
    );
    // An empty scene.
    let bvh = Bvh::build(&[]).unwrap();
    assert!(bvh.is_empty());
    assert_eq!(bvh.closest_hit(&Ray::new(Vec3::ZERO, Vec3::X)), None);
}

#[test]
fn a_bvh_too_large_is_refused_before_allocating() {
    let tris = soup(&icosphere(3), Mat4::IDENTITY);
    let needed = Bvh::estimate_bytes(tris.len());
    let err = Bvh::build_with(
        &tris,
        &BuildOptions {
            max_bytes: needed - 1,
        },
    )
    .unwrap_err();
    assert_eq!(
        err,
        BuildError::TooLarge {
            needed,
            limit: needed - 1
        }
    );
    assert!(err.to_string().contains("above the limit"));
    assert!(Bvh::build_with(&tris, &BuildOptions { max_bytes: needed }).is_ok());
    // The estimate of an absurd scene saturates instead of overflowing, and
    // is refused by the default limit.
    assert!(Bvh::estimate_bytes(usize::MAX) > BuildOptions::default().max_bytes);
    assert!(Bvh::estimate_bytes(1 << 30) > BuildOptions::default().max_bytes);
}

/// The tree (nodes, triangle order) is the same on 1, 2 and 3 threads, for
/// a mesh large enough to be built in parallel, binary and wide.
#[test]
fn one_thread_builds_the_same_tree_as_many() {
    let tris = soup(&uv_sphere(256, 128), Mat4::IDENTITY);
    let build = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| Bvh::build(&tris).unwrap())
    };
    let one = build(1);
    assert!(one.node_count() > 1000);
    assert_eq!(one, build(2));
    assert_eq!(one, build(3));
    let binary = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| BinaryBvh::build(&tris).unwrap())
    };
    let b1 = binary(1);
    assert_eq!(b1, binary(2));
    assert_eq!(Bvh::from_binary(&b1), one);
}

/// Axis-aligned rays whose origin lies exactly in a face plane of a node's
/// box (a zero direction component): they hit what lies on that face, as
/// brute force says, for every query, SIMD level and the binary tree.
/// (Found by a helper session: the slab test's `0 * (1 / MIN_POSITIVE)`
/// made the far distance 0, and the ray missed.)
#[test]
fn rays_in_a_box_face_plane_hit_the_triangles_on_it() {
    let (a, b, c, d) = (
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(2.0, 2.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
    );
    let tris = vec![[a, b, c], [a, c, d]];
    let wide = Bvh::build(&tris).unwrap();
    let binary = BinaryBvh::build(&tris).unwrap();
    let mut cases = Vec::new();
    for o in [
        Vec3::new(1.5, 2.0, 2.0),  // on the box's y = 2 face
        Vec3::new(1.5, 0.0, 2.0),  // y = 0
        Vec3::new(0.0, 0.7, 2.0),  // x = 0
        Vec3::new(2.0, 1.2, -2.0), // x = 2, from below
    ] {
        let dz = if o.z > 0.0 { -1.0 } else { 1.0 };
        for dir in [Vec3::new(0.0, 0.0, dz), Vec3::new(-0.0, -0.0, dz)] {
            cases.push(Ray::new(o, dir).with_range(0.0, 3.0));
        }
    }
    for ray in &cases {
        let want = closest_hit_brute_force(&tris, ray);
        assert!(want.is_some(), "{ray:?}");
        for simd in [Simd::Portable, wide.simd()] {
            let w = wide.clone().with_simd(simd);
            assert_eq!(w.closest_hit(ray), want, "{simd:?} {ray:?}");
            assert!(w.any_hit(ray), "{simd:?} {ray:?}");
            assert_eq!(w.closest_hit8(&[*ray; 8]), [want; 8], "{simd:?} {ray:?}");
            assert_eq!(w.any_hit8(&[*ray; 8]), 0xff, "{simd:?} {ray:?}");
        }
        assert_eq!(binary.closest_hit(ray), want, "binary {ray:?}");
        assert!(binary.any_hit(ray), "binary {ray:?}");
    }
}
