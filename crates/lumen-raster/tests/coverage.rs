//! Coverage: the fill rule, watertightness of meshes (fans, jittered grids,
//! random triangulations) and exact agreement with the snapped triangle.

mod common;

/// Mesh points (fixed point) and triangles.
type Mesh = (Vec<[i64; 2]>, Vec<[u32; 3]>);

use common::*;
use lumen_math::Vec4;
use lumen_raster::{CullMode, Renderer, Vertex, draw_indexed};
use proptest::prelude::*;
use std::collections::HashMap;

/// Whether the pixel centre `(x, y)` lies on the closed segment `a b`.
fn on_segment(a: [i64; 2], b: [i64; 2], x: i64, y: i64) -> bool {
    let p = [256 * x + 128, 256 * y + 128];
    orient(a, b, p) == 0
        && p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Renders a fixed-point mesh with a counting shader and checks that every
/// pixel centre strictly inside the mesh (inside a triangle, or on an edge
/// shared by two triangles) is written exactly once, every centre outside is
/// never written, and centres on the outline at most once.
fn check_watertight(points: &[[i64; 2]], tris: &[[u32; 3]], w: u32, h: u32, threads: usize) {
    // The mesh drawn inside a target large enough to hold it: a triangle
    // crossing a side is clipped there and its new vertices snapped, as
    // llvmpipe does, so its coverage is not the snapped triangle's
    // (`clipped_fans_are_watertight` checks those).
    let lo = |k: usize| points.iter().map(|p| p[k]).min().unwrap_or(0);
    let hi = |k: usize| points.iter().map(|p| p[k]).max().unwrap_or(0);
    let pad = |v: i64| (v.max(0) + 255) / 256 + 1;
    let (px, py) = (pad(-lo(0)), pad(-lo(1)));
    let w = w + (px + pad(hi(0) - 256 * w as i64)) as u32;
    let h = h + (py + pad(hi(1) - 256 * h as i64)) as u32;
    let shifted: Vec<[i64; 2]> = points
        .iter()
        .map(|p| [p[0] + 256 * px, p[1] + 256 * py])
        .collect();
    let points = &shifted[..];
    let vertices = mesh_vertices(points, w, h);
    let indices: Vec<u32> = tris.iter().flatten().copied().collect();
    let mut t = target(w, h);
    let counter = Counter::new(w, h);
    let stats = Renderer::with_threads(threads).draw_indexed(
        &mut t,
        &no_depth(),
        &vertices,
        &indices,
        &counter,
    );
    assert_eq!(stats.skipped_invalid, 0);
    let mut edge_use: HashMap<(u32, u32), u32> = HashMap::new();
    for tri in tris {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *edge_use.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let boundary: Vec<([i64; 2], [i64; 2])> = edge_use
        .iter()
        .filter(|&(_, &n)| n == 1)
        .map(|(&(a, b), _)| (points[a as usize], points[b as usize]))
        .collect();
    let fixed: Vec<[[i64; 2]; 3]> = tris.iter().map(|t| t.map(|i| points[i as usize])).collect();
    for y in 0..h {
        for x in 0..w {
            let n = counter.get(x, y);
            let (xi, yi) = (x as i64, y as i64);
            let mut strictly = false;
            let mut on = false;
            for t in &fixed {
                match classify(t, xi, yi) {
                    Some(true) => strictly = true,
                    Some(false) => on = true,
                    None => {}
                }
            }
            if strictly {
                assert_eq!(n, 1, "pixel ({x},{y}) strictly inside written {n} times");
            } else if on {
                let outline = boundary.iter().any(|&(a, b)| on_segment(a, b, xi, yi));
                if outline {
                    assert!(n <= 1, "outline pixel ({x},{y}) written {n} times");
                } else {
                    assert_eq!(n, 1, "pixel ({x},{y}) on a shared edge written {n} times");
                }
            } else {
                assert_eq!(n, 0, "pixel ({x},{y}) outside written {n} times");
            }
        }
    }
}

/// A fan around a centre, with ring points at random angles and radii,
/// inside the target (`inside`) or reaching past its sides.
fn fan(rng: &mut XorShift, w: u32, h: u32, inside: bool) -> Mesh {
    loop {
        let n = rng.range(3, 24) as usize;
        let mut angles: Vec<f64> = (0..n).map(|_| rng.unit() * std::f64::consts::TAU).collect();
        angles.sort_by(f64::total_cmp);
        let gaps_ok = (0..n).all(|i| {
            let next = if i + 1 < n {
                angles[i + 1]
            } else {
                angles[0] + std::f64::consts::TAU
            };
            next - angles[i] < 3.0
        });
        if !gaps_ok {
            continue;
        }
        let on_centres = rng.range(0, 3) == 0;
        let snap = |v: i64| {
            if on_centres {
                v.div_euclid(256) * 256 + 128
            } else {
                v
            }
        };
        let c = [
            snap(rng.range(0, 256 * w as i64)),
            snap(rng.range(0, 256 * h as i64)),
        ];
        let mut pts = vec![c];
        for a in &angles {
            let r = 256.0 * (0.3 + rng.unit() * w as f64 * 0.6);
            let p = [
                snap(c[0] + (r * a.cos()) as i64),
                snap(c[1] + (r * a.sin()) as i64),
            ];
            // Inside the target: a triangle crossing a side is clipped and
            // its new vertices snapped, as llvmpipe does, so its coverage is
            // not the snapped triangle's (`clipped_fans_are_watertight`).
            pts.push(if inside {
                [p[0].clamp(0, 256 * w as i64), p[1].clamp(0, 256 * h as i64)]
            } else {
                p
            });
        }
        let tris: Vec<[u32; 3]> = (0..n)
            .map(|i| [0, 1 + i as u32, 1 + ((i + 1) % n) as u32])
            .collect();
        // All triangles must keep one orientation (a valid fan).
        let signs: Vec<i64> = tris
            .iter()
            .map(|t| orient(pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]).signum())
            .collect();
        if signs.iter().all(|&s| s == signs[0] && s != 0) {
            return (pts, tris);
        }
    }
}

/// A jittered grid of quads, each split along a random diagonal.
fn grid(rng: &mut XorShift, w: u32, h: u32) -> Mesh {
    loop {
        if let Some(m) = try_grid(rng, w, h) {
            return m;
        }
    }
}

/// One jittered grid, or `None` when snapping to centres folded a triangle.
fn try_grid(rng: &mut XorShift, w: u32, h: u32) -> Option<Mesh> {
    let cell = rng.range(64, 256 * 12);
    let (nx, ny) = (rng.range(1, 12) as usize, rng.range(1, 12) as usize);
    let ox = rng.range(-256 * 8, 256 * w as i64 / 2);
    let oy = rng.range(-256 * 8, 256 * h as i64 / 2);
    let on_centres = rng.range(0, 3) == 0;
    let jit = cell / 5;
    let mut pts = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let mut p = [
                ox + i as i64 * cell + rng.range(-jit, jit + 1),
                oy + j as i64 * cell + rng.range(-jit, jit + 1),
            ];
            if on_centres && cell >= 512 {
                p = p.map(|v| v.div_euclid(256) * 256 + 128);
            }
            pts.push(p);
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            let flip = rng.range(0, 2) == 0;
            let (t1, t2) = if flip {
                ([a, b, c], [a, c, d])
            } else {
                ([a, b, d], [b, c, d])
            };
            // Random winding: culling is off.
            for t in [t1, t2] {
                let p = t.map(|i| pts[i as usize]);
                if orient(p[0], p[1], p[2]) <= 0 {
                    return None;
                }
                tris.push(if rng.range(0, 2) == 0 {
                    t
                } else {
                    [t[0], t[2], t[1]]
                });
            }
        }
    }
    Some((pts, tris))
}

