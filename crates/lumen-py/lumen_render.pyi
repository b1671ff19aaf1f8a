"""Type stubs of lumen_render, the Python package of lumen (PyPI: lumen-render)."""

from os import PathLike
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
INPUT_EXTENSIONS: Tuple[str, ...]

_Vec3 = Tuple[float, float, float]
_Path = Union[str, "PathLike[str]"]
_Image = npt.NDArray[np.uint8]

class LumenError(Exception):
    """An error from lumen; the message names the file and what is wrong."""

class Mesh:
    @staticmethod
    def from_arrays(
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
    ) -> "Mesh": ...
    @staticmethod
    def sphere(slices: int = 32, stacks: int = 16) -> "Mesh": ...
    @staticmethod
    def cube() -> "Mesh": ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...

class Material:
    def __init__(
        self,
        diffuse: _Vec3 = (0.8, 0.8, 0.8),
        ambient: Optional[_Vec3] = None,
        specular: _Vec3 = (0.0, 0.0, 0.0),
        shininess: float = 0.0,
        emission: _Vec3 = (0.0, 0.0, 0.0),
        alpha: float = 1.0,
    ) -> None: ...

class Light:
    @staticmethod
    def directional(direction: _Vec3, color: _Vec3 = (1.0, 1.0, 1.0)) -> "Light": ...
    @staticmethod
    def point(
        position: _Vec3, color: _Vec3 = (1.0, 1.0, 1.0), attenuation: _Vec3 = (1.0, 0.0, 0.0)
    ) -> "Light": ...
    @staticmethod
    def spot(
        position: _Vec3,
        direction: _Vec3,
        cutoff: float = 30.0,
        exponent: float = 0.0,
        color: _Vec3 = (1.0, 1.0, 1.0),
    ) -> "Light": ...

class Camera:
    @staticmethod
    def look_at(
        eye: _Vec3,
        target: _Vec3,
        up: _Vec3 = (0.0, 1.0, 0.0),
        fovy: float = 45.0,
        near: float = 0.1,
        far: float = 100.0,
    ) -> "Camera": ...
    @staticmethod
    def orbit(
        scene: "Scene", azimuth: float = 0.0, elevation: float = 20.0, aspect: float = 1.0
    ) -> "Camera": ...
    def view_matrix(self) -> npt.NDArray[np.float32]: ...
    def projection_matrix(self, aspect: float = 1.0) -> npt.NDArray[np.float32]: ...
    @property
    def position(self) -> _Vec3: ...
    @property
    def perspective(self) -> Optional[Tuple[float, float, float]]: ...

_CameraArg = Union[None, Camera, int]
# The image alone, or a tuple of the image and the requested extras, in the
# order depth (float32), ids (uint32), normals (uint8).
_Result = Union[_Image, Tuple[Any, ...]]

class Scene:
    def __init__(self, background: _Vec3 = (0.0, 0.0, 0.0)) -> None: ...
    def add(
        self,
        mesh: Mesh,
        material: Optional[Material] = None,
        transform: Optional[npt.ArrayLike] = None,
        name: Optional[str] = None,
        double_sided: bool = True,
    ) -> int: ...
    def add_light(self, light: Light, eye_space: bool = False) -> None: ...
    def bounds(self) -> Optional[Tuple[_Vec3, _Vec3]]: ...
    @property
    def triangle_count(self) -> int: ...
    @property
    def object_count(self) -> int: ...
    def render(
        self,
        width: int,
        height: int,
        camera: _CameraArg = None,
        shading: Optional[str] = None,
        azimuth: float = 0.0,
        elevation: float = 20.0,
        ssaa: int = 1,
        srgb: Optional[bool] = None,
        depth: bool = False,
        ids: bool = False,
        normals: bool = False,
        threads: Optional[int] = None,
    ) -> _Result: ...

def load(path: _Path) -> Scene: ...
def render(
    path: _Path,
    width: int = 512,
    height: int = 512,
    shading: Optional[str] = None,
    camera: _CameraArg = None,
    azimuth: float = 0.0,
    elevation: float = 20.0,
    ssaa: int = 1,
    srgb: Optional[bool] = None,
    depth: bool = False,
    ids: bool = False,
    normals: bool = False,
    threads: Optional[int] = None,
) -> _Result: ...
def batch(
    inputs: Sequence[_Path],
    outdir: _Path,
    size: Tuple[int, int] = (512, 512),
    views: int = 1,
    elevation: float = 20.0,
    shading: Optional[str] = None,
    ssaa: int = 1,
    depth: Optional[str] = None,
    normals: bool = False,
    ids: bool = False,
    shard: Optional[Tuple[int, int]] = None,
    threads: Optional[int] = None,
    overwrite: bool = False,
    report: Optional[_Path] = None,
) -> list[dict[str, Any]]: ...

run_batch = batch
