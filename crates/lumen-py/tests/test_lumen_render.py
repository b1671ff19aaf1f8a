"""pytest suite of the lumen_render Python package."""

import json
import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import lumen_render as lr

ROOT = Path(__file__).resolve().parents[3]
SPHERES = ROOT / "scenes" / "spheres.toml"


def tetra_scene():
    v = np.array([[0, 0, 0.5], [0.5, 0, -0.3], [-0.5, 0, -0.3], [0, 0.8, 0]], dtype=np.float64)
    f = np.array([[0, 1, 3], [1, 2, 3], [2, 0, 3], [0, 2, 1]])
    scene = lr.Scene(background=(0.0, 0.0, 0.2))
    mesh = lr.Mesh.from_arrays(v, f)
    a = scene.add(mesh, lr.Material(diffuse=(0.9, 0.2, 0.1)))
    b = scene.add(mesh, lr.Material(diffuse=(0.1, 0.9, 0.2)), transform=np.array(
        [[1, 0, 0, 1.2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))
    scene.add_light(lr.Light.directional((0, 0.5, 1)))
    return scene, a, b


def test_render_a_file_gives_rgba_depth_and_ids():
    rgba = lr.render(SPHERES, 64, 48)
    assert rgba.shape == (48, 64, 4) and rgba.dtype == np.uint8
    assert rgba[..., 3].min() == 255
    assert rgba[..., :3].std() > 5  # a picture, not a flat colour
    rgba2, depth, ids = lr.render(SPHERES, 64, 48, depth=True, ids=True)
    np.testing.assert_array_equal(rgba, rgba2)
    assert depth.dtype == np.float32 and depth.shape == (48, 64)
    assert ids.dtype == np.uint32 and ids.shape == (48, 64)
    # Depth and IDs cover the same pixels (same camera, no supersampling).
    np.testing.assert_array_equal(depth > 0, ids > 0)
    assert set(np.unique(ids)) - {0}, "some object drawn"


def test_a_scene_from_arrays_renders_each_object_with_its_id():
    scene, a, b = tetra_scene()
    assert (a, b) == (1, 2) and scene.object_count == 2 and scene.triangle_count == 8
    cam = lr.Camera.look_at((0.6, 0.4, 3.0), (0.6, 0.3, 0.0), fovy=40)
    rgba, depth, ids = scene.render(96, 64, camera=cam, depth=True, ids=True)
    assert set(np.unique(ids)) == {0, 1, 2}
    # The left object is red, the right one green, the background blue.
    left = rgba[ids == 1][:, :3].mean(axis=0)
    right = rgba[ids == 2][:, :3].mean(axis=0)
    assert left[0] > left[1] and right[1] > right[0]
    bg = rgba[ids == 0][:, :3]
    assert (bg[:, 2] > bg[:, 0]).all()
    # Depth: about the camera's distance (3) minus the front of the model.
    d = depth[ids > 0]
    assert 2.0 < d.min() < d.max() < 4.0
    assert (depth[ids == 0] == 0).all()


def test_the_turntable_camera_is_the_default_and_moves_with_azimuth():
    scene, _, _ = tetra_scene()
    a = scene.render(48, 48)
    b = scene.render(48, 48, azimuth=90.0)
    assert a.shape == (48, 48, 4) and not np.array_equal(a, b)
    cam = lr.Camera.orbit(scene, azimuth=90.0)
    np.testing.assert_array_equal(b, scene.render(48, 48, camera=cam))
    fovy, near, far = cam.perspective
    assert fovy == 45.0 and 0 < near < far
    v = cam.view_matrix()
    assert v.shape == (4, 4) and abs(np.linalg.det(v[:3, :3]) - 1) < 1e-5


def test_vertex_colors_and_normals_are_used():
    v = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]
    f = [[0, 1, 2]]
    colors = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    scene = lr.Scene()
    scene.add(lr.Mesh.from_arrays(v, f, normals=[[0, 0, 1]] * 3, colors=colors),
              lr.Material(diffuse=(1, 1, 1), ambient=(0, 0, 0)))
    scene.add_light(lr.Light.directional((0, 0, 1)))
    img = scene.render(64, 64, camera=lr.Camera.look_at((0, 0, 3), (0, 0, 0)))
    # Bottom left is red, bottom right green, top blue.
    assert img[50, 18, 0] > img[50, 18, 1]
    assert img[50, 46, 1] > img[50, 46, 0]
    assert img[15, 32, 2] > img[15, 32, 0]


@pytest.mark.parametrize("kwargs, match", [
    (dict(vertices=[[0, 0]], faces=[[0, 0, 0]]), "vertices"),
    (dict(vertices=[[0, 0, 0]], faces=[[0, 1, 2]]), "refers to vertex 1"),
    (dict(vertices=[[0, 0, np.nan]], faces=[[0, 0, 0]]), "NaN"),
    (dict(vertices=[[0, 0, 0]], faces=[[0, 0, 0]], normals=[[0, 0, 1], [0, 0, 1]]), "normals"),
    (dict(vertices=[[0, 0, 0]], faces=[[0, 0, 0]], colors=[[1, 1]]), "colors"),
])
def test_bad_arrays_raise_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        lr.Mesh.from_arrays(**kwargs)


def test_lumen_errors_carry_lumens_messages(tmp_path):
    with pytest.raises(lr.LumenError, match="unknown input type"):
        lr.render(tmp_path / "model.xyz", 8, 8)
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"glTF\x02\x00\x00\x00junk")
    with pytest.raises(lr.LumenError, match="bad.glb"):
        lr.render(bad, 8, 8)
    with pytest.raises(ValueError, match="out of range"):
        lr.render(SPHERES, 0, 8)
    with pytest.raises(ValueError, match="unknown shading"):
        lr.render(SPHERES, 8, 8, shading="glossy")
    with pytest.raises(ValueError, match="camera 3"):
        lr.render(SPHERES, 8, 8, camera=3)