/// A random triangulation of a rectangle by repeated interior and edge splits
/// (edge midpoints keep the neighbours conforming, so there are no
/// T-junctions); many slivers, some vertices on pixel centres.
fn triangulation(rng: &mut XorShift, w: u32, h: u32) -> (Vec<[i64; 2]>, Vec<[u32; 3]>, [i64; 4]) {
    let x0 = rng.range(-256 * 4, 256 * w as i64 / 2);
    let y0 = rng.range(-256 * 4, 256 * h as i64 / 2);
    let x1 = x0 + rng.range(256 * 4, 256 * w as i64);
    let y1 = y0 + rng.range(256 * 4, 256 * h as i64);
    let mut pts = vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    let mut tris: Vec<[u32; 3]> = vec![[0, 1, 2], [0, 2, 3]];
    let steps = rng.range(10, 120);
    for _ in 0..steps {
        let ti = rng.range(0, tris.len() as i64) as usize;
        let t = tris[ti];
        if rng.range(0, 3) > 0 {
            // Interior split at a random point, sometimes a pixel centre.
            let (u, v) = (rng.unit(), rng.unit());
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            let p = |k: usize| pts[t[k] as usize];
            let mut q: [i64; 2] = std::array::from_fn(|c| {
                (p(0)[c] as f64 + u * (p(1)[c] - p(0)[c]) as f64 + v * (p(2)[c] - p(0)[c]) as f64)
                    as i64
            });
            if rng.range(0, 4) == 0 {
                q = q.map(|v| v.div_euclid(256) * 256 + 128);
            }
            let s = orient(p(0), p(1), p(2)).signum();
            let inside = (0..3).all(|k| orient(p(k), p((k + 1) % 3), q).signum() == s);
            if !inside {
                continue;
            }
            let qi = pts.len() as u32;
            pts.push(q);
            tris[ti] = [t[0], t[1], qi];
            tris.push([t[1], t[2], qi]);
            tris.push([t[2], t[0], qi]);
        } else {
            // Edge split at the exact midpoint.
            let k = rng.range(0, 3) as usize;
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let (pa, pb) = (pts[a as usize], pts[b as usize]);
            if (pa[0] + pb[0]) % 2 != 0 || (pa[1] + pb[1]) % 2 != 0 {
                continue;
            }
            let m = [(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2];
            if m == pa || m == pb {
                continue;
            }
            let mi = pts.len() as u32;
            pts.push(m);
            let other = tris
                .iter()
                .position(|o| (0..3).any(|j| o[j] == b && o[(j + 1) % 3] == a));
            tris[ti] = [a, mi, c];
            tris.push([mi, b, c]);
            if let Some(oi) = other {
                let o = tris[oi];
                let j = (0..3).find(|&j| o[j] == b).unwrap();
                let d = o[(j + 2) % 3];
                tris[oi] = [b, mi, d];
                tris.push([mi, a, d]);
            }
        }
    }
    (pts, tris, [x0, y0, x1, y1])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn fans_are_watertight(seed in any::<u64>(), threads in 1usize..3) {
        let mut rng = XorShift(seed | 1);
        let (pts, tris) = fan(&mut rng, 64, 64, true);
        check_watertight(&pts, &tris, 64, 64, threads);
    }

    /// Fans reaching past the target's sides are clipped there: no pixel
    /// is written twice, and every pixel centre more than a pixel inside
    /// the fan is written.
    #[test]
    fn clipped_fans_are_watertight(seed in any::<u64>(), threads in 1usize..3) {
        let mut rng = XorShift(seed | 1);
        let (w, h) = (64u32, 64u32);
        let (pts, tris) = fan(&mut rng, w, h, false);
        let vertices = mesh_vertices(&pts, w, h);
        let indices: Vec<u32> = tris.iter().flatten().copied().collect();
        let mut t = target(w, h);
        let counter = Counter::new(w, h);
        Renderer::with_threads(threads).draw_indexed(&mut t, &no_depth(), &vertices, &indices, &counter);
        for y in 0..h {
            for x in 0..w {
                let n = counter.get(x, y);
                prop_assert!(n <= 1, "pixel ({}, {}) written {} times", x, y, n);
                let c = [256 * x as i64 + 128, 256 * y as i64 + 128];
                let deep = tris.iter().any(|tri| {
                    let p = tri.map(|i| pts[i as usize]);
                    let s = orient(p[0], p[1], p[2]).signum() as f64;
                    (0..3).all(|k| {
                        let (a, b) = (p[k], p[(k + 1) % 3]);
                        let len = (((b[0] - a[0]) as f64).powi(2) + ((b[1] - a[1]) as f64).powi(2)).sqrt();
                        s * orient(a, b, c) as f64 > 256.0 * len
                    })
                });
                if deep {
                    prop_assert_eq!(n, 1, "pixel ({}, {}) deep inside not written", x, y);
                }
            }
        }
    }

    #[test]
    fn jittered_grids_are_watertight(seed in any::<u64>(), threads in 1usize..3) {
        let mut rng = XorShift(seed | 1);
        let (pts, tris) = grid(&mut rng, 128, 64);
        check_watertight(&pts, &tris, 128, 64, threads);
    }

    #[test]
    fn random_triangulations_are_watertight(seed in any::<u64>()) {
        let mut rng = XorShift(seed | 1);
        let (w, h) = (64, 128);
        let (pts, tris, [x0, y0, x1, y1]) = triangulation(&mut rng, w, h);
        check_watertight(&pts, &tris, w, h, 1);
        // The outline is the rectangle: by the fill rule its left and (as
        // seen in the image) bottom sides are in, its right and top sides
        // out, so the covered centres are exactly x0 <= cx < x1,
        // y0 < cy <= y1 in PNG coordinates. (Only for a rectangle inside
        // the target: one crossing a side is clipped as llvmpipe clips,
        // whose re-snapped vertices can move a clipped piece's edge by a
        // pixel centre; check_watertight above draws it unclipped.)
        prop_assume!(x0 >= 0 && y0 >= 0 && x1 <= 256 * w as i64 && y1 <= 256 * h as i64);
        let vertices = mesh_vertices(&pts, w, h);
        let indices: Vec<u32> = tris.iter().flatten().copied().collect();
        let counter = Counter::new(w, h);
        let mut t = target(w, h);
        draw_indexed(&mut t, &no_depth(), &vertices, &indices, &counter);
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (256 * x as i64 + 128, 256 * y as i64 + 128);
                let want = (x0 <= cx && cx < x1 && y0 < cy && cy <= y1) as u32;
                prop_assert_eq!(counter.get(x, y), want, "pixel ({}, {})", x, y);
            }
        }
    }

    /// Every covered centre is inside or on the snapped triangle, every
    /// centre strictly inside is covered, and a centre exactly on the
    /// boundary is covered iff every edge it lies on is a left edge or a
    /// bottom edge in GL window coordinates.
    #[test]
    fn coverage_is_the_snapped_triangle_with_the_fill_rule(
        pts in prop::array::uniform3((-16i64 * 4..80 * 4, -16i64 * 4..80 * 4)),
        coarse in any::<bool>(),
        fine in prop::array::uniform6(0i64..64),
    ) {
        // On a coarse grid (quarter pixels) centres land on edges often.
        let unit = if coarse { 64 } else { 1 };
        let (w, h) = (64, 64);
        // Inside the target: a triangle crossing a side is clipped there and
        // its new vertices snapped, as llvmpipe does (see
        // `clipped_fans_are_watertight` and tests/raster_glref.rs).
        let t: [[i64; 2]; 3] = std::array::from_fn(|k| {
            let (x, y) = pts[k];
            let p = if coarse { [x * unit, y * unit] } else { [x * 64 + fine[2 * k], y * 64 + fine[2 * k + 1]] };
            [p[0].clamp(0, 256 * w as i64), p[1].clamp(0, 256 * h as i64)]
        });
        let vertices = mesh_vertices(&t, w, h);
        let counter = Counter::new(w, h);
        let mut target = target(w, h);
        draw_indexed(&mut target, &no_depth(), &vertices, &[0, 1, 2], &counter);
        let s = orient(t[0], t[1], t[2]).signum();
        // Positively oriented in PNG coordinates (y down).
        let p = if s >= 0 { t } else { [t[0], t[2], t[1]] };
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let n = counter.get(x as u32, y as u32);
                prop_assert!(n <= 1);
                let want = if s == 0 {
                    false
                } else {
                    let c = [256 * x + 128, 256 * y + 128];
                    let mut inside = true;
                    for k in 0..3 {
                        let (a, b) = (p[k], p[(k + 1) % 3]);
                        let e = orient(a, b, c);
                        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                        let owned = -dy > 0 || (dy == 0 && dx < 0);
                        inside &= e > 0 || (e == 0 && owned);
                    }
                    inside
                };
                prop_assert_eq!(n == 1, want, "pixel ({}, {}) of {:?}", x, y, t);
                if let Some(true) = classify(&t, x, y) {
                    prop_assert_eq!(n, 1);
                }
                if classify(&t, x, y).is_none() {
                    prop_assert_eq!(n, 0);
                }
            }
        }
    }
}

