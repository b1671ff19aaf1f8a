//! The conformance bar of lumen against Mesa (issue 12), and the
//! comparison of one in-memory glref scene and mesh, rendered by glref and
//! by lumen.
//!
//! The bar ([`check_bar`]):
//!
//! - coverage identical: 0 pixels covered by only one renderer (measured
//!   exactly, by drawing each scene twice with two clear colours that
//!   differ in every channel);
//! - visibility identical: a pixel won by another surface shows as a
//!   difference of more than one level, which the next two rules refuse;
//! - flat and smooth: at least 99.99 % of the pixels identical and none
//!   more than 1 level of 255 apart;
//! - phong: at least 99.9 % identical and none more than 1 level apart.
//!
//! Both `tests/gl_conformance.rs` and the differential fuzzer
//! (`tests/gl_fuzz.rs`, [`crate::glfuzz`]) apply it.
//!
//! ```
//! use lumen_suite::glcompare::check_bar;
//! use lumen_suite::glscene::{Comparison, GlShade};
//!
//! let mut c = Comparison { pixels: 10_000, identical: 9_999, off_by_one: 1, max_diff: 1, sum_sq: 1.0 };
//! assert!(check_bar(GlShade::Smooth, &c, 0).is_none());
//! c.identical = 9_998;
//! assert!(check_bar(GlShade::Smooth, &c, 0).is_some());
//! assert!(check_bar(GlShade::Phong, &c, 0).is_none());
//! assert!(check_bar(GlShade::Phong, &c, 1).is_some());
//! ```

use std::path::Path;

use image::{RgbImage, RgbaImage};
use lumen_render::math::Mesh;

use crate::glscene::{
    Comparison, GlScene, GlShade, Glref, coverage, heatmap, rgb_of_rgb, rgb_of_rgba, write_mesh,
};

/// The least share of identical pixels (percent) and the largest channel
/// difference (levels of 255) the bar allows for a shading mode.
#[must_use]
pub fn bar_for(shade: GlShade) -> (f64, u8) {
    match shade {
        GlShade::Flat | GlShade::Smooth => (99.99, 1),
        GlShade::Phong => (99.9, 1),
    }
}

