#!/bin/sh
# lumen against Mesa's llvmpipe on the speed cases of issue 7, in one run.
#
# Usage (from the workspace root, with ../shared beside it):
#     sh benches/vs-llvmpipe.sh [FRAMES] [ROUNDS]     (default 20 1)
#
# The machine is shared and noisy: with ROUNDS > 1 each case runs glref and
# lumen alternately ROUNDS times and each keeps its lowest median.
#
# 1. builds glref from ../shared/glref into target/glref (build.sh installs
#    its apt and pip packages if they are missing: OSMesa, numpy, Pillow);
# 2. generates the meshes with mkmesh.py into target/vs-llvmpipe/ if missing;
# 3. builds lumen's timing program (examples/glref_frame.rs) in release;
# 4. for each case runs glref (llvmpipe, LP_NUM_THREADS=2) and lumen
#    (2 threads), FRAMES timed frames after one warm-up each, under
#    /usr/bin/time for the peak resident memory (whole process: mesh,
#    buffers, libraries), and lumen with 1 thread (warm-up frame only) for
#    the thread-equivalence check; with LUMEN_NO_AVX512=1 lumen runs its
#    AVX2 kernels on an AVX-512 CPU (the AVX2-only figure);
# 5. prints a markdown table (also written to target/vs-llvmpipe/table.md):
#    medians, ratio lumen/llvmpipe, pixels identical and max difference
#    against llvmpipe's PNG, the conformance bar of tests/gl_conformance.rs,
#    and whether 1 and 2 lumen threads give identical PNGs.
#
# What each time covers: glref's frame is glClear + glDrawElements +
# glFinish, which includes the clear and OSMesa's copy-out at 1920x1080
# (4.6 ms on the machine of issue 7; glref's own clear+finish-only median is
# printed as "llvmpipe clear ms"). lumen's frame is one FrameRenderer::render call: clear of
# colour and depth, vertex transform, lighting and rasterization into the
# colour buffer, which is the image (no copy-out, no PNG encoding).
# Environment: LUMEN_SHARED overrides ../shared; CARGO_TARGET_DIR is honoured;
# LUMEN_CASES, an extended regular expression, keeps only the cases whose
# "name shade" matches it (e.g. LUMEN_CASES='real_engine phong|fill8').
set -e
cd "$(dirname "$0")/.."
FRAMES=${1:-20}
ROUNDS=${2:-1}
for n in "$FRAMES" "$ROUNDS"; do
    case "$n" in
        ''|*[!0-9]*) echo "usage: sh benches/vs-llvmpipe.sh [FRAMES] [ROUNDS]" >&2; exit 2 ;;
    esac
    [ "$n" -ge 1 ] || { echo "FRAMES and ROUNDS must be at least 1" >&2; exit 2; }
done
SHARED=${LUMEN_SHARED:-../shared}
if [ ! -d "$SHARED/glref" ]; then
    echo "vs-llvmpipe: $SHARED/glref not found (put shared/ beside the repository or set LUMEN_SHARED)" >&2
    exit 1
fi
SHARED=$(cd "$SHARED" && pwd)
TARGET=${CARGO_TARGET_DIR:-target}
OUT=target/vs-llvmpipe
mkdir -p "$OUT"

echo "== building glref" >&2
sh "$SHARED/glref/build.sh" target/glref >&2
GLREF=target/glref/glref

echo "== meshes" >&2
[ -f "$OUT/uvsphere_1M.mesh" ] || python3 "$SHARED/glref/mkmesh.py" uvsphere 1000 501 "$OUT/uvsphere_1M.mesh" >&2
[ -f "$OUT/uvsphere_20k.mesh" ] || python3 "$SHARED/glref/mkmesh.py" uvsphere 100 101 "$OUT/uvsphere_20k.mesh" >&2
# The real models of glref's scenes (Khronos samples in ../shared/assets).
for m in 2CylinderEngine MetalRoughSpheresNoTextures; do
    [ -f "$OUT/$m.mesh" ] || python3 "$SHARED/glref/mkmesh.py" gltf "$SHARED/assets/gltf/$m/$m.glb" "$OUT/$m.mesh" >&2
done

