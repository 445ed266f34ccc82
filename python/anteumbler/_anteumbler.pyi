"""Type stubs of the extension module (see ``python/src/lib.rs`` for the full docs)."""
from os import PathLike
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Vec3 = Tuple[float, float, float] | Sequence[float]
_F64 = npt.NDArray[np.float64]
_C128 = npt.NDArray[np.complex128]
_ArrayLike = npt.ArrayLike

__version__: str

class AnteumblerError(Exception):
    """Bad input (naming the file or field) or a failed computation: the CLI's one line."""

class Scene:
    @staticmethod
    def load(path: _Path) -> "Scene":
        """Loads a glTF 2.0 (.gltf, .glb), OBJ or Sionna RT (.xml, Mitsuba 3 with PLY/OBJ meshes)
        scene file."""
    @staticmethod
    def builtin(name: str) -> "Scene":
        """One of the built-in scenes (``hall``, ``office``)."""
    @property
    def name(self) -> str: ...
    @property
    def triangles(self) -> npt.NDArray[np.float32]:
        """float32 ``[n, 3, 3]`` (triangle, vertex, xyz), metres."""
    @property
    def triangle_material(self) -> npt.NDArray[np.uint32]:
        """uint32 ``[n]``: index into ``materials``."""
    @property
    def triangle_object(self) -> npt.NDArray[np.uint32]:
        """uint32 ``[n]``: index into ``objects``."""
    @property
    def materials(self) -> list[str]: ...
    @property
    def material_kinds(self) -> list[str]: ...
    @property
    def material_thickness_m(self) -> _F64: ...
    @property
    def objects(self) -> list[str]: ...
    def __len__(self) -> int: ...

class Paths:
    @property
    def delay_s(self) -> _F64:
        """float64 ``[n]``, seconds."""
    @property
    def a(self) -> _C128:
        """complex128 ``[n]``: coefficients with both antennas' patterns."""
    @property
    def gain_db(self) -> _F64: ...
    @property
    def interactions(self) -> list[list[str]]:
        """``reflection`` / ``transmission`` / ``diffraction`` / ``diffuse`` per path, from the tx."""
    @property
    def interaction_codes(self) -> npt.NDArray[np.int8]:
        """int8 ``[n, depth]``: 0 R, 1 T, 2 D, -1 past the last interaction."""
    @property
    def vertices_m(self) -> _F64:
        """float64 ``[n, depth, 3]``, NaN past the last interaction."""
    @property
    def num_interactions(self) -> npt.NDArray[np.int64]: ...
    @property
    def materials(self) -> npt.NDArray[np.int64]: ...
    @property
    def frequency_hz(self) -> float: ...
    @property
    def path_gain_db(self) -> float: ...
    @property
    def coherent_gain_db(self) -> float: ...
    def H(self, freqs_hz: _ArrayLike) -> _C128:
        """Channel frequency response at ``freqs_hz`` (its shape)."""
    def __len__(self) -> int: ...

class Antenna:
    @property
    def name(self) -> str: ...
    @property
    def freq_hz(self) -> float: ...
    def field(self, theta_rad: _ArrayLike, phi_rad: _ArrayLike) -> Tuple[_C128, _C128]:
        """``(c_theta, c_phi)`` in the antenna's local frame, broadcast shape."""
    def tilted(self, alpha_deg: float, beta_deg: float) -> "Antenna": ...

class RadioMap:
    @property
    def x_m(self) -> _F64: ...
    @property
    def y_m(self) -> _F64: ...
    @property
    def power_dbm(self) -> _F64:
        """float64 ``[ny, nx]``, dBm, NaN on surfaces."""
    @property
    def tx_m(self) -> _F64: ...
    @property
    def height_m(self) -> float: ...
    @property
    def freq_hz(self) -> float: ...

class Capture:
    def __init__(
        self,
        csi: _ArrayLike,
        *,
        timestamp_low: Optional[Sequence[int]] = None,
        bfee_count: Optional[Sequence[int]] = None,
        rssi: Optional[Sequence[Sequence[int]]] = None,
        noise_dbm: Optional[Sequence[int]] = None,
        agc: Optional[Sequence[int]] = None,
        antenna_sel: Optional[Sequence[int]] = None,
        fake_rate_n_flags: Optional[Sequence[int]] = None,
        states_rad: Optional[Sequence[float]] = None,
        packets_per_state: Optional[int] = None,
    ) -> None: ...
    @property
    def csi(self) -> _C128:
        """complex128 ``[packets, ntx, nrx, 30]``."""
    @property
    def timestamp_low(self) -> npt.NDArray[np.uint32]: ...
    @property
    def bfee_count(self) -> npt.NDArray[np.uint16]: ...
    @property
    def rssi(self) -> npt.NDArray[np.uint8]: ...
    @property
    def noise_dbm(self) -> npt.NDArray[np.int8]: ...
    @property
    def agc(self) -> npt.NDArray[np.uint8]: ...
    @property
    def antenna_sel(self) -> npt.NDArray[np.uint8]: ...
    @property
    def fake_rate_n_flags(self) -> npt.NDArray[np.uint16]: ...
    @property
    def states_rad(self) -> Optional[_F64]: ...
    @property
    def packets_per_state(self) -> Optional[int]: ...
    def __len__(self) -> int: ...

