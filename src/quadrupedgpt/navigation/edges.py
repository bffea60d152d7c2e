"""The navigator's view of the map: raised terrain grown by a margin, and nothing outside the area.

Keep clear of step edges: the navigator sees raised terrain (stairs, slopes, the bed) grown by
``margin_m``.

A path that hugs the side of a stair hump puts the feet of one side on the steps and the other on the
floor, and the robot tips over. With the labels of these categories dilated, the strip along their
edge costs what the terrain costs, so a planned path either keeps ``margin_m`` away or commits to
crossing. :class:`EdgeMarginMap` wraps the live :class:`InstanceMap` for the navigator only; the
mapper and the memory keep the map as perceived.

Stay in the area (``outside``, a cell mask): cells outside the area the walk may use (in simulation
the world's extent plus ``NavConfig.area_margin_m``; on a robot, a geofence) read as explored and
impassable, so no frontier lies there and no path leads there. Without it the square map reached past
the rendered floor: in ``terrain_showcase`` the nearest frontier led out of the door to the floor's
edge, where the depth camera saw nothing and the senses stopped the robot for good (the held-out
walks that timed out).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from quadrupedgpt.mapping.geometry import MapGeometry
from quadrupedgpt.mapping.instance_map import InstanceMap, normalise_category

RAISED = frozenset({"stairs", "slope", "bed"})


class EdgeMarginMap:
    """``labelled(name)`` of a raised category is dilated by ``margin_m``; with ``outside`` (an (M, M)
    bool mask) those cells are explored obstacles; everything else delegates."""

    def __init__(self, base: InstanceMap, margin_m: float = 0.25, raised: frozenset[str] = RAISED,
                 outside: np.ndarray | None = None) -> None:
        self._base, self._raised = base, raised
        r = round(margin_m / base.geometry.cell_size_m)
        yy, xx = np.ogrid[-r:r + 1, -r:r + 1]
        self._disk = (yy ** 2 + xx ** 2) <= r ** 2
        if outside is not None and np.shape(outside) != base.geometry.shape:
            raise ValueError(f"outside must have the map's shape {base.geometry.shape}, got {np.shape(outside)}")
        self._outside = None if outside is None or not np.any(outside) else np.asarray(outside, dtype=bool)

    @property
    def explored(self) -> np.ndarray:
        base = self._base.explored
        return base if self._outside is None else base | self._outside

    def obstacles(self, min_voxels: int = 1) -> np.ndarray:
        base = self._base.obstacles(min_voxels)
        return base if self._outside is None else base | self._outside

    def labelled(self, name: str) -> np.ndarray:
        cells = self._base.labelled(name)
        if normalise_category(name) in self._raised and cells.any():
            return ndimage.binary_dilation(cells, self._disk)
        return cells

    def __getattr__(self, attr: str):
        return getattr(self._base, attr)


def outside_area(geometry: MapGeometry, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(M, M) bool: the cells of a map of ``geometry`` whose centres lie outside the world rectangle
    ``lo``..``hi`` (m)."""
    xy = geometry.cell_centres()
    inside = np.all((xy >= np.asarray(lo, float)) & (xy <= np.asarray(hi, float)), axis=-1)
    return ~inside
