//! Placeholder; replaced by the normals benchmarks.
fn main() {}