def paths(
    scene: Scene,
    tx: _Vec3,
    rx: _Vec3,
    *,
    freq_hz: float = 5.19e9,
    max_depth: int = 3,
    samples: Optional[int] = None,
    tx_antenna: str = "half_wave_dipole",
    tx_tilt_deg: Tuple[float, float] = (0.0, 0.0),
    rx_antenna: str = "half_wave_dipole",
    rx_tilt_deg: Tuple[float, float] = (0.0, 0.0),
    transmission: bool = True,
    diffraction: bool = False,
    max_edges: int = 2,
    diffraction_depth: Optional[int] = None,
    diffuse: bool = False,
    diffuse_rays: int = 20000,
    sort: str = "delay",
) -> Paths: ...
def antenna(name: str, freq_hz: float = 5.19e9) -> Antenna: ...
def radiomap(
    scenario: str,
    ap: str,
    *,
    antenna: int = 1,
    band: str = "5g40",
    height_m: Optional[float] = None,
    cell_m: float = 0.25,
    diffraction: bool = False,
    max_edges: int = 2,
    diffraction_depth: Optional[int] = None,
    diffuse: bool = False,
    diffuse_rays: int = 20000,
    coupling: bool = True,
) -> RadioMap: ...
def csi(
    scenario: str,
    ap: str,
    plane_deg: float,
    *,
    band: str = "5g40",
    distance_m: Optional[float] = None,
    seed: int = 0,
    hardware: Optional[_Path] = None,
    max_depth: int = 3,
    samples: int = 100000,
    people: bool = True,
    diffraction: bool = False,
    max_edges: int = 2,
    diffraction_depth: Optional[int] = None,
    diffuse: bool = False,
    diffuse_rays: int = 20000,
    offset_m: Optional[tuple[float, float, float]] = None,
    out: Optional[_Path] = None,
    coupling: bool = True,
) -> Capture: ...
def read_dat(path: _Path) -> Capture: ...
def write_dat(path: _Path, capture: Capture) -> None: ...
def estimate(plan: _Path) -> list[dict[str, Any]]: ...
def state_power_ratios(
    capture: Capture,
    tx: int,
    *,
    rotating_rx: int = 0,
    fixed_rx: int = 1,
    packets_per_state: Optional[int] = None,
) -> _F64: ...
def fit_projection(states_rad: Sequence[float], power: Sequence[float]) -> dict[str, float]: ...
def intersect_planes(
    plane_azimuth_rad: Sequence[float],
    projection_rad: Sequence[float],
    weight: Optional[Sequence[float]] = None,
) -> dict[str, Any]: ...
def list_units(
    *,
    scenario: str = "all",
    hardware: Optional[_Path] = None,
    seed: int = 1,
    quick: bool = False,
    repeats: Optional[int] = None,
    packets_per_state: Optional[int] = None,
    max_edges: int = 2,
    only: Sequence[str] = (),
    side_by_side: Optional[Sequence[str]] = None,
    box_study: bool = True,
    coupling: bool = True,
) -> list[str]: ...
def evaluate(
    out: _Path,
    *,
    shard: Optional[Tuple[int, int]] = None,
    scenario: str = "all",
    hardware: Optional[_Path] = None,
    seed: int = 1,
    quick: bool = False,
    repeats: Optional[int] = None,
    packets_per_state: Optional[int] = None,
    max_edges: int = 2,
    only: Sequence[str] = (),
    side_by_side: Optional[Sequence[str]] = None,
    box_study: bool = True,
    coupling: bool = True,
    figure_format: str = "png",
    figure_size: str = "page",
) -> list[str]: ...
def merge(
    dirs: Sequence[_Path], out: _Path, *, figure_format: str = "png", figure_size: str = "page"
) -> None: ...
def audit(
    out: _Path,
    *,
    scenario: Optional[str] = None,
    scene: Optional[_Path] = None,
    aps: Optional[_Path] = None,
    shard: Optional[Tuple[int, int]] = None,
    hardware: Optional[_Path] = None,
    seed: int = 1,
    quick: bool = False,
    max_edges: Optional[int] = None,
    coupling: bool = True,
    flag_deg: float = 10.0,
    positions: int = 1,
    speed_m_s: Optional[float] = None,
    start: Optional[Tuple[float, float]] = None,
    figure_format: str = "png",
    figure_size: str = "page",
) -> Optional[dict[str, Any]]: ...
def code_version() -> str: ...
