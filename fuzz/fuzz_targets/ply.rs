//! cargo-fuzz target: see `lumen_fuzz::ply`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lumen_fuzz::ply(data));
