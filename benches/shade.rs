//! Placeholder; replaced by the shade benchmarks.
fn main() {}
