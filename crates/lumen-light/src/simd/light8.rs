//! The per-light pieces of the eight-lane kernels (`shade_group` in
//! `simd.rs`): the halfway vector, the specular factor, one light's terms
//! added to the sum, a positional light's direction and attenuation (also
//! as Mesa's vertex program computes them) and the spot factor, each as the
//! scalar code computes it. Moved from `simd.rs` (over 800 lines).

#![allow(clippy::needless_range_loop)]

use super::*;

/// The halfway vector's fast path, exactly as [`lumen_math::halfway`] takes
/// it when `|l + v|^2` is in `[1e-30, 1e30]`; a false lane in the second
/// place needs the scalar code.
#[inline(always)]
pub(super) fn halfway8<S: Lanes>(l: V8<S>, v: V8<S>) -> (V8<S>, S::Mask) {
    let s = l.add(v);
    let l2 = s.dot(s);
    let ok = l2.within(1e-30, 1e30);
    (s.scale(S::splat(1.0) / l2.sqrt()), ok)
}

/// The halfway vector of a local viewer or a positional light, as the
/// scalar `light_accumulate` computes it: [`halfway8`] (with the lanes that
/// need the scalar code), or under llvmpipe's arithmetic (the vertex
/// program and GLSL) `normalize_dp3(l + v)` on every lane.
#[inline(always)]
pub(super) fn halfway8_for<S: Lanes>(
    prep: &PreparedLights,
    l: V8<S>,
    v: V8<S>,
) -> (V8<S>, Option<S::Mask>) {
    if prep.model.llvmpipe_arithmetic {
        let s = l.add(v);
        let rcp = S::splat(1.0) / s.dp3(s).sqrt();
        let h = V8::select(rcp.positive_finite(), s.scale(rcp), V8::splat(Vec3::ZERO));
        (h, None)
    } else {
        let (h, ok) = halfway8(l, v);
        (h, Some(ok))
    }
}

/// The specular factor per lane, as the scalar `specular_factor`. Where
/// no lane has `cos > 0` it is 0 on every lane (shininess 0 aside), without
/// evaluating the power: `pow(0, s) = 0` for `s > 0`.
#[inline(always)]
pub(super) fn specular8<S: Lanes>(prep: &PreparedLights, cos: S) -> S {
    let s = prep.shininess;
    if prep.model.shininess_zero_is_one && s == 0.0 {
        return S::splat(1.0);
    }
    let positive = cos.gt(0.0);
    if !S::any(positive) {
        return S::splat(0.0);
    }
    let power = |x: S| {
        if prep.model.llvmpipe_arithmetic {
            x.pow_llvmpipe_nonneg(s)
        } else {
            x.pow_nonneg(s)
        }
    };
    if prep.model.shininess_zero_is_one {
        power(cos.max0())
    } else {
        S::select(positive, power(cos), S::splat(0.0))
    }
}

/// One light added to `acc` given `n . l`, the specular cosine and the
/// attenuation times spot: the tail of the scalar `light_accumulate`,
/// with the specular factor computed on every lane and selected.
#[inline(always)]
pub(super) fn combine8<S: Lanes>(
    prep: &PreparedLights,
    pl: &PreparedLight,
    nl: S,
    cos: S,
    att: S,
    acc: [S; 3],
) -> [S; 3] {
    let model = &prep.model;
    let m = nl.max0();
    let needs_lit = model.specular_needs_lit;
    let lit = nl.gt(0.0);
    if pl.vertex_program {
        // `((acc + att a) + (att m) d) + (att s) sp`, as the scalar code.
        let sf = if pl.has_specular && (!needs_lit || S::any(lit)) {
            let f = specular8(prep, cos);
            if needs_lit {
                S::select(lit, f, S::splat(0.0))
            } else {
                f
            }
        } else {
            S::splat(0.0)
        };
        let (am, asf) = (att * m, att * sf);
        let a = [pl.ambient.r, pl.ambient.g, pl.ambient.b];
        let d = [pl.diffuse.r, pl.diffuse.g, pl.diffuse.b];
        let k = [pl.specular.r, pl.specular.g, pl.specular.b];
        let mut out = acc;
        for ch in 0..3 {
            out[ch] = if model.ambient_attenuated {
                out[ch] + S::splat(a[ch]) * att
            } else {
                out[ch] + S::splat(a[ch])
            };
            out[ch] = out[ch] + S::splat(d[ch]) * am;
            if pl.has_specular {
                out[ch] = out[ch] + S::splat(k[ch]) * asf;
            }
        }
        return out;
    }
    let diffuse = [
        S::splat(pl.diffuse.r) * m,
        S::splat(pl.diffuse.g) * m,
        S::splat(pl.diffuse.b) * m,
    ];
    let ambient = [
        S::splat(pl.ambient.r),
        S::splat(pl.ambient.g),
        S::splat(pl.ambient.b),
    ];
    // Unlit lanes select 0 whatever the factor is: skip the power when no
    // lane needs it. (No closures or array `map` here: the AVX2 copy must
    // inline every lane operation.)
    let specular = if pl.has_specular && (!needs_lit || S::any(lit)) {
        let sf = specular8(prep, cos);
        let k = pl.specular;
        let zero = S::splat(0.0);
        if k.r.to_bits() == k.g.to_bits() && k.g.to_bits() == k.b.to_bits() {
            // A grey product: the three channels are the same bits.
            let mut t = S::splat(k.r) * sf;
            if needs_lit {
                t = S::select(lit, t, zero);
            }
            [t, t, t]
        } else {
            let mut spec = [S::splat(k.r) * sf, S::splat(k.g) * sf, S::splat(k.b) * sf];
            if needs_lit {
                spec = [
                    S::select(lit, spec[0], zero),
                    S::select(lit, spec[1], zero),
                    S::select(lit, spec[2], zero),
                ];
            }
            spec
        }
    } else {
        [S::splat(0.0); 3]
    };
    if model.ambient_attenuated {
        [
            acc[0] + att * (ambient[0] + diffuse[0] + specular[0]),
            acc[1] + att * (ambient[1] + diffuse[1] + specular[1]),
            acc[2] + att * (ambient[2] + diffuse[2] + specular[2]),
        ]
    } else {
        [
            acc[0] + (ambient[0] + att * (diffuse[0] + specular[0])),
            acc[1] + (ambient[1] + att * (diffuse[1] + specular[1])),
            acc[2] + (ambient[2] + att * (diffuse[2] + specular[2])),
        ]
    }
}

