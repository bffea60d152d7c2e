"""The 2D cost map: per-category costs in [0, 1] (from the reasoner) over the instance map, plus
geometric obstacles, inflated by the robot's radius.

Cost of a cell, before inflation:

* labelled with categories that have a cost: the largest of those costs (the reasoner decides, even
  for tall things such as stairs or a bed the user asks to cross), or, with
  ``labels_override_geometry=False``, the larger of that and the geometric cost;
* otherwise geometric: 1 where obstacle voxels were seen, ``free_cost`` where explored, and
  ``unknown_cost`` where unexplored (optimistic by default, as in GOAT).

Cost 1 means impassable. Every cell whose centre lies within ``robot_radius_m`` of an impassable cell's
centre becomes impassable too, so the planner can treat the robot as a point: 0.3 m covers the Go2's
half-width with its legs (0.19 m) plus tracking error. The body is 0.70 m long, though, and sweeps a
0.40 m radius when it turns, so cells up to ``clearance_m`` from an impassable cell cost at least a
ramp falling from ``clearance_cost`` (at ``robot_radius_m``) to 0: paths keep the body off furniture and
walls where there is room, and still pass an opening wider than ``2 * robot_radius_m``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from quadrupedgpt.errors import ConfigError, PlanningError
from quadrupedgpt.mapping.geometry import MapGeometry
from quadrupedgpt.mapping.instance_map import InstanceMap, normalise_category

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CostConfig:
    """Costs in [0, 1]; radius in m; ``min_obstacle_voxels``: evidence needed for a geometric obstacle."""

    robot_radius_m: float = 0.3
    clearance_m: float = 0.45
    clearance_cost: float = 0.5
    free_cost: float = 0.0
    unknown_cost: float | None = None  # None: same as free_cost
    min_obstacle_voxels: int = 1
    labels_override_geometry: bool = True

    def __post_init__(self) -> None:
        for name in ("free_cost", "unknown_cost"):
            v = getattr(self, name)
            if v is not None and not (0.0 <= v < 1.0):
                raise ConfigError(f"{name} must be in [0, 1), got {v!r}")
        if not (self.robot_radius_m >= 0 and math.isfinite(self.robot_radius_m)):
            raise ConfigError(f"robot_radius_m must be >= 0, got {self.robot_radius_m!r}")
        if not (0.0 <= self.clearance_cost < 1.0) or not self.clearance_m >= 0:
            raise ConfigError(f"need 0 <= clearance_cost < 1 and clearance_m >= 0, got {self.clearance_cost!r}, "
                              f"{self.clearance_m!r}")


@dataclass(frozen=True)
class CostMap:
    """``cost (M, M)`` in [0, 1] after inflation (1 = impassable); ``obstacles`` the impassable cells
    before inflation; ``unused`` the cost-table names that are not on the map."""

    cost: np.ndarray
    obstacles: np.ndarray
    geometry: MapGeometry
    unused: tuple[str, ...] = field(default=())

    @property
    def impassable(self) -> np.ndarray:
        return self.cost >= 1.0


def check_costs(costs: Mapping[str, float] | None) -> dict[str, float]:
    """Normalise category names and check every cost is a finite number in [0, 1]."""
    out: dict[str, float] = {}
    for name, value in (costs or {}).items():
        key = normalise_category(name) if isinstance(name, str) and name.strip() else None
        if key is None:
            raise PlanningError(f"cost table keys must be category names, got {name!r}")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise PlanningError(f"cost of {key!r} must be a number in [0, 1], got {value!r}") from None
        if not (0.0 <= v <= 1.0):
            raise PlanningError(f"cost of {key!r} must be in [0, 1], got {value!r}")
        out[key] = v
    return out


def inflate(cost: np.ndarray, radius_cells: float, clearance_cells: float = 0.0,
            clearance_cost: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Return (inflated cost, obstacles): cells within ``radius_cells`` of a cost-1 cell set to 1, and
    cells out to ``clearance_cells`` raised to a ramp from ``clearance_cost`` down to 0."""
    obstacles = cost >= 1.0
    out = cost.copy()
    if radius_cells > 0 and obstacles.any() and not obstacles.all():
        dist = ndimage.distance_transform_edt(~obstacles)
        if clearance_cells > radius_cells and clearance_cost > 0:
            ramp = clearance_cost * np.clip((clearance_cells - dist) / (clearance_cells - radius_cells), 0.0, 1.0)
            out = np.maximum(out, ramp)
        out[dist <= radius_cells] = 1.0
    return out, obstacles


def from_grid(cost: np.ndarray, geometry: MapGeometry, robot_radius_m: float = 0.0) -> CostMap:
    """A cost map from a hand-made (M, M) grid of costs in [0, 1] (tests, benchmarks)."""
    c = np.asarray(cost, dtype=float)
    if c.shape != geometry.shape or not np.all(np.isfinite(c)) or c.min() < 0 or c.max() > 1:
        raise PlanningError(f"cost grid must be finite, in [0, 1], of shape {geometry.shape}; got {c.shape}")
    inflated, obstacles = inflate(c, robot_radius_m / geometry.cell_size_m)
    return CostMap(inflated, obstacles, geometry)


def build_cost_map(instance_map: InstanceMap, costs: Mapping[str, float] | None = None,
                   config: CostConfig = CostConfig()) -> CostMap:
    """The inflated cost map of an instance map under a ``{category: cost}`` table."""
    table = check_costs(costs)
    unknown = config.free_cost if config.unknown_cost is None else config.unknown_cost
    geo = np.where(instance_map.explored, config.free_cost, unknown)
    geo[instance_map.obstacles(config.min_obstacle_voxels)] = 1.0
    sem = np.full(instance_map.shape, -1.0)
    for name in instance_map.categories:
        if name in table:
            cells = instance_map.labelled(name)
            sem[cells] = np.maximum(sem[cells], table[name])
    labelled = sem >= 0
    if config.labels_override_geometry:
        cost = np.where(labelled, sem, geo)
    else:
        cost = np.maximum(geo, sem)
    unused = tuple(sorted(set(table) - set(instance_map.categories)))
    if unused:
        log.debug("cost table names not on the map (ignored): %s", ", ".join(unused))
    cell = instance_map.geometry.cell_size_m
    inflated, obstacles = inflate(cost, config.robot_radius_m / cell, config.clearance_m / cell,
                                  config.clearance_cost)
    return CostMap(inflated, obstacles, instance_map.geometry, unused)
