"""Discrete obstacles: random boxes standing on flat ground (legged_gym's discrete_obstacles terrain)."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.base import Terrain, check_real, check_seed

MAX_BOX_HEIGHT_M = 0.5
MAX_BOXES = 200


@dataclass(frozen=True)
class Boxes(Terrain):
    """``count`` axis-aligned boxes on the ground plane z = 0, reproducible from ``seed``.

    Each box draws its sides uniformly from ``[min_size_m, max_size_m]``, its height uniformly from
    ``[max_height_m / 2, max_height_m]`` and its centre uniformly over the tile; a box that would
    overlap the central start platform (side ``platform_size_m``) is cut back to the platform's edge
    on the side nearest the centre (and dropped if nothing is left). Where boxes overlap the surface is
    the highest. legged_gym also digs pits (negative heights); here every box stands up, so stepping
    down only happens off a box.

    Attributes:
        max_height_m: Tallest box (m).
        min_size_m, max_size_m: Range of the box sides (m).
        count: Number of boxes drawn.
        seed: Seed of the draw.
        platform_size_m: Side of the clear start platform at the centre (m).
    """

    max_height_m: float = 0.1
    min_size_m: float = 0.3
    max_size_m: float = 1.0
    count: int = 40
    seed: int = 0
    platform_size_m: float = 1.0
    kind = "boxes"

    def _validate(self) -> None:
        check_real("Boxes", "max_height_m", self.max_height_m, 0.0, MAX_BOX_HEIGHT_M, low_open=True)
        lo = check_real("Boxes", "min_size_m", self.min_size_m, 0.0, self.tile_size_m, low_open=True)
        hi = check_real("Boxes", "max_size_m", self.max_size_m, 0.0, self.tile_size_m, low_open=True)
        if hi < lo:
            raise TerrainError(f"Boxes: max_size_m = {hi} is below min_size_m = {lo}; allowed: max >= min")
        if isinstance(self.count, bool) or not isinstance(self.count, (int, np.integer)) \
                or not 0 <= self.count <= MAX_BOXES:
            raise TerrainError(f"Boxes.count must be an integer in [0, {MAX_BOXES}], got {self.count!r}")
        check_seed("Boxes", self.seed)
        check_real("Boxes", "platform_size_m", self.platform_size_m, 0.0, self.tile_size_m)

    @functools.cached_property
    def boxes(self) -> np.ndarray:
        """(B, 5) boxes as ``x_min, x_max, y_min, y_max, height`` (m)."""
        rng = np.random.default_rng(int(self.seed))
        n = int(self.count)
        size = rng.uniform(self.min_size_m, self.max_size_m, (n, 2))
        height = rng.uniform(self.max_height_m / 2.0, self.max_height_m, n)
        half = self.tile_size_m / 2.0
        centre = rng.uniform(-half, half, (n, 2))
        lo = np.clip(centre - size / 2, -half, half)
        hi = np.clip(centre + size / 2, -half, half)
        p = self.platform_size_m / 2.0
        out = []
        for (x0, y0), (x1, y1), h in zip(lo, hi, height):
            if x1 > -p and x0 < p and y1 > -p and y0 < p:      # overlaps the platform: keep the largest
                parts = [(max(x0, p), x1, y0, y1), (x0, min(x1, -p), y0, y1),   # part outside it
                         (x0, x1, max(y0, p), y1), (x0, x1, y0, min(y1, -p))]
                x0, x1, y0, y1 = max(parts, key=lambda b: max(b[1] - b[0], 0) * max(b[3] - b[2], 0))
            if x1 - x0 > 1e-6 and y1 - y0 > 1e-6:
                out.append((x0, x1, y0, y1, h))
        return np.array(out, dtype=float).reshape(-1, 5)

    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x, y = np.broadcast_arrays(x, y)
        b = self.boxes
        inside = ((x[..., None] >= b[:, 0]) & (x[..., None] <= b[:, 1])
                  & (y[..., None] >= b[:, 2]) & (y[..., None] <= b[:, 3]))
        return np.max(np.where(inside, b[:, 4], 0.0), axis=-1, initial=0.0)

    def height_at(self, x, y) -> np.ndarray:
        """The exact surface (m) at world points ``(x, y)``: the highest box there, else 0."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return self._tile_heights(x, y) + 0.0

    def _add_ground(self, spec: mujoco.MjSpec, material: str) -> mujoco.MjsGeom:
        from quadrupedgpt.terrain import scene

        ground = scene.add_plane(spec, material)
        boxes = [(x0, x1, y0, y1, -0.05, h) for x0, x1, y0, y1, h in self.boxes]
        if boxes:
            scene.add_boxes(spec, boxes, material, prefix=f"{scene.GROUND_NAME}_box")
        return ground

