//! Tests of `cli`.

use super::*;
use proptest::prelude::*;

#[test]
fn sizes_parse_and_refuse_absurd_values() {
    assert_eq!(parse_size("640x480"), Ok((640, 480)));
    assert_eq!(parse_size("16384X1"), Ok((16384, 1)));
    assert!(parse_size("0x10").unwrap_err().contains("width 0"));
    assert!(parse_size("10x16385").unwrap_err().contains("1 to 16384"));
    assert!(parse_size("99999999999999999999x1").is_err());
    assert!(parse_size("640").is_err());
    assert!(parse_size("ax1").is_err());
}

#[test]
fn supersampled_buffers_are_bounded() {
    assert!(check_size(4096, 4096, 4).is_ok());
    assert!(check_size(4097, 10, 4).unwrap_err().contains("16388x40"));
    assert!(check_size(0, 10, 1).is_err());
    assert!(check_size(10, 10, 5).is_err());
}

#[test]
fn light_model_presets_keep_the_scene_state() {
    let base = LightModel::OPENGL
        .with_two_sided(true)
        .with_ambient(lumen_render::math::Color::splat(0.5));
    let m = LightModelArg::Textbook.apply(base);
    assert_eq!(m.specular, LightModel::TEXTBOOK.specular);
    assert!(m.local_viewer);
    assert!(m.two_sided);
    assert_eq!(m.ambient, lumen_render::math::Color::splat(0.5));
}

#[test]
fn every_shading_value_maps_to_a_distinct_strategy() {
    let all: Vec<Shading> = ShadingArg::value_variants()
        .iter()
        .map(|v| v.shading())
        .collect();
    for (i, a) in all.iter().enumerate() {
        for b in &all[i + 1..] {
            assert_ne!(a, b);
        }
    }
    assert_eq!(all.len(), 10);
}

#[test]
fn the_index_lists_every_figure() {
    let index = gallery_index(&Look::default());
    for fig in GALLERY {
        assert!(index.contains(fig.file));
        assert!(index.contains(fig.caption));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn parse_size_accepts_exactly_the_valid_range(w in 0u64..40000, h in 0u64..40000) {
        let r = parse_size(&format!("{w}x{h}"));
        let valid = (1..=16384).contains(&w) && (1..=16384).contains(&h);
        prop_assert_eq!(r.is_ok(), valid);
        if valid {
            prop_assert_eq!(r.unwrap(), (w as u32, h as u32));
        }
    }

    #[test]
    fn check_size_bounds_the_buffer(w in 0u32..20000, h in 0u32..20000, s in 0u32..6) {
        let ok = check_size(w, h, s).is_ok();
        let expect = w >= 1 && h >= 1 && (1..=4).contains(&s)
            && u64::from(w) * u64::from(s) <= 16384 && u64::from(h) * u64::from(s) <= 16384;
        prop_assert_eq!(ok, expect);
    }
}
