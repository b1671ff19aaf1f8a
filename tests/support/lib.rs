//! Shared helpers for lumen's workspace-level integration tests and benches:
//! locating `../shared` (skipping with a message when it is absent) and
//! comparing images.

pub mod alloc_count;
pub mod glref;

use std::path::PathBuf;

/// The `shared/` reference folder beside the repository, if present.
///
/// Looks at `$LUMEN_SHARED`, then `../shared` relative to the workspace root.
/// Tests that need it call this and return early with a message on `None`.
#[must_use]
pub fn shared_dir() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("LUMEN_SHARED") {
        let p = PathBuf::from(p);
        return p.is_dir().then_some(p);
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let p = root.join("..").join("shared");
    p.is_dir().then_some(p)
}
pub mod glcompare;
pub mod glfuzz;
pub mod glscene;
