"""Flat ground and legged_gym's pyramid terrains: slopes and stairs around a central platform.

The pyramids use the Chebyshev distance from the centre, ``d = max(|x|, |y|)``, so each face of a slope
has exactly the given rise over run in every direction, and each stair ring is a square annulus.
(legged_gym's sloped pyramid multiplies two tents instead; along the x and y axes, where the robot
walks, the two are the same.) The tile edge is at height 0; a negative slope or step height makes the
centre a pit (the robot walks uphill / upstairs out of it), a positive one a peak.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.base import Terrain, check_real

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
    """A stepped pyramid: rings of tread ``w`` from the tile edge inwards, each ``step_height_m`` higher.

    As in legged_gym, whole treads are cut from the edge while the square left in the middle is at
    least ``platform_size_m`` wide: there are ``n = floor((T - p) / (2 w))`` steps, and the platform
    (side ``T - 2 n w >= p``) is at height ``n * step_height_m``. At Chebyshev distance ``d``,
    ``h = step_height_m * min(n, floor((T/2 - d) / w))``. Each riser is a ramp one sample wide: a height
    field cannot be vertical.

    Attributes:
        step_width_m: Tread depth ``w`` (m).
        step_height_m: Riser height (m); negative: the centre is a pit, climbed out of upstairs.
        platform_size_m: Least side ``p`` of the flat platform at the centre (m).
    """

    step_width_m: float
    step_height_m: float
    platform_size_m: float = 1.0
    kind = "stairs"

    def _validate(self) -> None:
        check_real("Stairs", "step_width_m", self.step_width_m, self.resolution_m, self.tile_size_m / 2.0)
        check_real("Stairs", "step_height_m", self.step_height_m, -MAX_STEP_HEIGHT_M, MAX_STEP_HEIGHT_M)
        check_real("Stairs", "platform_size_m", self.platform_size_m, 0.0, self.tile_size_m, low_open=True)
        if self.n_steps < 1:
            raise TerrainError(
                f"Stairs: no whole tread of {self.step_width_m} m fits between a platform of"
                f" {self.platform_size_m} m and the edge of a {self.tile_size_m} m tile; allowed:"
                " step_width_m <= (tile_size_m - platform_size_m) / 2"
            )

    @property
    def n_steps(self) -> int:
        """Number of risers between the tile edge and the platform."""
        return math.floor((self.tile_size_m - self.platform_size_m) / (2.0 * self.step_width_m) + 1e-9)

    @property
    def platform_half_size_m(self) -> float:
        """Half the side of the central platform as built (m)."""
        return self.tile_size_m / 2.0 - self.n_steps * self.step_width_m

    def _tile_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        rings = np.floor((self.tile_size_m / 2.0 - _chebyshev(x, y)) / self.step_width_m + 1e-9)
        return self.step_height_m * np.minimum(rings, self.n_steps)
