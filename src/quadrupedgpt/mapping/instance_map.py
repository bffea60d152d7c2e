"""The 2D instance map m_t of the paper: K x M x M integers, K = C + 3.

Channels ``0 .. C-1`` hold, per semantic category, the instance id of the object or terrain region in
each cell (0 = none); then ``explored``, ``current position`` and ``past positions`` (0/1). Categories
are open-vocabulary: a channel is added the first time a category name is seen. Alongside the paper's
K channels the map keeps a geometric layer, ``obstacle_voxels``: how many distinct voxels in the
obstacle height band were ever seen in each cell (GOAT keeps the same as its channel 0).
"""

from __future__ import annotations

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D


def normalise_category(name: object) -> str:
    """Category names are compared stripped and lower-case; anything but a non-empty str is an error."""
    if not isinstance(name, str) or not name.strip():
        raise PerceptionError(f"a category name must be a non-empty string, got {name!r}")
    return " ".join(name.strip().lower().split())


class InstanceMap:
    """Semantic instance channels, explored / position channels and obstacle evidence on one grid."""

    N_EXTRA = 3  # explored, current position, past positions

    def __init__(self, geometry: MapGeometry, categories: tuple[str, ...] | list[str] = ()) -> None:
        self.geometry = geometry
        M = geometry.size_cells
        self._channels: dict[str, np.ndarray] = {}
        self.explored = np.zeros((M, M), bool)
        self.current = np.zeros((M, M), bool)
        self.past = np.zeros((M, M), bool)
        self.obstacle_voxels = np.zeros((M, M), np.int32)
        for c in categories:
            self.add_category(c)

    @property
    def categories(self) -> tuple[str, ...]:
        """Category names in channel order."""
        return tuple(self._channels)

    @property
    def shape(self) -> tuple[int, int]:
        return self.geometry.shape

    def add_category(self, name: str) -> str:
        """Add a channel for ``name`` if it is new; returns the normalised name."""
        key = normalise_category(name)
        if key not in self._channels:
            self._channels[key] = np.zeros(self.geometry.shape, np.int32)
        return key

    def has_category(self, name: str) -> bool:
        return normalise_category(name) in self._channels

    def channel(self, name: str) -> np.ndarray:
        """The (M, M) instance-id channel of a category (a live view); unknown names give all zeros."""
        key = normalise_category(name)
        ch = self._channels.get(key)
        return ch if ch is not None else np.zeros(self.geometry.shape, np.int32)

    def labelled(self, name: str) -> np.ndarray:
        """(M, M) bool: cells holding any instance of the category."""
        return self.channel(name) > 0

    def obstacles(self, min_voxels: int = 1) -> np.ndarray:
        """(M, M) bool: cells with at least ``min_voxels`` occupied voxels in the obstacle band."""
        return self.obstacle_voxels >= min_voxels

    def as_array(self) -> np.ndarray:
        """The paper's ``K x M x M`` int32 map: C instance-id channels, explored, current, past."""
        extra = [self.explored, self.current, self.past]
        return np.stack(list(self._channels.values()) + [e.astype(np.int32) for e in extra]).astype(np.int32)

    def cell_of(self, pose: Pose2D | np.ndarray) -> tuple[int, int]:
        """The (row, col) cell of a world pose or point; :class:`PerceptionError` if it is off the map."""
        xy = pose.xy if isinstance(pose, Pose2D) else np.asarray(pose, dtype=float)[:2]
        if not np.all(np.isfinite(xy)):
            raise PerceptionError(f"position must be finite, got {xy.tolist()}")
        rc = self.geometry.world_to_cell(xy)
        if not self.geometry.inside(rc):
            h = self.geometry.half_extent_m
            raise PerceptionError(
                f"position ({xy[0]:.2f}, {xy[1]:.2f}) m is outside the map (+-{h:.1f} m around its origin "
                f"({self.geometry.origin.x:.2f}, {self.geometry.origin.y:.2f}))")
        return int(rc[0]), int(rc[1])

    def set_position(self, pose: Pose2D | np.ndarray) -> tuple[int, int]:
        """Mark the robot's cell as current (clearing the last one) and add it to the past positions."""
        r, c = self.cell_of(pose)
        self.current[:] = False
        self.current[r, c] = True
        self.past[r, c] = True
        return r, c
