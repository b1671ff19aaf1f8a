//! Procedural meshes with exact (analytic) normals: UV sphere, icosphere,
//! plane grid, cube, cylinder and torus.
//!
//! All are wound counter-clockwise seen from outside (the front), and their
//! normals are the exact normals of the surface they approximate, unit
//! length. Parameters out of range are clamped (each function says to what),
//! so that every call returns a valid mesh ([`Mesh::validate`]) of at most
//! [`MAX_TRIANGLES`] triangles. The UV sphere, icosphere and plane grid
//! reproduce glref's `mkmesh.py` generators vertex for vertex and index for
//! index: positions and normals are computed in `f64` as there and rounded
//! to `f32` once (a radius or size is widened to `f64` through its shortest
//! decimal form, as if typed on mkmesh's command line), so lumen renders the
//! same meshes glref's benches use.
//! Texture coordinates follow glTF: `v = 0` is the top of the image.

use crate::Mesh;
use alloc::string::ToString;
use alloc::vec;
use alloc::vec::Vec;
use core::f64::consts::PI;
use glam::{Vec2, Vec3};
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use crate::float::Float as _;

/// The largest triangle count a generator produces, `2^26`: the clamps on
/// each generator's parameters keep its triangle count at or below this.
pub const MAX_TRIANGLES: usize = 1 << 26;

// The clamps keep every generator within MAX_TRIANGLES (checked at compile
// time): UV sphere, icosphere, plane grid, cylinder, torus.
const _: () = assert!(8192 * (2 * 4097 - 2) <= MAX_TRIANGLES);
const _: () = assert!(20 * 4usize.pow(10) <= MAX_TRIANGLES);
const _: () = assert!(2 * 4096 * 4096 <= MAX_TRIANGLES);
const _: () = assert!(4 << 24 <= MAX_TRIANGLES);
const _: () = assert!(2 * 4096 * 4096 <= MAX_TRIANGLES);

/// A finite length as `f64`: its absolute value; otherwise `default`.
///
/// The value is widened through its shortest decimal form (`0.7f32` becomes
/// `0.7f64`, not `0.699999988...`), which is what the same number typed on
/// mkmesh's command line gives, so that the meshes match glref's for any
/// size or radius.
fn radius_or(r: f32, default: f32) -> f64 {
    let r = if r.is_finite() { r.abs() } else { default };
    r.to_string().parse().unwrap_or(f64::from(r))
}

fn v3(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x as f32, y as f32, z as f32)
}

/// The unit UV sphere: [`uv_sphere_with_radius`] with radius 1.
///
/// Triangles: `slices * (2 * stacks - 2)`; vertices:
/// `(slices + 1) * (stacks + 1)`.
#[must_use]
pub fn uv_sphere(slices: u32, stacks: u32) -> Mesh {
    uv_sphere_with_radius(slices, stacks, 1.0)
}

