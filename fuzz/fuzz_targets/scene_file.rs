//! cargo-fuzz target: see `lumen_fuzz::scene_file`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lumen_fuzz::scene_file(data));
