"""A height map of a world's walkable static geometry, for the controller's footholds and metrics.

Built once: a ray is cast straight down (``mujoco.mj_ray``) at every node of a ``cell_m`` grid over the
world's bounds, against the geoms of walkable instances only (floor, terrain patches, the bed, clothes;
walls and furniture are not ground). Lookups are vectorised bilinear interpolation; points off the
grid get the floor height 0. The same grid holds the ground-truth terrain category under every node.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from quadrupedgpt.world.build import World

WALKABLE = frozenset({"floor", "grass", "gravel", "mattress", "stairs", "slope", "bed", "clothes"})
_RAY_TOP_M = 2.0


@dataclass(frozen=True)
class HeightMap:
    """``heights[i, j]`` (m) at ``(x0 + j cell_m, y0 + i cell_m)``; ``uids[i, j]`` the instance hit."""

    heights: np.ndarray
    uids: np.ndarray
    x0: float
    y0: float
    cell_m: float

    @classmethod
    def from_world(cls, world: World, cell_m: float = 0.05, margin_m: float = 0.5) -> HeightMap:
        """Cast the rays on ``world.build()`` with only walkable geoms enabled (geom group 0)."""
        model = world.build(free_camera=False)
        labels = world.label_table(model)
        walk = np.array([labels.labels.get(int(u), ("",))[0] in WALKABLE for u in labels.geom_uid])
        model.geom_group[:] = np.where(walk, 0, 5)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        lo, hi = world.bounds
        xs = np.arange(lo[0] - margin_m, hi[0] + margin_m + 1e-9, cell_m)
        ys = np.arange(lo[1] - margin_m, hi[1] + margin_m + 1e-9, cell_m)
        heights = np.zeros((len(ys), len(xs)))
        uids = np.zeros((len(ys), len(xs)), np.int32)
        group = np.array([1, 0, 0, 0, 0, 0], np.uint8)
        geom = np.zeros(1, np.int32)
        down = np.array([0.0, 0.0, -1.0])
        for i, y in enumerate(ys):
            for j, x in enumerate(xs):
                d = mujoco.mj_ray(model, data, np.array([x, y, _RAY_TOP_M]), down, group, 1, -1, geom)
                if d >= 0:
                    heights[i, j] = _RAY_TOP_M - d
                    uids[i, j] = labels.geom_uid[geom[0]]
        return cls(heights, uids, float(xs[0]), float(ys[0]), cell_m)

    def _index(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (np.asarray(x, float) - self.x0) / self.cell_m, (np.asarray(y, float) - self.y0) / self.cell_m

    def __call__(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height (m) at world ``(x, y)``, bilinear between grid nodes (vectorised)."""
        fj, fi = self._index(x, y)
        n_i, n_j = self.heights.shape
        outside = (fi < 0) | (fj < 0) | (fi > n_i - 1) | (fj > n_j - 1)
        fi, fj = np.clip(fi, 0, n_i - 1.000001), np.clip(fj, 0, n_j - 1.000001)
        i, j = fi.astype(int), fj.astype(int)
        ti, tj = fi - i, fj - j
        h = self.heights
        out = ((1 - ti) * ((1 - tj) * h[i, j] + tj * h[i, j + 1])
               + ti * ((1 - tj) * h[i + 1, j] + tj * h[i + 1, j + 1]))
        return np.where(outside, 0.0, out)

    def uid_at(self, x: float, y: float) -> int:
        """The walkable instance under ``(x, y)`` (nearest node; 0 off the grid)."""
        fj, fi = self._index(x, y)
        i, j = round(float(fi)), round(float(fj))
        if 0 <= i < self.uids.shape[0] and 0 <= j < self.uids.shape[1]:
            return int(self.uids[i, j])
        return 0
