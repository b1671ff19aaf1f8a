//! The lookup table of the mesh welding grid, the vertex-split table and
//! the icosphere's edge midpoints: with `std` a hash map with a small fast
//! hasher, without it (`no_std`) `alloc`'s B-tree map. The tables are only
//! looked up and filled, never iterated, so both give the same meshes.

/// The map type of the tables (see the module docs).
#[cfg(feature = "std")]
pub(crate) type FastMap<K, V> =
    std::collections::HashMap<K, V, core::hash::BuildHasherDefault<FxHasher>>;
/// The map type of the tables (see the module docs).
#[cfg(not(feature = "std"))]
pub(crate) type FastMap<K, V> = alloc::collections::BTreeMap<K, V>;

/// An empty table with room for `n` entries where the map type reserves.
#[cfg(feature = "std")]
pub(crate) fn with_capacity<K, V>(n: usize) -> FastMap<K, V> {
    FastMap::with_capacity_and_hasher(n, Default::default())
}
/// An empty table (a B-tree map does not reserve).
#[cfg(not(feature = "std"))]
pub(crate) fn with_capacity<K, V>(_n: usize) -> FastMap<K, V> {
    FastMap::new()
}

/// A small fast hasher for the integer keys of the welding grid and the
/// vertex-split table (the Fx hash of rustc: rotate, xor, multiply). Not
/// resistant to adversarial keys, which do not arise here.
#[cfg(feature = "std")]
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher(u64);

#[cfg(feature = "std")]
impl core::hash::Hasher for FxHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.write_u64(u64::from(v));
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
}
