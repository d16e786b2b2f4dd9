# Type stubs of the overcast package (the compiled overcast._overcast, re-exported).
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class Error(RuntimeError):
    message: str
    module: str  # "format", "baker", "runtime"
    code: str  # the module's code name: "bad_section_content", "bad_input", "cancelled", ...
    exit_code: int  # what the command line exits with for this error
    ovc: Optional[str]  # "OVC0011" for container errors, else None

class Cancelled(Error): ...

ArrayLike = npt.ArrayLike

class Level:
    @property
    def path(self) -> str: ...
    @property
    def version(self) -> tuple[int, int]: ...
    @property
    def metadata(self) -> Any: ...
    @property
    def layout(self) -> dict[str, Any]: ...
    @property
    def probe_positions(self) -> npt.NDArray[np.float32]: ...  # (N, 3), read-only view
    @property
    def probe_flags(self) -> npt.NDArray[np.uint32]: ...  # (N,), read-only view
    @property
    def probe_sh_records(self) -> npt.NDArray[np.uint8]: ...  # (N, 24), read-only view
    @property
    def occlusion_records(self) -> npt.NDArray[np.uint64]: ...  # (N,), read-only view
    @property
    def vertex_records(self) -> npt.NDArray[np.uint32]: ...  # (V,), read-only view
    @property
    def meshes(self) -> list[dict[str, Any]]: ...
    def probe_sh(self) -> npt.NDArray[np.float32]: ...  # (N, 9, 3)
    def probe_irradiance(self, normal: Sequence[float] = (0.0, 1.0, 0.0)) -> npt.NDArray[np.float32]: ...  # (N, 3)
    def vertex_lighting(self, scene: str, *, any_scene: bool = False) -> list[dict[str, Any]]: ...
    def vertex_luminance(self) -> npt.NDArray[np.float32]: ...  # (V, 2)
    def inspect(self) -> dict[str, Any]: ...
    def sample(self, points: ArrayLike, *, at: str = "surface", occlusion: bool = True) -> npt.NDArray[np.float32]: ...
    def audit(
        self,
        *,
        budget: str = "ps4",
        camera_path: Union[str, ArrayLike, None] = None,
        radius: Optional[float] = None,
        atlas_blocks: int = ...,
        slot_probes: int = ...,
    ) -> dict[str, Any]: ...

def open(path: str) -> Level: ...
def inspect(path: str) -> dict[str, Any]: ...
def validate(path: str) -> dict[str, Any]: ...
def audit(
    path: str,
    *,
    budget: str = "ps4",
    camera_path: Union[str, ArrayLike, None] = None,
    radius: Optional[float] = None,
    atlas_blocks: int = ...,
    slot_probes: int = ...,
) -> dict[str, Any]: ...
def bake(
    scene: str,
    output: str,
    *,
    sky: str = "cie-overcast:1",
    spacing: float = 1.0,
    bounds: Optional[Sequence[float]] = None,
    probes: Union[str, ArrayLike, None] = None,
    rays: int = 256,
    probe_rays_max: int = 0,
    probe_noise: float = 0.1,
    bounces: int = 16,
    bounce_cache: str = "on",
    occlusion_rays: int = 256,
    occlusion_model: str = "box",
    vertex_lighting: str = "all",
    mesh_lighting: str = "auto",
    light_sources: str = "auto",
    cell: float = 16.0,
    threads: int = 0,
    seed: int = 1,
    keep_authoring: bool = False,
    max_memory: Optional[str] = None,
    progress: Optional[Callable[[str, float], Optional[bool]]] = None,
) -> dict[str, Any]: ...
def convert(
    output: str,
    positions: ArrayLike,
    sh: ArrayLike,
    *,
    ray_directions: Optional[ArrayLike] = None,
    ray_distances: Optional[ArrayLike] = None,
    occlusion_max_distance: Optional[float] = None,
    cell: float = 16.0,
    keep_authoring: bool = False,
    dering: bool = False,
    compress: bool = False,
) -> dict[str, Any]: ...