/// A latitude/longitude sphere centred at the origin, poles on `±Y`, exactly
/// as glref's `mkmesh.py uvsphere SLICES STACKS --radius R` builds it.
///
/// Vertex `(i, j)` for stack `i` in `0..=stacks` (`i = 0` the north pole,
/// `+Y`) and slice `j` in `0..=slices` (the seam is duplicated: `j = slices`
/// repeats `j = 0` with `u = 1`) has index `i * (slices + 1) + j`, polar angle
/// `theta = pi i / stacks`, azimuth `phi = 2 pi j / slices` and normal
/// `n = (sin theta cos phi, cos theta, -sin theta sin phi)` (exactly `±Y` on
/// the pole rows, which also repeat one vertex per slice), the gradient
/// direction of `f(p) = p.p - r^2`; the position is `r n` and the UV is
/// `(j / slices, i / stacks)`.
///
/// Triangles: `slices * (2 * stacks - 2)` (one per quad at the poles, two
/// elsewhere); for each quad of stack `a`, slice `b` with corners `v00`
/// (`a`, `b`), `v01` (`a`, `b + 1`), `v10` (`a + 1`, `b`), `v11`, the
/// triangles `(v00, v10, v01)` (except at the north pole) and then
/// `(v01, v10, v11)` (except at the south pole). Vertices:
/// `(slices + 1) * (stacks + 1)`.
///
/// Clamps: `slices` to `3..=8192`, `stacks` to `2..=4097` (at most
/// `2^26` triangles); a negative radius is taken as its absolute value and a
/// non-finite one as 1.
#[must_use]
pub fn uv_sphere_with_radius(slices: u32, stacks: u32, radius: f32) -> Mesh {
    let slices = slices.clamp(3, 8192) as usize;
    let stacks = stacks.clamp(2, 4097) as usize;
    let r = radius_or(radius, 1.0);
    let w = slices + 1;
    let nv = w * (stacks + 1);
    let mut positions = Vec::with_capacity(nv);
    let mut normals = Vec::with_capacity(nv);
    let mut uvs = Vec::with_capacity(nv);
    for i in 0..=stacks {
        let theta = PI * i as f64 / stacks as f64;
        let (st, ct) = (theta.sin(), theta.cos());
        for j in 0..=slices {
            let phi = 2.0 * PI * j as f64 / slices as f64;
            let n = if i == 0 {
                [0.0, 1.0, 0.0]
            } else if i == stacks {
                [0.0, -1.0, 0.0]
            } else {
                [st * phi.cos(), ct, -st * phi.sin()]
            };
            normals.push(v3(n[0], n[1], n[2]));
            positions.push(v3(n[0] * r, n[1] * r, n[2] * r));
            uvs.push(Vec2::new(
                (j as f64 / slices as f64) as f32,
                (i as f64 / stacks as f64) as f32,
            ));
        }
    }
    let mut indices = Vec::with_capacity(3 * slices * (2 * stacks - 2));
    for a in 0..stacks {
        for b in 0..slices {
            let v00 = (a * w + b) as u32;
            let v01 = v00 + 1;
            let v10 = ((a + 1) * w + b) as u32;
            let v11 = v10 + 1;
            if a != 0 {
                indices.extend_from_slice(&[v00, v10, v01]);
            }
            if a != stacks - 1 {
                indices.extend_from_slice(&[v01, v10, v11]);
            }
        }
    }
    Mesh {
        positions,
        normals: Some(normals),
        colors: None,
        uvs: Some(uvs),
        indices,
    }
}

/// The unit icosphere: [`icosphere_with_radius`] with radius 1.
///
/// Triangles: `20 * 4^level`; vertices: `10 * 4^level + 2`.
#[must_use]
pub fn icosphere(level: u32) -> Mesh {
    icosphere_with_radius(level, 1.0)
}

