//! lumen-shade (work in progress).
