#!/usr/bin/env python3
"""The worst hostile files: a generator of small (< 64 KiB) hostile inputs
of every format lumen reads, each pushed to the largest size or work that
lumen's limits still let through under the *default* memory budget, run by
`lumen render` and `lumen info` under `/usr/bin/time` (peak RSS, wall time).

    python3 fuzz/worst.py target/release/lumen /tmp/worst > table.md
    python3 fuzz/worst.py target/release/lumen /tmp/worst png-bomb.gltf fan.obj  # some

It prints a Markdown table: per file its size, the command, the exit status,
the first line of lumen's message, the peak resident memory and the wall
time. A file passes when it ends with status 0 (an image) or 1 (a clear
error) within the memory budget and the time guard; anything else (a
signal, an abort, status 101, the guard) is marked FAIL and the script exits
1. Only the standard library is used (the PNGs are written by hand, the
JPEG is a constant).

The cases, and why each is the worst of its kind:

- glTF zero-filled accessors: accessors without a buffer view cost no file
  bytes; each may hold at most max(2^16, buffer bytes) elements, so a 64 KiB
  file holds about 340 of 2^16 - 1 elements (indices that name vertex 0: every
  triangle degenerate), all distinct (a shared accessor is decoded once).
- glTF instances: one mesh under thousands of nodes, up to the object cap
  (2^16) and the triangle cap (2^24 over all instances).
- glTF with a 1-bit PNG "bomb": 8192 x 8192 texels (the texel cap, 2^26)
  in about 8 KiB of deflate, 1.5 GiB at the 24 bytes a texel the budget
  counts (decoded, RGBA8 and float copies); the same with a JPEG whose
  header says 8192 x 8192; one of 16384 x 16384 (over the cap).
- Scene files: the triangle cap (2^22: two flat-shaded 1024 x 1024
  spheres), the largest
  render the budget allows (11585^2 pixels at 12 bytes), and a traced
  mirror-and-glass box at depth 64 (the ray tree that the path weight does
  not prune, bounded by the per-pixel ray cap).
- OBJ: a fan of 32 700 tiny triangles (one face) and an MTL naming the PNG
  bomb as `map_Kd`; PLY: one face of 16 000 corners; STL: 64 KiB of
  triangles.
"""

import base64
import json
import os
import struct
import subprocess
import sys
import zlib

LIMIT = 64 << 10
GUARD_S = 900


def png(w, h, bit_depth=1, colour=0):
    """A PNG of zeros (black), compressed as hard as zlib can."""
    bpp = {0: 1, 2: 3}[colour]
    row = 1 + (w * bpp * bit_depth + 7) // 8
    raw = b"\0" * (row * h)
    data = zlib.compress(raw, 9)

    def chunk(t, b):
        return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, colour, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", data) + chunk(b"IEND", b"")


# A 16 x 16 baseline JPEG (made once with an encoder; its frame header is
# patched below).
JPEG16 = base64.b64decode(
    "/9j/4AAQSkZJRgABAQAAAQABAAD/2wBDAAgGBgcGBQgHBwcJCQgKDBQNDAsLDBkSEw8UHRofHh0aHBwgJC4n"
    "ICIsIxwcKDcpLDAxNDQ0Hyc5PTgyPC4zNDL/2wBDAQkJCQwLDBgNDRgyIRwhMjIyMjIyMjIyMjIyMjIyMjIy"
    "MjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjIyMjL/wAARCAAQABADASIAAhEBAxEB/8QAHwAAAQUBAQEB"
    "AQEAAAAAAAAAAAECAwQFBgcICQoL/8QAtRAAAgEDAwIEAwUFBAQAAAF9AQIDAAQRBRIhMUEGE1FhByJxFDKB"
    "kaEII0KxwRVS0fAkM2JyggkKFhcYGRolJicoKSo0NTY3ODk6Q0RFRkdISUpTVFVWV1hZWmNkZWZnaGlqc3R1"
    "dnd4eXqDhIWGh4iJipKTlJWWl5iZmqKjpKWmp6ipqrKztLW2t7i5usLDxMXGx8jJytLT1NXW19jZ2uHi4+Tl"
    "5ufo6erx8vP09fb3+Pn6/8QAHwEAAwEBAQEBAQEBAQAAAAAAAAECAwQFBgcICQoL/8QAtREAAgECBAQDBAcF"
    "BAQAAQJ3AAECAxEEBSExBhJBUQdhcRMiMoEIFEKRobHBCSMzUvAVYnLRChYkNOEl8RcYGRomJygpKjU2Nzg5"
    "OkNERUZHSElKU1RVVldYWVpjZGVmZ2hpanN0dXZ3eHl6goOEhYaHiImKkpOUlZaXmJmaoqOkpaanqKmqsrO0"
    "tba3uLm6wsPExcbHyMnK0tPU1dbX2Nna4uPk5ebn6Onq8vP09fb3+Pn6/9oADAMBAAIRAxEAPwCOiiivmj7A"
    "/9k="
)


