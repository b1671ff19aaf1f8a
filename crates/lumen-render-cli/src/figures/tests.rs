//! Tests of `figures`.

use super::*;

#[test]
fn look_clamps_its_parameters() {
    assert_eq!(Look::new(0, 0), Look { tile: 16, ssaa: 1 });
    assert_eq!(
        Look::new(100_000, 9),
        Look {
            tile: 4096,
            ssaa: 4
        }
    );
    assert_eq!(Look::new(96, 1).font_scale(), 1);
    assert_eq!(Look::new(256, 1).font_scale(), 2);
}

#[test]
fn gallery_file_names_are_unique_pngs() {
    let mut names: Vec<_> = GALLERY.iter().map(|f| f.file).collect();
    assert!(names.iter().all(|n| n.ends_with(".png")));
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), GALLERY.len());
}

#[test]
fn hemisphere_is_the_lower_half_and_valid() {
    let h = hemisphere(16, 8);
    assert!(h.validate().is_ok());
    assert!(h.positions.iter().all(|p| p.y <= 1e-6));
    // Half of the sphere's triangles: 16 * (2 * 8 - 2) / 2.
    assert_eq!(h.triangle_count(), 16 * 7);
}

#[test]
fn averaged_normals_are_unit_and_smooth() {
    let m = averaged_icosphere();
    let normals = m.normals.as_ref().unwrap();
    for (p, n) in m.positions.iter().zip(normals) {
        assert!((n.length() - 1.0).abs() < 1e-5);
        // On an icosphere the averaged normal is close to the radius.
        assert!(n.dot(p.normalize()) > 0.98);
    }
}

#[test]
fn scanline_reads_a_row() {
    let mut img = RgbaImage::new(3, 2);
    img.put_pixel(1, 1, Rgba([255, 255, 255, 255]));
    assert_eq!(scanline(&img, 1), vec![0.0, 1.0, 0.0]);
    assert!(scanline(&img, 2).is_empty());
}
