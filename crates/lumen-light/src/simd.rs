//! Eight surface points at a time: [`PreparedLights::shade_soa`], the
//! structure-of-arrays form of [`PreparedLights::shade`] for per-pixel
//! lighting.
//!
//! The kernels are plain Rust over `[f32; 8]` lanes, specialised per light
//! kind (distant light with a constant halfway vector, distant light with a
//! local viewer, positional light with or without attenuation, range and
//! spot), so that LLVM vectorises each lane loop. They are compiled twice,
//! once for the baseline x86-64 and once with AVX2 enabled, and the AVX2
//! copy is chosen at run time when the CPU has it. Both copies run the same
//! operations in the same order (no fused multiply-add), so they give the
//! same bits, and both give exactly [`PreparedLights::shade`]'s bits.

// The lane loops index several structure-of-arrays at the same `i`; that is
// the shape LLVM vectorises.
#![allow(clippy::needless_range_loop)]

use glam::Vec3;
use lumen_math::{Color, clamp01};

use crate::shade::{
    PreparedLight, PreparedLights, dp3, finish, light_contribution, specular_factor,
};
use crate::{PreparedSpot, SpecularModel, Viewer};

/// Points per SIMD group of [`PreparedLights::shade_soa`].
pub const LANES: usize = 8;

/// One light as the kernels use it for one call: what is constant over all
/// points is computed once.
#[derive(Clone, Copy, Debug)]
enum Kernel {
    /// A distant light: `l` constant, `att = 1 * spot(l)` constant; `h`
    /// constant too for an infinite viewer.
    Distant { l: Vec3, att: f32, h: Option<Vec3> },
    /// A positional light: `l` and `att` per point.
    Positional,
}

/// Which shading path one call takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    /// The baseline kernels.
    Plain,
    /// The same kernels compiled with AVX2.
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl Path {
    /// The best path this CPU supports.
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                return Self::Avx2;
            }
        }
        Self::Plain
    }
}

