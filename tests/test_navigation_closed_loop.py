"""navigate_to closed loop on the paper's two fixed scenes: the walking Go2 sees, maps, plans and gets
there the way the paper describes (ground truth from the worlds' footprints)."""

from __future__ import annotations

import os
from itertools import pairwise

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.mapping.geometry import Pose2D
from quadrupedgpt.navigation import Ending, NavConfig, PresetGaits, scenarios
from quadrupedgpt.navigation.gaits import LSSGaits
from quadrupedgpt.navigation.session import navigate, world_sim
from quadrupedgpt.navigation.skill import register_navigate_to
from quadrupedgpt.navigation.task import resolve_task
from quadrupedgpt.planning.navigator import Navigator, NavStatus
from quadrupedgpt.reasoning import make_reasoner
from quadrupedgpt.skills.registry import Posture
from quadrupedgpt.skills.runner import Outcome
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World
from quadrupedgpt.world.spec import ObjectSpec, PatchSpec, RoomSpec, WorldSpec

CONFIG = NavConfig(timeout_s=40.0)


def _dense(xy: np.ndarray) -> np.ndarray:
    return np.vstack([a + np.outer(np.linspace(0, 1, 20, endpoint=False), b - a) for a, b in pairwise(xy)])


def test_reach_the_lawn_by_bypassing_the_stairs_through_the_skill_runner():
    world = World(scenarios.lawn_behind_stairs())
    runner = SimSkillRunner(world_sim(world))
    decided: list[str] = []

    def decide(terrain: str) -> BehaviorParams:            # a fast stand-in for the LSS search
        decided.append(terrain)
        return expert_params(terrain)

    register_navigate_to(runner, world, gaits=LSSGaits(decide=decide), config=CONFIG)
    result = runner.run("navigate_to", {"instruction": "reach the lawn by bypassing the stairs"})
    assert result.ok, result.reason
    d = result.data
    assert d["ending"] == "reached" and d["success"] and d["goal_distance_m"] <= 0.5
    assert d["falls"] == 0 and d["collisions"] == 0 and d["forbidden_time_s"] == 0.0
    assert "stairs" not in d["terrain_time_s"]
    [stairs] = world.footprints("stairs").values()
    walked = np.array([p[1:] for p in d["trajectory"]])
    assert stairs.distance(_dense(walked)).min() >= 0.2       # round the stairs, not over them
    assert walked[:, 1].min() < stairs.polygon[:, 1].min()   # through the southern passage
    assert decided[0] == "flat" and runner.posture() is Posture.STANDING
    # the walk ends on all four feet (not on one diagonal pair mid-trot), ready for a posture change
    assert runner.sim.state().foot_contact.all()


def test_safely_find_the_table_goes_round_the_gravel_that_the_shortest_path_crosses():
    world = World(scenarios.table_behind_gravel())
    runner = SimSkillRunner(world_sim(world))
    res = navigate(runner, world, "safely find the table", config=CONFIG)
    s = res.summary()
    assert s["ending"] == "reached" and res.success, s["reason"]
    assert s["falls"] == 0 and s["collisions"] == 0 and s["hazard_time_s"] == 0.0
    [gravel] = world.footprints("gravel").values()
    walked = np.array([p[1:] for p in res.monitor.track.trajectory])
    assert gravel.distance(walked).min() >= 0.2
    # on the map it built, the shortest-path table plans straight over the gravel
    x, y, yaw = world.spec.markers["start"]
    nocost = resolve_task(make_reasoner(), "safely find the table", res.task.categories, "nocost")
    nav = Navigator(res.loop.mapper.map, res.loop.mapper.memory, CONFIG.navigator)
    nav.set_goal(res.task.goal)
    fast = nav.step(Pose2D(x, y, yaw), nocost.plan_costs)
    assert fast.status is NavStatus.TO_GOAL
    assert gravel.contains(_dense(fast.plan.path_xy)).mean() > 0.2
    assert fast.plan.length_m < s["path_length_m"] - 0.5


def test_a_goal_walled_in_by_a_forbidden_patch_ends_as_no_reachable_goal_after_exploring():
    spec = WorldSpec("ball_on_gravel", rooms=(RoomSpec((0.0, 0.0), (4.5, 3.0)),),
                     patches=(PatchSpec("gravel", (3.2, 1.5), size=(1.8, 2.0, 0.03)),),
                     objects=(ObjectSpec("ball", (3.2, 1.5), colour="red"),), markers={"start": (0.8, 1.5, 0.0)})
    world = World(spec)
    runner = SimSkillRunner(world_sim(world))
    res = navigate(runner, world, "reach the red ball avoiding the gravel", gaits=PresetGaits(), config=CONFIG)
    assert res.outcome.ending is Ending.NO_REACHABLE_GOAL and not res.success
    assert "nothing reachable left to explore" in res.outcome.reason
    assert res.monitor.track.forbidden_time_s == 0.0 and res.monitor.track.falls == 0
    assert res.outcome.sim_time_s < CONFIG.timeout_s


def test_walking_through_gravel_switches_gait_on_it_and_back_without_a_fall():
    spec = WorldSpec("gravel_strip", rooms=(RoomSpec((0.0, 0.0), (5.0, 3.0)),),
                     patches=(PatchSpec("gravel", (2.6, 1.5), size=(1.2, 2.9, 0.03)),),
                     objects=(ObjectSpec("ball", (4.4, 1.5), colour="blue"),), markers={"start": (0.8, 1.5, 0.0)})
    world = World(spec)
    runner = SimSkillRunner(world_sim(world))
    res = navigate(runner, world, "reach the blue ball through the gravel", gaits=PresetGaits(), config=CONFIG)
    assert res.outcome.ending is Ending.REACHED and res.success, res.outcome.reason
    terrains = [t for _, t in res.outcome.gait_switches]
    assert terrains[:3] == ["flat", "uneven_ground", "flat"]
    assert res.monitor.track.terrain_time_s.get("gravel", 0.0) > 1.0 and res.monitor.track.falls == 0
    assert res.loop.blender.current == expert_params("flat")        # the blend back has finished


def test_a_fall_gets_one_stand_up_attempt_then_ends_as_fell():
    world = World(scenarios.table_behind_gravel())
    sim = world_sim(world)
    a = 1.3                                                          # lying on its side
    sim.data.qpos[3:7] = [np.cos(a / 2), np.sin(a / 2), 0.0, 0.0]
    sim.data.qpos[2] = 0.2
    runner = SimSkillRunner(sim)
    # stand_up rights a robot on its side (tests/test_skills_recovery.py); here it must fail
    runner.register("stand_up", lambda r, call: Outcome(False, "cannot stand (test)"))
    res = navigate(runner, world, "find the table", gaits=PresetGaits(), config=CONFIG)
    assert res.outcome.ending is Ending.FELL and res.outcome.recoveries == 1
    assert "stand_up" in res.outcome.reason and res.monitor.track.falls == 1
    assert res.outcome.sim_time_s < 1.0


def test_a_fall_on_its_side_is_righted_by_stand_up_and_the_episode_goes_on():
    world = World(scenarios.table_behind_gravel())
    sim = world_sim(world)
    a = 1.3                                                          # lying on its side
    sim.data.qpos[3:7] = [np.cos(a / 2), np.sin(a / 2), 0.0, 0.0]
    sim.data.qpos[2] = 0.2
    res = navigate(SimSkillRunner(sim), world, "find the table", gaits=PresetGaits(), config=CONFIG)
    assert res.outcome.recoveries == 1 and res.monitor.track.falls == 1
    assert res.outcome.ending is Ending.REACHED and res.success, res.outcome.reason
