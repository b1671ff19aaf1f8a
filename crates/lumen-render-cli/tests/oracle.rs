//! The ray tracer as an oracle for the rasterizer: with depth 0 and no
//! shadows, the traced image of every scene the gallery renders with Phong
//! shading equals the Phong-shaded raster image on at least 99.9 % of the
//! pixels within 1 level (8-bit, per channel).

use image::RgbaImage;
use lumen_render::shade::Shading;
use lumen_render::{RenderMethod, render};
use lumen_render_cli::figures::{GALLERY, Look, demo};
use lumen_render_cli::shots::{RecordedShot, record};

/// `(pixels, differing by more than 1, of those on a silhouette, largest
/// difference)`. A silhouette pixel is one with a background pixel among
/// its 8 neighbours in either image (coverage decided by a hair: the
/// rasterizer snaps vertices to 1/256 pixel, the tracer does not).
pub fn compare(a: &RgbaImage, b: &RgbaImage, background: [u8; 4]) -> (usize, usize, usize, u8) {
    let (w, h) = a.dimensions();
    let mut diff = 0;
    let mut edge = 0;
    let mut worst = 0u8;
    let bg = |img: &RgbaImage, x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < i64::from(w)
            && y < i64::from(h)
            && img.get_pixel(x as u32, y as u32).0 == background
    };
    for y in 0..h {
        for x in 0..w {
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            let d = (0..3).map(|k| p[k].abs_diff(q[k])).max().unwrap_or(0);
            worst = worst.max(d);
            if d > 1 {
                diff += 1;
                let near_bg = (-1..=1).any(|dy| {
                    (-1..=1).any(|dx| {
                        bg(a, i64::from(x) + dx, i64::from(y) + dy)
                            || bg(b, i64::from(x) + dx, i64::from(y) + dy)
                    })
                });
                if near_bg {
                    edge += 1;
                }
            }
        }
    }
    ((w * h) as usize, diff, edge, worst)
}

/// Returns how many pixels hard shadows change (so the test knows the
/// tracer, not the rasterizer, drew the traced images).
fn check(name: &str, shot: &RecordedShot, totals: &mut (usize, usize, usize)) -> usize {
    let mut raster = shot.options;
    raster.ssaa = 1;
    let mut traced = raster;
    traced.renderer = RenderMethod::Trace;
    traced.depth = 0;
    traced.shadows = false;
    let a = render(&shot.scene, &shot.camera, &raster).unwrap();
    let b = render(&shot.scene, &shot.camera, &traced).unwrap();
    let background = {
        let [r, g, bb] = shot
            .scene
            .background
            .map(|v| raster.encoding.encode(v))
            .to_rgb8();
        [r, g, bb, 255]
    };
    let (n, diff, edge, worst) = compare(&a, &b, background);
    eprintln!(
        "{name}: {diff} of {n} pixels differ by more than 1 ({edge} on silhouettes), largest {worst}"
    );
    totals.0 += n;
    totals.1 += diff;
    totals.2 += edge;
    assert!(
        diff * 1000 <= n,
        "{name}: {diff} of {n} pixels differ (largest {worst})"
    );
    let shadowed = render(&shot.scene, &shot.camera, &{
        let mut o = traced;
        o.shadows = true;
        o
    })
    .unwrap();
    compare(&b, &shadowed, background).1
}

#[test]
fn traced_depth_0_equals_phong_raster_on_every_gallery_scene() {
    let look = Look::new(128, 1);
    let mut totals = (0, 0, 0);
    let mut scenes = 0;
    let mut shadowed = 0;
    let (_, demo_shots) = record(|| demo(&look).unwrap());
    let mut all: Vec<(String, RecordedShot)> = demo_shots
        .into_iter()
        .map(|s| ("demo".to_string(), s))
        .collect();
    for fig in GALLERY {
        let (_, shots) = record(|| fig.draw(&look).unwrap());
        all.extend(shots.into_iter().map(|s| (fig.file.to_string(), s)));
    }
    for (i, (name, shot)) in all.iter().enumerate() {
        // The rasterizer's figures only (the traced figures are checked by
        // looking at them; see the hand-back note on 14-surface-classes).
        if shot.options.shading != Shading::Phong || shot.options.renderer != RenderMethod::Raster {
            continue;
        }
        // The mipmap figure compares texture filters of a plane minified to
        // the horizon: the rasterizer's mip level comes from each
        // triangle's screen-space footprint (and its SSAA panel averages
        // sub-pixel checks), which a ray from the eye through the pixel
        // centre does not have; the tracer samples the texture at the hit.
        // That is a sampling difference, not one of the local illumination
        // this oracle checks.
        if name == "19-mipmaps.png" {
            continue;
        }
        scenes += 1;
        shadowed += check(&format!("{name} #{i}"), shot, &mut totals);
    }
    eprintln!(
        "{scenes} Phong scenes: {} of {} pixels differ by more than 1 ({} on silhouettes)",
        totals.1, totals.0, totals.2
    );
    assert!(scenes >= 15, "only {scenes} Phong scenes recorded");
    // The sphere-on-floor scenes get shadows when traced with them.
    assert!(shadowed > 1000, "shadows changed only {shadowed} pixels");
}
