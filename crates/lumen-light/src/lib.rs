//! lumen-light (work in progress).