def jpeg(w, h):
    b = bytearray(JPEG16)
    sof = b.index(b"\xff\xc0")
    b[sof + 5 : sof + 7] = struct.pack(">H", h)
    b[sof + 7 : sof + 9] = struct.pack(">H", w)
    return bytes(b)


def data_uri(mime, b):
    return f"data:{mime};base64," + base64.b64encode(b).decode()


ASSET = {"version": "2.0"}
# Three vertices of a small triangle and a uv per vertex, in one buffer.
# Then 4 bytes of a sparse index (u8 0) and 12 of a sparse value (zeros):
# glTF accessors without a buffer view must be sparse.
TRI = (struct.pack("<9f", -0.5, -0.5, 0, 0.5, -0.5, 0, 0, 0.5, 0) + struct.pack("<6f", 0, 0, 1, 0, 0, 1)
       + b"\0" * 16)
TRI_BUFFER = {"byteLength": len(TRI), "uri": data_uri("application/octet-stream", TRI)}
TRI_VIEWS = [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
             {"buffer": 0, "byteOffset": 60, "byteLength": 1},
             {"buffer": 0, "byteOffset": 64, "byteLength": 12}]
SPARSE = {"count": 1, "indices": {"bufferView": 2, "componentType": 5121}, "values": {"bufferView": 3}}


def zero_filled(component, count, ty):
    """An accessor of zeros (no buffer view) but one sparse element."""
    return {"componentType": component, "count": count, "type": ty, "sparse": SPARSE}
