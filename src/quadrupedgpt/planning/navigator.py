"""The navigator: the paper's global policy (goal in memory -> long-term goal, else the nearest
frontier) and local policy (cost map -> fast marching -> next waypoint), once per camera frame.

Call :meth:`Navigator.step` after each map update with the robot's pose and the reasoner's
``{category: cost}`` table; it replans on the grown map and returns a :class:`NavStep` whose
``waypoint_xy`` (world m) the robot should head for, or a status saying why there is none. A goal is
reached within ``success_radius_m`` of the goal object's nearest cell (or the goal point); a goal the
robot may stand on (most of its cells passable: clothes on the floor, a lawn) within
``walkable_success_radius_m``, unless it stands above the floor (``raised_categories``: a bed).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from scipy import ndimage

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import Instance, InstanceMemory
from quadrupedgpt.planning.costmap import CostConfig, CostMap, build_cost_map
from quadrupedgpt.planning.follow import FollowConfig, velocity_command
from quadrupedgpt.planning.frontier import frontier_mask
from quadrupedgpt.planning.planner import FMMPlanner, Plan, PlannerConfig


class NavStatus(str, Enum):
    TO_GOAL = "to_goal"            # goal in memory, heading for it
    EXPLORING = "exploring"        # goal not (yet) in memory, heading for the nearest frontier (no
                                   # waypoint: looking around at a frontier just reached)
    REACHED = "reached"            # within success_radius_m of the goal
    UNREACHABLE = "unreachable"    # goal in memory but walled in by cost-1 cells
    EXHAUSTED = "exhausted"        # goal not in memory and no reachable frontier left
    NO_GOAL = "no_goal"            # set_goal was not called


@dataclass(frozen=True)
class NavGoal:
    """An object goal (category and optional attributes such as ``{"colour": "blue"}``) or a point.

    ``ordinal`` picks one of the matching instances by distance from where the walk started, nearest
    first (1 the nearest, 2 the second nearest, -1 the farthest); ``near`` ranks them by distance from
    the nearest instance of that category instead ("the clothes nearest the bed"; with an ordinal, "the
    second clothes nearest the bed"). Until the map holds enough
    matching instances (``ordinal``) or the reference category (``near``), the goal is not in memory and
    the navigator explores."""

    category: str | None = None
    attributes: Mapping[str, str] = field(default_factory=dict)
    xy: tuple[float, float] | None = None
    ordinal: int | None = None
    near: str | None = None

    def __post_init__(self) -> None:
        if (self.category is None) == (self.xy is None):
            raise PlanningError("a NavGoal needs exactly one of category or xy")
        if self.ordinal is not None and (self.ordinal == 0 or not -1 <= self.ordinal <= 20):
            raise PlanningError(f"a goal's ordinal is 1..20 or -1 (the last), got {self.ordinal}")

    def describe(self) -> str:
        """The goal in words: "'blue clothes' #2 near the bed"."""
        if self.xy is not None:
            return f"point ({self.xy[0]:.2f}, {self.xy[1]:.2f})"
        attrs = " ".join(f"{v}" for v in self.attributes.values())
        text = f"'{(attrs + ' ' if attrs else '')}{self.category}'"
        if self.ordinal is not None:
            text += " (the last)" if self.ordinal == -1 else f" #{self.ordinal}"
        return text + (f" nearest the {self.near}" if self.near else "")


@dataclass(frozen=True)
class NavigatorConfig:
    cost: CostConfig = field(default_factory=CostConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    success_radius_m: float = 0.5
    goal_radius_m: float = 0.45     # plan to passable cells this close to the goal
    # a goal the robot may stand on (clothes on the floor, a lawn: most of its cells passable) is
    # approached closer, so that drift of the estimated pose does not leave the robot short of it
    walkable_success_radius_m: float = 0.25
    walkable_goal_radius_m: float = 0.15
    # ... but not one that stands above the floor (a bed: 0.2 m): walked onto only when a task goes
    # through it, and as a goal reached from beside it like furniture; at 0.25 m from a bed the Go2's
    # head reached over the mattress and touched it, and its stand_up there counted as a fall
    raised_categories: frozenset[str] = frozenset({"bed"})
    lookahead_m: float = 0.6        # the next waypoint lies this far along the path
    frontier_min_cells: int = 5
    # frontier cells this close to a reached exploration target are no longer targets; those still
    # frontier after the robot looked around there (:meth:`Navigator.looked_around`) are dropped
    visited_radius_m: float = 0.6
    looked_radius_m: float = 1.5    # ... if the robot turned this close to them; farther ones it revisits


@dataclass(frozen=True)
class NavStep:
    """One decision: status, next waypoint and long-term goal (world m), the plan and cost map used."""

    status: NavStatus
    waypoint_xy: np.ndarray | None = None
    goal_xy: np.ndarray | None = None
    plan: Plan | None = None
    cost_map: CostMap | None = None
    instance_id: int | None = None
    message: str = ""

    def command(self, pose: Pose2D, config: FollowConfig = FollowConfig()) -> tuple[float, float, float]:
        """The body velocity ``(vx, vy, wz)`` towards the waypoint (zeros when there is none)."""
        return velocity_command(pose, self.waypoint_xy, config)


class Navigator:
    """Global + local policy over a live :class:`InstanceMap` and :class:`InstanceMemory`."""

    def __init__(self, instance_map: InstanceMap, memory: InstanceMemory,
                 config: NavigatorConfig = NavigatorConfig()) -> None:
        self.map, self.memory, self.config = instance_map, memory, config
        self.planner = FMMPlanner(config.planner)
        self.goal: NavGoal | None = None
        self._start_xy: np.ndarray | None = None
        self._visited = np.zeros(instance_map.shape, bool)     # frontier cells looked at in vain
        self._reached = np.zeros(instance_map.shape, bool)     # discs round reached exploration targets
        self._pending = np.zeros(instance_map.shape, bool)     # frontier cells there, to be looked at
        self._explore_target: np.ndarray | None = None

    def set_goal(self, goal: NavGoal, start_xy: np.ndarray | None = None) -> None:
        """The goal of a new walk from ``start_xy`` (world m; the origin of the goal's ordinal)."""
        self.goal = goal
        self._start_xy = None if start_xy is None else np.asarray(start_xy, float)
        self._visited[:] = False
        self._reached[:] = False
        self._pending[:] = False
        self._explore_target = None

    def _disc(self, rc: np.ndarray, radius_m: float) -> np.ndarray:
        g = self.map.geometry
        rr, cc = np.ogrid[0:g.size_cells, 0:g.size_cells]
        return (rr - rc[0]) ** 2 + (cc - rc[1]) ** 2 <= (radius_m / g.cell_size_m) ** 2

    def _goal_cells(self) -> tuple[np.ndarray | None, list[Instance]]:
        """(M, M) bool cells of the goal (object cells or the goal point's cell), or None if it is not
        in memory, and the matching instances."""
        g = self.map.geometry
        if self.goal.xy is not None:
            if not g.contains_world(np.asarray(self.goal.xy, float)):
                raise PlanningError(f"goal point {tuple(self.goal.xy)} is not on the map "
                                    f"(+-{g.half_extent_m:.1f} m)")
            cells = np.zeros(g.shape, bool)
            cells[tuple(self.map.cell_of(np.asarray(self.goal.xy, float)))] = True
            return cells, []
        found = self._select(self.memory.find(self.goal.category, **dict(self.goal.attributes)))
        if not found:
            return None, []
        cells = np.zeros(g.size_cells * g.size_cells, bool)
        for inst in found:
            cells[inst.cells] = True
        return cells.reshape(g.shape), found

    def _select(self, found: list[Instance]) -> list[Instance]:
        """The instances the goal means: all of them, or the one its ordinal or relation picks (none
        while the map cannot answer yet)."""
        g, goal = self.map.geometry, self.goal
        if not found or (goal.ordinal is None and goal.near is None):
            return found

        def gap(inst: Instance, xy: np.ndarray) -> float:       # metres from xy to the instance's cells
            return float(np.hypot(*(g.rc_to_world(inst.rc(g.size_cells)) - xy).T).min())

        if goal.near is not None:       # ranked by distance from the nearest reference instance
            refs = self.memory.find(goal.near)
            if not refs:
                return []
            ref_cells = np.zeros(g.size_cells * g.size_cells, bool)
            for r in refs:
                ref_cells[r.cells] = True
            to_ref = ndimage.distance_transform_edt(~ref_cells.reshape(g.shape)).ravel()
            ranked = sorted(found, key=lambda i: float(to_ref[i.cells].min()))
        else:                           # ranked by distance from where the walk started
            origin = self._start_xy if self._start_xy is not None else np.zeros(2)
            ranked = sorted(found, key=lambda i: gap(i, origin))
        n = goal.ordinal if goal.ordinal is not None else 1
        if n > len(ranked):
            return []
        found = [ranked[n - 1 if n > 0 else -1]]
        return found

    def _nearest(self, xy: np.ndarray, found: list[Instance],
                 cells: np.ndarray) -> tuple[int | None, float, np.ndarray]:
        """The id of the instance nearest to ``xy`` (None for a point goal), the distance from ``xy`` to
        its nearest cell (m) and its centroid (world m)."""
        g = self.map.geometry
        groups = [(i, i.rc(g.size_cells)) for i in found] or [(None, np.argwhere(cells))]
        best = min(groups, key=lambda ig: np.hypot(*(g.rc_to_world(ig[1]) - xy).T).min())
        d = float(np.hypot(*(g.rc_to_world(best[1]) - xy).T).min())
        return (best[0].id if best[0] is not None else None), d, g.rc_to_world(best[1].mean(axis=0))

    def step(self, pose: Pose2D, costs: Mapping[str, float] | None = None) -> NavStep:
        """Replan from ``pose`` on the current map; see :class:`NavStatus` for the outcomes."""
        if self.goal is None:
            return NavStep(NavStatus.NO_GOAL, message="no goal set")
        g, cfg = self.map.geometry, self.config
        xy = np.array([pose.x, pose.y], float)
        if not (np.all(np.isfinite(xy)) and g.contains_world(xy)):
            raise PlanningError(f"robot pose ({pose.x}, {pose.y}) is not on the map "
                                f"(+-{g.half_extent_m:.1f} m)")
        cost_map = build_cost_map(self.map, costs, cfg.cost)
        robot_rc = g.world_to_rc(xy)
        goal_cells, found = self._goal_cells()
        if goal_cells is not None:
            iid, d, goal_xy = self._nearest(xy, found, goal_cells)
            walkable = self.goal.xy is None and self.goal.category not in cfg.raised_categories and \
                (goal_cells & ~cost_map.impassable).sum() >= 0.5 * goal_cells.sum()
            success_m, goal_m = ((cfg.walkable_success_radius_m, cfg.walkable_goal_radius_m) if walkable
                                 else (cfg.success_radius_m, cfg.goal_radius_m))
            if d <= success_m:
                return NavStep(NavStatus.REACHED, None, goal_xy, None, cost_map, iid, "goal reached")
            dist = ndimage.distance_transform_edt(~goal_cells) * g.cell_size_m
            targets = (dist <= goal_m) & ~cost_map.impassable
            try:
                plan = self.planner.plan(cost_map, xy, targets)
            except PlanningError as exc:
                return NavStep(NavStatus.UNREACHABLE, None, goal_xy, None, cost_map, iid,
                               f"{self._name()}: {exc}")
            iid, _, goal_xy = self._nearest(plan.target_xy, found, goal_cells)   # the one planned to
            waypoint = plan.lookahead(xy, cfg.lookahead_m)
            return NavStep(NavStatus.TO_GOAL, waypoint, goal_xy, plan, cost_map, iid,
                           f"{self._name()} at ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) m")
        return self._explore(xy, robot_rc, cost_map)

    def looked_around(self, xy: np.ndarray | None = None) -> None:
        """The robot has looked around (turned in place) at ``xy``: the frontier cells round the
        exploration targets it reached that are still frontier are dropped for good if they lie within
        ``looked_radius_m`` of ``xy`` (all of them without ``xy``); farther ones become targets again,
        to be looked at from nearer (a turn 2 m from a doorway does not show what lies past it)."""
        if xy is None:
            near = np.ones(self.map.shape, bool)
        else:
            near = self._disc(self.map.geometry.world_to_rc(np.asarray(xy, float)), self.config.looked_radius_m)
        self._visited |= self._pending & near
        self._reached &= ~(self._pending & ~near)
        self._pending[:] = False

    def _explore(self, xy: np.ndarray, robot_rc: np.ndarray, cost_map: CostMap) -> NavStep:
        """Head for the nearest frontier. Frontier cells within ``visited_radius_m`` of an exploration
        target the robot reached are no longer targets; they are dropped only by :meth:`looked_around`
        (the camera looked and could not see past them). While no other frontier is left the step is
        EXPLORING without a waypoint: look around here; EXHAUSTED only once no frontier cell is left."""
        cfg, g = self.config, self.map.geometry
        front_all = frontier_mask(self.map.explored, ~cost_map.impassable, cfg.frontier_min_cells)
        if self._explore_target is not None:
            trc = g.world_to_rc(self._explore_target)
            if math.hypot(*(trc - robot_rc)) * g.cell_size_m <= cfg.visited_radius_m:
                self._reached |= self._disc(trc, cfg.visited_radius_m)
                self._explore_target = None
        self._pending = front_all & self._reached & ~self._visited
        front = front_all & ~self._visited & ~self._pending
        if not front.any():
            if self._pending.any():
                return NavStep(NavStatus.EXPLORING, None, g.rc_to_world(np.argwhere(self._pending).mean(axis=0)),
                               None, cost_map, None,
                               f"{self._name()} not in memory; looking around at the frontier just reached")
            return NavStep(NavStatus.EXHAUSTED, cost_map=cost_map,
                           message=f"{self._name()} not in memory and no frontier left to explore")
        try:
            plan = self.planner.plan(cost_map, xy, front)
        except PlanningError as exc:
            return NavStep(NavStatus.EXHAUSTED, cost_map=cost_map,
                           message=f"{self._name()} not in memory and no reachable frontier ({exc})")
        self._explore_target = plan.target_xy
        waypoint = plan.lookahead(xy, cfg.lookahead_m)
        return NavStep(NavStatus.EXPLORING, waypoint, plan.target_xy, plan, cost_map,
                       None, f"{self._name()} not in memory; exploring the nearest frontier")

    def _name(self) -> str:
        return self.goal.describe()


def seen_instead(memory: InstanceMemory, goal: NavGoal) -> str:
    """What was seen instead of ``goal`` (not in memory): instances of its category with other
    attributes ("saw a yellow ball instead"), or else the categories seen."""
    if goal.category is None:
        return "the goal is a point"
    matching = memory.find(goal.category, **dict(goal.attributes))
    words = " ".join([*goal.attributes.values(), goal.category])
    if matching and goal.near is not None and not memory.find(goal.near):
        return f"saw {len(matching)} {words} but no {goal.near}"
    if matching and goal.ordinal is not None:
        return f"saw only {len(matching)} {words}"
    same = memory.find(goal.category)
    if same:
        names = []
        for inst in same:
            attrs = " ".join(v for v in (inst.attribute(k) for k in goal.attributes) if v)
            words = f"{attrs + ' ' if attrs else ''}{inst.category}"
            name = f"{'an' if words[0] in 'aeiou' else 'a'} {words}"
            if name not in names:
                names.append(name)
        return f"saw {' and '.join(names)} instead"
    cats = [c for c in memory.categories() if c != "floor"]
    return f"saw no {goal.category}; saw {', '.join(cats)}" if cats else f"saw no {goal.category} and nothing else"