/// A subdivided icosahedron, exactly as glref's `mkmesh.py icosphere LEVEL
/// --radius R` builds it.
///
/// The 12 vertices `(±1, ±t, 0)`, `(0, ±1, ±t)`, `(±t, 0, ±1)` with
/// `t = (1 + sqrt 5) / 2`, normalised, and mkmesh's 20 faces; each level
/// splits every triangle `(a, b, c)` into `(a, ab, ca)`, `(b, bc, ab)`,
/// `(c, ca, bc)`, `(ab, bc, ca)`, where the edge midpoints are pushed out to
/// the unit sphere (`m = (a + b) / |a + b|`) and shared between neighbours
/// (new vertices in order of first use). The normal is the unit position
/// `n = p / |p|` (the sphere's gradient direction), the position `r n`. No
/// UVs: a sphere without a duplicated seam has no continuous texture
/// mapping.
///
/// Triangles: `20 * 4^level`; vertices: `10 * 4^level + 2`. Clamps: `level`
/// to `0..=10` (20,971,520 triangles at most); a negative radius is taken as
/// its absolute value and a non-finite one as 1.
#[must_use]
pub fn icosphere_with_radius(level: u32, radius: f32) -> Mesh {
    let level = level.min(10);
    let r = radius_or(radius, 1.0);
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let base: [[f64; 3]; 12] = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    #[rustfmt::skip]
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ];
    let unit = |v: [f64; 3]| {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / len, v[1] / len, v[2] / len]
    };
    let nv = 10 * 4usize.pow(level) + 2;
    let mut verts: Vec<[f64; 3]> = Vec::with_capacity(nv);
    verts.extend(base.iter().map(|&v| unit(v)));
    for _ in 0..level {
        let mut cache: crate::map::FastMap<(u32, u32), u32> =
            crate::map::with_capacity(faces.len() * 3 / 2);
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut mid = |a: u32, b: u32, verts: &mut Vec<[f64; 3]>| {
            *cache.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (verts[a as usize], verts[b as usize]);
                verts.push(unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                (verts.len() - 1) as u32
            })
        };
        for &[a, b, c] in &faces {
            let ab = mid(a, b, &mut verts);
            let bc = mid(b, c, &mut verts);
            let ca = mid(c, a, &mut verts);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh {
        positions: verts
            .iter()
            .map(|n| v3(n[0] * r, n[1] * r, n[2] * r))
            .collect(),
        normals: Some(verts.iter().map(|n| v3(n[0], n[1], n[2])).collect()),
        colors: None,
        uvs: None,
        indices: faces.into_iter().flatten().collect(),
    }
}

/// A flat grid of `n x n` quads on the XZ plane (`y = 0`), centred at the
/// origin and spanning `[-size/2, size/2]^2`, normal `+Y`, front side up,
/// exactly as glref's `mkmesh.py plane N --size S` builds it (use
/// [`Mesh::transform`] with a translation for its `--y`: adding `y` to 0 is
/// exact).
///
/// Vertex `r * (n + 1) + q` is at `(x_q, 0, z_r)` with
/// `x_k = z_k = -size/2 + k size/n` (`numpy.linspace`, the last exactly
/// `size/2`) and UV `(q / n, r / n)`. Each quad (row `r`, column `q`) gives
/// the triangles `(v00, v10, v11)` and `(v00, v11, v01)`, where `v01` is one
/// step along `x` and `v10` one along `z`; both are counter-clockwise seen
/// from `+Y`.
///
/// Triangles: `2 n^2`; vertices: `(n + 1)^2`. Clamps: `n` to `1..=4096`;
/// a negative size is taken as its absolute value and a non-finite one as 2.
#[must_use]
pub fn plane_grid(n: u32, size: f32) -> Mesh {
    let n = n.clamp(1, 4096) as usize;
    let s = radius_or(size, 2.0);
    let (start, stop) = (-s / 2.0, s / 2.0);
    let step = (stop - start) / n as f64;
    let c: Vec<f32> = (0..=n)
        .map(|k| {
            if k == n {
                stop as f32
            } else {
                (k as f64 * step + start) as f32
            }
        })
        .collect();
    let w = n + 1;
    let mut positions = Vec::with_capacity(w * w);
    let mut uvs = Vec::with_capacity(w * w);
    for r in 0..=n {
        for q in 0..=n {
            positions.push(Vec3::new(c[q], 0.0, c[r]));
            uvs.push(Vec2::new(
                (q as f64 / n as f64) as f32,
                (r as f64 / n as f64) as f32,
            ));
        }
    }
    let indices = grid_indices(n, n);
    Mesh {
        normals: Some(vec![Vec3::Y; positions.len()]),
        positions,
        colors: None,
        uvs: Some(uvs),
        indices,
    }
}

