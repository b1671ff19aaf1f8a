//! The differential fuzzer's generator and shrinker (issue 12): random GL
//! states over every key glref reads, random meshes, and the reduction of a
//! failing case to a small one.
//!
//! A case is a [`GlScene`] and a [`Mesh`], made by [`generate`] from a
//! campaign seed and a case number alone, so that one case can be run again
//! by itself. The generator covers:
//!
//! - up to 8 lights, at any of the 8 indices, of every kind: directional
//!   (`w = 0`), point, spot, and a spot cone on a directional light;
//!   attenuation (constant, linear, quadratic), spot direction, cutoff
//!   (including 0, 90 and 180) and exponent (including 0 and 128);
//!   `lightspace world` and `eye`;
//! - local and infinite viewer, two-sided lighting with a back material of
//!   its own, shininess 0 to 128 (0 and 128 often), emission, global
//!   ambient;
//! - identity, uniform (down to 0.005, with a mesh 200 times as large),
//!   non-uniform and negative-determinant model matrices, with rotations and
//!   translations;
//! - perspective (the eye sometimes inside the object, so that geometry
//!   crosses the near plane) and orthographic projections (near planes
//!   behind the eye too), geometry past the sides of the frustum;
//! - every cull mode, both front faces, the depth test on and off,
//!   `normalize 0` where it is exact (unit normals, rotation-only
//!   modelview), odd image sizes from 1 x 1;
//! - meshes: triangle soups, slivers, grids with tilted normals, UV and ico
//!   spheres, coplanar copies (depth ties), and the shared glTF models
//!   through glref's mesh format (`mkmesh.py gltf`, [`MeshSource`]).
//!
//! [`shrink`] makes a failing case smaller while it keeps failing the same
//! way: fewer lights, fewer triangles, simpler numbers.
//!
//! The random numbers are a SplitMix64 stream ([`Rng`]): a dozen lines
//! whose output is fixed forever, where a crate's generator could change
//! between versions and change every campaign's cases.
//!
//! ```
//! use lumen_suite::glfuzz::{generate, MeshSource};
//!
//! let a = generate(1, 7, &MeshSource::procedural());
//! let b = generate(1, 7, &MeshSource::procedural());
//! assert_eq!(a.scene, b.scene);
//! assert_eq!(a.mesh.positions, b.mesh.positions);
//! assert!(!a.mesh.indices.is_empty());
//! ```

use lumen_math::{icosphere, plane_grid, uv_sphere};
use lumen_render::math::{Mesh, Vec3};

use crate::glscene::{GlCull, GlLight, GlMaterial, GlProjection, GlScene, GlShade, GlView};

/// SplitMix64 (Steele, Lea and Flood 2014): `z = (s += 0x9E3779B97F4A7C15)`,
/// then two xor-shift-multiply rounds.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A stream for `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `[lo, hi)` as `f32`.
    pub fn f32(&mut self, lo: f64, hi: f64) -> f32 {
        self.range(lo, hi) as f32
    }

    /// Uniform integer in `lo..=hi`.
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        lo + (self.next_u64() % u64::from(hi - lo + 1)) as u32
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// One of `items`.
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[(self.next_u64() % items.len() as u64) as usize]
    }

    /// A direction uniform on the unit sphere.
    pub fn dir(&mut self) -> [f64; 3] {
        loop {
            let v = [
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            ];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if (0.05..=1.0).contains(&l) {
                return v.map(|x| x / l);
            }
        }
    }
}

/// The seed of case `index` of the campaign `seed`: each case has its own
/// stream, so that any one can be generated without the others.
#[must_use]
pub fn case_seed(seed: u64, index: u64) -> u64 {
    let mut r = Rng::new(seed ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03));
    r.next_u64()
}

/// Where glTF models come from: each entry is a name and a glref mesh
/// (converted by `mkmesh.py gltf`); empty for procedural meshes only.
#[derive(Clone, Debug, Default)]
pub struct MeshSource {
    /// The models, by name.
    pub models: Vec<(String, Mesh)>,
}