echo "== building lumen's timing program (release)" >&2
cargo build --release -p lumen-suite --example glref_frame >&2
LUMEN=$TARGET/release/examples/glref_frame
LUMEN_FLAGS=
[ "${LUMEN_NO_AVX512:-0}" = 1 ] && LUMEN_FLAGS=--no-avx512
[ -x /usr/bin/time ] || { echo "vs-llvmpipe: /usr/bin/time is needed for peak memory (apt-get install time)" >&2; exit 1; }

# field NAME LINE: the value of NAME= in a RESULT line.
field() {
    echo "$2" | tr ' ' '\n' | sed -n "s/^$1=//p" | tr -d '"'
}

# lowest A B: the smaller number (B when A is empty).
lowest() {
    awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b + 0 < a + 0) print b; else print a }'
}

# peak_kb FILE: the "MAXRSS n" line /usr/bin/time wrote (KiB).
peak_kb() {
    sed -n 's/^MAXRSS //p' "$1" | tail -n 1
}

# compare A.png B.png SHADE: "identical% maxdiff bar" (the bar of
# tests/support/glcompare.rs: flat/smooth >= 99.99% identical, phong >= 99.9%,
# max <= 1; coverage is not checked here).
compare() {
    python3 - "$1" "$2" "$3" <<'EOF'
import sys
import numpy as np
from PIL import Image
a = np.asarray(Image.open(sys.argv[1]).convert("RGB"), dtype=np.int16)
b = np.asarray(Image.open(sys.argv[2]).convert("RGB"), dtype=np.int16)
if a.shape != b.shape:
    print("size-mismatch - no")
    sys.exit(0)
d = np.abs(a - b).max(axis=2)
same = 100.0 * float(np.count_nonzero(d == 0)) / d.size
mx = int(d.max())
pct, lim = (99.9, 1) if sys.argv[3] == "phong" else (99.99, 1)
print("%.4f %d %s" % (same, mx, "yes" if same >= pct and mx <= lim else "no"))
EOF
}

# identical A.png B.png: "yes" or "no (N pixels differ)".
identical() {
    if cmp -s "$1" "$2"; then echo yes; return; fi
    python3 - "$1" "$2" <<'EOF'
import sys
import numpy as np
from PIL import Image
a = np.asarray(Image.open(sys.argv[1]).convert("RGB"))
b = np.asarray(Image.open(sys.argv[2]).convert("RGB"))
if a.shape != b.shape:
    print("no (sizes differ)")
else:
    n = int(np.count_nonzero((a != b).any(axis=2)))
    print("yes" if n == 0 else "no (%d pixels differ)" % n)
EOF
}

