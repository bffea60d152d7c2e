"""Injected faults end in named outcomes: a blown-up state and NaN sensor readings are ``unstable``
(never a fall, never a success), a hard push is a fall, a camera that stops is ``camera_lost``.

Ground truth: MuJoCo's own warning counters and the state put into ``MjData`` by the test."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from quadrupedgpt.agent import Agent
from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion import episode as episode_mod
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.reasoning import make_reasoner
from quadrupedgpt.robot.health import mujoco_warnings, unstable_reason
from quadrupedgpt.robot.sensors import SimSensors
from quadrupedgpt.skills.sim_runner import SimSkillRunner, standing_sim
from quadrupedgpt.terrain.grid import HeightGrid

SHORT = EpisodeConfig(control_steps=40, preroll_s=0.0)     # faults at control step k of the walk


def at_step(k: int, fault):
    """An ``on_control_step`` callback that applies ``fault(sim)`` at control step ``k`` (and after)."""
    state = {"k": 0}

    def cb(sim) -> None:
        state["k"] += 1
        if state["k"] >= k:
            fault(sim)
    return cb


def blow_up(sim) -> None:
    sim.data.qvel[:] = 1e12


def test_a_blown_up_state_is_unstable_not_a_fall_nor_a_walk():
    result = run_episode("flat", BehaviorParams(), 0, SHORT, on_control_step=at_step(10, blow_up))
    assert result.ending == "unstable" and not result.fell and result.fall_reason is None
    assert "huge simulator state (qvel" in result.unstable     # caught before the controller reads it
    assert result.steps == 11 and result.per_step[10:].sum() == 0.0      # the step it happened earns nothing
    assert result.summary()["ending"] == "unstable"
    assert 0.0 <= result.distance_m < 0.5                                # the last trustworthy position


def test_a_blow_up_while_trotting_in_place_ends_the_episode_before_the_walk():
    result = run_episode("flat", BehaviorParams(), 0, EpisodeConfig(control_steps=40), on_control_step=at_step(5, blow_up))
    assert result.ending == "unstable" and "huge simulator state (qvel" in result.unstable
    assert result.steps == 0 and result.metrics["r_vxy"] == 0.0 and result.distance_m == 0.0


def test_nan_sensor_readings_are_unstable(monkeypatch):
    real = SimSensors.read
    calls = {"n": 0}

    def broken_imu(self):
        calls["n"] += 1
        r = real(self)                # the gyro starts reading NaN after 60 physics steps
        return dataclasses.replace(r, gyro=np.full(3, np.nan)) if calls["n"] > 60 else r

    monkeypatch.setattr(SimSensors, "read", broken_imu)
    result = run_episode("flat", BehaviorParams(), 0, SHORT)
    assert result.ending == "unstable" and "non-finite values in gyro" in result.unstable
    assert not result.fell and result.steps <= 16


def test_nan_in_the_simulators_state_is_unstable_with_the_truth_ablation(monkeypatch):
    real = episode_mod.make_sim

    def make_sim(*a, **kw):
        sim = real(*a, **kw)
        state, calls = sim.state, {"n": 0}

        def broken():
            calls["n"] += 1
            s = state()
            if calls["n"] > 60:
                s = dataclasses.replace(s, base_ang_vel=np.full(3, np.nan))
            return s
        sim.state = broken
        return sim

    monkeypatch.setattr(episode_mod, "make_sim", make_sim)
    truth = dataclasses.replace(SHORT, sensing=SensingConfig(ground="truth", state="truth"))
    result = run_episode("flat", BehaviorParams(), 0, truth)
    assert result.ending == "unstable" and "non-finite" in result.unstable, result.unstable
    assert not result.fell and result.steps <= 16


def test_a_hard_push_is_a_fall_with_its_reason():
    def push(sim) -> None:
        sim.data.xfrc_applied[sim.base_id, 1] = 2000.0       # 2 kN sideways on the base

    result = run_episode("flat", BehaviorParams(), 0, SHORT, on_control_step=at_step(5, push))
    assert result.ending == "fell" and result.fall_reason and result.unstable is None
    assert result.steps < SHORT.control_steps


def test_a_normal_episode_has_no_warning():
    result = run_episode("flat", BehaviorParams(), 0, EpisodeConfig(control_steps=20))
    assert result.ending == "completed" and result.unstable is None


def test_health_check_reads_mujoco_warnings_and_finiteness():
    sim = standing_sim()
    assert unstable_reason(sim.data) is None and mujoco_warnings(sim.data) == {}
    state = sim.state()
    assert "non-finite sensor readings (foot_force)" in unstable_reason(
        sim.data, dataclasses.replace(state, foot_force=np.full((4, 3), np.inf)))
    assert "non-finite torques" in unstable_reason(sim.data, state, np.full(12, np.nan))
    sim.data.qvel[0] = np.nan
    sim.step()                                              # MuJoCo resets the state and counts it
    assert mujoco_warnings(sim.data) == {"BADQVEL": 1} and np.isfinite(sim.data.qvel).all()
    assert "BADQVEL" in unstable_reason(sim.data)


def test_height_grid_gives_nan_for_a_nan_point():
    grid = HeightGrid(np.arange(9.0).reshape(3, 3), 0.5)
    out = grid.height_at([np.nan, 0.0, np.inf], [0.0, 0.0, 0.0])
    assert np.isnan(out[0]) and out[1] == 4.0 and np.isnan(out[2])


def test_skill_runner_and_agent_stop_on_an_unstable_simulation():
    runner = SimSkillRunner(standing_sim())

    def exploding_shake(r: SimSkillRunner, call):
        r.hold(0.1)
        blow_up(r.sim)
        r.hold(0.5)
        from quadrupedgpt.skills.runner import Outcome
        return Outcome(True, "")                             # the skill itself noticed nothing

    runner.register("shake_body", exploding_shake)
    agent = Agent(make_reasoner(), runner)
    report = agent.execute("shake your body, then sit down")
    assert report.status == "stopped" and "unstable" in report.reason and report.recoveries == 0
    assert [s.call.name for s in report.steps] == ["shake_body"]
    step = report.steps[0].result
    assert not step.ok and step.data["ending"] == "unstable" and "qvel" in step.data["unstable"]
    later = runner.run("sit_down")                             # every later skill fails at once
    assert not later.ok and later.data["ending"] == "unstable" and later.start_s == later.end_s


@pytest.mark.slow
def test_a_camera_that_stops_ends_navigation_as_camera_lost(monkeypatch):
    from quadrupedgpt.navigation import Ending, NavConfig, scenarios
    from quadrupedgpt.navigation.session import navigate, world_sim
    from quadrupedgpt.perception.camera import Camera
    from quadrupedgpt.world.build import World

    real, frames = Camera.render, {"n": 0}

    def render(self, *a, **kw):
        frames["n"] += 1
        if frames["n"] > 2:
            raise PerceptionError("the head camera stopped sending frames")
        return real(self, *a, **kw)

    monkeypatch.setattr(Camera, "render", render)
    world = World(scenarios.lawn_behind_stairs())
    runner = SimSkillRunner(world_sim(world))
    result = navigate(runner, world, "reach the lawn", config=NavConfig(timeout_s=20.0))
    assert result.outcome.ending is Ending.CAMERA_LOST and "stopped sending frames" in result.outcome.reason
    assert result.outcome.frames == 2
