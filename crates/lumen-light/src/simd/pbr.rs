//! Eight surface points at a time under glTF's metallic-roughness BRDF:
//! [`PbrLights::shade_group`], the structure-of-arrays form of
//! [`PbrLights::shade`] for per-pixel shading.
//!
//! Per light and lane, exactly the scalar code's operations in its order
//! (see [`crate::pbr`] for the formulas):
//!
//! ```text
//! (l, att) = direction and distance attenuation;  att *= spot(l)
//! lit      = att > 0 and n.l > 0                  (other lanes add nothing)
//! h   = normalize_or_zero(l + v);  nh = clamp(n.h, 0, 1);  vh = clamp(v.h, 0, 1)
//! VD  = V(min(n.l, 1), min(n.v, 1), alpha) D(nh, alpha)   (0 unless n.v > 0; D = 0 where its denominator is 0)
//! w   = (1 - vh)^5;  F_d = f0 (1 - w) + f90 w;  F_m = baseColor (1 - w) + w
//! diffuse  += (1 - F_d) baseColor (1 - metallic) / pi  *  L_d pi att (n.l)
//! specular += (F_d (1 - metallic) + F_m metallic) VD    *  L_d pi att (n.l)
//! ```
//!
//! The same generic kernel runs on the portable lanes (`F8`, plain loops
//! LLVM vectorises for any CPU) and on AVX2 registers (`Y8`) when the CPU
//! has AVX2, chosen at run time as for the Phong kernels. Neither uses a
//! fused multiply-add, so for finite inputs both give exactly the bits of
//! [`PbrLights::shade`] (tested): the per-lane material parameters
//! (`alpha`, `f0`, `f90`) are the scalar code's own values, filled in by
//! [`PbrGroup::set`].

#![allow(clippy::needless_range_loop)]

use core::f32::consts::PI;

use glam::Vec3;

use super::{F8, LANES, Lanes, Path, V8, positional8, spot8};
use crate::pbr::{MetallicRoughness, PbrLights};

/// Eight shading points and their materials in structure-of-arrays layout
/// (`x[k][i]` is component `k` of lane `i`), for
/// [`PbrLights::shade_group`]. Lanes not filled in shade whatever they
/// hold (zeros by default) and their results are to be ignored.
#[derive(Clone, Copy, Debug, Default)]
pub struct PbrGroup {
    /// Shading-space positions `p`.
    pub position: [[f32; LANES]; 3],
    /// Unit normals `n`.
    pub normal: [[f32; LANES]; 3],
    /// Unit vectors `v` towards the viewer.
    pub view: [[f32; LANES]; 3],
    /// `baseColor`, linear.
    pub base_color: [[f32; LANES]; 3],
    /// `metallic`.
    pub metallic: [f32; LANES],
    /// `alpha = roughness^2` ([`MetallicRoughness::alpha`]).
    pub alpha: [f32; LANES],
    /// The dielectric `f0` ([`MetallicRoughness::dielectric_f0_f90`]).
    pub f0: [[f32; LANES]; 3],
    /// The dielectric `f90` (the same on the three channels).
    pub f90: [f32; LANES],
}

impl PbrGroup {
    /// Fills lane `i` (`i < 8`, else nothing happens) with the point `p`,
    /// unit normal `n`, unit view vector `v` and the material `mr` (which
    /// should be [`MetallicRoughness::sanitized`], as [`PbrLights::shade`]
    /// assumes).
    #[inline]
    pub fn set(&mut self, i: usize, mr: &MetallicRoughness, p: Vec3, n: Vec3, v: Vec3) {
        if i >= LANES {
            return;
        }
        let (f0, f90) = mr.dielectric_f0_f90();
        for (k, (((pp, nn), vv), (c, f))) in self
            .position
            .iter_mut()
            .zip(&mut self.normal)
            .zip(&mut self.view)
            .zip(self.base_color.iter_mut().zip(&mut self.f0))
            .enumerate()
        {
            pp[i] = p[k];
            nn[i] = n[k];
            vv[i] = v[k];
            c[i] = [mr.base_color.r, mr.base_color.g, mr.base_color.b][k];
            f[i] = [f0.r, f0.g, f0.b][k];
        }
        self.metallic[i] = mr.metallic;
        self.alpha[i] = mr.alpha();
        self.f90[i] = f90.r;
    }
}

