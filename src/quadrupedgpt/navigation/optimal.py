"""The shortest feasible path length from the start to the goal, for SPL (ground truth).

Grid of ``cell_m`` over the world's bounds; blocked where a non-walkable instance (walls, furniture)
lies within the robot radius; ``skfmm.distance`` from the start over the free cells (unit speed:
geodesic distance) and the least value within ``success_radius_m`` of the goal instances.
Terrain does not count: this is the length the no-cost strategy can at best achieve.
"""

from __future__ import annotations

import numpy as np
import skfmm
from scipy import ndimage

from quadrupedgpt.navigation.heightmap import WALKABLE
from quadrupedgpt.navigation.task import NavTask
from quadrupedgpt.world.build import World


def shortest_path_m(world: World, start_xy: tuple[float, float], task: NavTask, cell_m: float = 0.05,
                    robot_radius_m: float = 0.3, success_radius_m: float = 0.5) -> float:
    """Geodesic length (m) from ``start_xy`` to within ``success_radius_m`` of the goal; inf if none."""
    lo, hi = world.bounds
    shape = (int(np.ceil((hi[1] - lo[1]) / cell_m)), int(np.ceil((hi[0] - lo[0]) / cell_m)))
    origin = (float(lo[0]), float(lo[1]))
    blocked = np.zeros(shape, bool)
    goal = np.zeros(shape, bool)
    colour = task.goal.attributes.get("colour")
    for inst in world.instances.values():
        mask = inst.footprint.rasterize(origin, cell_m, shape)
        if inst.category == task.goal.category and colour in (None, inst.attributes.get("colour")):
            goal |= mask
        if inst.category not in WALKABLE:
            blocked |= mask
    r = robot_radius_m / cell_m
    blocked = ndimage.distance_transform_edt(~blocked) <= r
    near_goal = ndimage.distance_transform_edt(~goal) * cell_m <= success_radius_m
    col = int((start_xy[0] - lo[0]) / cell_m)
    row = int((start_xy[1] - lo[1]) / cell_m)
    phi = np.ones(shape)
    phi[row, col] = -1
    try:
        d = skfmm.distance(np.ma.MaskedArray(phi, blocked & ~(phi < 0)), dx=cell_m)
    except ValueError:
        return float("inf")
    reach = np.ma.filled(d, np.inf)[near_goal & ~blocked]
    return float(reach.min()) if reach.size else float("inf")