/// The points of one call in structure-of-arrays layout.
struct Soa<'a> {
    p: [&'a [f32]; 3],
    n: [&'a [f32]; 3],
}

impl PreparedLights {
    /// Shades the points `i < len` given in structure-of-arrays layout:
    /// `position[k][i]` and the unit normal `normal[k][i]` (`k` = x, y, z),
    /// writing the colour's red, green and blue to `out[0..3][i]`. Each
    /// colour is bit-identical to [`PreparedLights::shade`]`(p_i, n_i,
    /// viewer)` (tested), i.e. to [`shade`](crate::shade).
    ///
    /// Points are shaded eight at a time ([`LANES`]); where every slice is
    /// long enough, the last group also shades the entries from `len` up to
    /// the next multiple of 8 (their outputs are meaningless, and the inputs
    /// there must merely exist). Entries beyond the shortest slice are not
    /// shaded. Never panics.
    ///
    /// The common case, Blinn-Phong ([`LightModel::OPENGL`](crate::LightModel::OPENGL)
    /// and its variants), runs kernels specialised per light kind; the Phong
    /// specular model runs the scalar code point by point.
    ///
    /// ```
    /// use lumen_light::{Light, LightModel, Material, PreparedLights, Viewer};
    /// use lumen_math::{Color, Vec3};
    ///
    /// let lights = [Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE)];
    /// let m = Material::shiny(Color::splat(0.8), Color::WHITE, 32.0);
    /// let prep = PreparedLights::new(&LightModel::OPENGL, &lights, &m);
    /// let px = [0.0f32; 8];
    /// let pz = [-4.0f32; 8];
    /// let nx: Vec<f32> = (0..8).map(|i| (i as f32 * 0.1).sin()).collect();
    /// let nz: Vec<f32> = (0..8).map(|i| (i as f32 * 0.1).cos()).collect();
    /// let (mut r, mut g, mut b) = ([0.0f32; 8], [0.0f32; 8], [0.0f32; 8]);
    /// prep.shade_soa(&Viewer::EYE, 8, [&px, &px, &pz], [&nx, &px, &nz], [&mut r, &mut g, &mut b]);
    /// let c = prep.shade(Vec3::new(0.0, 0.0, -4.0), Vec3::new(nx[3], 0.0, nz[3]), &Viewer::EYE);
    /// assert_eq!((r[3], g[3], b[3]), (c.r, c.g, c.b));
    /// ```
    pub fn shade_soa(
        &self,
        viewer: &Viewer,
        len: usize,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: [&mut [f32]; 3],
    ) {
        self.shade_soa_on(Path::detect(), viewer, len, position, normal, out);
    }

    fn shade_soa_on(
        &self,
        path: Path,
        viewer: &Viewer,
        len: usize,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: [&mut [f32]; 3],
    ) {
        let avail = position
            .iter()
            .chain(normal.iter())
            .map(|s| s.len())
            .chain(out.iter().map(|s| s.len()))
            .min()
            .unwrap_or(0);
        let len = len.min(avail);
        let vec_end = if len.div_ceil(LANES) * LANES <= avail {
            len.div_ceil(LANES) * LANES
        } else {
            len / LANES * LANES
        };
        let soa = Soa {
            p: position,
            n: normal,
        };
        let [r, g, b] = out;
        let mut out = [r, g, b];
        if self.model.specular == SpecularModel::BlinnPhong && vec_end > 0 {
            let kernels: Vec<Kernel> = self
                .lights
                .iter()
                .map(|pl| kernel(pl, self, viewer))
                .collect();
            let groups = vec_end / LANES;
            dispatch(path, self, &kernels, viewer, &soa, groups, &mut out);
        } else {
            for i in 0..vec_end {
                scalar_point(self, viewer, &soa, i, &mut out);
            }
        }
        for i in vec_end..len {
            scalar_point(self, viewer, &soa, i, &mut out);
        }
    }
}

fn scalar_point(
    pl: &PreparedLights,
    viewer: &Viewer,
    soa: &Soa<'_>,
    i: usize,
    out: &mut [&mut [f32]; 3],
) {
    let p = Vec3::new(soa.p[0][i], soa.p[1][i], soa.p[2][i]);
    let n = Vec3::new(soa.n[0][i], soa.n[1][i], soa.n[2][i]);
    let c = pl.shade(p, n, viewer);
    out[0][i] = c.r;
    out[1][i] = c.g;
    out[2][i] = c.b;
}

fn kernel(pl: &PreparedLight, prep: &PreparedLights, viewer: &Viewer) -> Kernel {
    if pl.directional {
        let (l, attenuation) = pl.direction_and_attenuation(Vec3::ZERO);
        let att = attenuation * pl.spot.factor(l);
        let h = (!prep.model.local_viewer).then(|| lumen_math::halfway(l, viewer.direction));
        Kernel::Distant { l, att, h }
    } else {
        Kernel::Positional
    }
}

/// Runs the groups on the chosen path.
#[allow(unsafe_code)]
fn dispatch(
    path: Path,
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    groups: usize,
    out: &mut [&mut [f32]; 3],
) {
    match path {
        Path::Plain => groups_plain(prep, kernels, viewer, soa, groups, out),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Path::Avx2` is only chosen by `Path::detect` after
        // `is_x86_feature_detected!("avx2")` returned true on this CPU.
        Path::Avx2 => unsafe { groups_avx2(prep, kernels, viewer, soa, groups, out) },
    }
}

fn groups_plain(
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    groups: usize,
    out: &mut [&mut [f32]; 3],
) {
    shade_points(prep, kernels, viewer, soa, groups * LANES, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn groups_avx2(
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    groups: usize,
    out: &mut [&mut [f32]; 3],
) {
    shade_points(prep, kernels, viewer, soa, groups * LANES, out);
}

/// The halfway vector's fast path, exactly as [`lumen_math::halfway`] takes
/// it when `|l + v|^2` is in `[1e-30, 1e30]`; `false` in the second place
/// means the point needs the scalar code.
#[inline(always)]
fn halfway_fast(l: Vec3, v: Vec3) -> (Vec3, bool) {
    let s = l + v;
    let l2 = s.length_squared();
    let ok = (1e-30..=1e30).contains(&l2);
    (s * l2.sqrt().recip(), ok)
}

/// One light's contribution given `n . l`, the specular cosine and the
/// attenuation times spot: the tail of the scalar `light_contribution`,
/// with the specular factor computed on every lane and selected.
#[inline(always)]
fn combine(prep: &PreparedLights, pl: &PreparedLight, nl: f32, cos: f32, att: f32) -> Color {
    let model = &prep.model;
    let ambient = pl.ambient;
    let diffuse = pl.diffuse * nl.max(0.0);
    let lit = pl.has_specular && (nl > 0.0 || !model.specular_needs_lit);
    let sf = specular_factor(model, cos, prep.shininess);
    let sc = pl.specular * sf;
    let specular = if lit { sc } else { Color::BLACK };
    if model.ambient_attenuated {
        att * (ambient + diffuse + specular)
    } else {
        ambient + att * (diffuse + specular)
    }
}

/// Points per chunk of [`shade_points`]: the per-light contributions of one
/// chunk stay in a small stack buffer.
const CHUNK: usize = 64;

/// Shades the points `0..count`, chunk by chunk.
#[inline(always)]
fn shade_points(
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    count: usize,
    out: &mut [&mut [f32]; 3],
) {
    let mut start = 0;
    while start < count {
        let m = (count - start).min(CHUNK);
        shade_chunk(prep, kernels, viewer, soa, start, m, out);
        start += m;
    }
}

/// Shades the points `start .. start + m` (`m <= CHUNK`): for each light, one
/// loop over the points with a run-time trip count (which LLVM vectorises;
/// a constant count of 8 would be unrolled first), then the scalar code for
/// any point off the fast path, then the sum.
#[inline(always)]
fn shade_chunk(
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    start: usize,
    m: usize,
    out: &mut [&mut [f32]; 3],
) {
    let end = start + m;
    let (px, py, pz) = (
        &soa.p[0][start..end],
        &soa.p[1][start..end],
        &soa.p[2][start..end],
    );
    let (nx, ny, nz) = (
        &soa.n[0][start..end],
        &soa.n[1][start..end],
        &soa.n[2][start..end],
    );
    let model = &prep.model;
    let point = |i: usize| Vec3::new(px[i], py[i], pz[i]);
    let normal = |i: usize| Vec3::new(nx[i], ny[i], nz[i]);
    // The view vector per point (constant for an infinite viewer).
    let mut v = [[0.0f32; CHUNK]; 3];
    {
        let [vx, vy, vz] = &mut v;
        let (vx, vy, vz) = (&mut vx[..m], &mut vy[..m], &mut vz[..m]);
        for i in 0..m {
            let vi = viewer.view_vector(model.local_viewer, point(i));
            vx[i] = vi.x;
            vy[i] = vi.y;
            vz[i] = vi.z;
        }
    }
    let (vx, vy, vz) = (&v[0][..m], &v[1][..m], &v[2][..m]);
    let view = |i: usize| Vec3::new(vx[i], vy[i], vz[i]);
    let mut acc = [
        [prep.scene.r; CHUNK],
        [prep.scene.g; CHUNK],
        [prep.scene.b; CHUNK],
    ];
    let mut c = [[0.0f32; CHUNK]; 3];
    let mut ok = [true; CHUNK];
    for (pl, k) in prep.lights.iter().zip(kernels) {
        {
            let [cr, cg, cb] = &mut c;
            let (cr, cg, cb) = (&mut cr[..m], &mut cg[..m], &mut cb[..m]);
            let okm = &mut ok[..m];
            match *k {
                Kernel::Distant { l, att, h: Some(h) } => {
                    for i in 0..m {
                        let ni = normal(i);
                        let ci = combine(prep, pl, dp3(ni, l), dp3(ni, h), att);
                        (cr[i], cg[i], cb[i]) = (ci.r, ci.g, ci.b);
                    }
                    okm.fill(true);
                }
                Kernel::Distant { l, att, h: None } => {
                    for i in 0..m {
                        let ni = normal(i);
                        let (h, good) = halfway_fast(l, view(i));
                        let ci = combine(prep, pl, dp3(ni, l), dp3(ni, h), att);
                        (cr[i], cg[i], cb[i]) = (ci.r, ci.g, ci.b);
                        okm[i] = good;
                    }
                }
                Kernel::Positional => {
                    // One loop per spot kind: a `match` inside the loop
                    // would keep LLVM from vectorising it.
                    let c = [cr, cg, cb];
                    match pl.spot {
                        PreparedSpot::None => {
                            positional(prep, pl, m, &point, &normal, &view, |_| 1.0, c, okm);
                        }
                        PreparedSpot::Cutoff {
                            direction,
                            cos_cutoff,
                            exponent,
                        } => {
                            let spot = |l: Vec3| {
                                let sd = dp3(-l, direction);
                                let s = crate::pow(sd, exponent);
                                if sd > cos_cutoff { s } else { 0.0 }
                            };
                            positional(prep, pl, m, &point, &normal, &view, spot, c, okm);
                        }
                        PreparedSpot::Cone {
                            direction,
                            scale,
                            offset,
                        } => {
                            let spot = |l: Vec3| {
                                let cd = (-l).dot(direction);
                                let t = clamp01(cd * scale + offset);
                                t * t
                            };
                            positional(prep, pl, m, &point, &normal, &view, spot, c, okm);
                        }
                    }
                }
            }
        }
        if ok[..m].contains(&false) {
            // The halfway vector left the fast path (`l = -v`, or extreme
            // input): the scalar code for those points.
            for i in 0..m {
                if !ok[i] {
                    let (ci, _) =
                        light_contribution(model, pl, prep.shininess, point(i), normal(i), view(i));
                    (c[0][i], c[1][i], c[2][i]) = (ci.r, ci.g, ci.b);
                }
            }
        }
        for ch in 0..3 {
            let (a, b) = (&mut acc[ch][..m], &c[ch][..m]);
            for i in 0..m {
                a[i] += b[i];
            }
        }
    }
    let [or, og, ob] = out;
    let (or, og, ob) = (
        &mut or[start..end],
        &mut og[start..end],
        &mut ob[start..end],
    );
    let (ar, ag, ab) = (&acc[0][..m], &acc[1][..m], &acc[2][..m]);
    for i in 0..m {
        let col = finish(model, Color::new(ar[i], ag[i], ab[i]));
        (or[i], og[i], ob[i]) = (col.r, col.g, col.b);
    }
}

/// The lane loop of a positional light with the spot factor `spot`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn positional(
    prep: &PreparedLights,
    pl: &PreparedLight,
    m: usize,
    point: &impl Fn(usize) -> Vec3,
    normal: &impl Fn(usize) -> Vec3,
    view: &impl Fn(usize) -> Vec3,
    spot: impl Fn(Vec3) -> f32,
    c: [&mut [f32]; 3],
    ok: &mut [bool],
) {
    let [cr, cg, cb] = c;
    let (cr, cg, cb, ok) = (&mut cr[..m], &mut cg[..m], &mut cb[..m], &mut ok[..m]);
    for i in 0..m {
        let ni = normal(i);
        let (l, attenuation) = pl.direction_and_attenuation(point(i));
        let att = attenuation * spot(l);
        let (h, good) = halfway_fast(l, view(i));
        let ci = combine(prep, pl, dp3(ni, l), dp3(ni, h), att);
        (cr[i], cg[i], cb[i]) = (ci.r, ci.g, ci.b);
        ok[i] = good;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Attenuation, Light, LightModel, Material, Spot};
    use proptest::prelude::*;

    fn fill8() -> Vec<Light> {
        let d = |p: Vec3, c: f32| Light::directional(p, Color::splat(c));
        vec![
            d(Vec3::new(-1.0, 1.0, 1.0), 0.15),
            d(Vec3::new(1.0, 1.0, 1.0), 0.1),
            d(Vec3::new(0.0, -1.0, 1.0), 0.1),
            d(Vec3::new(0.3, 0.2, 1.0), 0.1),
            Light::point(Vec3::new(-0.5, -0.5, 2.0), Color::splat(0.15))
                .with_attenuation(Attenuation::new(0.5, 0.3, 0.2)),
            Light::point(Vec3::new(0.7, 0.4, 1.8), Color::splat(0.15))
                .with_attenuation(Attenuation::new(0.5, 0.3, 0.2)),
            Light::spot(
                Vec3::new(0.0, 1.5, 1.5),
                Vec3::new(0.0, -1.0, -1.0),
                30.0,
                4.0,
                Color::splat(0.25),
            )
            .with_attenuation(Attenuation::new(1.0, 0.1, 0.05)),
            Light::spot(
                Vec3::new(1.5, -0.5, 1.5),
                Vec3::new(-1.0, 0.3, -1.0),
                25.0,
                8.0,
                Color::splat(0.25),
            )
            .with_attenuation(Attenuation::new(1.0, 0.1, 0.05)),
        ]
    }

    /// Points on a unit sphere seen from `(0, 0, 1.3)`, as the fill8 scene.
    fn sphere_points(count: usize, seed: f32) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
        (0..count)
            .map(|i| {
                let t = i as f32 * 0.618_034 + seed;
                let (a, b) = (t * 2.399_963, (t * 0.377).sin() * 1.2);
                let n = Vec3::new(a.cos() * b.cos(), b.sin(), a.sin().abs() * b.cos() + 0.2)
                    .normalize();
                (n.to_array(), n.to_array())
            })
            .unzip()
    }

    fn run(
        prep: &PreparedLights,
        viewer: &Viewer,
        path: Path,
        p: &[[f32; 3]],
        n: &[[f32; 3]],
    ) -> Vec<[f32; 3]> {
        let col = |v: &[[f32; 3]], k: usize| v.iter().map(|a| a[k]).collect::<Vec<f32>>();
        let (px, py, pz) = (col(p, 0), col(p, 1), col(p, 2));
        let (nx, ny, nz) = (col(n, 0), col(n, 1), col(n, 2));
        let len = p.len();
        let (mut r, mut g, mut b) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        prep.shade_soa_on(
            path,
            viewer,
            len,
            [&px, &py, &pz],
            [&nx, &ny, &nz],
            [&mut r, &mut g, &mut b],
        );
        (0..len).map(|i| [r[i], g[i], b[i]]).collect()
    }

    fn scalar(
        prep: &PreparedLights,
        viewer: &Viewer,
        p: &[[f32; 3]],
        n: &[[f32; 3]],
    ) -> Vec<[f32; 3]> {
        p.iter()
            .zip(n)
            .map(|(p, n)| {
                let c = prep.shade(Vec3::from(*p), Vec3::from(*n), viewer);
                [c.r, c.g, c.b]
            })
            .collect()
    }

    fn bits(v: &[[f32; 3]]) -> Vec<[u32; 3]> {
        v.iter().map(|c| c.map(f32::to_bits)).collect()
    }

    #[test]
    fn fill8_lights_match_the_scalar_code_bit_for_bit() {
        let m = Material {
            ambient: Color::splat(0.2),
            diffuse: Color::splat(0.7),
            specular: Color::splat(0.5),
            shininess: 20.0,
            ..Material::GL_DEFAULT
        };
        let model = LightModel::OPENGL.with_ambient(Color::splat(0.05));
        let prep = PreparedLights::new(&model, &fill8(), &m);
        let viewer = Viewer::EYE;
        // 61 points: 7 full groups and a tail done by the scalar code.
        let (p, n) = sphere_points(61, 0.5);
        let want = scalar(&prep, &viewer, &p, &n);
        assert_eq!(bits(&run(&prep, &viewer, Path::Plain, &p, &n)), bits(&want));
        assert_eq!(
            bits(&run(&prep, &viewer, Path::detect(), &p, &n)),
            bits(&want)
        );
        // The spots light some of the points and not others.
        assert!(want.iter().any(|c| c[0] > 0.3) && want.iter().any(|c| c[0] < 0.3));
    }

    fn light() -> impl Strategy<Value = Light> {
        (
            0u8..6,
            (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0),
            (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
            (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
            (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
            (5.0f32..90.0, 0.0f32..64.0),
            prop::option::of(0.5f32..10.0),
        )
            .prop_map(
                |(kind, pos, dir, (a, s, d), (k0, k1, k2), (cut, exp), range)| {
                    let pos = Vec3::from(pos);
                    let dir = Vec3::from(dir);
                    let base = if kind % 2 == 0 {
                        Light::directional(pos, Color::new(d, s, a))
                    } else {
                        Light::point(pos, Color::new(d, s, a))
                            .with_attenuation(Attenuation::new(k0 + 0.1, k1, k2))
                            .with_range(range)
                    };
                    let base = base
                        .with_ambient(Color::new(a, d, s))
                        .with_specular(Color::new(s, a, d));
                    match kind {
                        2 | 3 => base.with_spot(Spot::Cutoff {
                            direction: dir,
                            cutoff_deg: cut,
                            exponent: exp,
                        }),
                        5 => base.with_spot(Spot::Cone {
                            direction: dir,
                            inner_cone_angle: cut.to_radians() * 0.5,
                            outer_cone_angle: cut.to_radians(),
                        }),
                        _ => base,
                    }
                },
            )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Any mix of lights, any of the light model's options, both paths:
        /// the same bits as `PreparedLights::shade`.
        #[test]
        fn shade_soa_equals_shade_bit_for_bit(
            lights in prop::collection::vec(light(), 0..9),
            flags in 0u8..64,
            shininess in prop::sample::select(vec![0.0f32, 1.0, 5.0, 20.0, 128.0]),
            seed in 0.0f32..10.0,
            count in 0usize..40,
            spread in 0.1f32..4.0,
        ) {
            let model = LightModel {
                local_viewer: flags & 1 != 0,
                ambient_attenuated: flags & 2 != 0,
                specular_needs_lit: flags & 4 != 0,
                shininess_zero_is_one: flags & 8 != 0,
                clamp: flags & 16 != 0,
                specular: if flags & 32 != 0 { SpecularModel::Phong } else { SpecularModel::BlinnPhong },
                ..LightModel::OPENGL
            };
            let m = Material {
                emission: Color::splat(0.01),
                specular: Color::new(0.5, 0.4, 0.3),
                shininess,
                ..Material::GL_DEFAULT
            };
            let prep = PreparedLights::new(&model, &lights, &m);
            let viewer = Viewer::new(Vec3::new(0.2, 0.1, 3.0), Vec3::new(0.0, 0.6, 0.8));
            let (mut p, n) = sphere_points(count, seed);
            for q in &mut p {
                *q = (Vec3::from(*q) * spread).to_array();
            }
            let want = bits(&scalar(&prep, &viewer, &p, &n));
            prop_assert_eq!(bits(&run(&prep, &viewer, Path::Plain, &p, &n)), want.clone());
            prop_assert_eq!(bits(&run(&prep, &viewer, Path::detect(), &p, &n)), want);
        }
    }

    #[test]
    fn degenerate_points_take_the_scalar_code() {
        // A point light exactly at a point and l = -v: zero vectors, the
        // scalar code's defined results.
        let lights = [
            Light::point(Vec3::ZERO, Color::WHITE),
            Light::directional(Vec3::NEG_Z, Color::WHITE),
        ];
        let m = Material::shiny(Color::splat(0.5), Color::WHITE, 10.0);
        let prep = PreparedLights::new(&LightModel::OPENGL, &lights, &m);
        let mut p = vec![[0.0f32; 3]; 8];
        p[3] = [f32::NAN, 0.0, 0.0];
        p[5] = [1e20, 0.0, 0.0];
        let n = vec![[0.0f32, 0.0, 1.0]; 8];
        let want = scalar(&prep, &Viewer::EYE, &p, &n);
        assert_eq!(
            bits(&run(&prep, &Viewer::EYE, Path::detect(), &p, &n)),
            bits(&want)
        );
        assert_eq!(
            bits(&run(&prep, &Viewer::EYE, Path::Plain, &p, &n)),
            bits(&want)
        );
    }

    #[test]
    fn short_slices_are_not_overrun() {
        let prep = PreparedLights::new(&LightModel::OPENGL, &fill8(), &Material::default());
        let a = [0.5f32; 5];
        let z = [1.0f32; 5];
        let (mut r, mut g, mut b) = ([9.0f32; 5], [9.0f32; 5], [9.0f32; 5]);
        prep.shade_soa(
            &Viewer::EYE,
            100,
            [&a, &a, &a],
            [&a, &a, &z],
            [&mut r, &mut g, &mut b],
        );
        let c = prep.shade(Vec3::splat(0.5), Vec3::new(0.5, 0.5, 1.0), &Viewer::EYE);
        assert_eq!(r, [c.r; 5]);
        assert_eq!(b, [c.b; 5]);
    }
}