TRI_POS = {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
           "min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 0]}
TRI_UV = {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}


def gltf(doc):
    return json.dumps(doc, separators=(",", ":")).encode()


def zero_filled_gltf():
    """As many distinct zero-filled index accessors of 2^16 as fit."""
    n = 1
    while True:
        doc = zero_filled_doc(n + 1)
        if len(gltf(doc)) >= LIMIT:
            return gltf(zero_filled_doc(n))
        n += 1


def zero_filled_doc(n):
    acc = [TRI_POS] + [zero_filled(5125, 65535, "SCALAR") for _ in range(n)]
    prims = [{"attributes": {"POSITION": 0}, "indices": i + 1} for i in range(n)]
    return {"asset": ASSET, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": prims}], "buffers": [TRI_BUFFER], "bufferViews": TRI_VIEWS,
            "accessors": acc}


def instances_gltf(nodes, prims_per_mesh, count):
    """`nodes` nodes of one mesh of `prims_per_mesh` primitives, each
    naming its own zero-filled index accessor of `count`."""
    acc = [TRI_POS] + [zero_filled(5125, count, "SCALAR")
                       for _ in range(prims_per_mesh)]
    prims = [{"attributes": {"POSITION": 0}, "indices": i + 1} for i in range(prims_per_mesh)]
    return gltf({"asset": ASSET, "scenes": [{"nodes": list(range(nodes))}],
                 "nodes": [{"mesh": 0}] * nodes, "meshes": [{"primitives": prims}],
                 "buffers": [TRI_BUFFER], "bufferViews": TRI_VIEWS, "accessors": acc})


def textured_gltf(image_uri):
    return gltf({"asset": ASSET, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                 "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                             "material": 0}]}],
                 "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
                 "textures": [{"source": 0}], "images": [{"uri": image_uri}],
                 "buffers": [TRI_BUFFER], "bufferViews": TRI_VIEWS,
                 "accessors": [TRI_POS, TRI_UV]})


def glb(json_bytes, bin_bytes):
    j = json_bytes + b" " * (-len(json_bytes) % 4)
    b = bin_bytes + b"\0" * (-len(bin_bytes) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def glb_zero_filled():
    """The same in a GLB: as many zero-filled VEC3 position accessors of
    65 535 elements (non-indexed triangles at the origin) as fit."""
    binary = TRI
    n, prev = 1, None
    while True:
        acc = [TRI_POS] + [dict(zero_filled(5126, 65535, "VEC3"), min=[0, 0, 0], max=[0, 0, 0])
                           for _ in range(n)]
        prims = [{"attributes": {"POSITION": i + 1}} for i in range(n)]
        doc = {"asset": ASSET, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
               "meshes": [{"primitives": prims}],
               "buffers": [{"byteLength": len(binary)}],
               "bufferViews": [{k: v for k, v in view.items()} for view in TRI_VIEWS],
               "accessors": acc}
        out = glb(gltf(doc), binary)
        if len(out) >= LIMIT:
            return prev
        prev = out
        n += 1


def cases(d):
    bomb = png(8192, 8192)
    v = [
        ("glTF", "zero-filled.gltf", zero_filled_gltf(), ["render"]),
        ("GLB", "zero-filled.glb", glb_zero_filled(), ["render"]),
        ("glTF", "instances.gltf", instances_gltf(3700, 16, 768), ["render"]),
        ("glTF + PNG", "png-bomb.gltf", textured_gltf(data_uri("image/png", bomb)), ["render"]),
        ("glTF + JPEG", "jpeg-8192.gltf", textured_gltf(data_uri("image/jpeg", jpeg(8192, 8192))), ["render"]),
        ("glTF + PNG", "png-16384.gltf", textured_gltf(data_uri("image/png", png(16384, 16384))), ["render"]),
        ("scene TOML", "sphere-cap.toml",
         b'[[object]]\nmesh = "sphere"\nslices = 1024\nstacks = 1024\nnormals = "flat"\n' * 2
         + b'[render]\nsize = [1024, 1024]\n', ["render"]),
        ("scene TOML", "big-image.toml",
         b'[[object]]\nmesh = "sphere"\n[render]\nsize = [11585, 11585]\n', ["render"]),
        ("scene TOML", "trace-box.toml", trace_box(64), ["render"]),
        ("OBJ", "fan.obj", obj_fan(), ["render"]),
        ("OBJ + MTL + PNG", "bomb.obj",
         b"mtllib bomb.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n", ["render"]),
        ("PLY", "face.ply", ply_face(), ["render"]),
        ("STL", "many.stl", stl_many(), ["render"]),
    ]
    # The MTL and the PNG named by bomb.obj (each file under 64 KiB).
    with open(os.path.join(d, "bomb.mtl"), "wb") as f:
        f.write(b"newmtl m\nKd 1 1 1\nmap_Kd bomb.png\n")
    with open(os.path.join(d, "bomb.png"), "wb") as f:
        f.write(bomb)
    return v


def trace_box(side):
    """The inside of a box of mirror glass, traced at depth 64."""
    return f"""[materials.glass]
color = 0.1
mirror = 1
transmission = 1
ior = 10

[[object]]
mesh = "cube"
material = "glass"
scale = 3

[[object]]
mesh = "sphere"
material = "glass"
translate = [0.5, 0, -1]

[camera]
eye = [0, 0, 2]
target = [0, 0, 0]

[[light]]
position = [0, 1, 1, 1]

[light_model]
two_sided = true

[render]
renderer = "trace"
depth = 64
size = [{side}, {side}]
""".encode()


def obj_fan():
    # A fourth vertex far off widens the framing, so that the fan is small
    # on screen (else the overdraw cap refuses it).
    s = "v 0 0 0\nv 0.001 0 0\nv 0 0.001 0\nv 100 100 0\nf 1 2 4\nf"
    n = (LIMIT - len(s) - 2) // 2 - 1
    return (s + "".join([" 1", " 2", " 3"][i % 3] for i in range(n)) + "\n").encode()


def ply_face():
    n = 16000
    head = (b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
            b"property float y\nproperty float z\nelement face 1\n"
            b"property list uint uint vertex_indices\nend_header\n")
    verts = struct.pack("<12f", 0, 0, 0, 0.001, 0, 0, 0, 0.001, 0, 100, 100, 0)
    face = struct.pack("<I", n) + b"".join(struct.pack("<I", i % 3) for i in range(n))
    return head + verts + face


def stl_many():
    n = (LIMIT - 84) // 50 - 1
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    return b"\0" * 80 + struct.pack("<I", n) + tri * n


def run(lumen, d, args):
    cmd = ["/usr/bin/time", "-f", "%M %e", lumen, "--quiet"] + args
    try:
        p = subprocess.run(cmd, cwd=d, capture_output=True, text=True, timeout=GUARD_S)
    except subprocess.TimeoutExpired:
        return None, f"still running after {GUARD_S} s", 0, GUARD_S
    lines = p.stderr.strip().splitlines()
    kib, wall = lines[-1].split()
    msg = next((l for l in lines[:-1] if l.strip() and not l.startswith("Command")), "")
    return p.returncode, msg, int(kib), float(wall)


def main():
    lumen = os.path.abspath(sys.argv[1])
    d = sys.argv[2]
    os.makedirs(d, exist_ok=True)
    print("| format | file | bytes | command | status | message | peak RSS | wall |")
    print("|---|---|---:|---|---:|---|---:|---:|")
    bad = 0
    only = set(sys.argv[3:])
    for fmt, name, data, _ in cases(d):
        assert len(data) < LIMIT, (name, len(data))
        if only and name not in only:
            continue
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
        for args in (["render", name, "-o", name + ".png"], ["info", name]):
            code, msg, kib, wall = run(lumen, d, args)
            ok = code in (0, 1) and kib < (2 << 20)
            bad += not ok
            msg = msg.replace("|", "\\|")[:110]
            print(f"| {fmt} | {name} | {len(data)} | {args[0]} | {code}{'' if ok else ' FAIL'} "
                  f"| {msg} | {kib / 1024:.0f} MiB | {wall:.2f} s |", flush=True)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
