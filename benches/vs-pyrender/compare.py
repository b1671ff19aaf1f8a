"""Throughput of lumen (batch and the Python package) against pyrender
(OSMesa, Mesa's llvmpipe) and pybullet's TinyRenderer: the shared glTF
models x 8 turntable views at 512x512, RGB + depth, same cameras, in one
run. Prints a table (images per second) and the mean absolute depth
difference against lumen over pixels both cover. See README.md."""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

import numpy as np

import lumen_render as lr


def models(root: Path) -> list[Path]:
    out = []
    for d in sorted(root.iterdir()):
        if d.is_dir():
            files = sorted(p for p in d.iterdir() if p.suffix.lower() in (".glb", ".gltf"))
            if files:
                out.append(files[0])
    return out


def cameras(path: Path, views: int, size: int):
    scene = lr.load(path)
    return scene, [lr.Camera.orbit(scene, azimuth=360.0 * i / views, elevation=20.0, aspect=1.0) for i in range(views)]


_CAMERAS: dict = {}


def shared_cameras(path: Path, views: int):
    """lumen's turntable cameras of a model, computed once before any timing
    (the peers get them for free)."""
    if path not in _CAMERAS:
        _CAMERAS[path] = cameras(path, views, 0)[1]
    return _CAMERAS[path]


def run_lumen_batch(lumen: str, paths: list[Path], views: int, size: int, tmp: Path) -> float:
    manifest = tmp / "models.txt"
    manifest.write_text("".join(f"{p}\n" for p in paths))
    out = tmp / "batch-out"
    shutil.rmtree(out, ignore_errors=True)
    t = time.perf_counter()
    r = subprocess.run([lumen, "batch", str(manifest), "-o", str(out), "--views", str(views),
                        "--size", f"{size}x{size}", "--depth", "npy", "--quiet"])
    dt = time.perf_counter() - t
    if r.returncode != 0:
        print(f"lumen batch exited {r.returncode}; see {out}/report.jsonl", file=sys.stderr)
    return dt


def run_lumen_python(paths, views, size, threads):
    depths = {}
    load = 0.0
    t = time.perf_counter()
    for p in paths:
        t0 = time.perf_counter()
        scene = lr.load(p)
        load += time.perf_counter() - t0
        for i, cam in enumerate(shared_cameras(p, views)):
            _, depth = scene.render(size, size, camera=cam, depth=True, threads=threads)
            depths[(p, i)] = depth
    return time.perf_counter() - t, load, depths


def run_pyrender(paths, views, size):
    import pyrender
    import trimesh

    r = pyrender.OffscreenRenderer(size, size)
    depths = {}
    errors = 0
    load = 0.0
    t = time.perf_counter()
    for p in paths:
        t0 = time.perf_counter()
        try:
            tm = trimesh.load(str(p), force="scene")
            scene = pyrender.Scene.from_trimesh_scene(tm, ambient_light=np.full(3, 0.2))
        except Exception as e:  # a model pyrender cannot read
            print(f"pyrender: {p.name}: {e}", file=sys.stderr)
            errors += 1
            continue
        finally:
            load += time.perf_counter() - t0
        cams = shared_cameras(p, views)
        light = scene.add(pyrender.DirectionalLight(intensity=3.0), pose=np.eye(4))
        for i, cam in enumerate(cams):
            fovy, near, far = cam.perspective
            pose = np.linalg.inv(cam.view_matrix().astype(np.float64))
            node = scene.add(pyrender.PerspectiveCamera(yfov=np.radians(fovy), znear=near, zfar=far, aspectRatio=1.0), pose=pose)
            scene.set_pose(light, pose)
            _, depth = r.render(scene)
            scene.remove_node(node)
            depths[(p, i)] = depth
    dt = time.perf_counter() - t
    r.delete()
    return dt, load, depths, errors