impl MeshSource {
    /// No models: every case gets a procedural mesh.
    #[must_use]
    pub fn procedural() -> Self {
        Self::default()
    }
}

/// One fuzz case: a name, what it is made of, the scene and the mesh.
#[derive(Clone, Debug)]
pub struct FuzzCase {
    /// `fuzz_SEED_INDEX`.
    pub name: String,
    /// The mesh's kind and the main choices, for the report.
    pub summary: String,
    /// The GL state.
    pub scene: GlScene,
    /// The mesh (with normals).
    pub mesh: Mesh,
}

/// The mesh kinds [`generate`] chooses from.
const MESH_KINDS: [&str; 8] = [
    "soup",
    "slivers",
    "grid",
    "uvsphere",
    "icosphere",
    "coplanar",
    "model",
    "model",
];

/// Generates case `index` of the campaign `seed` (see the module docs).
#[must_use]
pub fn generate(seed: u64, index: u64, models: &MeshSource) -> FuzzCase {
    let mut r = Rng::new(case_seed(seed, index));
    let mut kind = r.pick(&MESH_KINDS);
    if kind == "model" && models.models.is_empty() {
        kind = "uvsphere";
    }
    let (mesh, mesh_name, normalise) = make_mesh(&mut r, kind, models);
    let mut s = GlScene {
        frames: 0,
        ..GlScene::default()
    };
    s.size = match r.int(0, 19) {
        0 => (r.int(1, 8), r.int(1, 8)),
        1 => (r.int(150, 240), r.int(2, 12)),
        _ => (r.int(40, 200) | 1, r.int(30, 160) | r.int(0, 1)),
    };
    s.clear = [r.f32(0.0, 0.3), r.f32(0.0, 0.3), r.f32(0.0, 0.3), 1.0];
    s.shade = r.pick(&[GlShade::Flat, GlShade::Smooth, GlShade::Phong]);
    s.cull = r.pick(&[
        GlCull::None,
        GlCull::None,
        GlCull::Back,
        GlCull::Back,
        GlCull::Front,
        GlCull::FrontAndBack,
    ]);
    s.front_face_cw = r.chance(0.15);
    s.depth_test = !r.chance(0.1);

    // Model: the mesh brought to about unit size (glTF models) and then a
    // random transform.
    let (model, model_kind, orthonormal, prescale) = make_model(&mut r, normalise);
    s.model = model;
    let mut mesh = mesh;
    if prescale != 1.0 {
        let k = prescale as f32;
        for p in &mut mesh.positions {
            *p *= k;
        }
    }

    // Camera.
    let dist = if r.chance(0.15) {
        r.range(0.2, 1.0)
    } else {
        r.range(1.8, 6.0)
    };
    let d = r.dir();
    let eye = d.map(|x| x * dist);
    let center = [r.range(-0.3, 0.3), r.range(-0.3, 0.3), r.range(-0.3, 0.3)];
    let mut up = r.dir();
    if (up[0] * d[0] + up[1] * d[1] + up[2] * d[2]).abs() > 0.95 {
        up = [d[1], -d[0] + d[2], d[1]];
        if up == [0.0; 3] {
            up = [0.0, 1.0, 0.0];
        }
    }
    s.view = GlView::LookAt { eye, center, up };
    let ortho = r.chance(0.3);
    s.projection = if ortho {
        let h = r.range(0.5, 2.0);
        let a = f64::from(s.size.0) / f64::from(s.size.1);
        let (l, rt, b, t) = if r.chance(0.7) {
            (-h * a, h * a, -h, h)
        } else {
            (
                r.range(-2.0, 0.0),
                r.range(0.2, 2.0),
                r.range(-2.0, 0.0),
                r.range(0.2, 2.0),
            )
        };
        let near = if r.chance(0.2) {
            r.range(-2.0, 0.0)
        } else {
            r.range(0.05, dist)
        };
        GlProjection::Ortho([l, rt, b, t, near, dist + r.range(0.2, 4.0)])
    } else {
        // Sometimes a near plane through the object (radius about 1).
        let near = if r.chance(0.2) {
            r.range((dist - 1.2).max(0.05), dist + 0.3)
        } else {
            r.range(0.01, 0.5)
        };
        GlProjection::Perspective {
            fovy_deg: {
                let any = r.range(10.0, 120.0);
                r.pick(&[35.0, 45.0, 60.0, any])
            },
            aspect: if r.chance(0.7) {
                0.0
            } else {
                r.range(0.4, 2.5)
            },
            near,
            far: near.max(dist) + r.range(0.5, 20.0),
        }
    };

    // Lighting.
    s.lightspace_eye = r.chance(0.25);
    s.local_viewer = r.chance(0.5);
    s.two_side = r.chance(0.4);
    s.lightmodel_ambient = if r.chance(0.3) {
        [0.0, 0.0, 0.0, 1.0]
    } else {
        rgba(&mut r, 0.3)
    };
    let n_lights = r.pick(&[0, 1, 1, 2, 2, 3, 4, 4, 5, 6, 8]);
    let mut slots: Vec<usize> = (0..8).collect();
    for i in 0..8 {
        let j = i + (r.next_u64() % (8 - i) as u64) as usize;
        slots.swap(i, j);
    }
    for &i in slots.iter().take(n_lights) {
        s.lights[i] = make_light(&mut r, i, n_lights);
    }
    s.front = make_material(&mut r);
    s.back_set = r.chance(0.5);
    s.back = if s.back_set {
        make_material(&mut r)
    } else {
        s.front
    };
    s.normalize = !(orthonormal && unit_normals(&mesh) && r.chance(0.3));
    let summary = format!(
        "{mesh_name} ({} tris), {}, {model_kind}, {} {}, {} lights, cull {}{}",
        mesh.indices.len() / 3,
        s.shade.keyword(),
        if ortho { "ortho" } else { "perspective" },
        s.size.0.to_string() + "x" + &s.size.1.to_string(),
        n_lights,
        s.cull.keyword(),
        if s.two_side { ", two-sided" } else { "" },
    );
    FuzzCase {
        name: format!("fuzz_{seed}_{index}"),
        summary,
        scene: s,
        mesh,
    }
}

