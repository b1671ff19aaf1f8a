//! The render target: an RGBA8 colour buffer and an f32 depth buffer, row 0 at the top.

use std::fmt;

/// Why a [`Target`] could not be created.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RasterError {
    /// A side is zero or larger than [`Target::MAX_SIDE`].
    BadSize {
        /// The requested width in pixels.
        width: u32,
        /// The requested height in pixels.
        height: u32,
    },
    /// The buffers could not be allocated.
    OutOfMemory {
        /// The number of bytes that were requested.
        bytes: usize,
    },
}

impl fmt::Display for RasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RasterError::BadSize { width, height } => write!(
                f,
                "bad target size {width}x{height}: each side must be in 1..={}",
                Target::MAX_SIDE
            ),
            RasterError::OutOfMemory { bytes } => {
                write!(f, "could not allocate {bytes} bytes for the target")
            }
        }
    }
}

impl std::error::Error for RasterError {}

/// A framebuffer: `width x height` pixels of RGBA8 colour and f32 depth.
///
/// Both buffers are row-major with **row 0 at the top** of the image (PNG
/// order): pixel `(x, y)` is at index `y * width + x`, and its centre is at
/// PNG window coordinates `(x + 0.5, y + 0.5)`. OpenGL's window row (y up) is
/// `height - 1 - y`. The colour bytes are `[r, g, b, a]` per pixel, so
/// [`Target::color_bytes`] is exactly the layout of `image::RgbaImage::from_raw`.
/// Depth values are in `[0, 1]` (OpenGL's default depth range), 1 = far.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    width: u32,
    height: u32,
    color: Vec<[u8; 4]>,
    depth: Vec<f32>,
}

impl Target {
    /// The largest accepted width or height, in pixels.
    pub const MAX_SIDE: u32 = 16384;

    /// A target cleared to transparent black (`[0, 0, 0, 0]`) and depth 1.
    ///
    /// Fails with [`RasterError::BadSize`] when a side is 0 or larger than
    /// [`Target::MAX_SIDE`] (checked before allocating), and with
    /// [`RasterError::OutOfMemory`] when the allocation fails.
    pub fn new(width: u32, height: u32) -> Result<Self, RasterError> {
        if width == 0 || height == 0 || width > Self::MAX_SIDE || height > Self::MAX_SIDE {
            return Err(RasterError::BadSize { width, height });
        }
        let n = width as usize * height as usize;
        let bytes = n * 8;
        let mut color = Vec::new();
        let mut depth = Vec::new();
        color
            .try_reserve_exact(n)
            .map_err(|_| RasterError::OutOfMemory { bytes })?;
        depth
            .try_reserve_exact(n)
            .map_err(|_| RasterError::OutOfMemory { bytes })?;
        color.resize(n, [0; 4]);
        depth.resize(n, 1.0);
        Ok(Self {
            width,
            height,
            color,
            depth,
        })
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Fills the colour buffer with `rgba` and the depth buffer with `depth`
    /// (clamped to `[0, 1]`; NaN clears to 1, the far plane).
    pub fn clear(&mut self, rgba: [u8; 4], depth: f32) {
        self.clear_color(rgba);
        self.clear_depth(depth);
    }

    /// Fills the colour buffer with `rgba`.
    pub fn clear_color(&mut self, rgba: [u8; 4]) {
        self.color.fill(rgba);
    }

    /// Fills the depth buffer with `depth` clamped to `[0, 1]` (NaN gives 1).
    pub fn clear_depth(&mut self, depth: f32) {
        self.depth.fill(Self::clear_depth_value(depth));
    }

    /// The value [`Target::clear_depth`] writes: `depth` clamped to
    /// `[0, 1]`, 1 for NaN, quantised to the 24-bit depth buffer as a
    /// fragment's depth is (`depth::quantize_depth`, as `glClearDepth`).
    pub(crate) fn clear_depth_value(depth: f32) -> f32 {
        if depth.is_nan() {
            1.0
        } else {
            crate::depth::quantize_depth(depth.clamp(0.0, 1.0))
        }
    }

    /// The colour of pixel `(x, y)` (row 0 at the top), or `None` outside.
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        self.index(x, y).map(|i| self.color[i])
    }

