//! Golden images: every gallery figure rendered small and compared with the
//! PNG committed in `tests/golden/` at the workspace root.
//!
//! Tolerance: a pixel matches when every channel is within 2 levels (of
//! 255) of the golden one, and at most 0.1 % of a figure's pixels may fail
//! to match. Why: the golden images were made on one machine; another CPU,
//! compiler or libm may round a float differently (a `powf`, a fused
//! multiply-add), which moves a shaded value by a level or so, or flips a
//! sample that lies exactly on a triangle edge or a spot cone's border, which
//! changes that one pixel by more. A real change to the shading (a term
//! missing, a wrong exponent, a moved light) changes thousands of pixels by
//! far more than 2 levels.
//!
//! To regenerate after an intended change, run
//! `LUMEN_BLESS=1 cargo test -p lumen-render-cli --test golden`, then look at every
//! image before committing it. On a mismatch the rendered image and a diff
//! are written to `target/golden-failures/`.

use std::path::{Path, PathBuf};

use image::RgbaImage;
use lumen_render_cli::figures::{GALLERY, Look};

/// The panel size and supersampling of the golden images.
const LOOK: Look = Look { tile: 96, ssaa: 2 };
/// Per-channel difference that still counts as equal.
const LEVELS: u8 = 2;
/// Fraction of pixels that may differ by more.
const OUTLIERS: f64 = 0.001;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden")
}

/// False (with a message) when the golden images are absent: they live in
/// the workspace's `tests/golden/` (the README shows them), outside this
/// package, so a packaged lumen-render-cli skips these tests. In CI
/// (`CI` set) their absence is a failure.
fn have_golden_dir() -> bool {
    if golden_dir().is_dir() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is missing",
        golden_dir().display()
    );
    eprintln!(
        "skipping: {} is absent (outside this package)",
        golden_dir().display()
    );
    false
}

fn failures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/golden-failures")
}

fn bless() -> bool {
    std::env::var_os("LUMEN_BLESS").is_some_and(|v| v != "0" && !v.is_empty())
}

/// The number of pixels of `a` and `b` that differ by more than [`LEVELS`]
/// in some channel, and a diff image (red where they do).
fn compare(a: &RgbaImage, b: &RgbaImage) -> (usize, RgbaImage) {
    let mut diff = RgbaImage::new(a.width(), a.height());
    let mut bad = 0;
    for ((p, q), d) in a.pixels().zip(b.pixels()).zip(diff.pixels_mut()) {
        let worst = (0..4).map(|k| p.0[k].abs_diff(q.0[k])).max().unwrap_or(0);
        if worst > LEVELS {
            bad += 1;
            *d = image::Rgba([255, 0, 0, 255]);
        } else {
            let g = p.0[1] / 3;
            *d = image::Rgba([g, g, g, 255]);
        }
    }
    (bad, diff)
}

#[test]
fn every_gallery_figure_matches_its_golden_image() {
    if !bless() && !have_golden_dir() {
        return;
    }
    let dir = golden_dir();
    let mut problems = Vec::new();
    for fig in GALLERY {
        let img = fig.render(&LOOK).expect("the figure renders");
        let path = dir.join(fig.file);
        if bless() {
            std::fs::create_dir_all(&dir).unwrap();
            img.save(&path).unwrap();
            continue;
        }
        let golden = match image::open(&path) {
            Ok(g) => g.to_rgba8(),
            Err(e) => {
                problems.push(format!(
                    "{}: cannot read the golden image ({e}); run with LUMEN_BLESS=1",
                    path.display()
                ));
                continue;
            }
        };
        if golden.dimensions() != img.dimensions() {
            problems.push(format!(
                "{}: size {:?}, golden {:?}",
                fig.file,
                img.dimensions(),
                golden.dimensions()
            ));
            continue;
        }
        let (bad, diff) = compare(&img, &golden);
        let allowed = (OUTLIERS * f64::from(img.width() * img.height())).floor() as usize;
        if bad > allowed {
            let out = failures_dir();
            std::fs::create_dir_all(&out).unwrap();
            img.save(out.join(fig.file)).unwrap();
            diff.save(out.join(format!("diff-{}", fig.file))).unwrap();
            problems.push(format!(
                "{}: {bad} pixels differ by more than {LEVELS} levels (at most {allowed} may); \
                 see {}",
                fig.file,
                out.display()
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Whether `name` is named like a gallery figure, `NN-name.png` (other
/// crates keep their own golden images in the same directory).
fn gallery_like(name: &str) -> bool {
    let b = name.as_bytes();
    name.ends_with(".png")
        && b.len() > 3
        && b[0].is_ascii_digit()
        && b[1].is_ascii_digit()
        && b[2] == b'-'
}

#[test]
fn the_golden_directory_holds_the_gallery_and_no_stale_figure() {
    if bless() || !have_golden_dir() {
        return;
    }
    let mut on_disk: Vec<String> = std::fs::read_dir(golden_dir())
        .expect("tests/golden exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| gallery_like(n))
        .collect();
    on_disk.sort();
    let mut expected: Vec<String> = GALLERY.iter().map(|f| f.file.to_owned()).collect();
    expected.sort();
    assert!(expected.iter().all(|n| gallery_like(n)));
    assert_eq!(on_disk, expected);
    assert_eq!(GALLERY.len(), 19);
}

#[test]
fn the_comparison_catches_a_real_change() {
    // A figure matches itself; moving 1000 of its pixels by 3 levels (just
    // over the tolerance) is caught, pixel by pixel.
    let a = GALLERY[0].render(&LOOK).unwrap();
    let (same, _) = compare(&a, &a);
    assert_eq!(same, 0);
    let mut b = a.clone();
    for p in b.pixels_mut().take(1000) {
        p.0[0] = p.0[0].wrapping_add(3);
    }
    let (bad, _) = compare(&a, &b);
    assert_eq!(bad, 1000);
}
