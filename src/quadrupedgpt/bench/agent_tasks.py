"""The agent benchmark's tasks and how each is judged against ground truth.

A task: a world, an instruction, the skills that must succeed in that order, the posture the robot
must end in, and optionally the object it must end within 0.5 m of (``near``: category and colour),
or, for tasks that cannot be done, the ending the navigation must report (``stop``) and the skills
that must never run (``never``). Ground truth is the simulator's: the base position against the
world's object footprints and the posture measured from the body.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from quadrupedgpt.agent.report import AgentReport
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.navigation.session import goal_distance_m
from quadrupedgpt.planning.navigator import NavGoal
from quadrupedgpt.world.build import World
from quadrupedgpt.world.scenarios import make_world
from quadrupedgpt.world.spec import ObjectSpec, PatchSpec, RoomSpec, WorldSpec

EXAMPLE = ("squat down, stand up, greet me, then walk through the bed and grass, find the blue clothes, "
           "and sit next to them")
SUCCESS_RADIUS_M = 0.5


def stairs_wall(seed: int = 0) -> WorldSpec:
    """``stairs_detour`` with the stair hump across the hall's whole width: "bypassing the stairs"
    leaves no way to the red ball."""
    return WorldSpec(
        "stairs_wall", rooms=(RoomSpec((0.0, 0.0), (10.0, 6.0)),),
        patches=(PatchSpec("stairs", (5.0, 3.0), size=(2.5, 6.0, 0.3), steps=3),),
        objects=(ObjectSpec("ball", (9.0, 3.0), colour="red"), ObjectSpec("plant", (9.4, 5.4)),
                 ObjectSpec("cabinet", (0.6, 5.6), yaw=0.0), ObjectSpec("box", (2.5, 0.5), colour="brown")),
        markers={"start": (1.0, 3.0, 0.0), "goal": (9.0, 3.0)}, seed=seed)


def clothes_on_grass(seed: int = 0) -> WorldSpec:
    """An 8 m x 6 m room whose middle is a 3 m x 3 m lawn with the blue clothes at its centre: in sight
    from the start, but "without stepping on the grass" leaves no way to them."""
    return WorldSpec(
        "clothes_on_grass", rooms=(RoomSpec((0.0, 0.0), (8.0, 6.0)),),
        patches=(PatchSpec("grass", (5.0, 3.0), size=(3.0, 3.0, 0.02)),),
        objects=(ObjectSpec("clothes", (5.0, 3.0), colour="blue"), ObjectSpec("plant", (7.5, 0.5)),
                 ObjectSpec("cabinet", (0.5, 0.3))),
        markers={"start": (1.0, 3.0, 0.0), "goal": (5.0, 3.0)}, seed=seed)


#: worlds of this benchmark only (the shared registry is ``world.scenarios.WORLDS``).
EXTRA_WORLDS = {"stairs_wall": stairs_wall, "clothes_on_grass": clothes_on_grass}


def bench_world(name: str, seed: int) -> World:
    return World(EXTRA_WORLDS[name](seed)) if name in EXTRA_WORLDS else make_world(name, seed)


@dataclass(frozen=True)
class AgentTask:
    """One benchmark task (see the module docstring). ``goals``: the targets of the walks, in order
    (each ``{"category", "colour"?, "ordinal"?, "near"?}``: the k-th successful navigate_to must end within
    0.5 m of the world instance the k-th goal means); ``through``: categories the walks must enter and
    leave again; ``kind``: the row the report counts it under; ``seed``: the world's seed."""

    id: str
    world: str
    instruction: str
    skills: tuple[str, ...]
    posture: str | None = None
    near: Mapping[str, str] | None = None
    stop: str | None = None
    never: tuple[str, ...] = field(default_factory=tuple)
    goals: tuple[Mapping[str, Any], ...] = field(default_factory=tuple)
    through: tuple[str, ...] = field(default_factory=tuple)
    kind: str = "shipped"
    seed: int = 0

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> AgentTask:
        known = {"id", "world", "instruction", "skills", "posture", "near", "stop", "never", "goals", "through",
                 "kind", "seed"}
        if not {"id", "world", "instruction"} <= set(d) or set(d) - known:
            raise ConfigError(f"agent task needs id, world, instruction (allowed keys {sorted(known)}): {dict(d)}")
        goals = tuple(d.get("goals", ()))
        if any(not isinstance(g, Mapping) or "category" not in g for g in goals):
            raise ConfigError(f"agent task {d['id']}: every goal needs a category: {goals}")
        return AgentTask(str(d["id"]), str(d["world"]), str(d["instruction"]), tuple(d.get("skills", ())),
                         d.get("posture"), d.get("near"), d.get("stop"), tuple(d.get("never", ())), goals,
                         tuple(d.get("through", ())), str(d.get("kind", "shipped")), int(d.get("seed", 0)))