/// The result of [`PbrLights::shade_group`]: the reflected radiance split
/// as [`PbrLights::shade`] splits it, `x[channel][lane]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PbrGroupShade {
    /// The diffuse part, red, green, blue.
    pub diffuse: [[f32; LANES]; 3],
    /// The specular part.
    pub specular: [[f32; LANES]; 3],
}

impl PbrLights {
    /// [`PbrLights::shade`] on the eight lanes of `group`: lane `i` of the
    /// result is bit for bit `shade(mr_i, p_i, n_i, v_i)` for the material
    /// `mr_i` that [`PbrGroup::set`] stored there, whenever the inputs are
    /// finite (tested). On the AVX2 registers when the CPU has them.
    ///
    /// ```
    /// use lumen_light::simd::PbrGroup;
    /// use lumen_light::{Light, MetallicRoughness, PbrLights};
    /// use lumen_math::{Color, Vec3};
    ///
    /// let lights = PbrLights::new(&[Light::directional(Vec3::new(0.3, 1.0, 1.0), Color::WHITE)]);
    /// let mut mr = MetallicRoughness::default();
    /// let mut group = PbrGroup::default();
    /// for i in 0..8 {
    ///     mr.roughness = i as f32 / 7.0;
    ///     let n = Vec3::new(0.1 * i as f32, 0.0, 1.0).normalize();
    ///     group.set(i, &mr, Vec3::ZERO, n, Vec3::Z);
    /// }
    /// let out = lights.shade_group(&group);
    /// mr.roughness = 3.0 / 7.0;
    /// let (d, s) = lights.shade(&mr, Vec3::ZERO, Vec3::new(0.3, 0.0, 1.0).normalize(), Vec3::Z);
    /// assert_eq!((out.diffuse[0][3], out.specular[1][3]), (d.r, s.g));
    /// ```
    #[must_use]
    pub fn shade_group(&self, group: &PbrGroup) -> PbrGroupShade {
        self.shade_group_on(Path::detect(), group)
    }

