"""Set up and run navigate_to in a world: the Go2 placed at the world's start, the head camera, the
height map, the task from the reasoner, the loop; and the :class:`NavResult` with ground-truth scores.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from quadrupedgpt.estimation.senses import Ground, RobotSenses, SensingConfig
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.gaits import GaitSource, PresetGaits
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.loop import NavigationLoop, NavOutcome
from quadrupedgpt.navigation.monitor import Monitor
from quadrupedgpt.navigation.task import NavTask, resolve_task
from quadrupedgpt.perception.camera import Camera
from quadrupedgpt.perception.segmenter import make_segmenter
from quadrupedgpt.reasoning import Reasoner, make_reasoner
from quadrupedgpt.robot.go2 import standing_pose
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World

STAND_HEIGHT_M, STANCE_WIDTH_M = 0.30, 0.28


def world_sim(world: World, start: tuple[float, float, float] | None = None) -> SimGo2:
    """The Go2 standing in ``world`` at ``start`` (x, y, yaw; default the world's ``start`` marker)."""
    x, y, yaw = start if start is not None else world.spec.markers["start"]
    sim = SimGo2(build_model(add_scene=world.add_to_spec), start_pos=(x, y, 0.0))
    sim.reset(q=standing_pose(STAND_HEIGHT_M, STANCE_WIDTH_M), base_height_m=STAND_HEIGHT_M + 0.005,
              yaw_rad=yaw)
    return sim


def world_senses(sim: SimGo2, world: World, sensing: SensingConfig = SensingConfig(), seed: int = 0) -> RobotSenses:
    """The senses of the Go2 in ``world``: the world's own heights serve only ``ground="truth"``."""
    truth = HeightMap.from_world(world) if sensing.ground is Ground.TRUTH else None
    return RobotSenses(sim, sensing, truth_ground=truth, seed=seed)


def goal_distance_m(world: World, task: NavTask, xy: np.ndarray) -> float:
    """Ground truth: distance (m) from ``xy`` to the nearest world instance matching the goal."""
    colour = task.goal.attributes.get("colour")
    d = [float(inst.footprint.distance(np.asarray(xy, float)[None])[0]) for inst in world.instances.values()
         if inst.category == task.goal.category and colour in (None, inst.attributes.get("colour"))]
    return min(d) if d else float("inf")


@dataclass
class NavResult:
    """The outcome, the task and the ground-truth distance to the goal at the end (m)."""

    outcome: NavOutcome
    task: NavTask
    goal_distance_m: float
    loop: NavigationLoop
    monitor: Monitor

    @property
    def success(self) -> bool:
        return self.goal_distance_m <= self.loop.cfg.success_radius_m

    def summary(self) -> dict[str, Any]:
        o = self.outcome
        return {"instruction": self.task.instruction, "strategy": self.task.strategy, "ending": o.ending.value,
                "reason": o.reason, "success": self.success, "goal_distance_m": round(self.goal_distance_m, 3),
                "sim_time_s": round(o.sim_time_s, 2), "wall_s": round(o.wall_s, 2), "frames": o.frames,
                "recoveries": o.recoveries, "gait_switches": o.gait_switches, **self.monitor.track.summary()}


def map_cells(world: World, start_xy: np.ndarray, margin_m: float, cell_m: float = 0.05) -> int:
    """Cells across a square map centred on ``start_xy`` that holds the whole world plus ``margin_m``."""
    lo, hi = world.bounds
    reach = float(np.max(np.abs(np.array([lo - start_xy, hi - start_xy])))) + margin_m
    return int(2 * np.ceil(reach / cell_m))


def perceivable_categories(world: World) -> list[str]:
    """The category names the oracle can label in this world (the offline reasoner's ``labels``)."""
    return sorted({inst.category for inst in world.instances.values()} - {"floor"})


def navigate(runner: SimSkillRunner, world: World, instruction: str, reasoner: Reasoner | None = None,
             segmenter: Any = None, gaits: GaitSource | None = None, config: NavConfig = NavConfig(),
             strategy: str = "costmap", heights: HeightMap | None = None) -> NavResult:
    """Run navigate_to(``instruction``) on ``runner.sim`` (built with ``world`` in its scene)."""
    reasoner = reasoner if reasoner is not None else make_reasoner()
    segmenter = segmenter if segmenter is not None else make_segmenter("oracle")
    heights = heights if heights is not None else HeightMap.from_world(world)
    task = resolve_task(reasoner, instruction, perceivable_categories(world), strategy)
    labels = world.label_table(runner.sim.model)
    if not labels.geom_uid.any():
        raise NavigationError(f"the runner's sim does not hold world {world.name!r}: build it with "
                              "world_sim(world) or build_model(add_scene=world.add_to_spec)")
    monitor = Monitor(runner.sim, labels, heights, task.hazard_costs)
    with Camera(runner.sim.model, labels, width=config.image_width, height=config.image_height,
                camera="head_rgbd") as cam:
        loop = NavigationLoop(runner, cam, segmenter, heights, task, gaits or PresetGaits(), monitor, config,
                              map_cells(world, runner.sim.state().base_pos[:2], config.map_margin_m))
        outcome = loop.run()
    xy = runner.sim.state().base_pos[:2]            # the judge's: the simulator's truth
    return NavResult(outcome, task, goal_distance_m(world, task, xy), loop, monitor)
