//! Camera exposure and tone mapping: from scene radiance to display values
//! in `[0, 1]`, applied before the sRGB encoding.

use glam::{Mat3, Vec3};
use lumen_math::clamp01;

/// The tone mapping operator.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ToneMap {
    /// None: values are clamped to `[0, 1]` (OpenGL's behaviour; the
    /// default for scene files and the OpenGL preset).
    #[default]
    None,
    /// Khronos PBR Neutral (the glTF default in lumen): colours below
    /// `0.76` pass unchanged (after a small toe), the peak is compressed
    /// towards 1 and desaturated. See [`pbr_neutral`].
    PbrNeutral,
    /// ACES filmic, Stephen Hill's fit of the RRT and ODT, with the
    /// `1 / 0.6` exposure boost that three.js and the glTF Sample Viewer
    /// apply. See [`aces_filmic`].
    Aces,
}

/// Exposure and tone mapping.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Exposure {
    /// Exposure value: colours are multiplied by `2^ev` first (0: none).
    pub ev: f32,
    /// The operator applied after the exposure.
    pub tonemap: ToneMap,
}

impl Exposure {
    /// `tonemap(2^ev c)`, clamped to `[0, 1]` (NaN becomes 0).
    #[must_use]
    #[inline]
    pub fn apply(&self, c: Vec3) -> Vec3 {
        let c = if self.ev == 0.0 {
            c
        } else {
            c * self.ev.exp2()
        };
        let c = c.max(Vec3::ZERO);
        let t = match self.tonemap {
            ToneMap::None => c,
            ToneMap::PbrNeutral => pbr_neutral(c),
            ToneMap::Aces => aces_filmic(c),
        };
        Vec3::new(clamp01(t.x), clamp01(t.y), clamp01(t.z))
    }
}

/// Khronos PBR Neutral (Khronos 3D Commerce, 2024):
///
/// ```text
/// x = min(r, g, b);  offset = x < 0.08 ? x - 6.25 x^2 : 0.04;  c -= offset
/// peak = max(r, g, b);  if peak < 0.76 return c
/// d = 0.24;  newPeak = 1 - d^2 / (peak + d - 0.76)
/// c *= newPeak / peak
/// g = 1 - 1 / (0.15 (peak - newPeak) + 1)
/// return mix(c, (newPeak, newPeak, newPeak), g)
/// ```
#[must_use]
pub fn pbr_neutral(c: Vec3) -> Vec3 {
    const START: f32 = 0.8 - 0.04;
    const DESAT: f32 = 0.15;
    let x = c.min_element();
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = c - offset;
    let peak = c.max_element();
    if peak < START {
        return c;
    }
    let d = 1.0 - START;
    let new_peak = 1.0 - d * d / (peak + d - START);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESAT * (peak - new_peak) + 1.0);
    c.lerp(Vec3::splat(new_peak), g)
}

/// ACES filmic tone mapping, Stephen Hill's fit (as three.js's
/// `ACESFilmicToneMapping` and the glTF Sample Viewer's "ACES Hill exposure
/// boost"):
///
/// ```text
/// c = c / 0.6
/// c = M_in c
/// c = (c (c + 0.0245786) - 0.000090537) / (c (0.983729 c + 0.4329510) + 0.238081)
/// c = M_out c
/// ```
///
/// with `M_in` rows `(0.59719, 0.35458, 0.04823)`, `(0.07600, 0.90834,
/// 0.01566)`, `(0.02840, 0.13383, 0.83777)` and `M_out` rows `(1.60475,
/// -0.53108, -0.07367)`, `(-0.10208, 1.10813, -0.00605)`, `(-0.00327,
/// -0.07276, 1.07602)`.
#[must_use]
pub fn aces_filmic(c: Vec3) -> Vec3 {
    let m_in = Mat3::from_cols(
        Vec3::new(0.59719, 0.07600, 0.02840),
        Vec3::new(0.35458, 0.90834, 0.13383),
        Vec3::new(0.04823, 0.01566, 0.83777),
    );
    let m_out = Mat3::from_cols(
        Vec3::new(1.60475, -0.10208, -0.00327),
        Vec3::new(-0.53108, 1.10813, -0.07276),
        Vec3::new(-0.07367, -0.00605, 1.07602),
    );
    let v = m_in * (c / 0.6);
    let a = v * (v + 0.024_578_6) - 0.000_090_537;
    let b = v * (0.983_729 * v + 0.432_951) + 0.238_081;
    m_out * (a / b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neutral_keeps_mid_tones_and_compresses_highlights() {
        // A mid grey above the toe only loses the 0.04 offset.
        let g = pbr_neutral(Vec3::splat(0.5));
        assert!((g.x - 0.46).abs() < 1e-6);
        // Very bright goes towards 1, never above.
        let w = pbr_neutral(Vec3::splat(100.0));
        assert!(w.x > 0.99 && w.x <= 1.0);
        let e = Exposure {
            ev: 1.0,
            tonemap: ToneMap::None,
        };
        assert_eq!(
            e.apply(Vec3::new(0.25, 2.0, f32::NAN)),
            Vec3::new(0.5, 1.0, 0.0)
        );
    }

    #[test]
    fn aces_is_monotonic_and_bounded() {
        let mut prev = -1.0;
        for i in 0..200 {
            let v = aces_filmic(Vec3::splat(i as f32 * 0.1)).x;
            assert!(v >= prev && v <= 1.05, "{i} {v}");
            prev = v;
        }
        // Black stays (nearly) black.
        assert!(aces_filmic(Vec3::ZERO).x.abs() < 1e-3);
    }
}