    #[allow(unsafe_code)]
    pub(in crate::simd) fn shade_group_on(&self, path: Path, group: &PbrGroup) -> PbrGroupShade {
        match path {
            Path::Plain => shade_group_lanes::<F8>(self, group),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Path::Avx2` is only chosen by `Path::detect` after
            // `is_x86_feature_detected!("avx2")` and `("fma")` returned true on this CPU.
            Path::Avx2 => unsafe { shade_group_avx2(self, group) },
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn shade_group_avx2(lights: &PbrLights, group: &PbrGroup) -> PbrGroupShade {
    shade_group_lanes::<super::avx2::Y8>(lights, group)
}

#[inline(always)]
fn load3<S: Lanes>(a: &[[f32; LANES]; 3]) -> V8<S> {
    V8 {
        x: S::load(&a[0], 0),
        y: S::load(&a[1], 0),
        z: S::load(&a[2], 0),
    }
}

/// `min(x, 1)` on the lanes where `x` is a number (the others are unused).
#[inline(always)]
fn min1<S: Lanes>(x: S) -> S {
    S::select(x.gt(1.0), S::splat(1.0), x)
}

/// The kernel (see the module docs), generic over the lanes.
#[inline(always)]
fn shade_group_lanes<S: Lanes>(lights: &PbrLights, g: &PbrGroup) -> PbrGroupShade {
    let p = load3::<S>(&g.position);
    let n = load3::<S>(&g.normal);
    let v = load3::<S>(&g.view);
    let bc = [
        S::load(&g.base_color[0], 0),
        S::load(&g.base_color[1], 0),
        S::load(&g.base_color[2], 0),
    ];
    let f0 = [
        S::load(&g.f0[0], 0),
        S::load(&g.f0[1], 0),
        S::load(&g.f0[2], 0),
    ];
    let f90 = S::load(&g.f90, 0);
    let m = S::load(&g.metallic, 0);
    let alpha = S::load(&g.alpha, 0);
    let one = S::splat(1.0);
    let zero = S::splat(0.0);
    // Per point, as `eval_parts` computes them on every light.
    let nv = n.dot(v);
    let front = nv.gt(0.0);
    let nv1 = min1(nv);
    let a2 = alpha * alpha;
    let one_a2 = one - a2;
    let gl_v = (nv1 * nv1 * one_a2 + a2).sqrt();
    let kd = (one - m) / S::splat(PI);
    let one_m = one - m;
    let mut diffuse = [zero; 3];
    let mut specular = [zero; 3];
    for pl in &lights.lights {
        let (l, att) = if pl.directional {
            let (l, att) = pl.direction_and_attenuation(Vec3::ZERO);
            (V8::splat(l), S::splat(att * pl.spot.factor(l)))
        } else {
            let (l, att) = positional8(pl, p);
            (l, att * spot8(&pl.spot, l))
        };
        let nl = n.dot(l);
        // `att > 0 && n.l > 0`, as one comparison.
        let lit = S::select(att.gt(0.0), nl, zero).gt(0.0);
        if !S::any(lit) {
            continue;
        }
        let s = l.add(v);
        let rcp = one / s.dot(s).sqrt();
        let h = V8::select(rcp.positive_finite(), s.scale(rcp), V8::splat(Vec3::ZERO));
        let nh = n.dot(h).clamp01();
        let vh = v.dot(h).clamp01();
        // Height-correlated Smith visibility.
        let nl1 = min1(nl);
        let gv = nl1 * gl_v;
        let gl = nv1 * (nl1 * nl1 * one_a2 + a2).sqrt();
        let sum = gv + gl;
        let vis = S::select(sum.gt(0.0), S::splat(0.5) / sum, zero);
        // GGX.
        let f = nh * nh * (a2 - one) + one;
        // `nh > 0 && f > 0`, as one comparison.
        let peak = S::select(nh.gt(0.0), f, zero).gt(0.0);
        let d = S::select(peak, a2 / (S::splat(PI) * f * f), zero);
        let vd = vis * d;
        // Schlick.
        let x = (one - vh).clamp01();
        let x2 = x * x;
        let w = x2 * x2 * x;
        let one_w = one - w;
        let e = S::splat(PI) * att * nl;
        let col = [pl.diffuse.r, pl.diffuse.g, pl.diffuse.b];
        for c in 0..3 {
            let fd = f0[c] * one_w + f90 * w;
            let fm = bc[c] * one_w + one * w;
            let dd = S::select(front, (one - fd) * bc[c] * kd, zero);
            let ss = S::select(front, (fd * one_m + fm * m) * vd, zero);
            let ec = S::splat(col[c]) * e;
            diffuse[c] = S::select(lit, diffuse[c] + dd * ec, diffuse[c]);
            specular[c] = S::select(lit, specular[c] + ss * ec, specular[c]);
        }
    }
    let mut out = PbrGroupShade::default();
    for c in 0..3 {
        diffuse[c].write(&mut out.diffuse[c]);
        specular[c].write(&mut out.specular[c]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Attenuation, Light, Spot};
    use lumen_math::{Color, Degrees};
    use proptest::prelude::*;

    fn unit() -> impl Strategy<Value = Vec3> {
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_map(|(x, y, z)| Vec3::new(x, y, z).try_normalize().unwrap_or(Vec3::Z))
    }

    fn light() -> impl Strategy<Value = Light> {
        let col = (0.0f32..3.0, 0.0f32..3.0, 0.0f32..3.0).prop_map(|(r, g, b)| Color::new(r, g, b));
        let pos =
            (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0).prop_map(|(x, y, z)| Vec3::new(x, y, z));
        (0u8..5, pos, unit(), col, 1.0f32..60.0, 0.1f32..8.0).prop_map(
            |(kind, pos, dir, col, cutoff, range)| match kind {
                0 => Light::directional(dir, col),
                1 => Light::point(pos, col),
                2 => Light::point(pos, col).with_attenuation(Attenuation::new(0.2, 0.3, 0.5)),
                3 => Light::spot_cutoff(pos, dir, Degrees(cutoff), 3.0, col),
                _ => Light::point(pos, col)
                    .with_range(Some(range))
                    .with_spot(Spot::cone(dir, Degrees(cutoff * 0.5), Degrees(cutoff))),
            },
        )
    }

    fn material() -> impl Strategy<Value = MetallicRoughness> {
        (
            (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
            prop_oneof![Just(0.0f32), Just(1.0), 0.0f32..1.0],
            prop_oneof![Just(0.0f32), Just(1.0), 0.0f32..1.0],
            1.0f32..3.0,
            0.0f32..1.0,
            0.0f32..2.0,
        )
            .prop_map(|((r, g, b), metallic, roughness, ior, sf, sc)| {
                MetallicRoughness {
                    base_color: Color::new(r, g, b),
                    metallic,
                    roughness,
                    ior,
                    specular_factor: sf,
                    specular_color: Color::new(sc, 1.0, 0.5),
                }
                .sanitized()
            })
    }

    /// A point, normal and view; some views are exactly `-l` of a distant
    /// light or `n` itself (the degenerate halfway vectors).
    fn point() -> impl Strategy<Value = (MetallicRoughness, Vec3, Vec3, Vec3)> {
        (
            material(),
            (-2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
            unit(),
            prop_oneof![4 => unit(), 1 => Just(Vec3::Z), 1 => Just(-Vec3::Z)],
        )
            .prop_map(|(m, p, n, v)| (m, p, n, v))
    }

    fn paths() -> Vec<Path> {
        let mut p = vec![Path::Plain];
        if Path::detect() != Path::Plain {
            p.push(Path::detect());
        }
        p
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        /// Every lane, on every path this CPU has, is bit for bit the
        /// scalar `PbrLights::shade`.
        #[test]
        fn shade_group_equals_shade_bit_for_bit(
            lights in prop::collection::vec(light(), 0..5),
            with_z in any::<bool>(),
            points in prop::collection::vec(point(), LANES),
        ) {
            let mut lights = lights;
            if with_z {
                // A distant light along `-Z`: `l = -v` for the views `-Z`.
                lights.push(Light::directional(Vec3::Z, Color::WHITE));
            }
            let prep = PbrLights::new(&lights);
            let mut g = PbrGroup::default();
            for (i, (m, p, n, v)) in points.iter().enumerate() {
                g.set(i, m, *p, *n, *v);
            }
            for path in paths() {
                let out = prep.shade_group_on(path, &g);
                for (i, (m, p, n, v)) in points.iter().enumerate() {
                    let (d, s) = prep.shade(m, *p, *n, *v);
                    for (c, (dc, sc)) in [(d.r, s.r), (d.g, s.g), (d.b, s.b)].into_iter().enumerate() {
                        prop_assert_eq!(out.diffuse[c][i].to_bits(), dc.to_bits(), "{:?} lane {} ch {} d", path, i, c);
                        prop_assert_eq!(out.specular[c][i].to_bits(), sc.to_bits(), "{:?} lane {} ch {} s", path, i, c);
                    }
                }
            }
        }
    }

    #[test]
    fn something_is_lit() {
        // The property above is not vacuous: a head-on light gives a
        // non-zero result on every lane.
        let prep = PbrLights::new(&[Light::directional(Vec3::Z, Color::WHITE)]);
        let mut g = PbrGroup::default();
        for i in 0..LANES {
            let m = MetallicRoughness {
                roughness: (i + 1) as f32 / 8.0,
                ..MetallicRoughness::default()
            };
            g.set(
                i,
                &m.sanitized(),
                Vec3::ZERO,
                Vec3::Z,
                Vec3::new(0.1, 0.0, 1.0).normalize(),
            );
        }
        for path in paths() {
            let out = prep.shade_group_on(path, &g);
            assert!(out.specular[0].iter().all(|&s| s > 0.0), "{path:?} {out:?}");
        }
    }
}
