//! Tests of the band rasterizer's lane helpers.

use super::*;

/// The vectorisable quantiser equals `quantize` on the edge cases and on
/// a sweep of bit patterns across all of f32 (every sign, NaNs,
/// infinities, denormals, and dense in [0, 1]).
#[test]
fn quantize_lane_is_quantize() {
    let edges = [
        f32::NAN,
        -f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        -0.0,
        0.0,
        1.0,
        -1.0,
        0.5 / 255.0,
        1.5 / 255.0,
        254.5 / 255.0,
        f32::MIN_POSITIVE,
        f32::MAX,
    ];
    for v in edges {
        assert_eq!(quantize_lane(v), quantize(v) as u32, "{v}");
    }
    for bits in (0..=u32::MAX).step_by(997) {
        let v = f32::from_bits(bits);
        assert_eq!(quantize_lane(v), quantize(v) as u32, "{bits:#x}");
    }
    for k in 0..=2_000_000u32 {
        let v = k as f32 / 2_000_000.0;
        assert_eq!(quantize_lane(v), quantize(v) as u32, "{v}");
        // Values within an ulp of the rounding points.
        let t = (k % 256) as f32 + 0.5;
        for u in [t / 255.0, f32::from_bits((t / 255.0).to_bits() + 1)] {
            assert_eq!(quantize_lane(u), quantize(u) as u32, "{u}");
        }
    }
}

#[test]
fn clamp_depth_is_f32_clamp() {
    for v in [
        -1.0f32,
        -0.0,
        0.0,
        0.25,
        1.0,
        2.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ] {
        let c = v.clamp(0.0, 1.0);
        assert_eq!(clamp_depth(v).to_bits(), quantize_depth(c).to_bits());
        // 0, -0 and 1 are 24-bit depths already.
        if c == 0.0 || c == 1.0 {
            assert_eq!(clamp_depth(v).to_bits(), c.to_bits());
        }
    }
    assert!(clamp_depth(f32::NAN).is_nan());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2048))]

    /// The AVX2 row coverage of a block is the portable one's, bit for
    /// bit, for any edge values and steps (wrapping included), column
    /// count and row count.
    #[test]
    fn block_cover_avx2_is_block_cover(
        start in proptest::array::uniform3(proptest::prelude::any::<i32>()),
        step_x in proptest::array::uniform3(-(1i32 << 29)..(1i32 << 29)),
        step_y in proptest::array::uniform3(-(1i32 << 29)..(1i32 << 29)),
        last_col in 0u32..8,
        rows in 1u32..=8,
    ) {
        let portable = block_cover(start, step_x, step_y, i64::from(last_col), rows);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected just above.
            #[allow(unsafe_code)]
            let simd = unsafe {
                crate::kernels::block_cover_avx2(start, step_x, step_y, last_col, rows)
            };
            proptest::prop_assert_eq!(simd, portable);
        }
        // Rows past `rows` and lanes past `last_col` are never set.
        let lanes = (1u64 << (last_col + 1)) - 1;
        for y in 0..8 {
            let row = (portable >> (8 * y)) & 0xFF;
            proptest::prop_assert_eq!(row & !lanes, 0);
            if y >= rows {
                proptest::prop_assert_eq!(row, 0);
            }
        }
    }
}
