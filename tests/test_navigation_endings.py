"""Honest endings of navigate_to: a touch of furniture is a collision, not a fall; a target that does
not exist ends ``not_found`` naming what was seen instead; exploration does not give up while
frontier it has not looked at borders the robot."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import time

import numpy as np

from quadrupedgpt.agent import Agent, AgentConfig
from quadrupedgpt.agent.trace import Trace
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import InstanceMemory
from quadrupedgpt.navigation import Ending, NavConfig, PresetGaits
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.monitor import Monitor
from quadrupedgpt.navigation.session import navigate, world_sim
from quadrupedgpt.navigation.skill import register_navigate_to
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus, seen_instead
from quadrupedgpt.reasoning import make_reasoner
from quadrupedgpt.skills.sim_runner import SimSkillRunner
from quadrupedgpt.world.build import World
from quadrupedgpt.world.spec import ObjectSpec, RoomSpec, WorldSpec

G = MapGeometry(120, 0.05)


def _rect(x0, y0, x1, y1) -> np.ndarray:
    xy = G.rc_to_world(np.argwhere(np.ones(G.shape, bool))).reshape(*G.shape, 2)
    return (xy[..., 0] >= x0) & (xy[..., 0] <= x1) & (xy[..., 1] >= y0) & (xy[..., 1] <= y1)


def _facing_a_sofa() -> tuple[InstanceMap, InstanceMemory]:
    """The first frames of a walk that starts facing a sofa 0.6 m ahead: only a strip between the robot
    and the sofa is explored, all of its frontier within reach of the first exploration target."""
    m = InstanceMap(G)
    m.explored[_rect(-0.2, -0.45, 0.9, 0.45)] = True
    mem = InstanceMemory(m)
    mem.add("sofa", np.flatnonzero(_rect(0.6, -0.45, 0.9, 0.45)))
    return m, mem


def test_frontier_next_to_the_robot_is_not_wiped_out_by_the_first_target_reached():
    m, mem = _facing_a_sofa()
    nav = Navigator(m, mem)
    nav.set_goal(NavGoal("ball", {"colour": "green"}))
    costs = {"sofa": 1.0}
    pose = Pose2D(0.0, 0.0, 0.0)
    first = nav.step(pose, costs)
    assert first.status is NavStatus.EXPLORING and first.waypoint_xy is not None
    # the robot stands within visited_radius_m of that target but has not looked around: not exhausted
    for _ in range(3):
        step = nav.step(pose, costs)
        assert step.status is NavStatus.EXPLORING, step.message
    # turning in place explores behind it: the new frontier there is a target
    m.explored[_rect(-1.0, -1.0, 0.9, 1.0)] = True
    step = nav.step(pose, costs)
    assert step.status is NavStatus.EXPLORING and step.waypoint_xy is not None, step.message
    m.explored[:] = True
    assert nav.step(pose, costs).status is NavStatus.EXHAUSTED


def test_frontier_reached_and_looked_at_in_vain_is_dropped():
    m, mem = _facing_a_sofa()
    nav = Navigator(m, mem)
    nav.set_goal(NavGoal("ball"))
    pose = Pose2D(0.0, 0.0, 0.0)
    for _ in range(3):                                   # reached, then its neighbours in the strip
        assert nav.step(pose, {"sofa": 1.0}).status is NavStatus.EXPLORING
    assert nav.step(pose, {"sofa": 1.0}).waypoint_xy is None     # only frontier just reached is left
    nav.looked_around()                                  # it turned round and saw nothing new
    out = nav.step(pose, {"sofa": 1.0})
    assert out.status is NavStatus.EXHAUSTED and "no frontier left" in out.message


def test_what_was_seen_instead_of_a_missing_goal():
    m = InstanceMap(G)
    mem = InstanceMemory(m)
    mem.add("ball", np.flatnonzero(_rect(0.5, 0.5, 0.6, 0.6)), attributes={"colour": "yellow"})
    mem.add("sofa", np.flatnonzero(_rect(-1.0, -1.0, -0.5, -0.5)))
    assert seen_instead(mem, NavGoal("ball", {"colour": "green"})) == "saw a yellow ball instead"
    assert seen_instead(mem, NavGoal("table")) == "saw no table; saw ball, sofa"


# -- in simulation -------------------------------------------------------------------------------
def _world(*objects: ObjectSpec, start=(0.6, 1.0, 0.0), size=(4.0, 2.0)) -> World:
    return World(WorldSpec("endings", rooms=(RoomSpec((0.0, 0.0), size),), objects=objects,
                           markers={"start": start}))


def test_walking_into_a_sofa_is_a_collision_not_a_fall_and_a_tip_over_is_a_fall():
    world = _world(ObjectSpec("sofa", (2.2, 1.0), colour="grey"))
    sim = world_sim(world)
    runner = SimSkillRunner(sim)
    heights = HeightMap.from_world(world)
    monitor = Monitor(sim, world.label_table(sim.model), heights, {})
    ctrl, params = MPCController(ground_height=heights, joint_damping=sim.joint_damping), expert_params("flat")
    ctrl.reset(sim.state(), params)
    k = [0]

    def walk(state):
        k[0] += 1
        if k[0] % 4 == 0:                                       # the navigation loop's 50 Hz sample
            monitor.sample(sim.state(), 0.02)
        return ctrl.compute(state, VelocityCommand(vx=0.5), params)

    log = runner.drive(walk, 3.0)
    assert log.fell is None and log.unstable is None
    assert monitor.track.collisions >= 1 and set(monitor.track.collided_with()) == {"sofa"}
    assert monitor.track.collisions <= 3               # events, not one per sample the contact lasts
    assert sim.state().base_pos[0] > 0.9               # it did walk up to the sofa
    # a real fall: tipped onto its side on the floor
    tipped = world_sim(_world())
    a = 1.4
    tipped.data.qpos[3:7] = [np.cos(a / 2), np.sin(a / 2), 0.0, 0.0]
    tipped.data.qpos[2] = 0.25
    assert SimSkillRunner(tipped).hold(1.0).fell


def test_a_target_that_is_not_there_ends_not_found_naming_what_was_seen_and_the_agent_stops():
    world = _world(ObjectSpec("ball", (2.6, 1.4), colour="yellow"), start=(1.0, 1.0, 0.0), size=(3.0, 2.2))
    runner = SimSkillRunner(world_sim(world))
    config = NavConfig(timeout_s=30.0)
    register_navigate_to(runner, world, gaits=PresetGaits(), config=config)
    agent = Agent(make_reasoner(), runner, Trace(None), AgentConfig(preflight=False))
    t0 = time.perf_counter()
    report = agent.execute("find the green ball and sit down next to it")
    nav = [s for s in report.steps if s.call.name == "navigate_to"]
    assert len(nav) == 1, "not_found is final: no re-plan"
    data = nav[0].result.data
    assert data["ending"] == Ending.NOT_FOUND.value and data["falls"] == 0, data["reason"]
    assert "saw a yellow ball instead" in data["reason"]
    assert report.status == "stopped" and "saw a yellow ball instead" in report.reason
    assert not any(s.call.name == "sit_down" for s in report.steps)
    assert data["sim_time_s"] < config.timeout_s, time.perf_counter() - t0


def test_a_walk_that_starts_facing_a_sofa_looks_around_and_finds_the_ball_behind():
    world = _world(ObjectSpec("sofa", (3.3, 1.5), yaw=1.5708, colour="grey"),
                   ObjectSpec("ball", (0.6, 1.5), colour="red"), start=(2.3, 1.5, 0.0), size=(4.0, 3.0))
    runner = SimSkillRunner(world_sim(world))
    res = navigate(runner, world, "find the red ball", gaits=PresetGaits(), config=NavConfig(timeout_s=30.0))
    assert res.outcome.ending is Ending.REACHED and res.success, res.outcome.reason
    assert res.monitor.track.falls == 0