/// Pixels covered by triangle `tri` (a list of PNG pixel-space points).
fn coverage(points: &[[f64; 2]], tris: &[[u32; 3]], w: u32, h: u32) -> Vec<Vec<u32>> {
    let fixed: Vec<[i64; 2]> = points
        .iter()
        .map(|p| [(p[0] * 256.0) as i64, (p[1] * 256.0) as i64])
        .collect();
    let vertices = mesh_vertices(&fixed, w, h);
    let mut out = vec![vec![0; w as usize]; h as usize];
    for (k, tri) in tris.iter().enumerate() {
        let counter = Counter::new(w, h);
        let mut t = target(w, h);
        draw_indexed(&mut t, &no_depth(), &vertices, tri, &counter);
        for (y, row) in out.iter_mut().enumerate() {
            for (x, v) in row.iter_mut().enumerate() {
                if counter.get(x as u32, y as u32) > 0 {
                    assert_eq!(*v, 0, "double hit at ({x},{y})");
                    *v = k as u32 + 1;
                }
            }
        }
    }
    out
}

#[test]
fn shared_vertical_edge_through_centres_belongs_to_the_right_triangle() {
    // Two triangles sharing the vertical edge x = 2.5 (centres of column 2).
    let pts = [[2.5, 0.5], [2.5, 5.5], [0.5, 3.0], [4.5, 3.0]];
    let cov = coverage(&pts, &[[0, 1, 2], [0, 3, 1]], 6, 6);
    // Column 2 along the edge is the left edge of the right triangle (2).
    for (y, row) in cov.iter().enumerate().take(5).skip(1) {
        assert_eq!(row[2], 2, "row {y}: {cov:?}");
    }
    // The left triangle has pixel column 1 and never column 2.
    assert!(cov.iter().all(|r| r[2] != 1));
    assert_eq!(cov[3][1], 1);
}

