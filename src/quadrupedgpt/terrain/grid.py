"""A regular grid of ground heights, interpolated the way MuJoCo triangulates a height field."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


@dataclass(frozen=True, eq=False)
class HeightGrid:
    """Ground heights on a square, regular grid centred on the world origin.

    ``heights[r, c]`` is the ground height (m) at ``(x[c], y[r])``: rows run along y and columns along x,
    as in a MuJoCo height field (row 0 at the smallest y). The vertices are
    ``x[c] = (c - half_cells) * resolution_m`` (and the same for y), so the origin is a vertex.

    Between vertices the surface is the one MuJoCo collides with and renders: each cell is split into
    two triangles along the diagonal from vertex ``(r, c)`` to ``(r + 1, c + 1)``, and the height is
    linear on each triangle.

    Attributes:
        heights: (H, W) heights in metres, read-only.
        resolution_m: Distance between neighbouring vertices (m).
    """

    heights: np.ndarray
    resolution_m: float

    def __post_init__(self) -> None:
        if self.heights.ndim != 2 or self.heights.shape[0] != self.heights.shape[1]:
            raise ValueError(f"heights must be a square (N, N) array, got shape {self.heights.shape}")
        if self.heights.shape[0] % 2 != 1:
            raise ValueError("heights must have an odd number of vertices per side (the origin is one)")
        self.heights.setflags(write=False)

    @property
    def half_cells(self) -> int:
        """Number of cells from the origin to the grid edge."""
        return (self.heights.shape[0] - 1) // 2

    @property
    def half_extent_m(self) -> float:
        """Distance from the origin to the grid edge along x or y (m): MuJoCo's hfield radius."""
        return self.half_cells * self.resolution_m

    @property
    def x(self) -> np.ndarray:
        """(W,) x coordinates of the vertex columns (m)."""
        return (np.arange(self.heights.shape[1]) - self.half_cells) * self.resolution_m

    @property
    def y(self) -> np.ndarray:
        """(H,) y coordinates of the vertex rows (m)."""
        return (np.arange(self.heights.shape[0]) - self.half_cells) * self.resolution_m

    def height_at(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Ground height (m) at world points ``(x, y)``, broadcast together.

        With ``u, v`` in [0, 1] the position inside cell ``(r, c)`` along x and y, and ``z_a = z[r, c]``,
        ``z_b = z[r, c+1]``, ``z_c = z[r+1, c+1]``, ``z_d = z[r+1, c]``:
        ``z = z_a + u (z_b - z_a) + v (z_c - z_b)`` where ``u >= v``, else
        ``z = z_a + v (z_d - z_a) + u (z_c - z_d)``.
        Points beyond the grid take the height of the nearest grid edge point; a non-finite point
        (NaN, inf) has height NaN.
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        finite = np.isfinite(x) & np.isfinite(y)
        if not finite.all():
            x, y = np.where(finite, x, 0.0), np.where(finite, y, 0.0)
        n = self.heights.shape[0]
        gx = np.clip(x / self.resolution_m + self.half_cells, 0.0, n - 1.0)
        gy = np.clip(y / self.resolution_m + self.half_cells, 0.0, n - 1.0)
        c = np.minimum(np.floor(gx).astype(int), n - 2)
        r = np.minimum(np.floor(gy).astype(int), n - 2)
        u, v = gx - c, gy - r
        z = self.heights
        za, zb, zc, zd = z[r, c], z[r, c + 1], z[r + 1, c + 1], z[r + 1, c]
        lower = za + u * (zb - za) + v * (zc - zb)
        upper = za + v * (zd - za) + u * (zc - zd)
        out = np.where(u >= v, lower, upper)
        return out if finite.all() else np.where(finite, out, np.nan)
