"""The terrain base class: a frozen dataclass of parameters that builds a height grid and a MuJoCo scene.

Geometry (legged_gym conventions): a square tile of ``tile_size_m`` (8 m) centred on the world origin,
where the robot starts at (0, 0) facing +x; around it a flat margin of ``margin_m`` at the height of
the tile's edge (every point outside the tile takes the height of the nearest tile point), so a robot
that walks past the edge keeps walking. Heights are sampled every ``resolution_m`` (0.05 m).
"""

from __future__ import annotations

import abc
import functools
import math
from dataclasses import asdict, dataclass, field
from typing import Any, ClassVar

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.grid import HeightGrid

MAX_VERTICES_PER_SIDE = 4001


def check_real(
    owner: str,
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
) -> float:
    """Return ``value`` as a float, or raise TerrainError unless it is a finite number in range.

    The range is ``[low, high]`` (``(low, high]`` with ``low_open``); a bound of None is unbounded.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TerrainError(f"{owner}.{name} must be a number, got {value!r} ({type(value).__name__})")
    value = float(value)
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and value > high
    if not math.isfinite(value) or too_low or too_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        allowed = f"{'(' if low_open or low is None else '['}{lo}, {hi}]"
        raise TerrainError(f"{owner}.{name} = {value!r} is out of range; allowed: {allowed}")
    return value


def check_seed(owner: str, value: Any) -> int:
    """Return ``value`` as an int, or raise TerrainError unless it is a non-negative integer."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise TerrainError(f"{owner}.seed must be a non-negative integer, got {value!r}")
    return int(value)


@dataclass(frozen=True, kw_only=True)
class Terrain(abc.ABC):
    """A terrain kind: subclasses add their parameters and define the heights on the tile.

    Attributes:
        tile_size_m: Side of the square tile (m).
        margin_m: Width of the flat margin around the tile (m).
        resolution_m: Horizontal distance between height samples (m).
        name: A label (the registry's name, for example ``"uphill_slope"``); defaults to the kind.
    """

    kind: ClassVar[str] = ""

    tile_size_m: float = 8.0
    margin_m: float = 2.0
    resolution_m: float = 0.05
    name: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        owner = type(self).__name__
        check_real(owner, "resolution_m", self.resolution_m, 0.0, 1.0, low_open=True)
        check_real(owner, "tile_size_m", self.tile_size_m, 0.0, None, low_open=True)
        check_real(owner, "margin_m", self.margin_m, 0.0)
        for attr in ("tile_size_m", "margin_m"):
            cells = getattr(self, attr) / (2.0 if attr == "tile_size_m" else 1.0) / self.resolution_m
            if abs(cells - round(cells)) > 1e-6:
                raise TerrainError(
                    f"{owner}.{attr} must be a whole number of cells of resolution_m = {self.resolution_m}"
                    f" ({'half the tile' if attr == 'tile_size_m' else 'the margin'} is {cells:g} cells)"
                )
        if 2 * self._half_cells + 1 > MAX_VERTICES_PER_SIDE:
            raise TerrainError(
                f"{owner}: {2 * self._half_cells + 1} height samples per side is too many; allowed at most"
                f" {MAX_VERTICES_PER_SIDE} (use a coarser resolution_m or a smaller tile or margin)"
            )
        if not isinstance(self.name, str):
            raise TerrainError(f"{owner}.name must be a string, got {self.name!r}")
        if not self.name:
            object.__setattr__(self, "name", self.kind)
        self._validate()

    def _validate(self) -> None:
        """Check the kind's own parameters; raise TerrainError on a bad one."""

    @abc.abstractmethod
    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Heights (m) at points ``(x, y)`` of the tile, all within ``[-T/2, T/2]``, broadcast together."""

    @property
    def _half_cells(self) -> int:
        return round((self.tile_size_m / 2.0 + self.margin_m) / self.resolution_m)

    @property
    def edge_distance_m(self) -> float:
        """Distance from the centre (the start) to the tile edge along +x (m)."""
        return self.tile_size_m / 2.0

    def heights(self) -> HeightGrid:
        """The height grid over the tile and its margin (computed once per terrain, then cached)."""
        return _height_grid(self)

    def height_at(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Ground height (m) at world points ``(x, y)``, as MuJoCo collides with and renders it."""
        return self.heights().height_at(x, y)

    @property
    def start_height(self) -> float:
        """Ground height at the origin, where the robot starts (m)."""
        return float(self.height_at(0.0, 0.0))

    def add_to_spec(self, spec: mujoco.MjSpec) -> mujoco.MjsGeom:
        """Add the ground geom, a skybox, the ground material and lights to ``spec``; return the geom."""
        from quadrupedgpt.terrain import scene

        material = scene.add_assets_and_lights(spec, self)
        return self._add_ground(spec, material)

    def _add_ground(self, spec: mujoco.MjSpec, material: str) -> mujoco.MjsGeom:
        from quadrupedgpt.terrain import scene

        return scene.add_height_field(spec, self.heights(), material)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a dict that :func:`quadrupedgpt.terrain.terrain_from_dict` reads back."""
        return {"kind": self.kind, **asdict(self)}


@functools.lru_cache(maxsize=32)
def _height_grid(terrain: Terrain) -> HeightGrid:
    n = terrain._half_cells
    coords = np.arange(-n, n + 1) * terrain.resolution_m
    half = terrain.tile_size_m / 2.0
    clamped = np.clip(coords, -half, half)
    heights = terrain._tile_heights(clamped[None, :], clamped[:, None])
    heights = np.broadcast_to(np.asarray(heights, dtype=float), (2 * n + 1, 2 * n + 1)) + 0.0  # no -0.0
    return HeightGrid(heights=heights, resolution_m=terrain.resolution_m)
