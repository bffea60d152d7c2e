"""The map grid: 2D poses, and conversions between world metres and map cells.

The map frame is the robot's pose at the start of the episode (the paper's convention): its origin is
the start position, its x axis the start heading ("east" in the pictures), y to the left ("north").
Cell ``(row, col)`` covers map coordinates ``x in [(col - M/2) s, (col + 1 - M/2) s)`` and
``y in [(row - M/2) s, (row + 1 - M/2) s)`` for a map of ``M x M`` cells of ``s`` metres, so the start
position lies at the corner shared by the four centre cells and the map spans ``[-M s/2, M s/2)``.
Continuous cell coordinates ``(r, c)`` put cell centres at integers: ``c = x / s + M/2 - 1/2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import ConfigError


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position ``(x, y)`` in m and heading ``yaw`` in rad about z."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])

    @classmethod
    def from_matrix(cls, T: np.ndarray) -> Pose2D:
        """The planar part of a 4x4 pose whose x axis is the body's forward axis (world z up)."""
        T = np.asarray(T, dtype=float)
        return cls(float(T[0, 3]), float(T[1, 3]), math.atan2(T[1, 0], T[0, 0]))


@dataclass(frozen=True)
class MapGeometry:
    """An ``M x M`` grid of ``cell_size_m`` cells whose map frame is ``origin`` (a pose in the world)."""

    size_cells: int = 400
    cell_size_m: float = 0.05
    origin: Pose2D = Pose2D(0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not (isinstance(self.size_cells, int) and self.size_cells >= 4):
            raise ConfigError(f"size_cells must be an int >= 4, got {self.size_cells!r}")
        if not (math.isfinite(self.cell_size_m) and self.cell_size_m > 0):
            raise ConfigError(f"cell_size_m must be positive, got {self.cell_size_m!r}")
        if not all(math.isfinite(v) for v in (self.origin.x, self.origin.y, self.origin.yaw)):
            raise ConfigError(f"map origin must be finite, got {self.origin!r}")

    @property
    def shape(self) -> tuple[int, int]:
        return (self.size_cells, self.size_cells)

    @property
    def half_extent_m(self) -> float:
        """Half the side of the map in m: map coordinates lie in ``[-half, half)``."""
        return 0.5 * self.size_cells * self.cell_size_m

    def _rot(self) -> tuple[float, float]:
        return math.cos(self.origin.yaw), math.sin(self.origin.yaw)

    def world_to_map(self, xy: np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` -> map-frame ``(..., 2)`` in m: ``R(-yaw) (p - origin)``."""
        xy = np.asarray(xy, dtype=float)
        c, s = self._rot()
        dx, dy = xy[..., 0] - self.origin.x, xy[..., 1] - self.origin.y
        return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)

    def map_to_world(self, mxy: np.ndarray) -> np.ndarray:
        """Map-frame ``(..., 2)`` in m -> world ``(..., 2)``: ``origin + R(yaw) p``."""
        mxy = np.asarray(mxy, dtype=float)
        c, s = self._rot()
        x, y = mxy[..., 0], mxy[..., 1]
        return np.stack([self.origin.x + c * x - s * y, self.origin.y + s * x + c * y], axis=-1)

    def world_to_rc(self, xy: np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` -> continuous (row, col) cell coordinates ``(..., 2)``, centres at integers."""
        m = self.world_to_map(xy) / self.cell_size_m + 0.5 * self.size_cells - 0.5
        return np.stack([m[..., 1], m[..., 0]], axis=-1)

    def rc_to_world(self, rc: np.ndarray) -> np.ndarray:
        """Continuous (row, col) ``(..., 2)`` -> world ``(..., 2)`` in m."""
        rc = np.asarray(rc, dtype=float)
        k = 0.5 * self.size_cells - 0.5
        mxy = np.stack([(rc[..., 1] - k), (rc[..., 0] - k)], axis=-1) * self.cell_size_m
        return self.map_to_world(mxy)

    def cell_centres(self) -> np.ndarray:
        """(M, M, 2) world xy (m) of every cell's centre, indexed (row, col)."""
        rr, cc = np.mgrid[0:self.size_cells, 0:self.size_cells]
        return self.rc_to_world(np.stack([rr, cc], axis=-1).astype(float))

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` -> integer cell indices ``(..., 2)`` as (row, col); may lie outside."""
        return np.floor(self.world_to_rc(xy) + 0.5).astype(np.int64)

    def inside(self, cells: np.ndarray) -> np.ndarray:
        """Whether integer (row, col) cells ``(..., 2)`` lie on the map."""
        cells = np.asarray(cells)
        return np.all((cells >= 0) & (cells < self.size_cells), axis=-1)

    def contains_world(self, xy: np.ndarray) -> bool:
        """Whether one world point lies on the map."""
        return bool(self.inside(self.world_to_cell(np.asarray(xy, dtype=float)[:2])))

    def yaw_to_map(self, yaw: float) -> float:
        """A world heading expressed in the map frame, in rad."""
        return float(math.remainder(yaw - self.origin.yaw, 2 * math.pi))