fn rgba(r: &mut Rng, max: f64) -> [f32; 4] {
    [r.f32(0.0, max), r.f32(0.0, max), r.f32(0.0, max), 1.0]
}

fn make_light(r: &mut Rng, i: usize, n: usize) -> GlLight {
    let mut l = GlLight::gl_default(i);
    l.enabled = true;
    // Dimmer lights when there are many, so that fewer pixels saturate.
    let k = 1.2 / (n as f64).sqrt();
    l.ambient = rgba(r, 0.3 * k);
    l.diffuse = rgba(r, k);
    l.specular = rgba(r, k);
    let kind = r.int(0, 4);
    let d = r.dir();
    let dist = r.range(0.3, 5.0);
    l.position = match kind {
        0 | 4 => [d[0] as f32, d[1] as f32, d[2] as f32, 0.0],
        _ => [
            (d[0] * dist) as f32,
            (d[1] * dist) as f32,
            (d[2] * dist) as f32,
            1.0,
        ],
    };
    if kind != 0 && r.chance(0.6) {
        let (k0, k1, k2) = (r.f32(0.2, 2.0), r.f32(0.0, 1.0), r.f32(0.0, 1.0));
        l.attenuation = [
            r.pick(&[1.0, 0.0, k0]),
            r.pick(&[0.0, k1]),
            r.pick(&[0.0, k2]),
        ];
        if l.attenuation == [0.0; 3] {
            l.attenuation[0] = 1.0;
        }
    }
    if kind >= 3 {
        // A spot: towards the middle, or any direction.
        let sd = if r.chance(0.7) && kind == 3 {
            let p = l.position;
            [
                -p[0] + r.f32(-0.3, 0.3),
                -p[1] + r.f32(-0.3, 0.3),
                -p[2] + r.f32(-0.3, 0.3),
            ]
        } else {
            r.dir().map(|x| x as f32)
        };
        l.spot_direction = sd;
        let (c1, c2, e) = (r.f32(1.0, 89.0), r.f32(10.0, 60.0), r.f32(0.0, 128.0));
        l.spot_cutoff = r.pick(&[0.0, 90.0, 180.0, c1, c2]);
        l.spot_exponent = r.pick(&[0.0, 128.0, 1.0, 32.0, e]);
    }
    l
}

