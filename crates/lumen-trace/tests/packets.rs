//! The 8-ray packets' conservative node test (one interval of origins and
//! inverse directions for the whole packet): packets whose 8 rays start at
//! different points, as shadow rays from neighbouring pixels do, give
//! each lane's own answer, bit for bit.

use lumen_math::{Mat4, Vec3, icosphere, uv_sphere};
use lumen_trace::{Bvh, Ray, Simd, closest_hit_brute_force};
use proptest::prelude::*;

/// A closed sphere and a jittered sheet beside it (so shadow rays from the
/// sphere run along and across other surfaces).
fn scene(seed: u64, sheet: usize) -> Vec<[Vec3; 3]> {
    let m = if seed.is_multiple_of(2) {
        uv_sphere(24, 13)
    } else {
        icosphere(2)
    };
    let mut tris: Vec<[Vec3; 3]> = m
        .indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| m.positions[t[k] as usize]))
        .collect();
    let h = |i: usize, k: u64| {
        let x = (i as u64 ^ seed.rotate_left(k as u32 * 11)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        (x >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    };
    let p = |i: usize, j: usize| {
        let k = i * (sheet + 1) + j;
        Vec3::new(
            i as f32 / sheet as f32 * 6.0 - 3.0 + 0.1 * h(k, 1),
            -1.2 + 0.3 * h(k, 2),
            j as f32 / sheet as f32 * 6.0 - 3.0 + 0.1 * h(k, 3),
        )
    };
    for i in 0..sheet {
        for j in 0..sheet {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    let r = Mat4::from_rotation_y(h(7, 9) * 3.0) * Mat4::from_rotation_x(h(8, 9) * 3.0);
    tris.iter()
        .map(|t| t.map(|v| r.transform_point3(v)))
        .collect()
}

/// A point on triangle `t` at barycentrics from `(a, b)`.
fn on(t: [Vec3; 3], a: f32, b: f32) -> Vec3 {
    let (a, b) = if a + b > 1.0 {
        (1.0 - a, 1.0 - b)
    } else {
        (a, b)
    };
    t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// 96 scenes, 64 packets each: 8 origins on 8 neighbouring triangles
    /// (shadow-ray origins, from `eps` on), towards one distant light (one
    /// direction), one point light (8 directions, `t_max` at the light) or
    /// with origins spread far apart along one direction; each lane's
    /// closest and any hit equal brute force and the portable single rays.
    #[test]
    fn packets_with_spread_origins_equal_each_ray(
        seed in any::<u64>(),
        sheet in 2usize..12,
        picks in prop::collection::vec((any::<usize>(), 0.0f32..1.0, 0.0f32..1.0), 64 * 8),
        light in (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0),
        kind in 0u8..3,
        eps in prop::sample::select(vec![0.0f32, 1e-5, 1e-3]),
    ) {
        let tris = scene(seed, sheet);
        let bvh = Bvh::build(&tris).unwrap();
        let portable = bvh.clone().with_simd(Simd::Portable);
        let l = Vec3::new(light.0, light.1, light.2);
        let mut as_packets = 0;
        for (n, chunk) in picks.chunks_exact(8).enumerate() {
            let base = chunk[0].0 % tris.len();
            let rays: [Ray; 8] = core::array::from_fn(|k| {
                let (pick, a, b) = chunk[k];
                // Neighbouring triangles (nearby in the mesh's order).
                let t = tris[(base + pick % 4) % tris.len()];
                let p = on(t, a, b);
                match kind {
                    0 => Ray::new(p, l).with_range(eps, f32::INFINITY),
                    1 => {
                        let d = l - p;
                        Ray::new(p, d.normalize_or(Vec3::X)).with_range(eps, d.length())
                    }
                    // Origins far apart, one direction: a wide frustum.
                    _ => Ray::new(p * (1.0 + 3.0 * a) + l * b, l).with_range(0.0, 10.0 + n as f32),
                }
            });
            as_packets += usize::from(bvh.traces_as_packet(&rays));
            let got = bvh.closest_hit8(&rays);
            let any = bvh.any_hit8(&rays);
            prop_assert_eq!(portable.closest_hit8(&rays), got);
            prop_assert_eq!(portable.any_hit8(&rays), any);
            for k in 0..8 {
                let want = closest_hit_brute_force(&tris, &rays[k]);
                prop_assert_eq!(got[k], want, "lane {} of {:?}", k, rays);
                prop_assert_eq!(any & (1 << k) != 0, want.is_some());
            }
        }
        // One direction (kinds 0 and 2) always shares the octant and the
        // permutation, so the packet path really ran.
        if bvh.simd() == Simd::Avx2 && kind != 1 && l.abs().min_element() > 1e-3 {
            prop_assert_eq!(as_packets, 64);
        }
    }
}

/// A packet with one invalid lane (NaN, infinite, zero direction, empty
/// range) is traced ray by ray: the invalid lane hits nothing, the others
/// hit as alone.
#[test]
fn a_packet_with_an_invalid_lane_answers_per_lane() {
    let tris = scene(4, 3);
    let bvh = Bvh::build(&tris).unwrap();
    let good = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0));
    let bad = [
        Ray::new(Vec3::NAN, Vec3::Z),
        Ray::new(Vec3::ZERO, Vec3::new(0.0, f32::INFINITY, 0.0)),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
        good.with_range(2.0, 1.0),
        good.with_range(f32::NAN, 1.0),
        good.with_range(0.0, f32::NAN),
    ];
    let want = bvh.closest_hit(&good);
    assert!(want.is_some());
    for b in bad {
        let mut rays = [good; 8];
        rays[3] = b;
        assert!(!bvh.traces_as_packet(&rays));
        let hits = bvh.closest_hit8(&rays);
        for (k, h) in hits.iter().enumerate() {
            assert_eq!(*h, if k == 3 { None } else { want }, "{b:?}");
        }
        assert_eq!(bvh.any_hit8(&rays), !(1u8 << 3));
    }
    assert!(bvh.traces_as_packet(&[good; 8]) || bvh.simd() == Simd::Portable);
}

/// An `n x n` grid of unit squares (two triangles each, some cells also
/// reversed) in the plane `z = 0`, vertices at integers: rays through its
/// vertices and edges have exact zeros among the watertight test's
/// `U, V, W`.
fn lattice(n: usize) -> Vec<[Vec3; 3]> {
    let p = |i: usize, j: usize| Vec3::new(i as f32, j as f32, 0.0);
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            if (i + j) % 2 == 0 {
                tris.extend([[a, b, c], [a, c, d]]);
            } else {
                tris.extend([[a, b, d], [b, c, d]]);
            }
            if (i * 7 + j) % 5 == 0 {
                tris.push([a, c, b]);
            }
        }
    }
    tris
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Packets of parallel rays (one direction, as shadow rays towards a
    /// distant light) at quarter-integer points over the lattice, often
    /// exactly through its vertices and edges: either all 8 close together
    /// (every lane enters the same leaves: triangle by triangle) or spread
    /// over the grid (one lane per leaf: lane by lane); the ranges end
    /// just before, at and after the plane. Each lane's any hit is brute
    /// force's and the portable single ray's.
    #[test]
    fn parallel_packets_through_edges_and_vertices_equal_each_ray(
        n in 2usize..24,
        spread in any::<bool>(),
        // No zero component: a ray lying in a box's face plane along an
        // axis it does not move on is another matter (the slab test's
        // `0 * (1 / MIN_POSITIVE)`), not this test's.
        dir in prop::sample::select(vec![
            Vec3::new(0.25, -0.5, -1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::new(-0.125, 0.0625, -2.0),
            Vec3::new(0.5, 0.5, -0.25),
        ]),
        picks in prop::collection::vec((0u32..96, 0u32..96, 0u8..3), 16 * 8),
    ) {
        let tris = lattice(n);
        let bvh = Bvh::build(&tris).unwrap();
        let portable = bvh.clone().with_simd(Simd::Portable);
        let scale = if spread { n as f32 / 96.0 } else { 0.25 };
        for chunk in picks.chunks_exact(8) {
            let (x0, y0) = (chunk[0].0 % 4, chunk[0].1 % 4);
            let rays: [Ray; 8] = core::array::from_fn(|k| {
                let (x, y, end) = chunk[k];
                let (x, y) = if spread {
                    ((x as f32 * scale * 4.0).floor() / 4.0, (y as f32 * scale * 4.0).floor() / 4.0)
                } else {
                    ((x0 * 4 + x % 4) as f32 * scale, (y0 * 4 + y % 4) as f32 * scale)
                };
                // The point (x, y, 0) reached at t_plane, from 2 above it.
                let t_plane = 2.0 / -dir.z;
                let o = Vec3::new(x, y, 0.0) - dir * t_plane;
                let t_max = [t_plane * 0.999, t_plane, t_plane * 1.5][end as usize];
                Ray::new(o, dir).with_range(0.0, t_max)
            });
            let any = bvh.any_hit8(&rays);
            prop_assert_eq!(portable.any_hit8(&rays), any);
            for k in 0..8 {
                let want = closest_hit_brute_force(&tris, &rays[k]).is_some();
                prop_assert_eq!(any & (1 << k) != 0, want, "lane {} of {:?}", k, rays);
                prop_assert_eq!(bvh.any_hit(&rays[k]), want);
            }
        }
    }
}
