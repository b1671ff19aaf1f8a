//! Linear RGB colours, sRGB encoding and 8-bit quantisation.

use core::ops::{Add, AddAssign, Mul, MulAssign};
// Without std the float functions are libm's (in unit tests std is linked
// anyway, and its inherent methods take precedence).
#[cfg(not(any(feature = "std", test)))]
use crate::float::Float as _;

/// A linear RGB colour (or intensity) with `f32` channels.
///
/// The lecture writes a light's or surface's colour as the three-component
/// vector `I = (I_r, I_g, I_b)`. Channels are linear (not gamma-encoded) and
/// are not clamped: lighting sums may exceed 1 before the final clamp.
/// Products of two colours are per channel, as in `k_a L_a`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Color {
    /// Red channel.
    pub r: f32,
    /// Green channel.
    pub g: f32,
    /// Blue channel.
    pub b: f32,
}

impl Color {
    /// Black, `(0, 0, 0)`.
    pub const BLACK: Self = Self::new(0.0, 0.0, 0.0);
    /// White, `(1, 1, 1)`.
    pub const WHITE: Self = Self::new(1.0, 1.0, 1.0);

    /// A colour from its three channels.
    #[must_use]
    pub const fn new(r: f32, g: f32, b: f32) -> Self {
        Self { r, g, b }
    }

    /// The grey `(v, v, v)`.
    #[must_use]
    pub const fn splat(v: f32) -> Self {
        Self::new(v, v, v)
    }

    /// The channels as an array `[r, g, b]`.
    #[must_use]
    pub const fn to_array(self) -> [f32; 3] {
        [self.r, self.g, self.b]
    }

    /// A colour from an array `[r, g, b]`.
    #[must_use]
    pub const fn from_array(a: [f32; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }

    /// Each channel clamped to `[0, 1]`; NaN becomes 0.
    #[must_use]
    pub fn clamp01(self) -> Self {
        Self::new(clamp01(self.r), clamp01(self.g), clamp01(self.b))
    }

    /// Applies `f` to each channel.
    #[must_use]
    pub fn map(self, mut f: impl FnMut(f32) -> f32) -> Self {
        Self::new(f(self.r), f(self.g), f(self.b))
    }

    /// The largest channel.
    #[must_use]
    pub fn max_channel(self) -> f32 {
        self.r.max(self.g).max(self.b)
    }

    /// True when every channel is finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite()
    }

    /// Quantises each channel to 8 bits as OpenGL does:
    /// `round(clamp(v, 0, 1) * 255)`, computed as `floor(255 v + 0.5)`.
    /// NaN maps to 0. See [`quantize`].
    #[must_use]
    pub fn to_rgb8(self) -> [u8; 3] {
        [quantize(self.r), quantize(self.g), quantize(self.b)]
    }

    /// The colour of 8-bit linear values, `v / 255` per channel (no decoding).
    #[must_use]
    pub fn from_rgb8(c: [u8; 3]) -> Self {
        Self::new(
            f32::from(c[0]) / 255.0,
            f32::from(c[1]) / 255.0,
            f32::from(c[2]) / 255.0,
        )
    }

    /// Encodes linear channels with the sRGB transfer function and quantises
    /// to 8 bits (see [`linear_to_srgb`]).
    #[must_use]
    pub fn to_srgb8(self) -> [u8; 3] {
        self.map(linear_to_srgb).to_rgb8()
    }

    /// Decodes 8-bit sRGB-encoded values to linear (see [`srgb_to_linear`]).
    #[must_use]
    pub fn from_srgb8(c: [u8; 3]) -> Self {
        Self::from_rgb8(c).map(srgb_to_linear)
    }
}

/// Clamps `v` to `[0, 1]`; NaN becomes 0.
#[must_use]
#[inline]
pub fn clamp01(v: f32) -> f32 {
    // `max` returns the non-NaN operand, so NaN maps to 0 (`f32::clamp`
    // would keep NaN).
    #[allow(clippy::manual_clamp)]
    v.max(0.0).min(1.0)
}

