#!/bin/sh
# lumen-trace against Intel Embree 3 (shared/traceref) on the ray-casting
# cases of issue 14, in one run.
#
# Usage (from the workspace root, with ../shared beside it):
#     sh benches/vs-embree.sh [FRAMES] [ROUNDS]     (default 20 3)
#
# 1. builds traceref from ../shared/traceref into target/traceref
#    (build.sh installs libembree-dev and friends with apt if missing);
# 2. makes the meshes with glref's mkmesh.py into target/vs-embree/ if
#    missing (the 1M and 20k UV spheres, 2CylinderEngine from the shared
#    glTF assets);
# 3. builds lumen's timing program (examples/trace_frame.rs) in release;
# 4. for each case (bench1m, fill8, real_engine at 1920x1080) runs
#    traceref (-t 2, mode rtcIntersect1M and rtcIntersect8, medium build,
#    5 builds) and lumen (2 threads, 5 builds) alternately ROUNDS times,
#    FRAMES timed frames after one warm-up each; both cast the same rays:
#    one primary ray per pixel centre, one shadow ray per hit towards
#    light 0 (see shared/traceref/README.md and examples/trace_frame.rs);
# 5. prints a markdown table (also target/vs-embree/table.md): per case the
#    medians (lowest of the rounds) of BVH build ms, primary and shadow
#    Mrays/s for Embree's faster mode and lumen, the ratio lumen/Embree per
#    ray kind (higher is better), and whether both found the same number of
#    hits.
# Environment: LUMEN_SHARED overrides ../shared; CARGO_TARGET_DIR is honoured.
set -e
cd "$(dirname "$0")/.."
FRAMES=${1:-20}
ROUNDS=${2:-3}
for n in "$FRAMES" "$ROUNDS"; do
    case "$n" in
        ''|*[!0-9]*) echo "usage: sh benches/vs-embree.sh [FRAMES] [ROUNDS]" >&2; exit 2 ;;
    esac
    [ "$n" -ge 1 ] || { echo "FRAMES and ROUNDS must be at least 1" >&2; exit 2; }
done
SHARED=${LUMEN_SHARED:-../shared}
if [ ! -d "$SHARED/traceref" ]; then
    echo "vs-embree: $SHARED/traceref not found (put shared/ beside the repository or set LUMEN_SHARED)" >&2
    exit 1
fi
SHARED=$(cd "$SHARED" && pwd)
TARGET=${CARGO_TARGET_DIR:-target}
OUT=target/vs-embree
mkdir -p "$OUT"

echo "== building traceref" >&2
[ -x target/traceref/traceref ] || sh "$SHARED/traceref/build.sh" target/traceref >&2
EMBREE=target/traceref/traceref

echo "== meshes" >&2
MK="$SHARED/glref/mkmesh.py"
[ -f "$OUT/uvsphere_1M.mesh" ] || python3 "$MK" uvsphere 1000 501 "$OUT/uvsphere_1M.mesh" >&2
[ -f "$OUT/uvsphere_20k.mesh" ] || python3 "$MK" uvsphere 100 101 "$OUT/uvsphere_20k.mesh" >&2
[ -f "$OUT/2CylinderEngine.mesh" ] || python3 "$MK" gltf "$SHARED/assets/gltf/2CylinderEngine/2CylinderEngine.glb" "$OUT/2CylinderEngine.mesh" >&2

echo "== building lumen's timing program (release)" >&2
cargo build --release -p lumen-suite --example trace_frame >&2
LUMEN=$TARGET/release/examples/trace_frame

field() {
    echo "$2" | tr ' ' '\n' | sed -n "s/^$1=//p" | tr -d '"'
}
# lowest A B / highest A B (B when A is empty).
lowest() {
    awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b + 0 < a + 0) print b; else print a }'
}
highest() {
    awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b + 0 > a + 0) print b; else print a }'
}
ratio() {
    awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }'
}

CPU=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
FLAGS=$(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' | grep -x -E 'avx2|fma|avx512f' | tr '\n' ' ')
REV=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [ -n "$(git status --porcelain -- crates examples Cargo.toml Cargo.lock 2>/dev/null)" ]; then
    REV="$REV + uncommitted changes"
fi
LOAD=$(cut -d ' ' -f 1-3 /proc/loadavg)
TABLE=$OUT/table.md
LOG=$OUT/results.log
: > "$LOG"
{
    echo "Machine: $(nproc) CPUs, ${CPU:-unknown CPU} (${FLAGS:-no AVX2/FMA}), load average before the run $LOAD; lumen at $REV."
    echo "1920x1080, 2 threads, $FRAMES frames after one warm-up, medians (best of $ROUNDS alternating rounds)."
    echo "Embree: traceref, medium build quality, the faster of rtcIntersect8 and rtcIntersect1M per ray kind."
    echo "lumen: examples/trace_frame.rs (lumen_trace::Bvh, 8-wide, 4x2 packets: closest_hit8 / any_hit8)."
    echo
    echo "| case | tris | Embree build ms | lumen build ms | Embree primary Mrays/s | lumen primary Mrays/s | primary ratio | Embree shadow Mrays/s | lumen shadow Mrays/s | shadow ratio | hits Embree / lumen |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|"
} > "$TABLE"

for c in "bench1m uvsphere_1M" "fill8 uvsphere_20k" "real_engine 2CylinderEngine"; do
    set -- $c
    scene="$SHARED/glref/scenes/$1.scene"
    mesh="$OUT/$2.mesh"
    eb=; ep=; es=; lb=; lp=; ls=; eh=; lh=; tris=
    r=0
    while [ "$r" -lt "$ROUNDS" ]; do
        r=$((r + 1))
        echo "== $1 (round $r of $ROUNDS)" >&2
        e=$("$EMBREE" -q -t 2 -m 8,1M -r 5 -D "frames $FRAMES" "$scene" "$mesh" - | grep '^RESULT')
        echo "$e" | sed "s/^/embree $1 round=$r /" | tee -a "$LOG" >&2
        for line in $(echo "$e" | tr ' ' '#'); do
            line=$(echo "$line" | tr '#' ' ')
            eb=$(lowest "$eb" "$(field build_ms "$line")")
            ep=$(highest "$ep" "$(field primary_mrays "$line")")
            es=$(highest "$es" "$(field shadow_mrays "$line")")
            eh=$(field hits "$line")
        done
        l=$("$LUMEN" -q --threads 2 --builds 5 -D "frames $FRAMES" "$scene" "$mesh" - | grep '^RESULT')
        echo "lumen  $1 round=$r $l" | tee -a "$LOG" >&2
        lb=$(lowest "$lb" "$(field build_ms "$l")")
        lp=$(highest "$lp" "$(field primary_mrays "$l")")
        ls=$(highest "$ls" "$(field shadow_mrays "$l")")
        lh=$(field hits "$l")
        tris=$(field tris "$l")
    done
    printf '| %s | %s | %.1f | %.1f | %.2f | %.2f | %s | %.2f | %.2f | %s | %s / %s |\n' \
        "$1" "$tris" "$eb" "$lb" "$ep" "$lp" "$(ratio "$lp" "$ep")" "$es" "$ls" "$(ratio "$ls" "$es")" "$eh" "$lh" >> "$TABLE"
done
echo >> "$TABLE"
echo "Load average after the run: $(cut -d ' ' -f 1-3 /proc/loadavg). lumen's traversal: $(field simd "$l")." >> "$TABLE"
cat "$TABLE"
echo
echo "(RESULT lines: $LOG)"