CPU=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
FLAGS=$(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' | grep -x -E 'avx2|fma|avx512f' | tr '\n' ' ')
REV=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
# The build is of the working tree: say so when crates/ has uncommitted changes.
if [ -n "$(git status --porcelain -- crates Cargo.toml Cargo.lock 2>/dev/null)" ]; then
    REV="$REV + uncommitted changes in crates/"
fi
LOAD=$(cut -d ' ' -f 1-3 /proc/loadavg)

TABLE=$OUT/table.md
LOG=$OUT/results.log
: > "$LOG"
{
    echo "Machine: $(nproc) CPUs, ${CPU:-unknown CPU} (${FLAGS:-no AVX2/FMA}), load average before the run $LOAD; lumen at $REV."
    echo "1920x1080, $FRAMES frames after one warm-up, median (lowest of $ROUNDS alternating rounds). llvmpipe: LP_NUM_THREADS=2; its frame includes"
    echo "glClear + glFinish (4.6 ms of clear and OSMesa copy-out on the machine of issue 7; the clear+finish-only"
    echo "median measured here is the last column)."
    echo "lumen: 2 threads, FrameRenderer::render = clear + transform + lighting + rasterization, no PNG encoding."
    echo "Pixels: lumen's PNG against llvmpipe's (bar of tests/gl_conformance.rs without the coverage check:"
    echo "flat/smooth >= 99.99% identical, phong >= 99.9%, max diff <= 1); 1t = 2t: lumen's 1- and 2-thread PNGs."
    echo
    echo "| case | llvmpipe ms | lumen ms | lumen/llvmpipe | llvmpipe min ms | lumen min ms | identical px % | max diff | bar | 1t = 2t | llvmpipe clear ms | llvmpipe peak MiB | lumen peak MiB |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
} > "$TABLE"

for c in "bench1m smooth uvsphere_1M" "bench1m phong uvsphere_1M" \
         "fill8 smooth uvsphere_20k" "fill8 phong uvsphere_20k" \
         "real_engine smooth 2CylinderEngine" "real_engine phong 2CylinderEngine" \
         "real_spheres smooth MetalRoughSpheresNoTextures" "real_spheres phong MetalRoughSpheresNoTextures"; do
    set -- $c
    name="$1 $2"
    # The case filter (LUMEN_CASES, see the header).
    if [ -n "${LUMEN_CASES:-}" ] && ! echo "$name" | grep -q -E "$LUMEN_CASES"; then
        continue
    fi
    scene="$SHARED/glref/scenes/$1.scene"
    mesh="$OUT/$3.mesh"
    tag="$1_$2"
    # ROUNDS alternating runs; each side keeps its lowest median (and min).
    gm=; gn=; gc=; lm=; ln=; gp=; lp=
    r=0
    while [ "$r" -lt "$ROUNDS" ]; do
        r=$((r + 1))
        echo "== $name (round $r of $ROUNDS)" >&2
        g=$(env GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=2 /usr/bin/time -f 'MAXRSS %M' -o "$OUT/rss_g" \
            "$GLREF" -q -D "shade $2" -D "frames $FRAMES" \
            "$scene" "$mesh" "$OUT/${tag}_llvmpipe.png" | grep '^RESULT')
        echo "llvmpipe $name round=$r $g" | tee -a "$LOG" >&2
        l=$(/usr/bin/time -f 'MAXRSS %M' -o "$OUT/rss_l" \
            "$LUMEN" -q --threads 2 $LUMEN_FLAGS -D "shade $2" -D "frames $FRAMES" \
            "$scene" "$mesh" "$OUT/${tag}_lumen.png" | grep '^RESULT')
        echo "lumen    $name round=$r $l" | tee -a "$LOG" >&2
        gm=$(lowest "$gm" "$(field median_ms "$g")"); gn=$(lowest "$gn" "$(field min_ms "$g")")
        gc=$(lowest "$gc" "$(field clear_ms "$g")")
        lm=$(lowest "$lm" "$(field median_ms "$l")"); ln=$(lowest "$ln" "$(field min_ms "$l")")
        gp=$(lowest "$gp" "$(peak_kb "$OUT/rss_g")"); lp=$(lowest "$lp" "$(peak_kb "$OUT/rss_l")")
    done
    "$LUMEN" -q --threads 1 --frames 0 $LUMEN_FLAGS -D "shade $2" "$scene" "$mesh" "$OUT/${tag}_lumen_t1.png" >/dev/null
    ratio=$(awk -v a="$lm" -v b="$gm" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }')
    set -- $(compare "$OUT/${tag}_lumen.png" "$OUT/${tag}_llvmpipe.png" "$2")
    same=$1; mx=$2; bar=$3
    thr=$(identical "$OUT/${tag}_lumen.png" "$OUT/${tag}_lumen_t1.png")
    printf '| %s | %.1f | %.1f | %s | %.1f | %.1f | %s | %s | %s | %s | %.1f | %.1f | %.1f |\n' \
        "$name" "$gm" "$lm" "$ratio" "$gn" "$ln" "$same" "$mx" "$bar" "$thr" "$gc" \
        "$(awk -v k="$gp" 'BEGIN { print k / 1024 }')" "$(awk -v k="$lp" 'BEGIN { print k / 1024 }')" >> "$TABLE"
done
echo >&2
echo >> "$TABLE"
echo "Load average after the run: $(cut -d ' ' -f 1-3 /proc/loadavg)." >> "$TABLE"
echo "lumen's kernels on this CPU: $(field simd "$l") (run-time dispatch: avx512, avx2 or portable)." >> "$TABLE"
cat "$TABLE"
echo
echo "(images and RESULT lines: $OUT/*.png, $LOG)"
