#!/usr/bin/env bash
# Throughput of lumen against pyrender (OSMesa) and pybullet's TinyRenderer.
# Run from anywhere; needs ../shared/assets/gltf beside the checkout.
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=${VENV:-target/bench-venv}
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/pip" install -q maturin numpy pyrender trimesh
# pyrender pins PyOpenGL 3.1.0, whose OSMesa binding lacks
# OSMesaCreateContextAttribs; a newer PyOpenGL works (pip warns about the pin).
"$VENV/bin/pip" install -q "PyOpenGL>=3.1.7"
"$VENV/bin/pip" install -q --only-binary :all: pybullet || echo "pybullet: no wheel here; skipped"
command -v apt-get >/dev/null && { dpkg -s libosmesa6 >/dev/null 2>&1 || apt-get install -y -q libosmesa6; }
"$VENV/bin/pip" install -q ./crates/lumen-py
cargo build --release -p lumen-render-cli
PYOPENGL_PLATFORM=osmesa "$VENV/bin/python" benches/vs-pyrender/compare.py "$@"
