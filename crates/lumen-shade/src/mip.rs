//! 8-bit textures with mipmaps and trilinear filtering, for the
//! metallic-roughness path: each image stored once, compactly (RGBA8, as
//! glTF's PNG and JPEG images are), its mip chain built at load time, and
//! decoded (sRGB or linear) when sampled.
//!
//! Hand-written rather than taken from a crate: sampling is the inner loop
//! of the fragment shader and must follow glTF's (OpenGL's) sampler
//! semantics exactly (wrap modes per axis, `magFilter`, `minFilter` with its
//! mipmap mode); the image crates decode and resize but do not sample.

use glam::{Vec2, Vec4};
use lumen_math::srgb_to_linear;

use crate::texture::wrap_index;
use crate::{Filter, Wrap};

/// The largest image accepted, in texels (its width times height): 64
/// megatexels, 256 MiB of RGBA8 plus a third for the mip chain. Checked
/// before anything is allocated.
pub const MAX_TEXELS: u64 = 1 << 26;

/// One RGBA8 image and its mip chain (level 0 the image, each next level
/// half the size, rounded down, at least 1, down to 1 x 1).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MipImage {
    levels: Vec<Level>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
struct Level {
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

/// Why an image was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ImageError {
    /// Zero width or height.
    #[error("the image is empty ({0}x{1})")]
    Empty(u32, u32),
    /// More than [`MAX_TEXELS`].
    #[error("the image is {0}x{1} texels, more than the {MAX_TEXELS} accepted")]
    TooLarge(u32, u32),
    /// The data is not `4 width height` bytes.
    #[error("the image data has {found} bytes, expected {expected}")]
    Size {
        /// Expected bytes.
        expected: u64,
        /// Bytes given.
        found: u64,
    },
}

/// Checks an image's size before it is decoded or allocated: refused when
/// empty or larger than [`MAX_TEXELS`].
///
/// # Errors
/// [`ImageError::Empty`], [`ImageError::TooLarge`].
pub fn check_size(width: u32, height: u32) -> Result<(), ImageError> {
    if width == 0 || height == 0 {
        return Err(ImageError::Empty(width, height));
    }
    if u64::from(width) * u64::from(height) > MAX_TEXELS {
        return Err(ImageError::TooLarge(width, height));
    }
    Ok(())
}

impl MipImage {
    /// An image from RGBA8 texels (row 0 first, glTF's `v = 0`), with its
    /// mip chain: each texel of level `k + 1` is the mean of the 2 x 2
    /// texels of level `k` it covers (rounded; the last row or column of an
    /// odd size is folded into its neighbour), computed on the stored 8-bit
    /// values.
    ///
    /// # Errors
    /// A size refused by [`check_size`], or data of the wrong length.
    pub fn new(width: u32, height: u32, rgba: Vec<u8>) -> Result<Self, ImageError> {
        check_size(width, height)?;
        let expected = u64::from(width) * u64::from(height) * 4;
        if rgba.len() as u64 != expected {
            return Err(ImageError::Size {
                expected,
                found: rgba.len() as u64,
            });
        }
        let mut levels = vec![Level {
            width,
            height,
            rgba,
        }];
        while let Some(last) = levels.last() {
            if last.width == 1 && last.height == 1 {
                break;
            }
            let next = downsample(last);
            levels.push(next);
        }
        Ok(Self { levels })
    }

    /// Width of level 0.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    /// Height of level 0.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// The number of mip levels.
    #[must_use]
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// Bytes held by all levels.
    #[must_use]
    pub fn bytes(&self) -> usize {
        self.levels.iter().map(|l| l.rgba.len()).sum()
    }
}

fn downsample(l: &Level) -> Level {
    let (w, h) = ((l.width / 2).max(1), (l.height / 2).max(1));
    let mut rgba = Vec::with_capacity(w as usize * h as usize * 4);
    let at = |x: u32, y: u32, c: usize| -> u32 {
        let x = x.min(l.width - 1);
        let y = y.min(l.height - 1);
        u32::from(l.rgba[(y as usize * l.width as usize + x as usize) * 4 + c])
    };
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let (x0, y0) = (2 * x, 2 * y);
                let s =
                    at(x0, y0, c) + at(x0 + 1, y0, c) + at(x0, y0 + 1, c) + at(x0 + 1, y0 + 1, c);
                rgba.push(((s + 2) / 4) as u8);
            }
        }
    }
    Level {
        width: w,
        height: h,
        rgba,
    }
}

/// A glTF sampler: wrap modes, the magnification filter, and the
/// minification filter with its mipmap mode (`None`: no mipmaps, as
/// `NEAREST`/`LINEAR` minification; `Some(f)`: `*_MIPMAP_NEAREST` or
/// `*_MIPMAP_LINEAR`). The default (a sampler the file leaves unset) is
/// repeat, linear, and trilinear minification (`LINEAR_MIPMAP_LINEAR`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MipSampler {
    /// Wrap mode along `u` (`wrapS`).
    pub wrap_u: Wrap,
    /// Wrap mode along `v` (`wrapT`).
    pub wrap_v: Wrap,
    /// `magFilter`.
    pub mag: Filter,
    /// `minFilter`'s texel filter.
    pub min: Filter,
    /// `minFilter`'s filter between mip levels, if it uses mipmaps.
    pub mip: Option<Filter>,
}

impl Default for MipSampler {
    fn default() -> Self {
        Self {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            mag: Filter::Linear,
            min: Filter::Linear,
            mip: Some(Filter::Linear),
        }
    }
}

/// The decoding table of 8-bit values: `v / 255`, or the sRGB transfer
/// function's inverse.
#[derive(Clone, Debug)]
pub struct Decode {
    lut: [f32; 256],
}