#[test]
fn shared_horizontal_edge_through_centres_belongs_to_the_triangle_above() {
    // PNG y = 3.5 is GL y = H - 3.5: the upper triangle (in the image) has
    // it as its bottom edge in GL coordinates, so it owns row 3.
    let pts = [[0.5, 3.5], [5.5, 3.5], [3.0, 0.5], [3.0, 5.5]];
    let cov = coverage(&pts, &[[0, 1, 2], [0, 3, 1]], 6, 6);
    for (x, &v) in cov[3].iter().enumerate().take(5) {
        assert_eq!(v, 1, "column {x}: {cov:?}");
    }
    // The vertex (0.5, 3.5) is on a bottom and a left edge: covered; the
    // vertex (5.5, 3.5) is on a right edge: not covered.
    assert_eq!(cov[3][0], 1);
    assert_eq!(cov[3][5], 0);
    // The lower triangle starts one row below.
    assert_eq!(cov[4][3], 2);
    assert!(cov[3].iter().all(|&v| v != 2));
}

#[test]
fn a_centred_square_covers_its_lower_left_pixels() {
    // The square with corners on the centres (1.5, 1.5) and (3.5, 3.5):
    // left column 1 in, right column 3 out; bottom row 3 (in the image) in,
    // top row 1 out. Exactly 4 pixels: x in 1..3, y in 2..4.
    let pts = [[1.5, 1.5], [3.5, 1.5], [3.5, 3.5], [1.5, 3.5]];
    let cov = coverage(&pts, &[[0, 1, 2], [0, 2, 3]], 5, 5);
    let covered: Vec<(usize, usize)> = (0..5)
        .flat_map(|y| (0..5).map(move |x| (x, y)))
        .filter(|&(x, y)| cov[y][x] != 0)
        .collect();
    assert_eq!(covered, vec![(1, 2), (2, 2), (1, 3), (2, 3)]);
}