/// The cube `[-1, 1]^3` with flat faces: 24 vertices (4 per face, each with
/// its face's normal `±X`, `±Y` or `±Z`) and 12 triangles (2 per face).
///
/// Faces in the order `+X, -X, +Y, -Y, +Z, -Z`; each face's UVs run from
/// `(0, 1)` to `(1, 0)` across it, seen from outside with `v` down.
#[must_use]
pub fn cube() -> Mesh {
    // (normal, u axis, v axis) with u x v = normal, so that the corners
    // n + s u + t v for (s, t) = (-1,-1), (1,-1), (1,1), (-1,1) run
    // counter-clockwise seen from outside.
    let faces = [
        (Vec3::X, -Vec3::Z, Vec3::Y),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, -Vec3::Z),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, -Vec3::X, Vec3::Y),
    ];
    let mut m = Mesh {
        positions: Vec::with_capacity(24),
        normals: Some(Vec::with_capacity(24)),
        colors: None,
        uvs: Some(Vec::with_capacity(24)),
        indices: Vec::with_capacity(36),
    };
    for (f, (n, u, v)) in faces.into_iter().enumerate() {
        for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push(n + s * u + t * v);
            if let Some(ns) = &mut m.normals {
                ns.push(n);
            }
            if let Some(uv) = &mut m.uvs {
                uv.push(Vec2::new((s + 1.0) / 2.0, (1.0 - t) / 2.0));
            }
        }
        let b = 4 * f as u32;
        m.indices
            .extend_from_slice(&[b, b + 1, b + 2, b, b + 2, b + 3]);
    }
    m
}

/// A closed cylinder of radius 1 around the `Y` axis from `y = -1` to
/// `y = 1`, with flat caps.
///
/// The side has two rings of `slices + 1` vertices (seam duplicated) at
/// azimuth `phi = 2 pi j / slices`, position `(cos phi, ±1, -sin phi)`,
/// normal `(cos phi, 0, -sin phi)` (exact: the gradient of `x^2 + z^2 - 1`),
/// UV `(j / slices, 0 | 1)` (top row first), and `2 slices` triangles. Each
/// cap has a centre vertex and a ring of `slices` vertices, normal `±Y`,
/// planar UVs `(0.5 + x/2, 0.5 ± z/2)`, and `slices` triangles (a fan). The
/// edges between side and caps are hard (the vertices there are separate).
///
/// Triangles: `4 slices`; vertices: `4 slices + 4`. Clamps: `slices` to
/// `3..=2^24`.
#[must_use]
pub fn cylinder(slices: u32) -> Mesh {
    let s = slices.clamp(3, 1 << 24) as usize;
    let nv = 4 * s + 4;
    let mut positions = Vec::with_capacity(nv);
    let mut normals = Vec::with_capacity(nv);
    let mut uvs = Vec::with_capacity(nv);
    let dir = |j: usize| {
        let phi = 2.0 * PI * j as f64 / s as f64;
        v3(phi.cos(), 0.0, -phi.sin())
    };
    // Side: top ring 0..=s, bottom ring s+1..=2s+1.
    for (y, v) in [(1.0, 0.0), (-1.0, 1.0)] {
        for j in 0..=s {
            let d = if j == s { dir(0) } else { dir(j) };
            positions.push(d + Vec3::Y * y);
            normals.push(d);
            uvs.push(Vec2::new((j as f64 / s as f64) as f32, v));
        }
    }
    let mut indices = Vec::with_capacity(12 * s);
    let w = (s + 1) as u32;
    for j in 0..s as u32 {
        let (t0, t1, b0, b1) = (j, j + 1, w + j, w + j + 1);
        indices.extend_from_slice(&[t0, b0, b1, t0, b1, t1]);
    }
    // Caps: centre then ring.
    for (y, vsign) in [(1.0f32, 1.0f32), (-1.0, -1.0)] {
        let centre = positions.len() as u32;
        let n = Vec3::Y * y;
        positions.push(n);
        normals.push(n);
        uvs.push(Vec2::splat(0.5));
        for j in 0..s {
            let d = dir(j);
            positions.push(d + n);
            normals.push(n);
            uvs.push(Vec2::new(0.5 + 0.5 * d.x, 0.5 + 0.5 * vsign * d.z));
        }
        for j in 0..s as u32 {
            let a = centre + 1 + j;
            let b = centre + 1 + (j + 1) % s as u32;
            if y > 0.0 {
                indices.extend_from_slice(&[centre, a, b]);
            } else {
                indices.extend_from_slice(&[centre, b, a]);
            }
        }
    }
    Mesh {
        positions,
        normals: Some(normals),
        colors: None,
        uvs: Some(uvs),
        indices,
    }
}

