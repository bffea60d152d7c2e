"""The fast-marching planner: one travel-time field from the robot, the best target cell, the path.

``T`` is computed once from the robot (:func:`~quadrupedgpt.planning.fmm.travel_time`); the target is
the cell of the goal set with the least ``T`` (any goal shape: an object's surroundings, a frontier);
the path descends ``T`` from that target back to the robot, is reversed and shortcut. The robot's own
disc of ``robot_radius_m`` is cleared of inflation first, so a robot standing close to a wall can
still leave it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.planning.costmap import CostMap
from quadrupedgpt.planning.fmm import speed_from_cost, travel_time
from quadrupedgpt.planning.path import descend, path_cost, path_length, segment_ok, shortcut


@dataclass(frozen=True)
class PlannerConfig:
    """``min_speed``: speed of a cost just below 1; ``clear_radius_m``: disc cleared around the robot."""

    min_speed: float = 0.05
    step_cells: float = 1.0
    clear_radius_m: float = 0.3
    shortcut: bool = True
    order: int = 2


@dataclass(frozen=True)
class Plan:
    """A path from the robot to the chosen target, world ``(N, 2)`` m and cell coordinates;
    ``length_m`` its length; ``cost_m`` its weighted length ``∫ ds / F`` (m at unit speed);
    ``travel_time`` the field it came from (m), kept for pictures and frontier choice."""

    path_xy: np.ndarray
    path_rc: np.ndarray
    length_m: float
    cost_m: float
    target_xy: np.ndarray
    travel_time: np.ndarray

    def lookahead(self, xy: np.ndarray, distance_m: float) -> np.ndarray:
        """The point ``distance_m`` along the path past its point closest to ``xy`` (or its end)."""
        P = self.path_xy
        if len(P) == 1:
            return P[0].copy()
        seg = np.diff(P, axis=0)
        L = np.hypot(seg[:, 0], seg[:, 1])
        t = np.clip(np.einsum("ij,ij->i", np.asarray(xy)[None] - P[:-1], seg) / np.maximum(L**2, 1e-12), 0, 1)
        near = P[:-1] + t[:, None] * seg
        k = int(np.argmin(np.hypot(*(near - np.asarray(xy)[None]).T)))
        s = np.concatenate([[0.0], np.cumsum(L)])
        goal_s = min(s[k] + t[k] * L[k] + distance_m, s[-1])
        j = min(int(np.searchsorted(s, goal_s, side="right")) - 1, len(L) - 1)
        f = 0.0 if L[j] == 0 else (goal_s - s[j]) / L[j]
        return P[j] + min(max(f, 0.0), 1.0) * seg[j]

    def waypoints(self, spacing_m: float = 0.5) -> np.ndarray:
        """Points every ``spacing_m`` along the path, ending at its end, ``(K, 2)`` world m."""
        P = self.path_xy
        L = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(P, axis=0).T))])
        if L[-1] == 0:
            return P[-1:].copy()
        s = np.append(np.arange(spacing_m, L[-1], spacing_m), L[-1])
        return np.stack([np.interp(s, L, P[:, 0]), np.interp(s, L, P[:, 1])], axis=1)


class FMMPlanner:
    """Plans on a :class:`CostMap` with fast marching (see module docstring)."""

    def __init__(self, config: PlannerConfig = PlannerConfig()) -> None:
        self.config = config

    def _cleared(self, cost_map: CostMap, start_rc: np.ndarray) -> CostMap:
        """Remove inflation (and, if the robot stands in one, obstacles) within the robot's disc."""
        g = cost_map.geometry
        r = self.config.clear_radius_m / g.cell_size_m
        k = int(math.ceil(r)) + 1
        ri, ci = (int(round(v)) for v in start_rc)
        M = g.size_cells
        r0, r1, c0, c1 = max(ri - k, 0), min(ri + k + 1, M), max(ci - k, 0), min(ci + k + 1, M)
        rr, cc = np.mgrid[r0:r1, c0:c1]
        disc = np.hypot(rr - start_rc[0], cc - start_rc[1]) <= max(r, 0.75)
        win = cost_map.cost[r0:r1, c0:c1]
        keep = cost_map.obstacles[r0:r1, c0:c1] & ~cost_map.obstacles[ri, ci]
        clear = disc & (win >= 1.0) & ~keep
        if not clear.any():
            return cost_map
        cost = cost_map.cost.copy()
        cost[r0:r1, c0:c1][clear] = 0.99 if cost_map.obstacles[ri, ci] else 0.0
        return CostMap(cost, cost_map.obstacles, g, cost_map.unused)

    def plan(self, cost_map: CostMap, start_xy: np.ndarray, targets: np.ndarray) -> Plan:
        """Plan from the world point ``start_xy`` to the best cell of the (M, M) bool ``targets``.

        Raises :class:`PlanningError` when the start is off the map, there are no targets, or no
        target is reachable.
        """
        g = cost_map.geometry
        start_xy = np.asarray(start_xy, float)[:2]
        if not (np.all(np.isfinite(start_xy)) and g.contains_world(start_xy)):
            raise PlanningError(f"start {start_xy.tolist()} is not on the map (+-{g.half_extent_m:.1f} m)")
        targets = np.asarray(targets, bool)
        if targets.shape != g.shape or not targets.any():
            raise PlanningError("no goal cells to plan to (empty goal set)")
        start_rc = g.world_to_rc(start_xy)
        cm = self._cleared(cost_map, start_rc)
        T = travel_time(cm, start_rc, self.config.min_speed, order=self.config.order)
        Tt = np.where(targets, T, np.inf)
        k = int(np.argmin(Tt))
        if not np.isfinite(Tt.flat[k]):
            inside = cost_map.obstacles[tuple(np.floor(start_rc + 0.5).astype(int))]
            raise PlanningError(f"goal unreachable: none of its {int(targets.sum())} cells can be reached "
                                "from the robot without crossing cost-1 cells"
                                + (" (the robot stands inside an obstacle)" if inside else ""))
        target_rc = np.array(np.unravel_index(k, T.shape), float)
        passable = ~cm.impassable
        rc = descend(T, passable, target_rc, start_rc, self.config.step_cells)[::-1]
        weight = 1.0 / speed_from_cost(cm.cost, self.config.min_speed)
        if self.config.shortcut:
            rc = shortcut(rc, passable, weight)
        s = g.cell_size_m
        xy = g.rc_to_world(rc)
        return Plan(xy, rc, path_length(rc) * s, path_cost(rc, weight) * s, xy[-1].copy(), T)

    def plan_to_point(self, cost_map: CostMap, start_xy: np.ndarray, goal_xy: np.ndarray,
                      radius_m: float = 0.0) -> Plan:
        """Plan to the passable cells within ``radius_m`` of a world point (at least its own cell)."""
        g = cost_map.geometry
        goal_xy = np.asarray(goal_xy, float)[:2]
        if not (np.all(np.isfinite(goal_xy)) and g.contains_world(goal_xy)):
            raise PlanningError(f"goal {goal_xy.tolist()} is not on the map (+-{g.half_extent_m:.1f} m)")
        rc = g.world_to_rc(goal_xy)
        rr, cc = np.ogrid[0:g.size_cells, 0:g.size_cells]
        disc = (rr - rc[0]) ** 2 + (cc - rc[1]) ** 2 <= max(radius_m / g.cell_size_m, 0.5) ** 2
        disc[tuple(np.floor(rc + 0.5).astype(int))] = True
        targets = disc & ~cost_map.impassable
        if not targets.any():
            raise PlanningError(f"goal {goal_xy.tolist()} lies on impassable cells (cost 1, or within the "
                                "robot radius of them)")
        plan = self.plan(cost_map, start_xy, targets)
        if radius_m <= 0.5 * g.cell_size_m and segment_ok(plan.path_rc[-1], rc, ~cost_map.impassable):
            # end exactly on the goal point, not on its cell's centre
            path_rc = np.vstack([plan.path_rc[:-1], rc[None]])
            weight = 1.0 / speed_from_cost(cost_map.cost, self.config.min_speed)
            s = g.cell_size_m
            return Plan(g.rc_to_world(path_rc), path_rc, path_length(path_rc) * s,
                        path_cost(path_rc, weight) * s,
                        goal_xy.copy(), plan.travel_time)
        return plan