    /// The depth of pixel `(x, y)` (row 0 at the top), or `None` outside.
    #[must_use]
    pub fn depth_at(&self, x: u32, y: u32) -> Option<f32> {
        self.index(x, y).map(|i| self.depth[i])
    }

    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height).then(|| y as usize * self.width as usize + x as usize)
    }

    /// The colour buffer, one `[r, g, b, a]` per pixel, row 0 at the top.
    #[must_use]
    pub fn color(&self) -> &[[u8; 4]] {
        &self.color
    }

    /// The colour buffer, mutable.
    pub fn color_mut(&mut self) -> &mut [[u8; 4]] {
        &mut self.color
    }

    /// The depth buffer, row 0 at the top.
    #[must_use]
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// The depth buffer, mutable. Values outside `[0, 1]` written here are
    /// compared as they are.
    pub fn depth_mut(&mut self) -> &mut [f32] {
        &mut self.depth
    }

    /// The colour buffer as bytes `r, g, b, a, r, ...`, row 0 at the top: the
    /// layout `image::RgbaImage::from_raw(width, height, bytes.to_vec())` takes.
    #[must_use]
    pub fn color_bytes(&self) -> &[u8] {
        self.color.as_flattened()
    }

    /// Consumes the target and returns its colour bytes (a copy of
    /// [`Target::color_bytes`]), for `image::RgbaImage::from_raw`.
    #[must_use]
    pub fn into_color_bytes(self) -> Vec<u8> {
        self.color.as_flattened().to_vec()
    }

    /// Both buffers at once, mutable (for the renderer's disjoint band split).
    pub(crate) fn buffers_mut(&mut self) -> (&mut [[u8; 4]], &mut [f32]) {
        (&mut self.color, &mut self.depth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_bad_sizes_before_allocating() {
        assert_eq!(
            Target::new(0, 4),
            Err(RasterError::BadSize {
                width: 0,
                height: 4
            })
        );
        assert!(Target::new(4, 0).is_err());
        assert!(Target::new(Target::MAX_SIDE + 1, 1).is_err());
        assert!(Target::new(1, u32::MAX).is_err());
        assert!(Target::new(Target::MAX_SIDE, 1).is_ok());
        let e = Target::new(0, 0).unwrap_err().to_string();
        assert!(e.contains("0x0"), "{e}");
    }

    #[test]
    fn row_zero_is_the_top_and_bytes_are_rgba() {
        let mut t = Target::new(3, 2).unwrap();
        assert_eq!(t.pixel(0, 0), Some([0, 0, 0, 0]));
        assert_eq!(t.depth_at(2, 1), Some(1.0));
        t.color_mut()[3 + 1] = [1, 2, 3, 4]; // row 1, column 1
        assert_eq!(t.pixel(1, 1), Some([1, 2, 3, 4]));
        assert_eq!(&t.color_bytes()[16..20], &[1, 2, 3, 4]);
        assert_eq!(t.pixel(3, 0), None);
        assert_eq!(t.pixel(0, 2), None);
        assert_eq!(t.clone().into_color_bytes().len(), 24);
    }

    #[test]
    fn clear_clamps_depth() {
        let mut t = Target::new(2, 2).unwrap();
        t.clear([9, 8, 7, 6], 0.25);
        assert!(t.color().iter().all(|&c| c == [9, 8, 7, 6]));
        // 0.25 (2^22 / (2^24 - 1) in 24 bits) as the depth buffer holds it.
        let q = crate::depth::quantize_depth(0.25);
        assert!(q > 0.25 && q - 0.25 < 1e-7);
        assert!(t.depth().iter().all(|&d| d == q));
        t.clear_depth(f32::NAN);
        assert_eq!(t.depth_at(0, 0), Some(1.0));
        t.clear_depth(-3.0);
        assert_eq!(t.depth_at(1, 1), Some(0.0));
    }
}
