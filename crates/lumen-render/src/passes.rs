//! Extra outputs besides the colour image, for datasets: eye-space depth
//! read back from the z-buffer, and an object-ID mask.

use lumen_light::{Material, Materials};
use lumen_math::Color;
use lumen_math::glam::DVec4;
use lumen_raster::Target;
use lumen_shade::{AlphaMode, DebugView, Encoding, Shading, Term};

use crate::{Camera, Error, FrameRenderer, RenderOptions, Scene};

/// The eye-space depth of every output pixel, row 0 at the top: the
/// distance along the view axis, `-z_eye`, in scene units (as OpenGL's
/// linearised depth and pyrender's depth maps), and `0` where nothing was
/// drawn (the z-buffer still holds its clear value 1).
///
/// The z-buffer holds window depth `d` in `[0, 1]`; with normalised device
/// coordinates `x_n = 2 (x + 0.5) / w - 1`, `y_n = 1 - 2 (y + 0.5) / h` and
/// `z_n = 2 d - 1`, the eye-space point is `P^-1 (x_n, y_n, z_n, 1)`
/// (computed in `f64`), and the depth is `-z / w` of it. `target` is the
/// buffer `FrameRenderer::render` returned with these `options` and
/// `camera`; with supersampling `s > 1`, each output pixel takes the
/// nearest of its `s x s` samples.
#[must_use]
pub fn linear_depth(target: &Target, camera: &Camera, options: &RenderOptions) -> Vec<f32> {
    let s = options.ssaa.max(1);
    let (tw, th) = (target.width(), target.height());
    let (w, h) = (tw / s, th / s);
    let projection = camera
        .projection
        .matrix(options.width as f32 / options.height as f32)
        .as_dmat4();
    let inverse = projection.inverse();
    let depth = target.depth();
    let mut out = vec![0.0f32; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut best = f32::INFINITY;
            for dy in 0..s {
                for dx in 0..s {
                    let (sx, sy) = (x * s + dx, y * s + dy);
                    let d = depth[(sy * tw + sx) as usize];
                    if !d.is_finite() || d >= 1.0 {
                        continue;
                    }
                    let n = DVec4::new(
                        2.0 * (f64::from(sx) + 0.5) / f64::from(tw) - 1.0,
                        1.0 - 2.0 * (f64::from(sy) + 0.5) / f64::from(th),
                        2.0 * f64::from(d) - 1.0,
                        1.0,
                    );
                    let e = inverse * n;
                    let z = (-e.z / e.w) as f32;
                    if z.is_finite() {
                        best = best.min(z);
                    }
                }
            }
            if best.is_finite() {
                out[(y * w + x) as usize] = best;
            }
        }
    }
    out
}

/// The object-ID mask: for every output pixel (row 0 at the top) `i + 1`
/// where `scene.objects[i]` is the nearest surface, `0` where nothing was
/// drawn. Supports up to `2^24 - 1` objects.
///
/// How (a reason to need no new shader): the scene is drawn again at the
/// output size without supersampling, each object with a material whose
/// only non-zero term is the emission `e_cm = (r, g, b) / 255` with
/// `(r, g, b)` the bytes of its ID (`id = r + 256 g + 65536 b`), in the
/// emission debug view with linear output, which writes `floor(255 e + 0.5)`
/// = the bytes exactly. Blended objects are drawn opaque (they are visible
/// surfaces); textures are dropped, so alpha-masked cut-outs are drawn
/// whole.
///
/// # Errors
/// As [`FrameRenderer::render`].
pub fn object_ids(
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
) -> Result<Vec<u32>, Error> {
    let mut ids = scene.clone();
    ids.background = Color::BLACK;
    for (i, object) in ids.objects.iter_mut().enumerate() {
        let id = u32::try_from(i + 1).unwrap_or(u32::MAX).min(0xFF_FFFF);
        // (A constructor, then fields: Material may become non-exhaustive.)
        let mut m = Material::matte(Color::BLACK);
        m.specular = Color::BLACK;
        m.emission = id_color(id);
        object.materials = Materials::same(m);
        object.texture = None;
        // Vertex colours multiply only the diffuse term, zero here.
        object.alpha_mode = AlphaMode::Opaque;
    }
    let mut o = *options;
    o.ssaa = 1;
    o.encoding = Encoding::Linear;
    o.shading = Shading::Debug(DebugView::Term(Term::Emission));
    let mut frame = FrameRenderer::new();
    let target = frame.render(&ids, camera, &o)?;
    Ok(target
        .color()
        .iter()
        .map(|p| u32::from(p[0]) | u32::from(p[1]) << 8 | u32::from(p[2]) << 16)
        .collect())
}

/// The emission colour that encodes `id` (its three low bytes over 255).
fn id_color(id: u32) -> Color {
    let byte = |k: u32| f32::from(((id >> k) & 0xFF) as u8) / 255.0;
    Color::new(byte(0), byte(8), byte(16))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_id_byte_survives_quantisation() {
        for k in 0..=255u32 {
            let c = id_color(k | k << 8 | k << 16);
            assert_eq!(lumen_math::quantize(c.r), k as u8);
            assert_eq!(lumen_math::quantize(c.g), k as u8);
            assert_eq!(lumen_math::quantize(c.b), k as u8);
        }
    }
}