/// A torus around the `Y` axis: a tube of radius `minor_radius` whose centre
/// runs around a circle of radius `major_radius` in the XZ plane.
///
/// Vertex `(i, j)` for `i` in `0..=major_segments` (angle
/// `theta = 2 pi i / major_segments` around `Y`) and `j` in
/// `0..=minor_segments` (angle `phi = 2 pi j / minor_segments` around the
/// tube), both seams duplicated, has index `i * (minor_segments + 1) + j`,
/// normal `n = cos phi (cos theta, 0, -sin theta) + sin phi (0, 1, 0)` (the
/// exact normal: the direction from the tube's centre line), position
/// `R (cos theta, 0, -sin theta) + r n` and UV
/// `(i / major_segments, j / minor_segments)`.
///
/// Triangles: `2 * major_segments * minor_segments`; vertices:
/// `(major_segments + 1) * (minor_segments + 1)`. Clamps: both segment
/// counts to `3..=4096`; a negative radius is taken as its absolute value, a
/// non-finite major radius as 1 and a non-finite minor radius as 0.25. With
/// `minor_radius > major_radius` the surface intersects itself (the normals
/// stay those of the tube); with `minor_radius = 0` every triangle is
/// degenerate.
#[must_use]
pub fn torus(
    major_segments: u32,
    minor_segments: u32,
    major_radius: f32,
    minor_radius: f32,
) -> Mesh {
    let big = major_segments.clamp(3, 4096) as usize;
    let small = minor_segments.clamp(3, 4096) as usize;
    let rr = radius_or(major_radius, 1.0);
    let r = radius_or(minor_radius, 0.25);
    let w = small + 1;
    let nv = (big + 1) * w;
    let mut positions = Vec::with_capacity(nv);
    let mut normals = Vec::with_capacity(nv);
    let mut uvs = Vec::with_capacity(nv);
    for i in 0..=big {
        let theta = 2.0 * PI * (i % big) as f64 / big as f64;
        let (st, ct) = theta.sin_cos();
        for j in 0..=small {
            let phi = 2.0 * PI * (j % small) as f64 / small as f64;
            let (sp, cp) = phi.sin_cos();
            let n = [cp * ct, sp, -cp * st];
            normals.push(v3(n[0], n[1], n[2]));
            positions.push(v3(rr * ct + r * n[0], r * n[1], -rr * st + r * n[2]));
            uvs.push(Vec2::new(
                (i as f64 / big as f64) as f32,
                (j as f64 / small as f64) as f32,
            ));
        }
    }
    let indices = grid_indices(big, small);
    Mesh {
        positions,
        normals: Some(normals),
        colors: None,
        uvs: Some(uvs),
        indices,
    }
}

