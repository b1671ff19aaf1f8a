//! cargo-fuzz target: see `lumen_fuzz::gltf`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lumen_fuzz::gltf(data));