fn make_material(r: &mut Rng) -> GlMaterial {
    GlMaterial {
        ambient: rgba(r, 0.6),
        diffuse: [r.f32(0.0, 0.9), r.f32(0.0, 0.9), r.f32(0.0, 0.9), 1.0],
        specular: rgba(r, 0.8),
        emission: if r.chance(0.3) {
            rgba(r, 0.3)
        } else {
            [0.0, 0.0, 0.0, 1.0]
        },
        shininess: {
            let (a, b) = (r.f32(0.0, 128.0), r.f32(0.0, 40.0));
            r.pick(&[0.0, 128.0, 1.0, a, b])
        },
    }
}

/// A random model matrix (row-major) applied after `normalise` (which
/// brings the mesh to about unit size at the origin); its kind, and whether
/// it is a rotation (so that `normalize 0` is exact), and the factor the
/// mesh's positions are to be multiplied by (`1/k` for a tiny model scale
/// `k`: a large mesh made small by the model matrix, as CAD models in
/// millimetres).
fn make_model(r: &mut Rng, normalise: [f64; 16]) -> ([f64; 16], &'static str, bool, f64) {
    let kind = r.pick(&[
        "identity",
        "rotation",
        "uniform",
        "non-uniform",
        "mirror",
        "tiny",
    ]);
    let rot = rotation(r.dir(), r.range(0.0, std::f64::consts::TAU));
    let t = if r.chance(0.5) {
        [r.range(-0.4, 0.4), r.range(-0.4, 0.4), r.range(-0.4, 0.4)]
    } else {
        [0.0; 3]
    };
    let scale = match kind {
        "identity" | "rotation" => [1.0; 3],
        "uniform" => [r.range(0.3, 2.0); 3],
        "non-uniform" => [r.range(0.4, 1.8), r.range(0.4, 1.8), r.range(0.4, 1.8)],
        "mirror" => {
            let mut s = [r.range(0.5, 1.5), r.range(0.5, 1.5), r.range(0.5, 1.5)];
            let axis = r.int(0, 2) as usize;
            s[axis] = -s[axis];
            if r.chance(0.3) {
                s = s.map(|x| -x);
            }
            s
        }
        // The mesh is made 1/k times as large and the model scales it back
        // by k (below).
        _ => [1.0; 3],
    };
    let any = r.range(0.001, 0.01);
    let tiny = r.pick(&[0.005, 0.0027, any]);
    let mut m = [0.0; 16];
    for i in 0..3 {
        for j in 0..3 {
            m[4 * i + j] = if kind == "identity" {
                f64::from(u8::from(i == j)) * scale[j]
            } else {
                rot[3 * i + j] * scale[j]
            };
        }
        m[4 * i + 3] = t[i];
    }
    m[15] = 1.0;
    let mut n = normalise;
    let mut prescale = 1.0;
    if kind == "tiny" {
        for k in [0, 1, 2, 4, 5, 6, 8, 9, 10] {
            n[k] *= tiny;
        }
        prescale = 1.0 / tiny;
    }
    let orthonormal = matches!(kind, "identity" | "rotation") && is_identity(&normalise);
    (mat_mul(&m, &n), kind, orthonormal, prescale)
}

