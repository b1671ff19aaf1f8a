//! Eight surface points at a time: [`PreparedLights::shade_soa`], the
//! structure-of-arrays form of [`PreparedLights::shade`] for per-pixel
//! lighting.
//!
//! The kernels are generic over the lane type (the trait `Lanes`) and
//! specialised per light kind (distant light with a constant halfway
//! vector, distant light with a local viewer, positional light with or
//! without attenuation, range and spot). They are instantiated with plain
//! Rust `[f32; 8]` lanes (loops LLVM vectorises, for any CPU) and with AVX2
//! registers written with `core::arch` intrinsics, chosen at run time when
//! the CPU has AVX2; the AVX2 path shades two groups of 8 at a time (a pair
//! of registers per value, `X2`) so that the two groups' dependency chains
//! overlap. All run the same IEEE operations in the same order per lane (no
//! fused multiply-add), so they give the same bits, and all give exactly
//! [`PreparedLights::shade`]'s bits.

// The lane loops index several structure-of-arrays at the same `i`; that is
// the shape LLVM vectorises.
#![allow(clippy::needless_range_loop)]

use alloc::vec::Vec;
use glam::Vec3;
use lumen_math::Color;

use crate::prepared::PreparedLight;
use crate::shade::{PreparedLights, light_accumulate};
use crate::{MAX_LIGHTS, PreparedSpot, SpecularModel, Viewer};

pub use lanes::LANES;

/// One light as the kernels use it for one call: what is constant over all
/// points is computed once.
#[derive(Clone, Copy, Debug)]
enum Kernel {
    /// A distant light: `l` constant, `att = 1 * spot(l)` constant; `h`
    /// constant too for an infinite viewer.
    Distant { l: Vec3, att: f32, h: Option<Vec3> },
    /// A positional light: `l` and `att` per point. `skippable`: every
    /// light's products and the scene colour are finite and not negative
    /// (nor `-0`) and the shininess is at most 1000, so that for a group
    /// of normals no longer than about 1 where `att` is 0 on every lane the
    /// light adds exactly `+-0` (OpenGL's model) or its ambient term, and
    /// its other terms need not be computed.
    Positional { skippable: bool },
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
    /// The best path this CPU supports: with `std` detected at run time;
    /// without it (`no_std`) chosen at compile time, AVX2 when the build
    /// enables it (`-C target-feature=+avx2`).
    fn detect() -> Self {
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Self::Avx2;
            }
        }
        #[cfg(all(target_arch = "x86_64", not(feature = "std")))]
        {
            if cfg!(all(target_feature = "avx2", target_feature = "fma")) {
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
    /// `Some(flip)`: the normals are not unit yet; each is first made unit
    /// by [`unit_normal`] (and negated when `flip`).
    raw: Option<bool>,
}

/// A normal that is not unit length yet made unit as GLSL's `normalize`
/// computes it on llvmpipe ([`crate::normalize_dp3`]), `+z` where that
/// fails (a zero or non-finite normal), negated when `flip` (the back face
/// of two-sided lighting): what
/// [`SoaLights::shade_raw_normals`] does to each normal before shading.
#[inline(always)]
fn unit_normal(n: Vec3, flip: bool) -> Vec3 {
    let u = crate::unit_normal_dp3(n);
    if flip { -u } else { u }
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
        self.for_viewer(viewer).shade(len, position, normal, out);
    }

    /// These lights set up for shading many blocks of points seen by
    /// `viewer` with [`SoaLights::shade`]: what [`PreparedLights::shade_soa`]
    /// computes on every call (the kernel per light kind, constant halfway
    /// vectors, the CPU's vector path) is computed once. Allocates only
    /// for more than [`MAX_LIGHTS`] lights.
    #[must_use]
    pub fn for_viewer(&self, viewer: &Viewer) -> SoaLights<'_> {
        self.for_viewer_on(Path::detect(), viewer)
    }

    fn for_viewer_on(&self, path: Path, viewer: &Viewer) -> SoaLights<'_> {
        let skippable = plain_positive(self.scene)
            && self.shininess <= 1000.0
            && self.lights.iter().all(|pl| {
                plain_positive(pl.ambient)
                    && plain_positive(pl.diffuse)
                    && plain_positive(pl.specular)
            });
        let make = |pl| kernel(pl, self, viewer, skippable);
        let kernels = if self.lights.len() <= MAX_LIGHTS {
            let mut fixed = [Kernel::Positional { skippable: false }; MAX_LIGHTS];
            for (k, pl) in fixed.iter_mut().zip(&self.lights) {
                *k = make(pl);
            }
            Kernels::Fixed(fixed, self.lights.len())
        } else {
            Kernels::Heap(self.lights.iter().map(make).collect())
        };
        SoaLights {
            prep: self,
            viewer: *viewer,
            kernels,
            path,
        }
    }

    #[cfg(test)]
    fn shade_soa_on(
        &self,
        path: Path,
        viewer: &Viewer,
        len: usize,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: [&mut [f32]; 3],
    ) {
        self.for_viewer_on(path, viewer)
            .shade(len, position, normal, out);
    }
}

