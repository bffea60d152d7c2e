"""Uneven ground: random uniform heights on a coarse grid, interpolated (legged_gym's random_uniform)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.base import Terrain, check_real, check_seed

MAX_ROUGHNESS_M = 1.0


@dataclass(frozen=True)
class Uneven(Terrain):
    """Random bumps between ``min_height_m`` and ``max_height_m``, reproducible from ``seed``.

    Construction: coarse nodes are spread evenly over the tile, at most ``downsampled_scale_m`` apart
    (``ceil(T / s) + 1`` per side, so 41 for an 8 m tile and 0.2 m). Each node draws a height uniformly
    from ``min + k * height_step_m``, ``k = 0 .. floor((max - min) / height_step_m)``
    (``numpy.random.default_rng(seed)``). The fine grid interpolates the nodes bilinearly and rounds to
    the nearest ``min + k * height_step_m``, so every sample lies in ``[min, max]`` on the height step.
    Outside the tile the margin continues the tile's edge. With ``platform_size_m > 0`` the central
    square of that side is flattened to the height at the origin.

    Attributes:
        min_height_m: Lowest height (m).
        max_height_m: Highest height (m).
        seed: Seed of the random heights.
        downsampled_scale_m: Greatest spacing of the random nodes (m).
        height_step_m: Vertical quantisation of the heights (m).
        platform_size_m: Side of a flat start platform at the centre (m); 0 for none (legged_gym).
    """

    min_height_m: float = 0.0
    max_height_m: float = 0.2
    seed: int = 0
    downsampled_scale_m: float = 0.2
    height_step_m: float = 0.005
    platform_size_m: float = 0.0
    kind = "uneven"

    def _validate(self) -> None:
        lo = check_real("Uneven", "min_height_m", self.min_height_m, -MAX_ROUGHNESS_M, MAX_ROUGHNESS_M)
        hi = check_real("Uneven", "max_height_m", self.max_height_m, -MAX_ROUGHNESS_M, MAX_ROUGHNESS_M)
        if hi < lo:
            raise TerrainError(
                f"Uneven: max_height_m = {hi} is below min_height_m = {lo}; allowed: max >= min"
            )
        check_seed("Uneven", self.seed)
        check_real(
            "Uneven", "downsampled_scale_m", self.downsampled_scale_m, self.resolution_m, self.tile_size_m
        )
        check_real("Uneven", "height_step_m", self.height_step_m, 0.0, MAX_ROUGHNESS_M, low_open=True)
        check_real("Uneven", "platform_size_m", self.platform_size_m, 0.0, self.tile_size_m)

    def _coarse_heights(self) -> tuple[np.ndarray, np.ndarray]:
        """Node coordinates along x (and y) (m) and the (n, n) random node heights (m), rows along y."""
        n = math.ceil(self.tile_size_m / self.downsampled_scale_m - 1e-9) + 1
        nodes = np.linspace(-self.tile_size_m / 2.0, self.tile_size_m / 2.0, n)
        levels = math.floor((self.max_height_m - self.min_height_m) / self.height_step_m + 1e-9)
        rng = np.random.default_rng(int(self.seed))
        return nodes, self.min_height_m + self.height_step_m * rng.integers(0, levels + 1, size=(n, n))

    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        nodes, coarse = self._coarse_heights()
        h = _bilinear(nodes, coarse, x, y)
        if self.platform_size_m > 0.0:
            centre = _bilinear(nodes, coarse, np.zeros(1), np.zeros(1))[0]
            inside = np.maximum(np.abs(x), np.abs(y)) <= self.platform_size_m / 2.0 + 1e-9
            h = np.where(inside, centre, h)
        steps = np.rint((h - self.min_height_m) / self.height_step_m)
        return self.min_height_m + self.height_step_m * steps


def _bilinear(nodes: np.ndarray, values: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of ``values[row(y), col(x)]`` given on the square grid ``nodes`` x ``nodes``."""
    x, y = np.broadcast_arrays(x, y)
    spacing = nodes[1] - nodes[0]
    last = len(nodes) - 2
    gx, gy = (x - nodes[0]) / spacing, (y - nodes[0]) / spacing
    c = np.clip(np.floor(gx).astype(int), 0, last)
    r = np.clip(np.floor(gy).astype(int), 0, last)
    u, v = np.clip(gx - c, 0.0, 1.0), np.clip(gy - r, 0.0, 1.0)
    top = values[r, c] * (1 - u) + values[r, c + 1] * u
    bottom = values[r + 1, c] * (1 - u) + values[r + 1, c + 1] * u
    return top * (1 - v) + bottom * v
