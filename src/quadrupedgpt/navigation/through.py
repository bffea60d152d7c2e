""""Walk through the bed and grass": measured, and made part of the plan.

Measurement. A walked path is a polyline of base positions; each segment counts as on a category when
its midpoint lies on it, and the category's *share* is the length of those segments over the whole
length. The loop measures it on its own instance map (:func:`map_shares`: the category's channel under
the estimated track); the judge on the world's ground truth (:func:`truth_crossings`: the instances'
footprints under the simulator's track), which also says whether the track *entered* a footprint (a
sample outside, then one inside) and *exited* it (and then one outside again).

Plan. :class:`ThroughPlanner` turns the ``through`` categories into via-points, in order: the first
pending category on the robot's map is walked to (its passable cells at least ``depth_m`` inside the
category's region, the nearest one), then the next, then the goal. A category that cannot be walked
sets :attr:`ThroughPlanner.failed`: its via-point is walled in, or the robot did not get onto it within
``timeout_s`` (it stalled at the edge or slid off), or the goal was reached and it was never seen or
walked.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap, normalise_category
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavigatorConfig, NavStatus, NavStep

MIN_SHARE = 0.05      # a through category counts as walked when this much of the path lay on it


def _segments(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(midpoints (N-1, 2), lengths (N-1,)) of a polyline (N, 2)."""
    p = np.asarray(xy, float).reshape(-1, 2)
    if len(p) < 2:
        return np.zeros((0, 2)), np.zeros(0)
    return (p[1:] + p[:-1]) / 2, np.hypot(*(p[1:] - p[:-1]).T)


def path_share(xy: np.ndarray, on: np.ndarray) -> float:
    """The fraction of the path length whose segments lie on the category: ``on`` (N-1,) per segment."""
    _, length = _segments(xy)
    total = float(length.sum())
    return float(length[np.asarray(on, bool)].sum()) / total if total > 0 else 0.0


def entered_exited(inside: np.ndarray) -> tuple[bool, bool]:
    """(entered, exited) of a per-sample ``inside`` sequence: a sample outside followed later by one
    inside; and after that entry, one outside again."""
    inside = np.asarray(inside, bool)
    outside = np.flatnonzero(~inside)
    if not len(outside):
        return False, False
    later_in = np.flatnonzero(inside[outside[0]:])
    if not len(later_in):
        return False, False
    entry = outside[0] + later_in[0]
    return True, bool((~inside[entry:]).any())


def truth_crossings(footprints: Mapping[str, Sequence], categories: Iterable[str],
                    xy: np.ndarray) -> dict[str, dict]:
    """Ground truth per category: ``share`` of the path on its footprints (``{category: [Footprint]}``),
    and whether the path ``entered`` and ``exited`` one of them."""
    p = np.asarray(xy, float).reshape(-1, 2)
    mid, _ = _segments(p)
    out: dict[str, dict] = {}
    for cat in categories:
        fps = footprints.get(cat, ())
        seg_in = np.zeros(len(mid), bool)
        entered = exited = False
        for fp in fps:
            seg_in |= fp.contains(mid) if len(mid) else seg_in
            e, x = entered_exited(fp.contains(p)) if len(p) else (False, False)
            entered, exited = entered or e, exited or (e and x)
        out[cat] = {"share": round(path_share(p, seg_in), 3), "entered": entered, "exited": exited}
    return out


def map_shares(instance_map: InstanceMap, categories: Iterable[str], xy: np.ndarray) -> dict[str, float]:
    """The share of the path on each category by the robot's own instance map (its channel > 0 under
    each segment's midpoint)."""
    mid, _ = _segments(xy)
    g = instance_map.geometry
    rc = g.world_to_cell(mid) if len(mid) else np.zeros((0, 2), int)
    ok = g.inside(rc) if len(rc) else np.zeros(0, bool)
    out = {}
    for cat in categories:
        on = np.zeros(len(mid), bool)
        if len(mid) and instance_map.has_category(cat):
            ch = instance_map.channel(cat)
            on[ok] = ch[rc[ok, 0], rc[ok, 1]] > 0
        out[cat] = round(path_share(xy, on), 3)
    return out


@dataclass(frozen=True)
class ThroughConfig:
    """``depth_m``: how far inside a category's region its via-point lies; ``timeout_s``: robot time to
    get there once it is the current via-point; ``reached_m``: how near counts as there."""

    depth_m: float = 0.6
    timeout_s: float = 25.0
    reached_m: float = 0.2


