"""Flat ground and legged_gym's pyramid terrains: slopes and stairs around a central platform.

The pyramids use the Chebyshev distance from the centre, ``d = max(|x|, |y|)``, so each face of a slope
has exactly the given rise over run in every direction, and each stair ring is a square annulus.
(legged_gym's sloped pyramid multiplies two tents instead; along the x and y axes, where the robot
walks, the two are the same.) The tile edge is at height 0; a negative slope or step height makes the
centre a pit (the robot walks uphill / upstairs out of it), a positive one a peak.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.base import Terrain, check_real, check_seed

MAX_SLOPE = 1.0
MAX_STEP_HEIGHT_M = 0.5


def _chebyshev(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.maximum(np.abs(x), np.abs(y))


@dataclass(frozen=True, kw_only=True)
class Flat(Terrain):
    """Flat ground at height 0, built as an infinite MuJoCo plane."""

    kind = "flat"

    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.zeros(np.broadcast(x, y).shape)

    def _add_ground(self, spec: mujoco.MjSpec, material: str) -> mujoco.MjsGeom:
        from quadrupedgpt.terrain import scene

        return scene.add_plane(spec, material)


@dataclass(frozen=True)
class Slope(Terrain):
    """A square pyramid: ``h(d) = slope * (T/2 - max(d, p/2))`` for Chebyshev distance ``d <= T/2``.

    Attributes:
        slope: Rise over run of the faces; the centre is ``slope * (T/2 - p/2)`` above the edge
            (negative: a pit, walked out of uphill).
        platform_size_m: Side ``p`` of the flat square platform at the centre (m).
    """

    slope: float
    platform_size_m: float = 1.0
    kind = "slope"

    def _validate(self) -> None:
        check_real("Slope", "slope", self.slope, -MAX_SLOPE, MAX_SLOPE)
        check_real("Slope", "platform_size_m", self.platform_size_m, 0.0, self.tile_size_m)

    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        half = self.tile_size_m / 2.0
        return self.slope * (half - np.maximum(_chebyshev(x, y), self.platform_size_m / 2.0))


@dataclass(frozen=True)
class Stairs(Terrain):
    """A stepped pyramid of box geoms: rings of tread ``w`` from the tile edge inwards, each a riser higher.

    As in legged_gym, whole treads are cut from the edge while the square left in the middle is at
    least ``platform_size_m`` wide. Without jitter there are ``n = floor((T - p) / (2 w))`` steps, the
    platform (side ``T - 2 n w >= p``) is at height ``n * step_height_m``, and at Chebyshev distance
    ``d``, ``h = step_height_m * min(n, floor((T/2 - d) / w))``. With jitter, ring ``k`` (0 at the edge)
    has its own tread ``w_k = w + U(-tread_jitter_m, tread_jitter_m)`` and the riser inside it its own
    height ``h_k = step_height_m + U(-riser_jitter_m, riser_jitter_m)`` (same sign as the step), drawn
    from ``seed``; the steps are those that fit.

    The rings are built from boxes (four per ring, one for the platform), so risers are vertical, as
    on real stairs, and a foot contact never sees a height field's triangle edges; ``height_at`` is
    the exact surface (a riser at ``d_k`` belongs to the ring inside it).

    Attributes:
        step_width_m: Tread depth ``w`` (m).
        step_height_m: Riser height (m); negative: the centre is a pit, climbed out of upstairs.
        platform_size_m: Least side ``p`` of the flat platform at the centre (m).
        tread_jitter_m: Half-width of the uniform jitter of each tread (m), less than ``w / 2``.
        riser_jitter_m: Half-width of the uniform jitter of each riser (m), less than ``|h|``.
        seed: Seed of the jitter (ignored without jitter).
    """

    step_width_m: float
    step_height_m: float
    platform_size_m: float = 1.0
    tread_jitter_m: float = 0.0
    riser_jitter_m: float = 0.0
    seed: int = 0
    kind = "stairs"

    def _validate(self) -> None:
        check_real("Stairs", "step_width_m", self.step_width_m, self.resolution_m, self.tile_size_m / 2.0)
        check_real("Stairs", "step_height_m", self.step_height_m, -MAX_STEP_HEIGHT_M, MAX_STEP_HEIGHT_M)
        check_real("Stairs", "platform_size_m", self.platform_size_m, 0.0, self.tile_size_m, low_open=True)
        check_real("Stairs", "tread_jitter_m", self.tread_jitter_m, 0.0, self.step_width_m / 2.0)
        check_real("Stairs", "riser_jitter_m", self.riser_jitter_m, 0.0, abs(self.step_height_m))
        check_seed("Stairs", self.seed)
        if self.n_steps < 1:
            raise TerrainError(
                f"Stairs: no whole tread of {self.step_width_m} m fits between a platform of"
                f" {self.platform_size_m} m and the edge of a {self.tile_size_m} m tile; allowed:"
                " step_width_m <= (tile_size_m - platform_size_m) / 2"
            )

    @functools.cached_property
    def _rings(self) -> tuple[np.ndarray, np.ndarray]:
        """``(bounds, levels)``: ``bounds[k]`` (n,) the Chebyshev distance of the riser inside ring k,
        decreasing; ``levels`` (n + 1,) the height of ring k, ``levels[n]`` the platform's."""
        half, w, h = self.tile_size_m / 2.0, self.step_width_m, self.step_height_m
        most = math.floor((self.tile_size_m - self.platform_size_m) / (2.0 * (w - self.tread_jitter_m)) + 1e-9) + 1
        if self.tread_jitter_m > 0 or self.riser_jitter_m > 0:
            rng = np.random.default_rng(int(self.seed))
            treads = w + rng.uniform(-self.tread_jitter_m, self.tread_jitter_m, most)
            risers = h + np.sign(h) * rng.uniform(-self.riser_jitter_m, self.riser_jitter_m, most)
        else:
            treads, risers = np.full(most, w), np.full(most, h)
        bounds = half - np.cumsum(treads)
        n = int(np.count_nonzero(bounds >= self.platform_size_m / 2.0 - 1e-9))
        return bounds[:n], np.concatenate([[0.0], np.cumsum(risers[:n])])

    @property
    def n_steps(self) -> int:
        """Number of risers between the tile edge and the platform."""
        return len(self._rings[0])

    @property
    def platform_half_size_m(self) -> float:
        """Half the side of the central platform as built (m)."""
        return float(self._rings[0][-1])

    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        bounds, levels = self._rings
        ring = np.count_nonzero(_chebyshev(x, y)[..., None] <= bounds + 1e-9, axis=-1)
        return levels[ring]

    def height_at(self, x, y) -> np.ndarray:
        """The exact surface of the boxes (m) at world points ``(x, y)``; outside the tile, the edge's."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        half = self.tile_size_m / 2.0
        return self._tile_heights(np.clip(x, -half, half), np.clip(y, -half, half)) + 0.0

    def _add_ground(self, spec: mujoco.MjSpec, material: str) -> mujoco.MjsGeom:
        from quadrupedgpt.terrain import scene

        bounds, levels = self._rings
        outer = np.concatenate([[self.tile_size_m / 2.0 + self.margin_m], bounds])
        bottom = float(levels.min()) - scene.BASE_DEPTH_M
        boxes = [scene.square_ring(outer[k], outer[k + 1], bottom, levels[k]) for k in range(len(bounds))]
        boxes.append([(-bounds[-1], bounds[-1], -bounds[-1], bounds[-1], bottom, levels[-1])])
        return scene.add_boxes(spec, [b for ring in boxes for b in ring], material)
