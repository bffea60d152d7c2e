"""Filling solid objects: the camera sees an object's faces and top edge, never its inside, so the
projected cells of a box seen from all round are a ring. For a compact, solid instance the map keeps
the convex hull of its cells instead: the cells whose centres satisfy every hull facet
``n . x + b <= 0`` (qhull's half-planes through the cell centres).

Only *solid* instances are filled (at least ``min_solid_fraction`` of their cells hold obstacle
voxels, so flat terrain patches are not) and only *compact* ones (bounding box at most
``max_extent_m`` on each side, so walls and large patches, which may be concave, are not).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError


@dataclass(frozen=True)
class FillConfig:
    enabled: bool = True
    max_extent_m: float = 2.5
    min_solid_fraction: float = 0.3


def hull_cells(cells: np.ndarray, size_cells: int) -> np.ndarray:
    """Flat indices of the cells inside the convex hull of ``cells`` (flat indices, M x M grid);
    the input itself when the cells are too few or collinear."""
    r, c = np.divmod(np.asarray(cells, dtype=np.int64), size_cells)
    if r.size < 3 or r.min() == r.max() or c.min() == c.max():
        return np.asarray(cells, dtype=np.int64)
    pts = np.stack([r, c], axis=1).astype(float)
    try:
        hull = ConvexHull(pts)
    except QhullError:
        return np.asarray(cells, dtype=np.int64)
    rr, cc = np.mgrid[r.min():r.max() + 1, c.min():c.max() + 1]
    eq = hull.equations  # (F, 3): n_r, n_c, b with |n| = 1; broadcasting, not a BLAS call
    gr, gc = rr.reshape(-1, 1).astype(float), cc.reshape(-1, 1).astype(float)
    inside = np.all(gr * eq[:, 0] + gc * eq[:, 1] + eq[:, 2] <= 1e-6, axis=1)
    return (rr.ravel()[inside] * size_cells + cc.ravel()[inside]).astype(np.int64)


def should_fill(cells: np.ndarray, obstacle_voxels: np.ndarray, cell_size_m: float,
                config: FillConfig) -> bool:
    """Whether an instance with these cells is compact and solid enough to be filled."""
    if not config.enabled or cells.size < 3:
        return False
    M = obstacle_voxels.shape[0]
    r, c = np.divmod(cells, M)
    extent = max(r.max() - r.min(), c.max() - c.min()) * cell_size_m
    solid = float((obstacle_voxels.reshape(-1)[cells] > 0).mean())
    return extent <= config.max_extent_m and solid >= config.min_solid_fraction