/// The indices of a `rows x cols` grid of quads over a `(rows + 1) x
/// (cols + 1)` vertex grid laid out row by row: each quad `v00 v01 / v10 v11`
/// becomes the triangles `(v00, v10, v11)` and `(v00, v11, v01)`.
fn grid_indices(rows: usize, cols: usize) -> Vec<u32> {
    let w = cols + 1;
    let mut indices = Vec::with_capacity(6 * rows * cols);
    for r in 0..rows {
        for q in 0..cols {
            let v00 = (r * w + q) as u32;
            let v01 = v00 + 1;
            let v10 = v00 + w as u32;
            let v11 = v10 + 1;
            indices.extend_from_slice(&[v00, v10, v11, v00, v11, v01]);
        }
    }
    indices
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(m: &Mesh, triangles: usize, vertices: usize) {
        assert_eq!(m.validate(), Ok(()));
        assert_eq!(m.triangle_count(), triangles);
        assert_eq!(m.vertex_count(), vertices);
        for n in m.normals.as_ref().unwrap() {
            assert!((n.length() - 1.0).abs() < 1e-6, "{n}");
        }
    }

    #[test]
    fn documented_counts() {
        check(&uv_sphere(64, 48), 64 * (2 * 48 - 2), 65 * 49);
        check(&uv_sphere(3, 2), 3 * 2, 4 * 3);
        check(&icosphere(0), 20, 12);
        check(&icosphere(3), 20 * 64, 10 * 64 + 2);
        check(&plane_grid(4, 2.0), 32, 25);
        check(&cube(), 12, 24);
        check(&cylinder(16), 64, 68);
        check(&torus(24, 12, 1.0, 0.3), 2 * 24 * 12, 25 * 13);
    }

    #[test]
    fn absurd_parameters_are_clamped() {
        check(&uv_sphere(0, 0), 3 * 2, 12);
        check(&plane_grid(0, f32::NAN), 2, 4);
        check(&cylinder(1), 12, 16);
        check(&torus(0, 1, f32::INFINITY, -0.5), 18, 16);
        assert_eq!(
            plane_grid(1, -4.0).bounds().unwrap().max,
            Vec3::new(2.0, 0.0, 2.0)
        );
        let s = uv_sphere_with_radius(8, 4, f32::NAN);
        assert!((s.bounds().unwrap().max.y - 1.0).abs() < 1e-6);
    }

    #[test]
    fn plane_grid_spans_the_square_facing_up() {
        let m = plane_grid(4, 2.0);
        let b = m.bounds().unwrap();
        assert_eq!(b.min, Vec3::new(-1.0, 0.0, -1.0));
        assert_eq!(b.max, Vec3::new(1.0, 0.0, 1.0));
        assert!(m.face_normals().iter().all(|&n| n == Vec3::Y));
        assert_eq!(m.uvs.as_ref().unwrap()[24], Vec2::ONE);
    }

    #[test]
    fn uv_sphere_poles_and_seam() {
        let m = uv_sphere(8, 4);
        let n = m.normals.as_ref().unwrap();
        assert!(n[..9].iter().all(|&v| v == Vec3::Y));
        assert!(n[36..].iter().all(|&v| v == -Vec3::Y));
        // The seam column repeats the first column (to rounding).
        for i in 0..5 {
            assert!((m.positions[i * 9] - m.positions[i * 9 + 8]).length() < 1e-6);
            assert_eq!(m.uvs.as_ref().unwrap()[i * 9 + 8].x, 1.0);
        }
    }

    #[test]
    fn cube_faces_match_their_normals() {
        let m = cube();
        let f = m.face_normals();
        let n = m.normals.as_ref().unwrap();
        for (t, tri) in m.triangles().enumerate() {
            for v in tri {
                assert_eq!(n[v as usize], f[t]);
            }
            assert!(f[t].dot(m.positions[tri[0] as usize]) > 0.0);
        }
    }

    #[test]
    fn torus_positions_lie_on_the_tube() {
        let (rr, r) = (2.0, 0.5);
        let m = torus(16, 8, rr, r);
        for (p, n) in m.positions.iter().zip(m.normals.as_ref().unwrap()) {
            let ring = Vec3::new(p.x, 0.0, p.z).normalize() * rr;
            assert!(((*p - ring).length() - r).abs() < 1e-5);
            assert!(((*p - ring).normalize() - *n).length() < 1e-5);
        }
    }
}