class ThroughPlanner:
    """Via-points for the ``through`` categories on the robot's own map (see the module docstring)."""

    def __init__(self, through: Sequence[str], planning_map, memory, navigator: NavigatorConfig,
                 config: ThroughConfig = ThroughConfig()) -> None:
        self.pending = [normalise_category(c) for c in dict.fromkeys(through) if c]
        self.done: list[str] = []
        self.map, self.cfg = planning_map, config
        cfg = NavigatorConfig(cost=navigator.cost, planner=navigator.planner, success_radius_m=config.reached_m,
                              goal_radius_m=min(navigator.goal_radius_m, config.reached_m / 2),
                              lookahead_m=navigator.lookahead_m)
        self.nav = Navigator(planning_map, memory, cfg)
        self.failed: str | None = None
        self.current: str | None = None
        self._since = 0.0
        self._closest = float("inf")
        self._via_xy: np.ndarray | None = None

    @property
    def base_map(self) -> InstanceMap:
        return getattr(self.map, "_base", self.map)

    def _via(self, name: str, xy: np.ndarray) -> np.ndarray | None:
        """The via-point of ``name``: its cell nearest to ``xy`` at least ``depth_m`` inside its region
        (the region itself where it is thinner), or None when it is not on the map."""
        m = self.base_map
        cells = m.labelled(name) if m.has_category(name) else None
        if cells is None or not cells.any():
            return None
        if name == self.current and self._via_xy is not None:      # keep it while it stays deep inside
            rc = m.geometry.world_to_cell(self._via_xy)
            if self._depth(cells)[rc[0], rc[1]] >= min(self.cfg.depth_m, self._depth(cells).max()) - 1e-9:
                return self._via_xy
        depth = self._depth(cells)
        inner = depth >= self.cfg.depth_m
        rc = np.argwhere(inner if inner.any() else depth >= depth.max())
        w = m.geometry.rc_to_world(rc.astype(float))
        return w[int(np.argmin(np.hypot(*(w - xy).T)))]

    def _depth(self, cells: np.ndarray) -> np.ndarray:
        """Distance (m) of each cell into the category's region (holes and gaps of a cell or two filled)."""
        filled = ndimage.binary_fill_holes(ndimage.binary_closing(cells, iterations=2))
        return ndimage.distance_transform_edt(filled) * self.base_map.geometry.cell_size_m

    def step(self, pose: Pose2D, costs: Mapping[str, float] | None, time_s: float) -> NavStep | None:
        """The step toward the current via-point; None when no pending category is on the map (head
        for the goal). Sets :attr:`failed` (and returns None) when the current one cannot be walked."""
        xy = np.array([pose.x, pose.y])
        for name in list(self.pending):
            via = self._via(name, xy)
            if via is None:
                continue
            if name != self.current:
                self.current, self._since, self._closest = name, time_s, float("inf")
            self._via_xy = via
            self.nav.set_goal(NavGoal(xy=(float(via[0]), float(via[1]))))
            step = self.nav.step(pose, costs)
            self._closest = min(self._closest, float(np.hypot(*(via - xy))))
            if step.status is NavStatus.REACHED:
                self.pending.remove(name)
                self.done.append(name)
                self.current = None
                continue
            if step.status is NavStatus.UNREACHABLE:
                self.failed = f"the {name} is not reachable ({step.message})"
                return None
            if time_s - self._since > self.cfg.timeout_s:
                self.failed = (f"did not get onto the {name} within {self.cfg.timeout_s:.0f} s "
                               f"(came within {self._closest:.2f} m of a point {self.cfg.depth_m:.2f} m inside it)")
                return None
            return NavStep(step.status, self._carry_on(xy, step.waypoint_xy), step.goal_xy, step.plan, step.cost_map, None,
                           f"through the {name}: via ({via[0]:.2f}, {via[1]:.2f}) m")
        return None

    def _carry_on(self, xy: np.ndarray, waypoint: np.ndarray | None) -> np.ndarray | None:
        """The waypoint moved out to the navigator's lookahead along the same direction: a via-point is
        walked through, not stopped at (slowing down while the hind legs climb the bed's edge tipped
        the Go2 back off it)."""
        if waypoint is None:
            return None
        d = np.asarray(waypoint, float) - xy
        n = float(np.hypot(*d))
        return xy + d * (self.nav.config.lookahead_m / n) if 1e-6 < n < self.nav.config.lookahead_m else waypoint

    def check_at_goal(self, shares: Mapping[str, float]) -> str | None:
        """At the goal: why a through category was not walked (never seen, or too little of the path on
        it), or None."""
        for name in self.pending:
            if shares.get(name, 0.0) < MIN_SHARE:
                seen = self.base_map.has_category(name) and self.base_map.labelled(name).any()
                return (f"the goal was reached without walking through the {name} "
                        f"({'it was never seen' if not seen else f'{shares.get(name, 0.0):.0%} of the path on it'})")
        return None
