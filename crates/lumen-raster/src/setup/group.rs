//! Back-face (or front-face) culling of eight indexed triangles at once,
//! before any per-triangle work: the common reject of a closed mesh, half of
//! whose triangles face away.

use super::*;

/// Triangles per group of [`culled_group`].
pub(crate) const GROUP: usize = 8;

/// Which of the eight triangles `t..t + 8` of `indices` (`3 t + 24 <=
/// indices.len()`) [`setup_fast`] would cull (bit `k`: triangle `t + k`),
/// decided exactly as it decides them: the vertices' indices in range (of
/// `pre`'s `n >= 1` entries), no vertex needing the clipper, non-finite or
/// not near the screen, not all three outside one plane, the facing decided
/// by the snapped area ([`facing_from_area`]: `|A| > E + M`) and culled by
/// `cull`. Every other triangle (bit 0) goes through [`setup_fast`] as
/// before, which decides it the same way; a set bit is only ever a triangle
/// it culls.
///
/// The vertices are loaded lane by lane; the area test runs in eight `f64`
/// lanes (vectorised in the AVX2 build), exact: near the screen a snapped
/// coordinate is at most `2.5 * 16384 * 256 < 2^24` in magnitude
/// ([`Target::MAX_SIDE`](crate::Target::MAX_SIDE) = 16384), so an edge
/// vector component is below `2^25`, each product of two below `2^50` and
/// the area below `2^51`, all exact in an f64, as is `E`.
#[inline(always)]
pub(crate) fn culled_group(
    vp: &Viewport,
    cull: CullMode,
    indices: &[u32],
    pre: &[PreVertex],
    t: usize,
) -> u32 {
    let n = pre.len();
    let Some(idx) = indices.get(3 * t..3 * t + 3 * GROUP) else {
        return 0;
    };
    if n == 0 || cull == CullMode::None || vp.snap_err <= 0 {
        return 0;
    }
    let mut code = [[0u32; GROUP]; 3];
    let mut x = [[0i32; GROUP]; 3];
    let mut y = [[0i32; GROUP]; 3];
    let mut bad = 0u32;
    for k in 0..GROUP {
        for j in 0..3 {
            let i = idx[3 * k + j] as usize;
            bad |= u32::from(i >= n) << k;
            let p = pre[if i < n { i } else { 0 }];
            code[j][k] = p.code;
            x[j][k] = p.fixed[0];
            y[j][k] = p.fixed[1];
        }
    }
    let d = vp.snap_err as f64;
    let margin = 8.0 * d * d + vp.det_margin as f64;
    let mut culled = 0u32;
    for k in 0..GROUP {
        let (c0, c1, c2) = (code[0][k], code[1][k], code[2][k]);
        let plain = (c0 | c1 | c2) & (NON_FINITE | NEEDS_CLIP | NOT_NEAR) == 0
            && c0 & c1 & c2 & OUT_VIEW == 0;
        // (Wrapping: lanes that are not plain may hold anything.)
        let ux = x[1][k].wrapping_sub(x[0][k]) as f64;
        let uy = y[1][k].wrapping_sub(y[0][k]) as f64;
        let vx = x[2][k].wrapping_sub(x[0][k]) as f64;
        let vy = y[2][k].wrapping_sub(y[0][k]) as f64;
        let area = ux * vy - uy * vx;
        let e = 2.0 * d * (ux.abs() + uy.abs() + vx.abs() + vy.abs()) + margin;
        // Front faces have negative PNG area.
        let away = match cull {
            CullMode::Back => area > 0.0,
            _ => area < 0.0,
        };
        culled |= u32::from(plain && area.abs() > e && away) << k;
    }
    culled & !bad
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A clip position: mostly near the screen, some beyond the guard band,
    /// behind the eye or not finite.
    fn clip() -> impl Strategy<Value = Vec4> {
        let near = (-1.3f32..1.3, -1.3f32..1.3, -1.2f32..1.2, 0.2f32..4.0)
            .prop_map(|(x, y, z, w)| Vec4::new(x * w, y * w, z * w, w));
        let wide = (-9.0f32..9.0, -9.0f32..9.0, -2.0f32..2.0, -1.0f32..3.0)
            .prop_map(|(x, y, z, w)| Vec4::new(x, y, z, w));
        let odd = prop::sample::select(vec![
            Vec4::new(f32::NAN, 0.0, 0.0, 1.0),
            Vec4::new(0.0, f32::INFINITY, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 0.0, 0.0),
            Vec4::new(1e30, 1e30, 0.0, 1e-3),
        ]);
        prop_oneof![8 => near, 2 => wide, 1 => odd]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// A triangle's bit is set exactly when `setup_fast` culls it (and
        /// its indices are in range), for both cull modes and on targets of
        /// several sizes: tiny (a few vertices share a pixel), ordinary and
        /// the largest.
        #[test]
        fn group_culls_what_setup_fast_culls(
            clips in prop::collection::vec(clip(), 1..40),
            idx in prop::collection::vec(0u32..44, 3 * GROUP..6 * GROUP),
            back in any::<bool>(),
            size in prop::sample::select(vec![(7u32, 5u32), (1920, 1080), (16384, 16384), (300, 16384)]),
        ) {
            let vp = Viewport::new(size.0, size.1);
            let pre: Vec<PreVertex> = clips.iter().map(|&c| PreVertex::new(&vp, c)).collect();
            let cull = if back { CullMode::Back } else { CullMode::Front };
            let n = pre.len();
            for t in 0..idx.len() / 3 + 1 - GROUP {
                let got = culled_group(&vp, cull, &idx, &pre, t);
                for k in 0..GROUP {
                    let tri = [idx[3 * (t + k)], idx[3 * (t + k) + 1], idx[3 * (t + k) + 2]];
                    let want = tri.iter().all(|&i| (i as usize) < n) && {
                        let p = tri.map(|i| pre[i as usize]);
                        let c = tri.map(|i| clips[i as usize]);
                        matches!(
                            setup_fast::<false>(&vp, cull, false, 0, tri, || c, p),
                            Fast::Done(Outcome::Culled)
                        )
                    };
                    prop_assert_eq!(got >> k & 1 == 1, want, "triangle {} of group {}", k, t);
                }
            }
        }
    }

    /// Groups past the end, empty vertex lists and no culling cull nothing.
    #[test]
    fn group_edges_cull_nothing() {
        let vp = Viewport::new(64, 64);
        let pre = vec![PreVertex::new(&vp, Vec4::new(0.0, 0.0, 0.0, 1.0)); 3];
        let idx = vec![0u32; 3 * GROUP];
        assert_eq!(culled_group(&vp, CullMode::Back, &idx, &pre, 1), 0);
        assert_eq!(culled_group(&vp, CullMode::Back, &idx, &[], 0), 0);
        assert_eq!(culled_group(&vp, CullMode::None, &idx, &pre, 0), 0);
    }

    /// Alternating front faces (counter-clockwise in GL) and back faces: the
    /// back ones culled with `Back`, the front ones with `Front`; an index
    /// out of range culls nothing.
    #[test]
    fn group_culls_back_or_front_faces() {
        let vp = Viewport::new(64, 64);
        let p = |x: f32, y: f32| PreVertex::new(&vp, Vec4::new(x, y, 0.0, 1.0));
        let pre = vec![p(-0.5, -0.5), p(0.5, -0.5), p(-0.5, 0.5)];
        let mut idx: Vec<u32> = (0..GROUP)
            .flat_map(|k| if k % 2 == 0 { [0, 1, 2] } else { [0, 2, 1] })
            .collect();
        assert_eq!(
            culled_group(&vp, CullMode::Back, &idx, &pre, 0),
            0b1010_1010
        );
        assert_eq!(
            culled_group(&vp, CullMode::Front, &idx, &pre, 0),
            0b0101_0101
        );
        idx[3 * 3 + 1] = 3;
        assert_eq!(
            culled_group(&vp, CullMode::Back, &idx, &pre, 0),
            0b1010_0010
        );
    }
}