def example_task() -> AgentTask:
    return AgentTask("example", "bed_grass_clothes", EXAMPLE,
                     ("squat_down", "stand_up", "greet", "navigate_to", "sit_down"), "sitting",
                     {"category": "clothes", "colour": "blue"}, kind="example")


def load_tasks(path: str | Path | None = None) -> list[AgentTask]:
    """The tasks of a JSON-lines file (default: the set shipped with the package)."""
    if path is None:
        text = resources.files("quadrupedgpt.bench").joinpath("data/agent_tasks.jsonl").read_text()
    elif Path(path).is_file():
        text = Path(path).read_text()
    else:
        raise ConfigError(f"no agent task file at {path}")
    return [AgentTask.from_dict(json.loads(line)) for line in text.splitlines() if line.strip()]


def nav_goal(spec: Mapping[str, Any]) -> NavGoal:
    """A task's goal spec as the navigator's goal (the same meaning of ordinal and relation)."""
    attrs = {"colour": spec["colour"]} if spec.get("colour") else {}
    return NavGoal(spec["category"], attrs, ordinal=spec.get("ordinal"), near=spec.get("near"))


def walked_goals(task: AgentTask, report: AgentReport, world: World) -> list[str]:
    """Problems with the walks against ``task.goals``: the k-th successful navigate_to must end within
    the success radius of the instance the k-th goal means (ground truth from the world)."""
    walks = [s.result.data for s in report.steps if s.call.name == "navigate_to" and s.result.ok]
    if len(walks) != len(task.goals):
        return [f"{len(walks)} successful walk(s), expected {len(task.goals)} (one per goal)"]
    problems = []
    for k, (spec, walk) in enumerate(zip(task.goals, walks), 1):
        goal = nav_goal(spec)
        start, end = np.asarray(walk["start_xy"], float), np.asarray(walk["end_xy"], float)
        d = goal_distance_m(world, goal, end, start)
        if d > SUCCESS_RADIUS_M:
            problems.append(f"walk {k} ended {d:.2f} m from {goal.describe()}")
    return problems


def crossed(world: World, category: str, walks: list[Mapping[str, Any]]) -> tuple[bool, bool]:
    """Ground truth: whether the walked trajectories entered a ``category`` instance from outside and
    left it again."""
    inside_any = []
    for walk in walks:
        track = np.asarray(walk.get("trajectory") or [], float).reshape(-1, 3)
        if not len(track):
            continue
        inside = np.zeros(len(track), bool)
        for inst in world.instances.values():
            if inst.category == category:
                inside |= inst.footprint.distance(track[:, 1:3]) <= 0.0
        inside_any.append(inside)
    if not inside_any:
        return False, False
    inside = np.concatenate(inside_any)
    enter = np.flatnonzero(~inside[:-1] & inside[1:])
    leave = np.flatnonzero(inside[:-1] & ~inside[1:])
    return bool(enter.size), bool(enter.size and (leave > enter[0]).any())


def judge(task: AgentTask, report: AgentReport, world: World, base_xy: np.ndarray,
          posture: str | None) -> tuple[bool, list[str]]:
    """Success and the reasons it failed (empty on success)."""
    problems: list[str] = []
    done = [s.call.name for s in report.steps if s.role == "plan" and s.result.ok]
    ran = {s.call.name for s in report.steps}
    if task.stop is not None:
        if report.status != "stopped" or task.stop not in report.reason:
            problems.append(f"expected a stop with '{task.stop}', got {report.status}: {report.reason}")
        problems += [f"{name} ran but must not" for name in task.never if name in ran]
        return not problems, problems
    if not report.ok:
        problems.append(f"{report.status}: {report.reason}")
    if done != list(task.skills):
        problems.append(f"skills done {done}, expected {list(task.skills)}")
    if task.posture is not None and posture != task.posture:
        problems.append(f"ended {posture or 'in no posture'}, expected {task.posture}")
    if task.near is not None:
        d = goal_distance_m(world, nav_goal(task.near), base_xy)     # ground truth
        if not np.isfinite(d):
            what = " ".join(filter(None, (task.near.get("colour"), task.near["category"])))
            raise ConfigError(f"world {world.name!r} has no {what}")
        if d > SUCCESS_RADIUS_M:
            problems.append(f"ended {d:.2f} m from the {task.near.get('colour', '')} {task.near['category']}")
    if task.goals:
        problems += walked_goals(task, report, world)
    walks = [s.result.data for s in report.steps if s.call.name == "navigate_to"]
    for category in task.through:
        entered, left = crossed(world, category, walks)
        if not (entered and left):
            problems.append(f"the walk did not go through the {category} "
                            f"({'entered but did not leave' if entered else 'never entered'})")
    return not problems, problems