/// Checks the bar (see the module docs) for the shading mode; `None` when
/// it is met, else what misses it.
#[must_use]
pub fn check_bar(shade: GlShade, cmp: &Comparison, coverage_diff: u64) -> Option<String> {
    let (min_identical, max_diff) = bar_for(shade);
    let mut why = Vec::new();
    if cmp.identical_percent() < min_identical {
        why.push(format!(
            "{:.4}% identical < {min_identical}%",
            cmp.identical_percent()
        ));
    }
    if cmp.max_diff > max_diff {
        why.push(format!("max difference {} > {max_diff}", cmp.max_diff));
    }
    if coverage_diff > 0 {
        why.push(format!(
            "{coverage_diff} pixels covered by only one renderer"
        ));
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// A second clear colour that differs from `c` in every 8-bit channel.
#[must_use]
pub fn other_clear(c: [f32; 4]) -> [f32; 3] {
    [0, 1, 2].map(|k| if c[k] < 0.5 { 0.9 } else { 0.1 })
}

/// One scene compared: the figures and the first pair of images.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Pixel by pixel, with the scene's clear colour.
    pub cmp: Comparison,
    /// Pixels covered by one renderer only.
    pub coverage_diff: u64,
    /// Which pixels those are (row 0 at the top).
    pub coverage_map: Vec<bool>,
    /// Pixels glref covered.
    pub covered: u64,
    /// What misses the bar, or `None`.
    pub failure: Option<String>,
    /// lumen's image.
    pub lumen: RgbaImage,
    /// glref's image.
    pub glref: RgbImage,
}

impl Outcome {
    /// The share of pixels glref covered.
    #[must_use]
    pub fn covered_share(&self) -> f64 {
        let n = self.coverage_map.len().max(1) as f64;
        self.covered as f64 / n
    }

    /// The difference heat-map (see [`heatmap`]).
    #[must_use]
    pub fn heatmap(&self) -> RgbImage {
        heatmap(&self.lumen, &self.glref, &self.coverage_map)
    }
}

/// Writes `scene` and `mesh` into `dir` as `NAME.scene` and `NAME.mesh`,
/// renders them with glref and with lumen (each twice, the second time with
/// [`other_clear`]), and applies the bar.
///
/// lumen renders the mesh read back from the written text, so both
/// renderers see the same `f32` values.
///
/// # Errors
/// A file cannot be written, glref fails, or lumen refuses the options.
pub fn compare_scene(
    glref: &Glref,
    dir: &Path,
    name: &str,
    scene: &GlScene,
    mesh: &Mesh,
) -> Result<Outcome, String> {
    let scene_path = dir.join(format!("{name}.scene"));
    let mesh_path = dir.join(format!("{name}.mesh"));
    let mesh_text = write_mesh(mesh);
    std::fs::write(&scene_path, scene.to_text()).map_err(|e| format!("write scene: {e}"))?;
    std::fs::write(&mesh_path, &mesh_text).map_err(|e| format!("write mesh: {e}"))?;
    let mesh = crate::glscene::parse_mesh(&mesh_text, name).map_err(|e| e.to_string())?;
    let alt = other_clear(scene.clear);
    let alt_line = format!("clear {} {} {}", alt[0], alt[1], alt[2]);
    let g1 = glref.render(
        &scene_path,
        &mesh_path,
        &dir.join(format!("{name}-glref.png")),
        &[],
    )?;
    let g2 = glref.render(
        &scene_path,
        &mesh_path,
        &dir.join(format!("{name}-glref2.png")),
        &[&alt_line],
    )?;
    let mut scene2 = scene.clone();
    scene2.clear = [alt[0], alt[1], alt[2], scene.clear[3]];
    let l1 = scene
        .to_lumen(&mesh)
        .render()
        .map_err(|e| format!("lumen: {e}"))?;
    let l2 = scene2
        .to_lumen(&mesh)
        .render()
        .map_err(|e| format!("lumen: {e}"))?;
    let cmp = Comparison::new(&l1, &g1)?;
    let q = |c: [f32; 4]| [c[0], c[1], c[2]].map(lumen_render::math::quantize);
    let cov_gl = coverage(
        &rgb_of_rgb(&g1),
        q(scene.clear),
        &rgb_of_rgb(&g2),
        q(scene2.clear),
    );
    let cov_lu = coverage(
        &rgb_of_rgba(&l1),
        q(scene.clear),
        &rgb_of_rgba(&l2),
        q(scene2.clear),
    );
    let (coverage_map, covered): (Vec<bool>, u64) = match (cov_gl, cov_lu) {
        (Some(a), Some(b)) => (
            a.iter().zip(&b).map(|(x, y)| x != y).collect(),
            a.iter().filter(|&&c| c).count() as u64,
        ),
        _ => return Err("image sizes differ".to_owned()),
    };
    let coverage_diff = coverage_map.iter().filter(|&&d| d).count() as u64;
    Ok(Outcome {
        failure: check_bar(scene.shade, &cmp, coverage_diff),
        cmp,
        coverage_diff,
        coverage_map,
        covered,
        lumen: l1,
        glref: g1,
    })
}

/// Whether a test that needs glref must fail rather than skip when glref
/// (or `../shared`) is missing: `LUMEN_REQUIRE_GLREF=1`, which `.ci/run`
/// sets.
#[must_use]
pub fn glref_required() -> bool {
    std::env::var("LUMEN_REQUIRE_GLREF").is_ok_and(|v| v == "1")
}

/// Reports that `test` cannot compare with glref because of `why`: prints
/// `SKIP` and returns, or panics under `LUMEN_REQUIRE_GLREF=1` (CI), so a
/// missing reference never passes silently.
///
/// # Panics
/// When [`glref_required`].
pub fn skip(test: &str, why: &str) {
    assert!(
        !glref_required(),
        "{test}: LUMEN_REQUIRE_GLREF=1 but the comparison cannot run: {why}"
    );
    println!("SKIP {test}: {why}");
}