fn is_identity(m: &[f64; 16]) -> bool {
    (0..16).all(|k| m[k] == if k % 5 == 0 { 1.0 } else { 0.0 })
}

/// Rotation by `angle` about the unit `axis` (Rodrigues), row-major 3x3.
fn rotation(a: [f64; 3], angle: f64) -> [f64; 9] {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = a;
    [
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    ]
}

fn mat_mul(a: &[f64; 16], b: &[f64; 16]) -> [f64; 16] {
    let mut t = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            t[i * 4 + j] = (0..4).map(|k| a[i * 4 + k] * b[k * 4 + j]).sum();
        }
    }
    t
}

fn unit_normals(m: &Mesh) -> bool {
    m.normals
        .as_deref()
        .is_some_and(|n| n.iter().all(|v| (v.length() - 1.0).abs() < 1e-6))
}

fn identity() -> [f64; 16] {
    let mut m = [0.0; 16];
    m[0] = 1.0;
    m[5] = 1.0;
    m[10] = 1.0;
    m[15] = 1.0;
    m
}

/// A mesh of `kind`, its name, and the matrix that brings it to about unit
/// size at the origin (identity for the procedural meshes, which are).
fn make_mesh(r: &mut Rng, kind: &str, models: &MeshSource) -> (Mesh, String, [f64; 16]) {
    let v = |r: &mut Rng, k: f64| Vec3::new(r.f32(-k, k), r.f32(-k, k), r.f32(-k, k));
    let random_normal = |r: &mut Rng| {
        let d = r.dir();
        let len = if r.chance(0.3) {
            r.range(0.2, 3.0)
        } else {
            1.0
        };
        Vec3::new(
            (d[0] * len) as f32,
            (d[1] * len) as f32,
            (d[2] * len) as f32,
        )
    };
    match kind {
        "soup" | "slivers" => {
            let n = r.int(1, 60) as usize;
            let mut positions = Vec::with_capacity(3 * n);
            for _ in 0..n {
                let a = v(r, 1.0);
                if kind == "soup" {
                    positions.push(a);
                    positions.push(v(r, 1.0));
                    positions.push(v(r, 1.0));
                } else {
                    // A long thin triangle: two far corners and a third
                    // almost on their line.
                    let b = v(r, 1.2);
                    let t = r.f32(0.0, 1.0);
                    let k = r.pick(&[1e-3, 1e-2, 5e-2]);
                    let off = v(r, k);
                    positions.push(a);
                    positions.push(b);
                    positions.push(a + (b - a) * t + off);
                }
            }
            let normals = (0..positions.len()).map(|_| random_normal(r)).collect();
            let indices = (0..positions.len() as u32).collect();
            let mut m = Mesh::new(positions, indices);
            m.normals = Some(normals);
            (m, kind.to_owned(), identity())
        }
        "grid" => {
            let mut m = plane_grid(r.int(1, 12), r.f32(1.0, 3.0));
            if let Some(ns) = m.normals.as_mut() {
                for n in ns.iter_mut() {
                    if r.chance(0.5) {
                        *n = random_normal(r);
                    }
                }
            }
            (m, "grid".to_owned(), identity())
        }
        "uvsphere" => {
            let m = uv_sphere(r.int(3, 40), r.int(2, 30));
            (m, "uvsphere".to_owned(), identity())
        }
        "icosphere" => (icosphere(r.int(0, 3)), "icosphere".to_owned(), identity()),
        "coplanar" => {
            // The same grid twice (the copy with other normals), or a grid
            // and a sphere through it: ties and near-ties of depth.
            let g = plane_grid(r.int(1, 8), 2.0);
            let mut positions = g.positions.clone();
            let mut normals = g.normals.clone().unwrap_or_default();
            let mut indices = g.indices.clone();
            let base = positions.len() as u32;
            let shift = r.pick(&[0.0, 0.0, 1e-6, 1e-4]);
            for (p, n) in g.positions.iter().zip(g.normals.iter().flatten()) {
                positions.push(*p + Vec3::new(0.0, shift, 0.0));
                normals.push(if r.chance(0.5) { random_normal(r) } else { *n });
            }
            indices.extend(g.indices.iter().map(|i| i + base));
            let mut m = Mesh::new(positions, indices);
            m.normals = Some(normals);
            (m, "coplanar".to_owned(), identity())
        }
        _ => {
            let k = (r.next_u64() % models.models.len() as u64) as usize;
            let (name, m) = &models.models[k];
            (m.clone(), name.clone(), normalising(m))
        }
    }
}