impl Decode {
    /// Linear values `v / 255`.
    #[must_use]
    pub fn linear() -> Self {
        Self {
            lut: std::array::from_fn(|i| i as f32 / 255.0),
        }
    }

    /// sRGB-encoded values (base colour and emissive textures).
    #[must_use]
    pub fn srgb() -> Self {
        Self {
            lut: std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)),
        }
    }
}

impl MipImage {
    fn texel(&self, level: usize, x: i64, y: i64, s: &MipSampler, d: &Decode) -> Vec4 {
        let l = &self.levels[level];
        let x = wrap_index(x, l.width, s.wrap_u);
        let y = wrap_index(y, l.height, s.wrap_v);
        let o = (y * l.width as usize + x) * 4;
        let p = &l.rgba[o..o + 4];
        Vec4::new(
            d.lut[p[0] as usize],
            d.lut[p[1] as usize],
            d.lut[p[2] as usize],
            f32::from(p[3]) / 255.0,
        )
    }

    /// One level, nearest or bilinear (texel centres at `(i + 0.5) / size`;
    /// bilinear blends the four texels around `uv size - 0.5` with weights
    /// `(1 - fx)(1 - fy)`, `fx (1 - fy)`, `(1 - fx) fy`, `fx fy`).
    fn sample_level(&self, level: usize, uv: Vec2, f: Filter, s: &MipSampler, d: &Decode) -> Vec4 {
        let l = &self.levels[level];
        let p = uv * Vec2::new(l.width as f32, l.height as f32);
        match f {
            Filter::Nearest => self.texel(level, p.x.floor() as i64, p.y.floor() as i64, s, d),
            Filter::Linear => {
                let p = p - 0.5;
                let (x0, y0) = (p.x.floor(), p.y.floor());
                let (fx, fy) = (p.x - x0, p.y - y0);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let t00 = self.texel(level, x0, y0, s, d);
                let t10 = self.texel(level, x0 + 1, y0, s, d);
                let t01 = self.texel(level, x0, y0 + 1, s, d);
                let t11 = self.texel(level, x0 + 1, y0 + 1, s, d);
                t00.lerp(t10, fx).lerp(t01.lerp(t11, fx), fy)
            }
        }
    }

    /// Samples at `uv` with level of detail `lod` (`log2` of the texels of
    /// level 0 per pixel), as OpenGL: `lod <= 0` magnifies with `mag`;
    /// otherwise `min` on level 0 without mipmaps, on the nearest level
    /// `round(lod)` (`*_MIPMAP_NEAREST`), or blended between levels
    /// `floor(lod)` and `floor(lod) + 1` by `fract(lod)` (`*_MIPMAP_LINEAR`,
    /// trilinear with `min = LINEAR`), the level clamped to the chain.
    /// Non-finite coordinates sample `(0, 0)`; a non-finite `lod` is 0.
    #[must_use]
    pub fn sample(&self, uv: Vec2, lod: f32, s: &MipSampler, d: &Decode) -> Vec4 {
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        let uv = uv.clamp(Vec2::splat(-1.0e6), Vec2::splat(1.0e6));
        let lod = if lod.is_finite() { lod } else { 0.0 };
        if lod <= 0.0 {
            return self.sample_level(0, uv, s.mag, s, d);
        }
        let top = (self.levels.len() - 1) as f32;
        match s.mip {
            None => self.sample_level(0, uv, s.min, s, d),
            Some(Filter::Nearest) => {
                let k = (lod + 0.5).floor().min(top) as usize;
                self.sample_level(k, uv, s.min, s, d)
            }
            Some(Filter::Linear) => {
                let lod = lod.min(top);
                let k = lod.floor();
                let t = lod - k;
                let k = k as usize;
                let a = self.sample_level(k, uv, s.min, s, d);
                if t == 0.0 || k + 1 >= self.levels.len() {
                    return a;
                }
                a.lerp(self.sample_level(k + 1, uv, s.min, s, d), t)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_of_a_checker_is_grey() {
        // 4 x 2 checker of black and white: level 1 is 2 x 1, level 2 1 x 1.
        let mut rgba = Vec::new();
        for y in 0..2 {
            for x in 0..4 {
                let v = if (x + y) % 2 == 0 { 0 } else { 255 };
                rgba.extend_from_slice(&[v, v, v, 255]);
            }
        }
        let m = MipImage::new(4, 2, rgba).unwrap();
        assert_eq!(m.level_count(), 3);
        assert_eq!(m.bytes(), 32 + 8 + 4);
        let s = MipSampler::default();
        let d = Decode::linear();
        // Magnified: a black texel centre.
        assert_eq!(m.sample(Vec2::new(0.125, 0.25), 0.0, &s, &d).x, 0.0);
        // Minified by 2: grey (128 / 255) everywhere.
        let g = m.sample(Vec2::new(0.3, 0.7), 1.0, &s, &d).x;
        assert!((g - 128.0 / 255.0).abs() < 1e-6, "{g}");
        // Half way between level 0 (black at a centre) and level 1 (grey).
        let h = m.sample(Vec2::new(0.125, 0.25), 0.5, &s, &d).x;
        assert!((h - 64.0 / 255.0).abs() < 1e-3, "{h}");
    }

    #[test]
    fn sizes_are_checked_before_allocation() {
        assert_eq!(check_size(0, 5), Err(ImageError::Empty(0, 5)));
        assert!(matches!(
            check_size(1 << 20, 1 << 20),
            Err(ImageError::TooLarge(..))
        ));
        assert!(MipImage::new(2, 2, vec![0; 15]).is_err());
    }
}