/// The kernels of one [`SoaLights`].
// Inline for up to eight lights on purpose: no allocation per call of
// `PreparedLights::shade_soa`.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Kernels {
    Fixed([Kernel; MAX_LIGHTS], usize),
    Heap(Vec<Kernel>),
}

impl Kernels {
    fn as_slice(&self) -> &[Kernel] {
        match self {
            Self::Fixed(k, n) => &k[..*n],
            Self::Heap(k) => k,
        }
    }
}

/// [`PreparedLights`] set up for one viewer (see
/// [`PreparedLights::for_viewer`]), to shade many blocks of points.
#[derive(Clone, Debug)]
pub struct SoaLights<'a> {
    prep: &'a PreparedLights,
    viewer: Viewer,
    kernels: Kernels,
    path: Path,
}

impl SoaLights<'_> {
    /// Exactly [`PreparedLights::shade_soa`] with this viewer: the colours
    /// of the points `i < len` (and possibly up to the next multiple of 8),
    /// bit-identical to [`PreparedLights::shade`].
    pub fn shade(
        &self,
        len: usize,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        out: [&mut [f32]; 3],
    ) {
        self.shade_soa(len, position, normal, None, out);
    }

    /// [`SoaLights::shade`] for normals that are not unit length yet (the
    /// interpolated normals of per-pixel lighting): each normal `n_i` is
    /// first made unit as GLSL's `normalize` does on llvmpipe,
    /// `n (1 / sqrt(n.x n.x + (n.y n.y + n.z n.z)))`
    /// ([`normalize_dp3`](crate::normalize_dp3); `+z` for a zero or
    /// non-finite normal), and negated when `flip` (the back face of
    /// two-sided lighting), inside the SIMD kernels. The colours are
    /// bit-identical to [`SoaLights::shade`] of the normals so prepared
    /// (tested).
    ///
    /// ```
    /// use lumen_light::{Light, LightModel, Material, PreparedLights, Viewer, normalize_dp3};
    /// use lumen_math::{Color, Vec3};
    ///
    /// let lights = [Light::directional(Vec3::new(-1.0, 1.0, 1.0), Color::WHITE)];
    /// let m = Material::shiny(Color::splat(0.8), Color::WHITE, 32.0);
    /// let prep = PreparedLights::new(&LightModel::OPENGL, &lights, &m);
    /// let soa = prep.for_viewer(&Viewer::EYE);
    /// let (x, y, z) = ([0.3f32; 8], [0.0f32; 8], [-4.0f32; 8]);
    /// let (nx, ny, nz) = ([0.5f32; 8], [0.25f32; 8], [2.0f32; 8]);
    /// let (mut r, mut g, mut b) = ([0.0f32; 8], [0.0f32; 8], [0.0f32; 8]);
    /// soa.shade_raw_normals(8, [&x, &y, &z], [&nx, &ny, &nz], false, [&mut r, &mut g, &mut b]);
    /// let n = normalize_dp3(Vec3::new(0.5, 0.25, 2.0));
    /// let c = prep.shade(Vec3::new(0.3, 0.0, -4.0), n, &Viewer::EYE);
    /// assert_eq!((r[5], g[5], b[5]), (c.r, c.g, c.b));
    /// ```
    pub fn shade_raw_normals(
        &self,
        len: usize,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        flip: bool,
        out: [&mut [f32]; 3],
    ) {
        self.shade_soa(len, position, normal, Some(flip), out);
    }

    fn shade_soa(
        &self,
        len: usize,
        position: [&[f32]; 3],
        normal: [&[f32]; 3],
        raw: Option<bool>,
        out: [&mut [f32]; 3],
    ) {
        let (prep, viewer, path) = (self.prep, &self.viewer, self.path);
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
            raw,
        };
        let [r, g, b] = out;
        let mut out = [r, g, b];
        // The kernels compute the shininess-0 specular factor as 1; the
        // rare `(n . l)^(n . l)` of Mesa's vertex program runs the scalar
        // code.
        if prep.model.specular == SpecularModel::BlinnPhong
            && !prep.has_specular_nl_power()
            && vec_end > 0
        {
            let groups = vec_end / LANES;
            let kernels = self.kernels.as_slice();
            dispatch(path, prep, kernels, viewer, &soa, groups, &mut out);
        } else {
            for i in 0..vec_end {
                scalar_point(prep, viewer, &soa, i, &mut out);
            }
        }
        for i in vec_end..len {
            scalar_point(prep, viewer, &soa, i, &mut out);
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
    let n = match soa.raw {
        Some(flip) => unit_normal(n, flip),
        None => n,
    };
    let c = pl.shade(p, n, viewer);
    out[0][i] = c.r;
    out[1][i] = c.g;
    out[2][i] = c.b;
}