def run_pybullet(paths, views, size, tmp: Path):
    import pybullet as pb
    import trimesh

    pb.connect(pb.DIRECT)
    depths = {}
    load = 0.0
    t = time.perf_counter()
    for p in paths:
        pb.resetSimulation()
        t0 = time.perf_counter()
        try:
            mesh = trimesh.load(str(p), force="scene").to_geometry()
            obj = tmp / (p.stem + ".obj")
            mesh.export(obj)
            vs = pb.createVisualShape(pb.GEOM_MESH, fileName=str(obj))
            pb.createMultiBody(baseVisualShapeIndex=vs)
        except Exception as e:
            print(f"pybullet: {p.name}: {e}", file=sys.stderr)
            continue
        finally:
            load += time.perf_counter() - t0
        cams = shared_cameras(p, views)
        for i, cam in enumerate(cams):
            fovy, near, far = cam.perspective
            view = cam.view_matrix().astype(np.float64).T.flatten().tolist()  # column-major
            proj = cam.projection_matrix(1.0).astype(np.float64).T.flatten().tolist()
            _, _, _, zbuf, _ = pb.getCameraImage(size, size, viewMatrix=view, projectionMatrix=proj,
                                                 renderer=pb.ER_TINY_RENDERER)
            d = np.asarray(zbuf, dtype=np.float64).reshape(size, size)
            # Window depth to eye distance; the far plane (clear value) = nothing.
            z = far * near / (far - (far - near) * d)
            z[d >= 0.999999] = 0.0
            depths[(p, i)] = z
    dt = time.perf_counter() - t
    pb.disconnect()
    return dt, load, depths


def depth_diff(ref, other):
    diffs, rel = [], []
    for k, d in other.items():
        a = ref.get(k)
        if a is None:
            continue
        both = (a > 0) & (d > 0)
        if both.any():
            diffs.append(np.abs(a[both] - d[both]).mean())
            rel.append((np.abs(a[both] - d[both]) / a[both]).mean())
    if not diffs:
        return "n/a"
    return f"{np.mean(diffs):.4g} (rel. {100 * np.mean(rel):.2f} %)"


def main() -> int:
    here = Path(__file__).resolve().parent
    root = here.parents[1]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", type=Path, default=root.parent / "shared" / "assets" / "gltf")
    ap.add_argument("--views", type=int, default=8)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--lumen", default=str(root / "target" / "release" / "lumen"))
    ap.add_argument("--skip", nargs="*", default=[], help="peers to skip: pyrender pybullet batch")
    args = ap.parse_args()
    paths = []
    for p in models(args.models):
        try:
            shared_cameras(p, args.views)
            paths.append(p)
        except lr.LumenError as e:
            # Left out for every renderer, so that all render the same set.
            print(f"left out (lumen cannot read it): {e}")
    n = len(paths) * args.views
    cores = os.cpu_count()
    print(f"{len(paths)} models x {args.views} views at {args.size}x{args.size}, RGB + depth; {cores} cores")
    for p in paths:
        shared_cameras(p, args.views)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if "batch" not in args.skip and Path(args.lumen).exists():
            dt = run_lumen_batch(args.lumen, paths, args.views, args.size, tmp)
            rows.append(("lumen batch (all cores, a model per thread; PNG + .npy written)", dt, None, "(same renderer as below)"))
        dt, load, ref = run_lumen_python(paths, args.views, args.size, None)
        rows.append(("lumen_render Python, all cores per image", dt, load, "reference"))
        dt1, load1, _ = run_lumen_python(paths, args.views, args.size, 1)
        rows.append(("lumen_render Python, 1 thread", dt1, load1, "reference"))
        if "pyrender" not in args.skip:
            try:
                dt, load, d, errors = run_pyrender(paths, args.views, args.size)
                rows.append((f"pyrender + OSMesa (llvmpipe){'; %d models failed' % errors if errors else ''}", dt, load, depth_diff(ref, d)))
            except Exception as e:
                print(f"pyrender did not run: {e}", file=sys.stderr)
        if "pybullet" not in args.skip:
            try:
                dt, load, d = run_pybullet(paths, args.views, args.size, tmp)
                rows.append(("pybullet TinyRenderer (1 thread; load = trimesh to OBJ + pybullet)", dt, load, depth_diff(ref, d)))
            except Exception as e:
                print(f"pybullet did not run: {e}", file=sys.stderr)
    print()
    print("| renderer | seconds in all | images/s in all | of which loading, s | images/s rendering only | mean abs depth difference vs lumen (scene units) |")
    print("|---|---|---|---|---|---|")
    for name, dt, load, diff in rows:
        if load is None:
            print(f"| {name} | {dt:.2f} | {n / dt:.1f} | - | - | {diff} |")
        else:
            print(f"| {name} | {dt:.2f} | {n / dt:.1f} | {load:.2f} | {n / max(dt - load, 1e-9):.1f} | {diff} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