/// Quantises one channel to 8 bits exactly as Mesa's llvmpipe converts a
/// float to unorm8: `y = 255 clamp(v, 0, 1)` in `f32`, rounded to the
/// nearest integer, ties to even (`cvtps2dq`; measured on Mesa 22.3: a
/// colour whose `f32` product is exactly 10.5 is stored as 10, not 11). NaN
/// maps to 0.
#[must_use]
#[inline]
pub fn quantize(v: f32) -> u8 {
    // `y` is in [0, 255]; adding 2^23 rounds it to an integer, ties to
    // even (the f32 addition's rounding), and subtracting it is exact.
    const BIG: f32 = 8_388_608.0;
    let y = clamp01(v) * 255.0;
    ((y + BIG) - BIG) as u8
}

/// The sRGB transfer function (IEC 61966-2-1) for one linear channel in
/// `[0, 1]`: `12.92 v` below 0.0031308, else `1.055 v^(1/2.4) - 0.055`.
/// Input is clamped to `[0, 1]` first.
#[must_use]
pub fn linear_to_srgb(v: f32) -> f32 {
    let v = clamp01(v);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer function for one encoded channel in `[0, 1]`:
/// `v / 12.92` up to 0.04045, else `((v + 0.055) / 1.055)^2.4`.
/// Input is clamped to `[0, 1]` first.
#[must_use]
pub fn srgb_to_linear(v: f32) -> f32 {
    let v = clamp01(v);
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

impl Add for Color {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.r + o.r, self.g + o.g, self.b + o.b)
    }
}

impl AddAssign for Color {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl Mul for Color {
    type Output = Self;
    /// Per-channel product, as in `k_a L_a`.
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self::new(self.r * o.r, self.g * o.g, self.b * o.b)
    }
}

impl MulAssign for Color {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl Mul<f32> for Color {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32) -> Self {
        Self::new(self.r * s, self.g * s, self.b * s)
    }
}

impl Mul<Color> for f32 {
    type Output = Color;
    #[inline]
    fn mul(self, c: Color) -> Color {
        c * self
    }
}

impl MulAssign<f32> for Color {
    #[inline]
    fn mul_assign(&mut self, s: f32) {
        *self = *self * s;
    }
}

impl From<[f32; 3]> for Color {
    fn from(a: [f32; 3]) -> Self {
        Self::from_array(a)
    }
}

impl From<Color> for [f32; 3] {
    fn from(c: Color) -> Self {
        c.to_array()
    }
}

impl From<glam::Vec3> for Color {
    fn from(v: glam::Vec3) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

impl From<Color> for glam::Vec3 {
    fn from(c: Color) -> Self {
        glam::Vec3::new(c.r, c.g, c.b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantize_matches_opengl_rounding() {
        assert_eq!(quantize(0.0), 0);
        assert_eq!(quantize(1.0), 255);
        assert_eq!(quantize(2.0), 255);
        assert_eq!(quantize(-1.0), 0);
        assert_eq!(quantize(f32::NAN), 0);
        assert_eq!(quantize(0.51 / 255.0), 1);
        assert_eq!(quantize(0.49 / 255.0), 0);
        // Read back from Mesa 22.3 (llvmpipe; the flat emission colour of a
        // triangle): floats whose f32 product with 255 is a tie, rounded to
        // even; `floor(255 v + 0.5)` gives one more for each.
        for (bits, mesa) in [
            (0x3b00_8080_u32, 0_u8),
            (0x3b00_8081, 0),
            (0x3c20_a0a1, 2),
            (0x3c90_9091, 4),
            (0x3cd0_d0d1, 6),
            (0x3d08_8889, 8),
            (0x3d28_a8a9, 10),
            // And ordinary values, read back the same way.
            (0x3f4e_14ac, 205),
            (0x3e92_548f, 73),
            (0x3d5c_e671, 14),
            (0x3d47_b62a, 12),
            (0x3f7f_ca02, 255),
            (0x3e70_2371, 60),
        ] {
            assert_eq!(quantize(f32::from_bits(bits)), mesa, "{bits:#x}");
        }
        for i in 0..=255u8 {
            assert_eq!(quantize(f32::from(i) / 255.0), i);
        }
    }

    #[test]
    fn srgb_round_trips_every_byte() {
        for i in 0..=255u8 {
            let c = Color::from_srgb8([i, i, i]);
            assert_eq!(c.to_srgb8(), [i, i, i]);
        }
        assert!((linear_to_srgb(0.5) - 0.735_357).abs() < 1e-5);
    }
}
