//! Placeholder; replaced by the raster benchmarks.
fn main() {}
