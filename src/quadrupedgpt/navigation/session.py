"""Set up and run navigate_to in a world: the Go2 placed at the world's start, the head camera, the
height map, the task from the reasoner, the loop; and the :class:`NavResult` with ground-truth scores.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from quadrupedgpt.estimation.senses import Ground, RobotSenses, SensingConfig
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.gaits import GaitSource, PresetGaits
from quadrupedgpt.navigation.heightmap import WALKABLE, HeightMap
from quadrupedgpt.navigation.loop import NavigationLoop, NavOutcome
from quadrupedgpt.navigation.monitor import Monitor
from quadrupedgpt.navigation.task import NavRequest, NavTask, resolve_task
from quadrupedgpt.navigation.through import truth_crossings
from quadrupedgpt.perception.camera import Camera
from quadrupedgpt.perception.segmenter import make_segmenter
from quadrupedgpt.planning.navigator import NavGoal
from quadrupedgpt.reasoning import Reasoner, make_reasoner
from quadrupedgpt.robot.placement import place_standing
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World


def mark_obstacles(sim: SimGo2, world: World) -> None:
    """Tell ``sim`` which geoms are obstacles (instances not walked on: furniture, walls, objects): the
    body touching them is a collision, not a fall."""
    labels = world.label_table(sim.model)
    cats = np.array([labels.labels.get(int(u), ("",))[0] for u in labels.geom_uid])
    sim.set_obstacles((labels.geom_uid != 0) & ~np.isin(cats, list(WALKABLE)))


def world_sim(world: World, start: tuple[float, float, float] | None = None) -> SimGo2:
    """The Go2 standing in ``world`` at ``start`` (x, y, yaw; default the world's ``start`` marker)."""
    x, y, yaw = start if start is not None else world.spec.markers.get("start", (0.0, 0.0, 0.0))
    sim = SimGo2(build_model(add_scene=world.add_to_spec))
    place_standing(sim, float(x), float(y), float(yaw))
    mark_obstacles(sim, world)
    return sim


def world_senses(sim: SimGo2, world: World, sensing: SensingConfig = SensingConfig(), seed: int = 0) -> RobotSenses:
    """The senses of the Go2 in ``world``: the world's own heights serve only ``ground="truth"``."""
    truth = HeightMap.from_world(world) if sensing.ground is Ground.TRUTH else None
    return RobotSenses(sim, sensing, truth_ground=truth, seed=seed)


def goal_instances(world: World, goal: NavGoal, start_xy: np.ndarray) -> list[Any]:
    """Ground truth: the world's instances that ``goal`` means for a walk from ``start_xy``: those of its
    category and colour, narrowed by its ordinal and relation as the navigator does on its map (ranked
    by distance from the nearest ``near`` instance, else from ``start_xy``). Empty if none is."""
    colour = goal.attributes.get("colour")
    found = [inst for inst in world.instances.values()
             if inst.category == goal.category and colour in (None, inst.attributes.get("colour"))]
    if goal.ordinal is None and goal.near is None or not found:
        return found
    if goal.near is not None:
        refs = [inst for inst in world.instances.values() if inst.category == goal.near]
        if not refs:
            return []
        ranked = sorted(found, key=lambda i: min(_gap(i, r) for r in refs))
    else:
        ranked = sorted(found, key=lambda i: float(i.footprint.distance(np.asarray(start_xy, float)[None])[0]))
    n = goal.ordinal if goal.ordinal is not None else 1
    return [ranked[n - 1 if n > 0 else -1]] if n <= len(ranked) else []


def _gap(a: Any, b: Any) -> float:
    """Metres between two instances' footprints (polygons; 0 when they overlap)."""
    return float(min(a.footprint.distance(b.footprint.polygon).min(), b.footprint.distance(a.footprint.polygon).min()))


def goal_distance_m(world: World, goal: NavGoal, xy: np.ndarray, start_xy: np.ndarray | None = None) -> float:
    """Ground truth: distance (m) from ``xy`` to the nearest world instance the goal means."""
    start = np.asarray(xy if start_xy is None else start_xy, float)
    d = [float(inst.footprint.distance(np.asarray(xy, float)[None])[0])
         for inst in goal_instances(world, goal, start)]
    return min(d) if d else float("inf")


@dataclass
class RunMap:
    """The one map of a run: every navigate_to of one agent run (or chat session) fuses into the same
    instance map and memory, in one fixed frame (the robot's odometry frame, the map centred where the
    first walk started), so a walk re-planned after a failure starts knowing what the walk before it saw.
    ``results``: every walk's :class:`NavResult`, in order."""

    mapper: Mapper | None = None
    results: list[Any] = field(default_factory=list)

    @property
    def last(self) -> Any:
        return self.results[-1] if self.results else None

    def tracks(self) -> list[np.ndarray]:
        """(N, 3) ``(t, x, y)`` walked by each walk (the monitor's: the simulator's truth)."""
        return [np.asarray(r.monitor.track.trajectory, float) for r in self.results if r.monitor.track.trajectory]


@dataclass
class NavResult:
    """The outcome, the task and the ground-truth distance to the goal at the end (m)."""

    outcome: NavOutcome
    task: NavTask
    goal_distance_m: float
    loop: NavigationLoop
    monitor: Monitor
    start_xy: tuple[float, float] = (float("nan"), float("nan"))     # the judge's: the simulator's truth
    end_xy: tuple[float, float] = (float("nan"), float("nan"))
    through_truth: dict[str, dict] = field(default_factory=dict)   # the judge's, see .through

    @property
    def success(self) -> bool:
        return self.goal_distance_m <= self.loop.cfg.success_radius_m

    def summary(self) -> dict[str, Any]:
        o = self.outcome
        return {"instruction": self.task.instruction, "goal": self.task.goal.describe(),
                "strategy": self.task.strategy, "ending": o.ending.value,
                "reason": o.reason, "success": self.success, "goal_distance_m": round(self.goal_distance_m, 3),
                "sim_time_s": round(o.sim_time_s, 2), "wall_s": round(o.wall_s, 2), "frames": o.frames,
                "recoveries": o.recoveries, "gait_switches": o.gait_switches,
                "start_xy": [round(v, 3) for v in self.start_xy], "end_xy": [round(v, 3) for v in self.end_xy],
                **self.monitor.track.summary(),
                "through_share": self.loop.through_shares(), "through_truth": self.through_truth}


def map_cells(world: World, start_xy: np.ndarray, margin_m: float, cell_m: float = 0.05) -> int:
    """Cells across a square map centred on ``start_xy`` that holds the whole world plus ``margin_m``."""
    lo, hi = world.bounds
    reach = float(np.max(np.abs(np.array([lo - start_xy, hi - start_xy])))) + margin_m
    return int(2 * np.ceil(reach / cell_m))


def walk_area(world: World, margin_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The world rectangle (lo, hi) a walk may explore and use: the world's extent plus ``margin_m``
    (``NavConfig.area_margin_m``; the floor reaches 2 m past the extent, the camera sees nothing past
    the floor)."""
    lo, hi = world.bounds
    return np.asarray(lo, float) - margin_m, np.asarray(hi, float) + margin_m


def perceivable_categories(world: World) -> list[str]:
    """The category names the oracle can label in this world (the offline reasoner's ``labels``)."""
    return sorted({inst.category for inst in world.instances.values()} - {"floor"})


def navigate(runner: SimSkillRunner, world: World, request: NavRequest | str, reasoner: Reasoner | None = None,
             segmenter: Any = None, gaits: GaitSource | None = None, config: NavConfig = NavConfig(),
             strategy: str = "costmap", heights: HeightMap | None = None, run_map: RunMap | None = None,
             on_event: Callable[..., None] | None = None) -> NavResult:
    """Run navigate_to on ``runner.sim`` (built with ``world`` in its scene). ``request``: the call's
    validated target, or words (then the reasoner reads the target once). ``run_map``: the run's one map
    (created on the first walk, kept for the next; default: a map of this walk only)."""
    reasoner = reasoner if reasoner is not None else make_reasoner()
    segmenter = segmenter if segmenter is not None else make_segmenter("oracle")
    heights = heights if heights is not None else HeightMap.from_world(world)
    if isinstance(request, str):
        request = NavRequest.from_instruction(reasoner, request)
    task = resolve_task(reasoner, request, perceivable_categories(world), strategy)
    labels = world.label_table(runner.sim.model)
    if not labels.geom_uid.any():
        raise NavigationError(f"the runner's sim does not hold world {world.name!r}: build it with "
                              "world_sim(world) or build_model(add_scene=world.add_to_spec)")
    run_map = run_map if run_map is not None else RunMap()
    if not runner.sim.obstacle_geoms.any():
        mark_obstacles(runner.sim, world)
    monitor = Monitor(runner.sim, labels, heights, task.hazard_costs)
    start_xy = runner.sim.state().base_pos[:2].copy()     # the judge's: the simulator's truth
    with Camera(runner.sim.model, labels, width=config.image_width, height=config.image_height,
                camera="head_rgbd") as cam:
        loop = NavigationLoop(runner, cam, segmenter, heights, task, gaits or PresetGaits(), monitor, config,
                              map_cells(world, runner.sim.state().base_pos[:2], config.map_margin_m),
                              mapper=run_map.mapper, on_event=on_event,
                              area=walk_area(world, config.area_margin_m))
        run_map.mapper = loop.mapper
        outcome = loop.run()
    xy = runner.sim.state().base_pos[:2]
    truth = truth_crossings({c: list(world.footprints(c).values()) for c in task.through}, task.through,
                            np.asarray(monitor.track.trajectory, float).reshape(-1, 3)[:, 1:])
    result = NavResult(outcome, task, goal_distance_m(world, task.goal, xy, start_xy), loop, monitor,
                       (float(start_xy[0]), float(start_xy[1])), (float(xy[0]), float(xy[1])), truth)
    run_map.results.append(result)
    return result
