//! cargo-fuzz target: see `lumen_fuzz::obj`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| lumen_fuzz::obj(data));
