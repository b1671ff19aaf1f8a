//! lumen-raster (work in progress).
