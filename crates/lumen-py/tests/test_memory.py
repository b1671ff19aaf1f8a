"""A render whose memory the system refuses raises LumenError, never aborts.

The child process renders once small (so that its thread pool and
allocator arenas exist), then limits its own address space
(``setrlimit(RLIMIT_AS)``) to what it has plus room for the 8-byte-a-sample
colour and depth target of a W x W render and half of the 4-byte-a-pixel
output image. The target is allocated, the final copy (``try_resolve``) is
refused: before issue 13 that copy aborted the interpreter ("memory
allocation failed", SIGABRT).
"""

import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent(
    """
    import resource
    import numpy as np
    import lumen_render as lr

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)
    scene = lr.Scene()
    scene.add(lr.Mesh.from_arrays(v, [[0, 1, 2]]), lr.Material(diffuse=(0.8, 0.2, 0.1)))
    scene.add_light(lr.Light.directional((0, 0, 1)))
    cam = lr.Camera.look_at((0.3, 0.3, 3), (0.3, 0.3, 0))
    assert scene.render(64, 64, camera=cam)[..., :3].std() > 0
    w = {w}
    with open("/proc/self/status") as f:
        vm = next(int(l.split()[1]) for l in f if l.startswith("VmSize:")) * 1024
    limit = vm + 8 * w * w + 2 * w * w
    resource.setrlimit(resource.RLIMIT_AS, (limit, resource.getrlimit(resource.RLIMIT_AS)[1]))
    try:
        scene.render(w, w, camera=cam)
        print("rendered")
    except lr.LumenError as e:
        print("LumenError:", e)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc and RLIMIT_AS")
def test_a_render_the_system_cannot_hold_raises_lumen_error():
    out = subprocess.run(
        [sys.executable, "-c", CHILD.format(w=8000)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, (out.returncode, out.stderr[-2000:])
    line = out.stdout.strip().splitlines()[-1]
    assert line.startswith("LumenError: could not allocate"), out.stdout + out.stderr
    assert "8000x8000 output image" in line, line
