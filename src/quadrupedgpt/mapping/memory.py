"""Instance memory (paper "Memory Module for Objects and Terrains").

Instance ``i`` is a set of map cells ``C_i``, a set of views ``M_i`` (bounding boxes with their image
crop) and a category ``S_i``. A detection ``d`` with cells ``C_d`` matches ``i`` when ``S_d = S_i`` and
``D_d ∩ C_i ≠ ∅``, with ``D_d`` the cells of ``C_d`` dilated by ``p`` cells (a square of side 2p + 1);
then ``C_i ← C_i ∪ C_d`` and ``M_i ← M_i ∪ {I_d}``. Otherwise ``d`` becomes a new instance. When a
detection matches several instances of its category it joins them (they were one object seen in
pieces); the oldest id survives. Ids are unique over all categories and written into the category's
channel of the :class:`~quadrupedgpt.mapping.instance_map.InstanceMap`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.mapping.instance_map import InstanceMap, normalise_category


@dataclass(frozen=True)
class MemoryConfig:
    """``dilation_cells``: the paper's p; ``max_views``: views kept per instance (the newest)."""

    dilation_cells: int = 2
    max_views: int = 16

    def __post_init__(self) -> None:
        if self.dilation_cells < 0 or self.max_views < 1:
            raise ConfigError(f"need dilation_cells >= 0 and max_views >= 1, got {self}")


@dataclass(frozen=True)
class View:
    """One sighting: pixel box ``(u0, v0, u1, v1)`` (end exclusive), the RGB crop, time and frame index."""

    bbox: tuple[int, int, int, int]
    crop: np.ndarray | None = None
    time_s: float = 0.0
    frame_index: int = 0


@dataclass
class Instance:
    """One remembered object or terrain region; ``cells`` are sorted flat indices ``row * M + col``."""

    id: int
    category: str
    cells: np.ndarray
    views: list[View] = field(default_factory=list)
    attributes: dict[str, Counter] = field(default_factory=dict)

    def attribute(self, key: str) -> str | None:
        """The most often seen value of an attribute (for example ``"colour"``), or None."""
        counts = self.attributes.get(key)
        return counts.most_common(1)[0][0] if counts else None

    def rc(self, size_cells: int) -> np.ndarray:
        """(N, 2) integer (row, col) of the instance's cells."""
        return np.stack(np.divmod(self.cells, size_cells), axis=1)

    def centroid_rc(self, size_cells: int) -> np.ndarray:
        """Mean (row, col) of the cells (continuous cell coordinates)."""
        return self.rc(size_cells).mean(axis=0)


class InstanceMemory:
    """Matches detections to instances of the same category and keeps the map's channels in sync."""

    def __init__(self, instance_map: InstanceMap, config: MemoryConfig = MemoryConfig()) -> None:
        self.map = instance_map
        self.config = config
        self.instances: dict[int, Instance] = {}
        self._next_id = 1

    def __len__(self) -> int:
        return len(self.instances)

    def _dilated(self, cells: np.ndarray) -> np.ndarray:
        """Flat indices of ``D_d``: the cells dilated by p, clipped to the map."""
        M, p = self.map.geometry.size_cells, self.config.dilation_cells
        r, c = np.divmod(cells, M)
        r0, c0 = max(int(r.min()) - p, 0), max(int(c.min()) - p, 0)
        r1, c1 = min(int(r.max()) + p + 1, M), min(int(c.max()) + p + 1, M)
        win = np.zeros((r1 - r0, c1 - c0), bool)
        win[r - r0, c - c0] = True
        if p > 0:
            win = ndimage.binary_dilation(win, np.ones((2 * p + 1, 2 * p + 1), bool))
        wr, wc = np.nonzero(win)
        return (wr + r0) * M + (wc + c0)

    def add(self, category: str, cells: np.ndarray, view: View | None = None,
            attributes: Mapping[str, str] | None = None) -> Instance:
        """Merge one detection (its map cells, flat indices) into memory; returns its instance."""
        category = self.map.add_category(category)
        cells = np.unique(np.asarray(cells, dtype=np.int64))
        M = self.map.geometry.size_cells
        if cells.size == 0 or cells[0] < 0 or cells[-1] >= M * M:
            raise PerceptionError(f"a detection of {category!r} needs map cells in [0, {M * M}), "
                                  f"got {cells.size} cells")
        channel = self.map.channel(category).reshape(-1)
        hits = np.unique(channel[self._dilated(cells)])
        hits = [int(h) for h in hits if h > 0]
        if hits:
            inst = self.instances[hits[0]]
            for other in hits[1:]:
                self._absorb(inst, self.instances.pop(other), channel)
            inst.cells = np.union1d(inst.cells, cells)
        else:
            inst = Instance(self._next_id, category, cells)
            self.instances[inst.id] = inst
            self._next_id += 1
        channel[cells] = inst.id
        if view is not None:
            inst.views = (inst.views + [view])[-self.config.max_views:]
        for key, value in (attributes or {}).items():
            inst.attributes.setdefault(str(key), Counter())[str(value)] += 1
        return inst

    def grow(self, instance_id: int, cells: np.ndarray) -> Instance:
        """Add map cells to an instance (a filling step); other instances of the same category that
        the new cells cover are joined to it, as a detection touching several instances joins them."""
        inst = self.instances[instance_id]
        channel = self.map.channel(inst.category).reshape(-1)
        cells = np.unique(np.asarray(cells, dtype=np.int64))
        for other in {int(h) for h in np.unique(channel[cells])} - {0, inst.id}:
            self._absorb(inst, self.instances.pop(other), channel)
        channel[cells] = inst.id
        inst.cells = np.union1d(inst.cells, cells)
        return inst

    def _absorb(self, inst: Instance, other: Instance, channel: np.ndarray) -> None:
        channel[other.cells] = inst.id
        inst.cells = np.union1d(inst.cells, other.cells)
        inst.views = (inst.views + other.views)[-self.config.max_views:]
        for key, counts in other.attributes.items():
            inst.attributes.setdefault(key, Counter()).update(counts)

    def find(self, category: str, **attributes: str) -> list[Instance]:
        """Instances of a category whose most seen value of each given attribute equals the one asked
        (case-insensitive). Unknown categories give an empty list. Largest instances first."""
        key = normalise_category(category)
        want = {k: str(v).strip().lower() for k, v in attributes.items()}
        found = [i for i in self.instances.values() if i.category == key
                 and all((i.attribute(k) or "").lower() == v for k, v in want.items())]
        return sorted(found, key=lambda i: -i.cells.size)

    def categories(self) -> list[str]:
        """The categories that have at least one instance."""
        return sorted({i.category for i in self.instances.values()})
