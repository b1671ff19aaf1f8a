//! Encoders of the extra outputs: 32-bit float NumPy `.npy` files and
//! 16-bit grey PNGs.

use std::path::Path;

use image::{ImageBuffer, Luma};

use crate::output::OutputError;

/// Encodes a row-major `height x width` array of `f32` as a NumPy `.npy`
/// file (format version 1.0: the magic `\x93NUMPY`, version `1 0`, a
/// little-endian `u16` header length, the header dictionary
/// `{'descr': '<f4', 'fortran_order': False, 'shape': (H, W), }` padded with
/// spaces and a newline so that the data starts on a multiple of 64 bytes,
/// then the values little-endian).
///
/// Written here (40 lines) rather than with a crate: the format is fixed
/// and tiny, and it writes into memory so that the file is written
/// atomically like every other output.
#[must_use]
pub fn encode_npy_f32(width: u32, height: u32, data: &[f32]) -> Vec<u8> {
    encode_npy(width, height, "<f4", data.len(), |out| {
        for v in data {
            out.extend_from_slice(&v.to_le_bytes());
        }
    })
}

/// As [`encode_npy_f32`] for `u32` values (`'descr': '<u4'`).
#[must_use]
pub fn encode_npy_u32(width: u32, height: u32, data: &[u32]) -> Vec<u8> {
    encode_npy(width, height, "<u4", data.len(), |out| {
        for v in data {
            out.extend_from_slice(&v.to_le_bytes());
        }
    })
}

fn encode_npy(
    width: u32,
    height: u32,
    descr: &str,
    len: usize,
    values: impl FnOnce(&mut Vec<u8>),
) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({height}, {width}), }}");
    // 10 bytes of preamble; pad so that preamble + header ends at 64k.
    let total = (10 + header.len() + 1).div_ceil(64) * 64;
    while 10 + header.len() + 1 < total {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(total + 4 * len);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    values(&mut out);
    out
}

/// Encodes `height x width` 16-bit values as a grey PNG.
///
/// # Errors
/// [`OutputError::Encode`] naming `path`.
pub fn encode_png16(
    width: u32,
    height: u32,
    data: Vec<u16>,
    path: &Path,
) -> Result<Vec<u8>, OutputError> {
    let img: ImageBuffer<Luma<u16>, Vec<u16>> = ImageBuffer::from_raw(width, height, data)
        .ok_or_else(|| OutputError::Encode {
            path: path.to_path_buf(),
            source: image::ImageError::Parameter(image::error::ParameterError::from_kind(
                image::error::ParameterErrorKind::DimensionMismatch,
            )),
        })?;
    crate::output::encode_png_buffer(&img, path)
}

/// Depth as 16-bit values over the range `(lo, hi)` of the covered pixels:
/// `v = 1 + round(65534 (z - lo) / (hi - lo))` (`v = 1` everywhere when
/// `hi = lo`), and `0` where nothing was drawn (`z = 0`). Decode with
/// `z = lo + (v - 1) (hi - lo) / 65534`. Returns the values and the range,
/// `None` when nothing was drawn.
#[must_use]
pub fn depth_to_u16(depth: &[f32]) -> (Vec<u16>, Option<(f32, f32)>) {
    let covered = depth.iter().copied().filter(|&z| z > 0.0);
    let range = covered.fold(None, |r: Option<(f32, f32)>, z| {
        Some(r.map_or((z, z), |(a, b)| (a.min(z), b.max(z))))
    });
    let Some((lo, hi)) = range else {
        return (vec![0; depth.len()], None);
    };
    let span = f64::from(hi - lo);
    let values = depth
        .iter()
        .map(|&z| {
            if z > 0.0 {
                if span > 0.0 {
                    1 + (65534.0 * f64::from(z - lo) / span).round() as u16
                } else {
                    1
                }
            } else {
                0
            }
        })
        .collect();
    (values, Some((lo, hi)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_aligned_and_describes_the_array() {
        let data = [1.0f32, 2.0, 3.0, 4.5, 0.0, -1.0];
        let b = encode_npy_f32(3, 2, &data);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(header.ends_with('\n'));
        let values: Vec<f32> = b[10 + hlen..]
            .chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(values, data);
    }

    #[test]
    fn png16_depth_spans_its_stated_range() {
        let (v, r) = depth_to_u16(&[0.0, 2.0, 3.0, 4.0]);
        assert_eq!(r, Some((2.0, 4.0)));
        assert_eq!(v, vec![0, 1, 32768, 65535]);
        let (v, r) = depth_to_u16(&[0.0, 0.0]);
        assert_eq!((v, r), (vec![0, 0], None));
        let (v, _) = depth_to_u16(&[5.0, 5.0, 0.0]);
        assert_eq!(v, vec![1, 1, 0]);
    }
}
