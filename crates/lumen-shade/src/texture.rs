//! Textures and their sampling: wrap modes, nearest and bilinear filtering.

use glam::{Vec2, Vec4};
use lumen_math::{Color, srgb_to_linear};

/// How texture coordinates outside `[0, 1]` are folded back (glTF sampler
/// wrap modes, as OpenGL's `GL_REPEAT`, `GL_MIRRORED_REPEAT`,
/// `GL_CLAMP_TO_EDGE`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Wrap {
    /// `u - floor(u)`: the texture tiles (glTF's default).
    #[default]
    Repeat,
    /// The texture tiles, every other copy mirrored.
    MirroredRepeat,
    /// Coordinates clamp to the edge texels.
    ClampToEdge,
}

/// How a texel value is reconstructed between texel centres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Filter {
    /// The nearest texel.
    Nearest,
    /// Bilinear interpolation of the four nearest texels (in linear colour).
    #[default]
    Linear,
}

/// A sampler: wrap modes per axis and a filter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Wrap mode along `u` (glTF `wrapS`).
    pub wrap_u: Wrap,
    /// Wrap mode along `v` (glTF `wrapT`).
    pub wrap_v: Wrap,
    /// Magnification and minification filter (no mipmaps).
    pub filter: Filter,
}

/// An RGBA texture with linear-colour `f32` texels, row 0 at `v = 0`
/// (glTF's and the image's top row).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    texels: Vec<Vec4>,
    /// How the texture is sampled.
    pub sampler: Sampler,
}

impl Texture {
    /// A texture from linear RGBA texels, row-major with row 0 first.
    /// `None` when the size is zero or `texels.len() != width * height`.
    #[must_use]
    pub fn new(width: u32, height: u32, texels: Vec<Vec4>, sampler: Sampler) -> Option<Self> {
        let n = (width as usize).checked_mul(height as usize)?;
        (n > 0 && texels.len() == n).then_some(Self {
            width,
            height,
            texels,
            sampler,
        })
    }

    /// A texture from 8-bit RGBA data; the colour channels are decoded from
    /// sRGB to linear when `srgb` (glTF base colour textures are sRGB),
    /// alpha is always linear. `None` when sizes disagree.
    #[must_use]
    pub fn from_rgba8(
        width: u32,
        height: u32,
        data: &[u8],
        srgb: bool,
        sampler: Sampler,
    ) -> Option<Self> {
        let n = (width as usize).checked_mul(height as usize)?;
        if data.len() != n.checked_mul(4)? {
            return None;
        }
        let mut lut = [0.0f32; 256];
        for (i, v) in lut.iter_mut().enumerate() {
            let x = i as f32 / 255.0;
            *v = if srgb { srgb_to_linear(x) } else { x };
        }
        let texels = data
            .chunks_exact(4)
            .map(|p| {
                Vec4::new(
                    lut[p[0] as usize],
                    lut[p[1] as usize],
                    lut[p[2] as usize],
                    f32::from(p[3]) / 255.0,
                )
            })
            .collect();
        Self::new(width, height, texels, sampler)
    }

    /// Width in texels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    fn texel(&self, x: i64, y: i64) -> Vec4 {
        let x = wrap_index(x, self.width, self.sampler.wrap_u);
        let y = wrap_index(y, self.height, self.sampler.wrap_v);
        self.texels[y * self.width as usize + x]
    }

    /// Samples the texture at `uv` (texel centres at `(i + 0.5) / width`).
    ///
    /// Nearest: the texel containing `uv`. Linear: the bilinear blend
    /// `(1-fx)(1-fy) t00 + fx (1-fy) t10 + (1-fx) fy t01 + fx fy t11` of the
    /// four texels around `uv * size - 0.5`. Non-finite coordinates sample
    /// texel (0, 0).
    #[must_use]
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        // Keep the coordinates in a range where i64 conversion is exact.
        let uv = uv.clamp(Vec2::splat(-1.0e6), Vec2::splat(1.0e6));
        let s = uv * Vec2::new(self.width as f32, self.height as f32);
        match self.sampler.filter {
            Filter::Nearest => self.texel(s.x.floor() as i64, s.y.floor() as i64),
            Filter::Linear => {
                let p = s - 0.5;
                let (x0, y0) = (p.x.floor(), p.y.floor());
                let (fx, fy) = (p.x - x0, p.y - y0);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let t00 = self.texel(x0, y0);
                let t10 = self.texel(x0 + 1, y0);
                let t01 = self.texel(x0, y0 + 1);
                let t11 = self.texel(x0 + 1, y0 + 1);
                t00.lerp(t10, fx).lerp(t01.lerp(t11, fx), fy)
            }
        }
    }

    /// The colour part of [`sample`](Self::sample).
    #[must_use]
    pub fn sample_color(&self, uv: Vec2) -> Color {
        let t = self.sample(uv);
        Color::new(t.x, t.y, t.z)
    }
}

pub(crate) fn wrap_index(i: i64, n: u32, wrap: Wrap) -> usize {
    let n = i64::from(n);
    let r = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
    };
    r as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(sampler: Sampler) -> Texture {
        // 2x2: black, white / white, black.
        let b = Vec4::new(0.0, 0.0, 0.0, 1.0);
        let w = Vec4::ONE;
        Texture::new(2, 2, vec![b, w, w, b], sampler).unwrap()
    }

    #[test]
    fn nearest_picks_the_containing_texel() {
        let t = checker(Sampler {
            filter: Filter::Nearest,
            ..Sampler::default()
        });
        assert_eq!(t.sample(Vec2::new(0.25, 0.25)).x, 0.0);
        assert_eq!(t.sample(Vec2::new(0.75, 0.25)).x, 1.0);
        // Repeat: 1.25 wraps to 0.25.
        assert_eq!(t.sample(Vec2::new(1.25, 0.25)).x, 0.0);
        assert_eq!(t.sample(Vec2::new(f32::NAN, 0.25)).x, 0.0);
    }

    #[test]
    fn linear_blends_between_texel_centres() {
        let t = checker(Sampler {
            wrap_u: Wrap::ClampToEdge,
            wrap_v: Wrap::ClampToEdge,
            filter: Filter::Linear,
        });
        // Midway between the centres of a black and a white texel.
        let v = t.sample(Vec2::new(0.5, 0.25)).x;
        assert!((v - 0.5).abs() < 1e-6);
        // Clamped at the edge: the edge texel itself.
        assert_eq!(t.sample(Vec2::new(0.0, 0.0)).x, 0.0);
    }

    #[test]
    fn wrap_modes_fold_indices() {
        assert_eq!(wrap_index(-1, 4, Wrap::Repeat), 3);
        assert_eq!(wrap_index(-1, 4, Wrap::MirroredRepeat), 0);
        assert_eq!(wrap_index(5, 4, Wrap::MirroredRepeat), 2);
        assert_eq!(wrap_index(9, 4, Wrap::ClampToEdge), 3);
    }

    #[test]
    fn srgb_texels_are_decoded() {
        let t = Texture::from_rgba8(1, 1, &[188, 188, 188, 255], true, Sampler::default()).unwrap();
        let c = t.sample(Vec2::splat(0.5));
        assert!((c.x - 0.502_886).abs() < 1e-3);
        assert!(Texture::from_rgba8(2, 2, &[0; 4], true, Sampler::default()).is_none());
    }
}
