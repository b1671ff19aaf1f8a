//! lumen-gltf (work in progress).