/// The matrix `S(1/R) T(-centre)` that puts the bounding box's centre at
/// the origin and its half-diagonal `R` at 1.
fn normalising(m: &Mesh) -> [f64; 16] {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &m.positions {
        for (k, c) in [p.x, p.y, p.z].into_iter().enumerate() {
            lo[k] = lo[k].min(f64::from(c));
            hi[k] = hi[k].max(f64::from(c));
        }
    }
    let c: Vec<f64> = (0..3).map(|k| 0.5 * (lo[k] + hi[k])).collect();
    let r = (0..3)
        .map(|k| (hi[k] - lo[k]) * (hi[k] - lo[k]))
        .sum::<f64>()
        .sqrt()
        * 0.5;
    let s = if r > 0.0 && r.is_finite() {
        1.0 / r
    } else {
        1.0
    };
    let mut out = identity();
    for k in 0..3 {
        out[5 * k] = s;
        out[4 * k + 3] = -s * c[k];
    }
    out
}

/// How a case fails, coarsely: the shrinker keeps a simplification only
/// when the case still fails the same way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureKind {
    /// Pixels covered by one renderer only.
    Coverage,
    /// A colour difference beyond the bar (more than 1 level).
    Level,
    /// Too few identical pixels, each within 1 level.
    Share,
    /// glref or lumen could not render it.
    Error,
}

impl FailureKind {
    /// Classifies a comparison's figures.
    #[must_use]
    pub fn of(coverage_diff: u64, max_diff: u8) -> Self {
        if coverage_diff > 0 {
            Self::Coverage
        } else if max_diff > 1 {
            Self::Level
        } else {
            Self::Share
        }
    }
}