#[test]
fn front_faces_are_counter_clockwise_in_gl_window_coordinates() {
    // In clip space (y up) this triangle is counter-clockwise.
    let v = [
        Vertex::new(Vec4::new(-1.0, -1.0, 0.0, 1.0), []),
        Vertex::new(Vec4::new(1.0, -1.0, 0.0, 1.0), []),
        Vertex::new(Vec4::new(-1.0, 1.0, 0.0, 1.0), []),
    ];
    let facing = std::sync::Mutex::new(vec![]);
    let shader = |f: &lumen_raster::Fragment<0>| {
        facing.lock().unwrap().push(f.front_facing);
        Some([1.0; 4])
    };
    for (cull, indices, drawn, front) in [
        (CullMode::None, [0, 1, 2], 1, true),
        (CullMode::Back, [0, 1, 2], 1, true),
        (CullMode::Front, [0, 1, 2], 0, true),
        (CullMode::None, [0, 2, 1], 1, false),
        (CullMode::Back, [0, 2, 1], 0, false),
        (CullMode::Front, [0, 2, 1], 1, false),
    ] {
        facing.lock().unwrap().clear();
        let state = no_depth().with_cull(cull);
        let mut t = target(8, 8);
        let s = draw_indexed(&mut t, &state, &v, &indices, &shader);
        assert_eq!(s.drawn, drawn, "{cull:?} {indices:?}");
        assert_eq!(s.culled, 1 - drawn);
        let f = facing.lock().unwrap();
        assert_eq!(f.is_empty(), drawn == 0);
        assert!(f.iter().all(|&x| x == front));
    }
}

/// A shrunk proptest failure, kept: a jittered grid whose snapping to pixel
/// centres folded a quad (the generator now rejects such grids); the grid it
/// gives now must be watertight.
#[test]
fn regression_grid_seed() {
    let mut rng = XorShift(17626866194046436718 | 1);
    let (pts, tris) = grid(&mut rng, 128, 64);
    check_watertight(&pts, &tris, 128, 64, 1);
}
