#!/bin/sh
# Scaling curves of lumen and Mesa's llvmpipe, measured side by side in one
# run and drawn as plots (issue 17):
#
#   - frame time against triangle count: UV spheres of 10k to 10M triangles
#     (mkmesh.py uvsphere) in glref's bench1m scene (1920x1080, Gouraud, one
#     light), and
#   - frame time against resolution: glref's fill8 scene (a 20,000-triangle
#     sphere filling the screen, 8 lights) at 640x360 to 3840x2160, Gouraud
#     and per-pixel Phong,
#
# each for 1 and 2 threads of both renderers (LP_NUM_THREADS for llvmpipe,
# --threads for lumen), median of FRAMES frames after one warm-up.
#
# Usage (from the workspace root, with ../shared beside it):
#     sh benches/scaling.sh [FRAMES]        (default 10)
#
# Writes target/scaling/scaling.csv (sweep,case,x,renderer,threads,median_ms)
# and draws docs/speed/scaling_triangles.png and
# docs/speed/scaling_resolution.png with benches/plot_scaling.py (matplotlib,
# installed into a virtual environment under target/scaling/ if missing).
# The meshes (up to 610 MB for 10M triangles) are kept in target/scaling/.
# Environment: LUMEN_SHARED overrides ../shared; CARGO_TARGET_DIR is
# honoured; SCALING_MAX_TRIS (default 10000000) drops the larger spheres.
set -e
cd "$(dirname "$0")/.."
FRAMES=${1:-10}
case "$FRAMES" in
    ''|*[!0-9]*) echo "usage: sh benches/scaling.sh [FRAMES]" >&2; exit 2 ;;
esac
[ "$FRAMES" -ge 1 ] || { echo "FRAMES must be at least 1" >&2; exit 2; }
SHARED=${LUMEN_SHARED:-../shared}
if [ ! -d "$SHARED/glref" ]; then
    echo "scaling: $SHARED/glref not found (put shared/ beside the repository or set LUMEN_SHARED)" >&2
    exit 1
fi
SHARED=$(cd "$SHARED" && pwd)
TARGET=${CARGO_TARGET_DIR:-target}
OUT=target/scaling
MAX_TRIS=${SCALING_MAX_TRIS:-10000000}
mkdir -p "$OUT" docs/speed

echo "== building glref" >&2
sh "$SHARED/glref/build.sh" target/glref >&2
GLREF=target/glref/glref
echo "== building lumen's timing program (release)" >&2
cargo build --release -p lumen-suite --example glref_frame >&2
LUMEN=$TARGET/release/examples/glref_frame

# median_of LINE: the median_ms= field of a RESULT line.
median_of() {
    echo "$1" | tr ' ' '\n' | sed -n 's/^median_ms=//p'
}

CSV=$OUT/scaling.csv
echo "sweep,case,x,renderer,threads,median_ms" > "$CSV"

# run SWEEP CASE X SCENE MESH SHADE [EXTRA -D LINE]: both renderers, 1 and 2
# threads, alternating.
run() {
    sweep=$1; case=$2; x=$3; scene=$4; mesh=$5; shade=$6; extra=${7:-}
    for t in 1 2; do
        if [ -n "$extra" ]; then
            g=$(env GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=$t "$GLREF" -q -D "shade $shade" \
                -D "frames $FRAMES" -D "$extra" "$scene" "$mesh" - | grep '^RESULT')
            l=$("$LUMEN" -q --threads $t -D "shade $shade" -D "frames $FRAMES" -D "$extra" \
                "$scene" "$mesh" - | grep '^RESULT')
        else
            g=$(env GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=$t "$GLREF" -q -D "shade $shade" \
                -D "frames $FRAMES" "$scene" "$mesh" - | grep '^RESULT')
            l=$("$LUMEN" -q --threads $t -D "shade $shade" -D "frames $FRAMES" \
                "$scene" "$mesh" - | grep '^RESULT')
        fi
        echo "$sweep,$case,$x,llvmpipe,$t,$(median_of "$g")" >> "$CSV"
        echo "$sweep,$case,$x,lumen,$t,$(median_of "$l")" >> "$CSV"
        echo "$sweep $case x=$x threads=$t: llvmpipe $(median_of "$g") ms, lumen $(median_of "$l") ms" >&2
    done
}

echo "== frame time against triangle count (bench1m, smooth)" >&2
# slices stacks: triangles = slices (2 stacks - 2).
for ss in "71 71" "122 124" "224 224" "388 388" "1000 501" "1732 867" "3162 1582"; do
    set -- $ss
    tris=$(($1 * (2 * $2 - 2)))
    [ "$tris" -le "$MAX_TRIS" ] || continue
    mesh=$OUT/uvsphere_$tris.mesh
    [ -f "$mesh" ] || python3 "$SHARED/glref/mkmesh.py" uvsphere "$1" "$2" "$mesh" >&2
    run triangles smooth "$tris" "$SHARED/glref/scenes/bench1m.scene" "$mesh" smooth
done

echo "== frame time against resolution (fill8)" >&2
mesh=$OUT/uvsphere_20000.mesh
[ -f "$mesh" ] || python3 "$SHARED/glref/mkmesh.py" uvsphere 100 101 "$mesh" >&2
for shade in smooth phong; do
    for wh in "640 360" "1280 720" "1920 1080" "2560 1440" "3840 2160"; do
        set -- $wh
        run resolution "$shade" $(($1 * $2)) "$SHARED/glref/scenes/fill8.scene" "$mesh" "$shade" "size $1 $2"
    done
done

echo "== plots" >&2
PY=$OUT/venv/bin/python
if ! [ -x "$PY" ] || ! "$PY" -c "import matplotlib" 2>/dev/null; then
    python3 -m venv "$OUT/venv" >&2
    "$PY" -m pip install -q matplotlib >&2
fi
CPU=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
FLAGS=$(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' | grep -x -E 'avx2|avx512f' | tr '\n' ' ')
REV=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
"$PY" benches/plot_scaling.py "$CSV" docs/speed \
    "$(nproc) CPUs, ${CPU:-unknown CPU} (${FLAGS:-no AVX2}), lumen at $REV, $FRAMES frames, median"
echo "(data: $CSV; plots: docs/speed/scaling_triangles.png, docs/speed/scaling_resolution.png)"