/// Shrinks a failing `case`: tries each simplification in turn (disable a
/// light; drop a run of triangles, halving the run length down to one;
/// round numbers; reset states to OpenGL's defaults) and keeps it when
/// `fails` still returns `Some(kind)` of the original failure; stops after
/// `budget` calls of `fails`. Returns the smallest failing case found.
pub fn shrink(
    case: &FuzzCase,
    kind: FailureKind,
    budget: usize,
    fails: &mut dyn FnMut(&FuzzCase) -> Option<FailureKind>,
) -> FuzzCase {
    let mut best = case.clone();
    let mut calls = 0usize;
    let mut attempt = |c: FuzzCase, best: &mut FuzzCase, calls: &mut usize| -> bool {
        if *calls >= budget {
            return false;
        }
        *calls += 1;
        if fails(&c) == Some(kind) {
            *best = c;
            true
        } else {
            false
        }
    };
    // 1. Lights.
    for i in 0..8 {
        if best.scene.lights[i].enabled {
            let mut c = best.clone();
            c.scene.lights[i] = GlLight::gl_default(i);
            attempt(c, &mut best, &mut calls);
        }
    }
    // 2. Triangles: drop runs, halving the run length.
    let mut run = (best.mesh.indices.len() / 3).div_ceil(2);
    while run >= 1 && calls < budget {
        let mut start = 0;
        while start < best.mesh.indices.len() / 3 && calls < budget {
            let tris = best.mesh.indices.len() / 3;
            if tris <= 1 {
                break;
            }
            let end = (start + run).min(tris);
            let mut c = best.clone();
            c.mesh.indices.drain(3 * start..3 * end);
            if c.mesh.indices.is_empty() || !attempt(c, &mut best, &mut calls) {
                start += run;
            }
        }
        if run == 1 {
            break;
        }
        run = run.div_ceil(2);
    }
    if best.mesh.indices.len() != case.mesh.indices.len() {
        best.mesh = compact(&best.mesh);
    }
    // 3. States back to the defaults, numbers rounded.
    let simplifications: [fn(&mut GlScene); 12] = [
        |s| s.two_side = false,
        |s| s.local_viewer = false,
        |s| {
            s.back_set = false;
            s.back = s.front;
        },
        |s| s.cull = GlCull::None,
        |s| s.front_face_cw = false,
        |s| s.lightmodel_ambient = [0.0, 0.0, 0.0, 1.0],
        |s| s.front.emission = [0.0, 0.0, 0.0, 1.0],
        |s| s.lightspace_eye = false,
        |s| s.normalize = true,
        |s| round_scene(s, 100.0),
        |s| round_scene(s, 10.0),
        |s| s.clear = [0.0, 0.0, 0.0, 1.0],
    ];
    for f in simplifications {
        let mut c = best.clone();
        f(&mut c.scene);
        if c.scene != best.scene {
            attempt(c, &mut best, &mut calls);
        }
    }
    let mut c = best.clone();
    c.mesh.positions = c.mesh.positions.iter().map(|p| round_v(*p)).collect();
    attempt(c, &mut best, &mut calls);
    best
}

fn round_v(v: Vec3) -> Vec3 {
    let q = |x: f32| (x * 64.0).round() / 64.0;
    Vec3::new(q(v.x), q(v.y), q(v.z))
}

/// Rounds the light and material numbers to multiples of `1 / k`.
fn round_scene(s: &mut GlScene, k: f32) {
    let q = |x: &mut f32| *x = (*x * k).round() / k;
    for l in s.lights.iter_mut().filter(|l| l.enabled) {
        l.position.iter_mut().for_each(q);
        l.ambient.iter_mut().for_each(q);
        l.diffuse.iter_mut().for_each(q);
        l.specular.iter_mut().for_each(q);
        l.spot_direction.iter_mut().for_each(q);
        l.attenuation.iter_mut().for_each(q);
        q(&mut l.spot_exponent);
        q(&mut l.spot_cutoff);
        if l.attenuation == [0.0; 3] {
            l.attenuation[0] = 1.0;
        }
        l.spot_cutoff = if l.spot_cutoff > 90.0 {
            180.0
        } else {
            l.spot_cutoff.max(0.0)
        };
    }
    for m in [&mut s.front, &mut s.back] {
        m.ambient.iter_mut().for_each(q);
        m.diffuse.iter_mut().for_each(q);
        m.specular.iter_mut().for_each(q);
        m.emission.iter_mut().for_each(q);
        q(&mut m.shininess);
    }
    s.lightmodel_ambient.iter_mut().for_each(q);
}

/// The mesh with only the vertices its triangles use, renumbered.
#[must_use]
pub fn compact(m: &Mesh) -> Mesh {
    let mut map = vec![u32::MAX; m.positions.len()];
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let src_n = m.normals.as_deref();
    let indices = m
        .indices
        .iter()
        .map(|&i| {
            let slot = &mut map[i as usize];
            if *slot == u32::MAX {
                *slot = positions.len() as u32;
                positions.push(m.positions[i as usize]);
                if let Some(n) = src_n {
                    normals.push(n[i as usize]);
                }
            }
            *slot
        })
        .collect();
    let mut out = Mesh::new(positions, indices);
    out.normals = src_n.map(|_| normals);
    out
}