/// `l` and the distance attenuation of a positional light, as
/// [`PreparedLight::direction_and_attenuation`].
#[inline(always)]
pub(super) fn positional8<S: Lanes>(pl: &PreparedLight, p: V8<S>) -> (V8<S>, S) {
    let d = V8::splat(pl.position).sub(p);
    if pl.vertex_program {
        return vertex_program8(pl, d);
    }
    let dist = d.dp3(d).sqrt();
    let l = V8::select(dist.gt(0.0), d.div(dist), V8::splat(Vec3::ZERO));
    let mut att = if pl.has_attenuation {
        let a = pl.attenuation;
        let den =
            S::splat(a.constant) + S::splat(a.linear) * dist + S::splat(a.quadratic) * dist * dist;
        S::select(den.gt(0.0), S::splat(1.0) / den, S::splat(0.0))
    } else {
        S::splat(1.0)
    };
    if pl.inv_range > 0.0 {
        let q = dist * S::splat(pl.inv_range);
        let q2 = q * q;
        att = att * (S::splat(1.0) - q2 * q2).clamp01();
    }
    (l, att)
}

/// `l` and the distance attenuation as Mesa's vertex program computes
/// them, as the scalar `PreparedLight::vertex_program_direction`.
#[inline(always)]
pub(super) fn vertex_program8<S: Lanes>(pl: &PreparedLight, d: V8<S>) -> (V8<S>, S) {
    let one = S::splat(1.0);
    let dd = d.dp3(d);
    let inv = dd.sqrt();
    let r = one / inv;
    let finite = r.within(0.0, f32::MAX);
    let l = V8::select(finite, d.scale(r), V8::splat(Vec3::ZERO));
    let mut att = if pl.has_attenuation {
        let a = pl.attenuation;
        let den = S::splat(a.constant) * (r * inv)
            + (S::splat(a.linear) * inv + S::splat(a.quadratic) * dd);
        let att = S::select(den.gt(0.0), one / den, S::splat(0.0));
        S::select(finite, att, S::splat(0.0))
    } else {
        one
    };
    if pl.inv_range > 0.0 {
        let q = inv * S::splat(pl.inv_range);
        let q2 = q * q;
        att = att * (one - q2 * q2).clamp01();
    }
    (l, att)
}

/// The spot factor per lane, as [`PreparedSpot::factor`].
#[inline(always)]
pub(super) fn spot8<S: Lanes>(spot: &PreparedSpot, l: V8<S>) -> S {
    match *spot {
        PreparedSpot::None => S::splat(1.0),
        PreparedSpot::Cutoff {
            direction,
            cos_cutoff,
            exponent,
            llvmpipe_pow,
            ..
        } => {
            let sd = l.neg().dp3(V8::splat(direction));
            let inside = sd.gt(cos_cutoff);
            if S::any(inside) {
                // `sd > cos_cutoff >= 0` on the lanes kept.
                let p = if llvmpipe_pow {
                    sd.pow_llvmpipe_nonneg(exponent)
                } else {
                    sd.pow_nonneg(exponent)
                };
                S::select(inside, p, S::splat(0.0))
            } else {
                S::splat(0.0)
            }
        }
        PreparedSpot::Cone {
            direction,
            scale,
            offset,
        } => {
            let cd = l.neg().dot(V8::splat(direction));
            let t = (cd * S::splat(scale) + S::splat(offset)).clamp01();
            t * t
        }
    }
}
