"""Reading an elevation grid at world points: cell lookup, nearest-observed fill, bilinear sampling.

A grid ``height (n, n)`` (NaN: unobserved) with integer offset ``origin_rc = (r0, c0)`` and cell
``cell_m`` has its cell ``(r, c)`` centred at ``x = (c0 + c + 0.5) cell_m``, ``y = (r0 + r + 0.5) cell_m``.

* :func:`nearest_index`: every unobserved cell takes the height of its nearest observed cell (Euclidean
  distance between cell centres, ``scipy.ndimage.distance_transform_edt``): a step stays a step with
  its edge halfway across the gap, a slope becomes terraces (no extrapolation that could invent a
  rise or a drop).
* :func:`bilinear`: ``z = (1-u)(1-v) z00 + u(1-v) z01 + (1-u) v z10 + u v z11`` between the four cell
  centres around the point; points beyond the outer centres take the edge cells' values. So a step
  between two cells becomes a ramp one cell wide, as the terrain's own height field makes its risers
  a ramp one sample wide, and slopes stay slopes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage


def nearest_index(height: np.ndarray) -> tuple[np.ndarray, np.ndarray] | bool:
    """For each cell the (row, column) index arrays of the nearest cell with a finite ``height``, so
    that ``height[nearest_index(height)]`` is the filled grid; False when nothing needs filling (no
    NaN, or nothing finite)."""
    missing = ~np.isfinite(height)
    if not missing.any() or missing.all():
        return False
    idx = ndimage.distance_transform_edt(missing, return_distances=False, return_indices=True)
    return idx[0], idx[1]


def cell_of(x: ArrayLike, y: ArrayLike, origin_rc: tuple[int, int], cell_m: float,
            n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row and column of the cell under each point (clipped onto the grid) and whether it is on it."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    with np.errstate(invalid="ignore"):
        c = np.floor(x / cell_m) - origin_rc[1]
        r = np.floor(y / cell_m) - origin_rc[0]
        inside = (c >= 0) & (c < n) & (r >= 0) & (r < n)
    r = np.clip(np.nan_to_num(r), 0, n - 1).astype(np.intp)
    c = np.clip(np.nan_to_num(c), 0, n - 1).astype(np.intp)
    return r, c, inside


def bilinear(grid: np.ndarray, origin_rc: tuple[int, int], cell_m: float, x: ArrayLike,
             y: ArrayLike) -> np.ndarray:
    """The grid interpolated bilinearly between cell centres at world points (x, y), broadcast (one
    ``scipy.ndimage.map_coordinates`` call, order 1; beyond the outer centres the edge cells')."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    shape = np.broadcast_shapes(x.shape, y.shape)
    gx = np.broadcast_to(x / cell_m - (origin_rc[1] + 0.5), shape).ravel()
    gy = np.broadcast_to(y / cell_m - (origin_rc[0] + 0.5), shape).ravel()
    return ndimage.map_coordinates(grid, [gy, gx], order=1, mode="nearest").reshape(shape)
