//! lumen (work in progress).
