"""Ground-truth footprints: the convex outline of an instance on the floor, and its rasterisation.

A footprint is a convex polygon (counter-clockwise, world xy in m): the rotated L x W rectangle of an
object or patch, or a 32-gon for round things. Rasterising marks every grid cell whose centre lies
inside the polygon: a cell centre c is inside when cross(v_{k+1} - v_k, c - v_k) >= 0 for all edges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import ConfigError


@dataclass(frozen=True)
class Footprint:
    """``polygon`` (N, 2) counter-clockwise vertices in m; ``height_m`` the instance's top above z = 0."""

    polygon: np.ndarray
    height_m: float

    @classmethod
    def rectangle(cls, xy: tuple[float, float], length_m: float, width_m: float, yaw: float,
                  height_m: float) -> Footprint:
        """The L x W rectangle centred at ``xy``, its length along the yaw direction."""
        local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float) * [length_m / 2, width_m / 2]
        return cls(_rotate(local, yaw) + np.asarray(xy, float), float(height_m))

    @classmethod
    def disc(cls, xy: tuple[float, float], radius_m: float, height_m: float, n: int = 32) -> Footprint:
        """A regular n-gon with its vertices on the circle of ``radius_m`` around ``xy``."""
        a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
        return cls(np.c_[np.cos(a), np.sin(a)] * radius_m + np.asarray(xy, float), float(height_m))

    @property
    def area_m2(self) -> float:
        """Shoelace formula: A = 1/2 sum_k (x_k y_{k+1} - x_{k+1} y_k)."""
        x, y = self.polygon[:, 0], self.polygon[:, 1]
        return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    @property
    def centroid_xy(self) -> np.ndarray:
        """Area centroid of the polygon (m)."""
        x, y = self.polygon[:, 0], self.polygon[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        a = 0.5 * cross.sum()
        return np.array([np.sum((x + np.roll(x, -1)) * cross), np.sum((y + np.roll(y, -1)) * cross)]) / (6 * a)

    @property
    def max_extent_m(self) -> float:
        """The largest distance between two vertices (m): the size used to pick "objects > 0.3 m"."""
        d = self.polygon[:, None, :] - self.polygon[None, :, :]
        return float(np.sqrt((d ** 2).sum(-1)).max())

    def contains(self, points_xy: np.ndarray) -> np.ndarray:
        """Boolean array: which of ``points_xy`` (..., 2) lie inside or on the polygon."""
        p = np.asarray(points_xy, float)
        inside = np.ones(p.shape[:-1], dtype=bool)
        v = self.polygon
        for k in range(len(v)):
            a, b = v[k], v[(k + 1) % len(v)]
            inside &= (b[0] - a[0]) * (p[..., 1] - a[1]) - (b[1] - a[1]) * (p[..., 0] - a[0]) >= -1e-12
        return inside

    def distance(self, points_xy: np.ndarray) -> np.ndarray:
        """Euclidean distance (m) from each of ``points_xy`` (..., 2) to the polygon (0 inside):
        the minimum over edges of |p - (a + clip(t, 0, 1)(b - a))|, t = (p - a).(b - a) / |b - a|^2."""
        p = np.asarray(points_xy, float)
        best = np.full(p.shape[:-1], np.inf)
        v = self.polygon
        for k in range(len(v)):
            a, b = v[k], v[(k + 1) % len(v)]
            e = b - a
            t = np.clip(((p - a) @ e) / max(float(e @ e), 1e-18), 0.0, 1.0)
            best = np.minimum(best, np.linalg.norm(p - (a + t[..., None] * e), axis=-1))
        return np.where(self.contains(p), 0.0, best)

    def rasterize(self, origin_xy: tuple[float, float], cell_size_m: float,
                  shape: tuple[int, int]) -> np.ndarray:
        """Mask (rows, cols) of a grid whose cell (r, c) has its centre at
        origin + ((c + 0.5) s, (r + 0.5) s): rows run along +y, columns along +x."""
        if cell_size_m <= 0 or len(shape) != 2 or min(shape) <= 0:
            raise ConfigError(f"grid needs a positive cell size and shape, got {cell_size_m}, {shape}")
        ys = origin_xy[1] + (np.arange(shape[0]) + 0.5) * cell_size_m
        xs = origin_xy[0] + (np.arange(shape[1]) + 0.5) * cell_size_m
        gx, gy = np.meshgrid(xs, ys)
        return self.contains(np.stack([gx, gy], axis=-1))


def _rotate(points: np.ndarray, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return points @ np.array([[c, s], [-s, c]])