def test_the_gil_is_released_while_rendering():
    # A Python thread keeps counting while another renders: with the GIL
    # held it could not run at all during the render.
    scene = lr.Scene()
    scene.add(lr.Mesh.sphere(256, 128))
    scene.add_light(lr.Light.directional((0, 0, 1)))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    start = time.perf_counter()
    for _ in range(3):
        scene.render(512, 512, ssaa=2, threads=1)
    end = time.perf_counter()
    done.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert len(during) >= 3, f"{len(during)} ticks in {end - start:.3f} s"


def test_batch_writes_outputs_and_reports_bad_files(tmp_path):
    models = tmp_path / "models"
    models.mkdir()
    (models / "spheres.toml").write_text(SPHERES.read_text())
    (models / "broken.gltf").write_text("{ not json")
    out = tmp_path / "out"
    lines = lr.batch([models], out, size=(32, 24), views=2, depth="npy", ids=True)
    by = {(l["key"], l["view"]): l for l in lines}
    assert by[("spheres.toml", 0)]["status"] == "ok"
    assert by[("spheres.toml", 1)]["status"] == "ok"
    assert by[("broken.gltf", None)]["status"] == "error"
    assert "broken.gltf" in by[("broken.gltf", None)]["error"]
    depth = np.load(out / "spheres.toml" / "001.depth.npy")
    assert depth.dtype == np.float32 and depth.shape == (24, 32) and depth.max() > 0
    report = [json.loads(l) for l in (out / "report.jsonl").read_text().splitlines()]
    assert len(report) == len(lines) == 3
    again = lr.batch([models], out, size=(32, 24), views=2, depth="npy", ids=True)
    assert {l["status"] for l in again if l["key"] == "spheres.toml"} == {"skipped"}
    with pytest.raises(ValueError):
        lr.batch([models], out, depth="exr")


def test_dask_local_cluster_renders_a_directory(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    import sys
    sys.path.insert(0, str(ROOT / "examples"))
    import dask_render

    models = tmp_path / "models"
    (models / "sub").mkdir(parents=True)
    for i in range(3):
        (models / f"s{i}.toml").write_text(SPHERES.read_text())
    (models / "sub" / "s3.toml").write_text(SPHERES.read_text())
    (models / "sub" / "bad.glb").write_bytes(b"nope")
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        lines = dask_render.render_directory(client, str(models), str(out), views=2, size=(24, 24))
    ok = [l for l in lines if l["status"] == "ok"]
    bad = [l for l in lines if l["status"] == "error"]
    assert len(ok) == 4 * 2 and len(bad) == 1
    for l in ok:
        for f in l["outputs"]:
            assert os.path.getsize(f) > 0
