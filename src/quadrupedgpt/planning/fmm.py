"""Fast marching on a cost map: the travel time from the robot to every cell.

The front leaves a disc of ``seed_radius_cells`` around the start and moves with speed
``F = max(1 - cost, min_speed)`` (cells of cost 1 are masked out), so ``T`` solves the eikonal
equation ``|grad T| F = 1`` with ``T`` in metres at unit speed: the weighted length of the best path,
``∫ ds / F``. ``scikit-fmm``'s ``travel_time`` (second order) does the work.
"""

from __future__ import annotations

import numpy as np
import skfmm

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.planning.costmap import CostMap


def speed_from_cost(cost: np.ndarray, min_speed: float = 0.05) -> np.ndarray:
    """``F = 1 - cost`` clipped below at ``min_speed`` (so a cost of 0.99 is slow but still passable)."""
    return np.maximum(1.0 - np.asarray(cost, dtype=float), min_speed)


def travel_time(cost_map: CostMap, start_rc: np.ndarray, min_speed: float = 0.05,
                seed_radius_cells: float = 1.0, order: int = 2) -> np.ndarray:
    """(M, M) travel time in m (unit-speed metres) from the continuous cell ``start_rc``;
    ``inf`` on impassable or unreachable cells, 0 inside the seed disc.

    The start cell must be passable (the planner clears the robot's own disc first).
    """
    M = cost_map.geometry.size_cells
    r, c = float(start_rc[0]), float(start_rc[1])
    ri, ci = int(round(r)), int(round(c))
    if not (0 <= ri < M and 0 <= ci < M):
        raise PlanningError(f"start cell ({ri}, {ci}) is outside the {M}x{M} map")
    impassable = cost_map.impassable
    if impassable[ri, ci]:
        raise PlanningError(f"start cell ({ri}, {ci}) is impassable")
    k = int(np.ceil(seed_radius_cells)) + 2
    r0, r1, c0, c1 = max(ri - k, 0), min(ri + k + 1, M), max(ci - k, 0), min(ci + k + 1, M)
    phi = np.ones((M, M))
    rr, cc = np.mgrid[r0:r1, c0:c1]
    phi[r0:r1, c0:c1] = np.hypot(rr - r, cc - c) - seed_radius_cells
    inside = phi < 0
    inside &= ~impassable
    if not inside.any():
        phi[ri, ci], inside[ri, ci] = -1.0, True
    speed = speed_from_cost(cost_map.cost, min_speed)
    phi_m = np.ma.MaskedArray(phi, mask=impassable & ~inside)
    try:
        T = skfmm.travel_time(phi_m, speed, dx=cost_map.geometry.cell_size_m, order=order)
    except ValueError as exc:  # no zero contour: the seed is walled in
        raise PlanningError(f"fast marching failed from cell ({ri}, {ci}): {exc}") from None
    out = np.ma.filled(T.astype(float), np.inf)
    out[~np.isfinite(out)] = np.inf
    out[impassable & ~inside] = np.inf
    out[inside] = 0.0
    return out