/// True when `c` is finite and not negative, `-0` included.
fn plain_positive(c: Color) -> bool {
    [c.r, c.g, c.b]
        .iter()
        .all(|x| x.is_finite() && x.is_sign_positive())
}

fn kernel(pl: &PreparedLight, prep: &PreparedLights, viewer: &Viewer, skippable: bool) -> Kernel {
    if pl.directional {
        let (l, attenuation) = pl.direction_and_attenuation(Vec3::ZERO);
        let att = attenuation * pl.spot.factor(l);
        // GLSL normalises `l + v` on every fragment (`normalize_dp3`); the
        // vertex program takes Mesa's CPU halfway vector.
        let h = (!prep.model.local_viewer).then(|| {
            if prep.model.llvmpipe_arithmetic && !pl.vertex_program {
                crate::normalize_dp3(l + viewer.direction)
            } else {
                lumen_math::halfway(l, viewer.direction)
            }
        });
        Kernel::Distant { l, att, h }
    } else {
        Kernel::Positional { skippable }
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
        // `is_x86_feature_detected!("avx2")` and `("fma")` returned true on this CPU (or,
        // without std, when the build targets AVX2 and FMA CPUs).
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
    for g in 0..groups {
        shade_group::<F8>(prep, kernels, viewer, soa, g * LANES, out);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn groups_avx2(
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    groups: usize,
    out: &mut [&mut [f32]; 3],
) {
    // Two groups at a time: two independent chains of operations per
    // light keep the core busy while each one waits on its divisions and
    // square roots.
    let pairs = groups / 2;
    for k in 0..pairs {
        shade_group::<X2<avx2::Y8>>(prep, kernels, viewer, soa, k * 2 * LANES, out);
    }
    if groups % 2 == 1 {
        shade_group::<avx2::Y8>(prep, kernels, viewer, soa, pairs * 2 * LANES, out);
    }
}

/// The AVX2 lanes: one `__m256` register, each operation one instruction
/// (or a few for `pow`), the same IEEE operations as the scalar code.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx2;
mod lanes;
#[cfg(target_arch = "x86_64")]
use lanes::X2;
use lanes::{F8, Lanes, MAX_WIDTH, V8};

/// The metallic-roughness kernel on the same lanes.
mod pbr;
pub use pbr::{PbrGroup, PbrGroupShade};

/// The per-light pieces of `shade_group`: halfway vector, specular factor,
/// one light's sum, positional direction and attenuation, spot factor.
mod light8;
use light8::{combine8, halfway8_for, positional8, spot8};

/// Shades the points `start .. start + S::WIDTH`.
#[inline(always)]
fn shade_group<S: Lanes>(
    prep: &PreparedLights,
    kernels: &[Kernel],
    viewer: &Viewer,
    soa: &Soa<'_>,
    start: usize,
    out: &mut [&mut [f32]; 3],
) {
    let p = V8 {
        x: S::load(soa.p[0], start),
        y: S::load(soa.p[1], start),
        z: S::load(soa.p[2], start),
    };
    let n = V8 {
        x: S::load(soa.n[0], start),
        y: S::load(soa.n[1], start),
        z: S::load(soa.n[2], start),
    };
    // `unit_normal` on every lane.
    let n = match soa.raw {
        Some(flip) => {
            let r = S::splat(1.0) / n.dp3(n).sqrt();
            let u = V8::select(r.positive_finite(), n.scale(r), V8::splat(Vec3::Z));
            if flip { u.neg() } else { u }
        }
        None => n,
    };
    let model = &prep.model;
    // The view vector (constant for an infinite viewer), as
    // `Viewer::view_vector`: `normalize_or_zero(position - p)`.
    // The vertex program and GLSL sum `|d|^2` with a `DP3`
    // (`PreparedLights::view_vector`).
    let v = if model.local_viewer {
        let d = V8::splat(viewer.position).sub(p);
        let d2 = if prep.model.llvmpipe_arithmetic {
            d.dp3(d)
        } else {
            d.dot(d)
        };
        let rcp = S::splat(1.0) / d2.sqrt();
        V8::select(rcp.positive_finite(), d.scale(rcp), V8::splat(Vec3::ZERO))
    } else {
        V8::splat(viewer.direction)
    };
    // Normals of length at most about 1 keep every cosine, and with it the
    // light's terms, finite (see `Kernel::Positional`).
    let unit = n.dot(n).all_le(1.0001);
    let mut acc = [
        S::splat(prep.scene.r),
        S::splat(prep.scene.g),
        S::splat(prep.scene.b),
    ];
    for (pl, k) in prep.lights.iter().zip(kernels) {
        let before = acc;
        let (c, ok) = match *k {
            Kernel::Distant { l, att, h: Some(h) } => {
                let (l, h) = (V8::splat(l), V8::splat(h));
                (
                    combine8(prep, pl, n.dp3(l), n.dp3(h), S::splat(att), acc),
                    None,
                )
            }
            Kernel::Distant { l, att, h: None } => {
                let l = V8::splat(l);
                let (h, ok) = halfway8_for(prep, l, v);
                (
                    combine8(prep, pl, n.dp3(l), n.dp3(h), S::splat(att), acc),
                    ok,
                )
            }
            Kernel::Positional { skippable } => {
                let (l, attenuation) = positional8(pl, p);
                let att = attenuation * spot8(&pl.spot, l);
                if skippable && unit && !att.any_nonzero() {
                    // Outside the spot cone (or the range) on every lane:
                    // `att * (...)` is +-0 and adding it changes nothing,
                    // or, unattenuated, the ambient term alone is left.
                    if model.ambient_attenuated {
                        continue;
                    }
                    let a = [pl.ambient.r, pl.ambient.g, pl.ambient.b];
                    for ch in 0..3 {
                        acc[ch] = acc[ch] + S::splat(a[ch]);
                    }
                    continue;
                }
                let (h, ok) = halfway8_for(prep, l, v);
                (combine8(prep, pl, n.dp3(l), n.dp3(h), att, acc), ok)
            }
        };
        acc = match ok {
            Some(ok) if !S::all(ok) => fix_lanes(prep, pl, &p, &n, &v, ok, before, c),
            _ => c,
        };
    }
    if model.clamp {
        acc = [acc[0].clamp01(), acc[1].clamp01(), acc[2].clamp01()];
    }
    for (o, a) in out.iter_mut().zip(acc) {
        a.write(&mut o[start..]);
    }
}

/// The halfway vector left the fast path (`l = -v`, or extreme input) on
/// the lanes where `ok` is false: the scalar code for those points.
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn fix_lanes<S: Lanes>(
    prep: &PreparedLights,
    pl: &PreparedLight,
    p: &V8<S>,
    n: &V8<S>,
    v: &V8<S>,
    ok: S::Mask,
    before: [S; 3],
    c: [S; 3],
) -> [S; 3] {
    let mut good = [0.0; MAX_WIDTH];
    S::select(ok, S::splat(1.0), S::splat(0.0)).write(&mut good);
    let (p, n, v) = (p.lanes(), n.lanes(), v.lanes());
    let mut out = [[0.0; MAX_WIDTH]; 3];
    for (o, ch) in out.iter_mut().zip(c) {
        ch.write(o);
    }
    let mut acc = [[0.0; MAX_WIDTH]; 3];
    for (o, ch) in acc.iter_mut().zip(before) {
        ch.write(o);
    }
    for i in 0..S::WIDTH {
        if good[i] == 0.0 {
            let a = Color::new(acc[0][i], acc[1][i], acc[2][i]);
            let (ci, _) = light_accumulate(&prep.model, pl, prep.shininess, p[i], n[i], v[i], a);
            out[0][i] = ci.r;
            out[1][i] = ci.g;
            out[2][i] = ci.b;
        }
    }
    [
        S::load(&out[0], 0),
        S::load(&out[1], 0),
        S::load(&out[2], 0),
    ]
}

#[cfg(test)]
mod tests;
