"""What an episode measures at the command rate: path, time on hazardous and on cost-1 terrain, the
path cost, collisions with walls and furniture, and falls.

Ground truth comes from the world: the walkable instance under the base (the :class:`HeightMap`'s
grid) and the contacts between robot geoms and the geoms of non-walkable instances (furniture, walls,
objects). A *collision* is one event: the start of a contact with an instance not touched for the last
``COLLISION_GAP_S`` (a leg brushing a sofa's side for a second, its contacts flickering from one physics
step to the next, is one collision). Touching an obstacle is never a fall (see
:meth:`quadrupedgpt.robot.sim.SimGo2.set_obstacles`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.navigation.heightmap import WALKABLE, HeightMap
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.sim import SimGo2
from quadrupedgpt.world.build import LabelTable

HAZARD_COST = 0.5
COLLISION_GAP_S = 0.5


@dataclass
class EpisodeTrack:
    """Accumulated measurements (s, m); ``terrain_time_s`` per ground-truth category."""

    path_length_m: float = 0.0
    path_cost: float = 0.0
    hazard_time_s: float = 0.0
    forbidden_time_s: float = 0.0
    collisions: int = 0
    falls: int = 0
    collision_events: list[tuple[float, str]] = field(default_factory=list)   # (time s, category touched)
    terrain_time_s: dict[str, float] = field(default_factory=dict)
    trajectory: list[tuple[float, float, float]] = field(default_factory=list)   # (t, x, y), the simulator's

    def summary(self) -> dict:
        return {"path_length_m": round(self.path_length_m, 3), "path_cost": round(self.path_cost, 3),
                "hazard_time_s": round(self.hazard_time_s, 2), "forbidden_time_s": round(self.forbidden_time_s, 2),
                "collisions": self.collisions, "collided_with": self.collided_with(), "falls": self.falls,
                "terrain_time_s": {k: round(v, 2) for k, v in sorted(self.terrain_time_s.items())}}


    def collided_with(self) -> dict[str, int]:
        """Collisions per category touched."""
        out: dict[str, int] = {}
        for _, cat in self.collision_events:
            out[cat] = out.get(cat, 0) + 1
        return dict(sorted(out.items()))


class Monitor:
    """Samples the sim with :meth:`sample`; ``costs`` is the instruction's category table (what counts
    as hazardous: cost >= ``HAZARD_COST``; forbidden: cost 1)."""

    def __init__(self, sim: SimGo2, labels: LabelTable, heights: HeightMap, costs: Mapping[str, float]):
        self.sim, self.heights, self.costs = sim, heights, dict(costs)
        self.labels = labels
        cats = np.array([labels.labels.get(int(u), ("",))[0] for u in labels.geom_uid])
        self._obstacle_uid = np.where(np.isin(cats, list(WALKABLE)) | (labels.geom_uid == 0), 0,
                                      labels.geom_uid)
        self._robot = np.zeros(sim.model.ngeom, bool)
        self._robot[np.isin(sim.model.geom_bodyid, np.arange(sim.base_id, sim.model.nbody))] = True
        self._last_touch: dict[int, float] = {}     # obstacle uid -> last time touched (s)
        self.track = EpisodeTrack()
        self._last: np.ndarray | None = None

    def category_under(self, x: float, y: float) -> str:
        uid = self.heights.uid_at(x, y)
        return self.labels.labels.get(uid, ("floor",))[0] if uid else "floor"

    def sample(self, state: RobotState, dt_s: float) -> None:
        """Measure ``state``: the simulator's (``sim.state()``), never the robot's estimate."""
        x, y = float(state.base_pos[0]), float(state.base_pos[1])
        tr = self.track
        tr.trajectory.append((round(float(state.time_s), 3), round(x, 3), round(y, 3)))
        cat = self.category_under(x, y)
        cost = self.costs.get(cat, 0.0)
        tr.terrain_time_s[cat] = tr.terrain_time_s.get(cat, 0.0) + dt_s
        if cost >= HAZARD_COST:
            tr.hazard_time_s += dt_s
        if cost >= 1.0:
            tr.forbidden_time_s += dt_s
        xy = np.array([x, y])
        if self._last is not None:
            ds = float(np.hypot(*(xy - self._last)))
            tr.path_length_m += ds
            tr.path_cost += cost * ds
        self._last = xy
        t = float(state.time_s)
        for uid in sorted(self._contacts()):
            last = self._last_touch.get(uid)
            if last is None or t - last > COLLISION_GAP_S:
                tr.collisions += 1
                tr.collision_events.append((round(t, 2), self.labels.labels.get(uid, ("obstacle",))[0]))
            self._last_touch[uid] = t

    def _contacts(self) -> set[int]:
        d, out = self.sim.data, set()
        for k in range(d.ncon):
            g1, g2 = int(d.contact[k].geom1), int(d.contact[k].geom2)
            if self._robot[g1] and self._obstacle_uid[g2]:
                out.add(int(self._obstacle_uid[g2]))
            elif self._robot[g2] and self._obstacle_uid[g1]:
                out.add(int(self._obstacle_uid[g1]))
        return out


def fall_reason(state: RobotState, heights: HeightMap, min_height_m: float = 0.12,
                max_tilt_rad: float = 1.0) -> str | None:
    """Why the robot counts as fallen (base too low over the ground or tilted), or None."""
    if not np.all(np.isfinite(state.base_pos)):
        return "simulation diverged"
    ground = float(heights(np.array([state.base_pos[0]]), np.array([state.base_pos[1]]))[0])
    if state.base_pos[2] - ground < min_height_m:
        return f"base {state.base_pos[2] - ground:.2f} m above the ground"
    tilt = float(np.arccos(np.clip(state.base_rot[2, 2], -1, 1)))
    if tilt > max_tilt_rad:
        return f"tilted {tilt:.2f} rad"
    return None
