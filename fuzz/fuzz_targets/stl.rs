//! cargo-fuzz target: see `lumen_fuzz::stl`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lumen_fuzz::stl(data));
