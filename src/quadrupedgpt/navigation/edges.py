"""Keep clear of step edges: the navigator sees raised terrain (stairs, slopes, the bed) grown by
``margin_m``.

A path that hugs the side of a stair hump puts the feet of one side on the steps and the other on the
floor, and the robot tips over. With the labels of these categories dilated, the strip along their
edge costs what the terrain costs, so a planned path either keeps ``margin_m`` away or commits to
crossing. :class:`EdgeMarginMap` wraps the live :class:`InstanceMap` for the navigator only; the
mapper and the memory keep the map as perceived.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from quadrupedgpt.mapping.instance_map import InstanceMap, normalise_category

RAISED = frozenset({"stairs", "slope", "bed"})


class EdgeMarginMap:
    """``labelled(name)`` of a raised category is dilated by ``margin_m``; everything else delegates."""

    def __init__(self, base: InstanceMap, margin_m: float = 0.25, raised: frozenset[str] = RAISED) -> None:
        self._base, self._raised = base, raised
        r = round(margin_m / base.geometry.cell_size_m)
        yy, xx = np.ogrid[-r:r + 1, -r:r + 1]
        self._disk = (yy ** 2 + xx ** 2) <= r ** 2

    def labelled(self, name: str) -> np.ndarray:
        cells = self._base.labelled(name)
        if normalise_category(name) in self._raised and cells.any():
            return ndimage.binary_dilation(cells, self._disk)
        return cells

    def __getattr__(self, attr: str):
        return getattr(self._base, attr)
