"""A fall and a stand_up on the robot's own senses (MuJoCo Go2, flat ground): while the robot is down
the elevation map takes nothing, and back on its feet the odometry restarts on the ground the feet
stood on and the map starts afresh, so that the walk after a recovery reads a true height.

Before this, the example task's seed 5 read a base height of 0.90 m (truth 0.31 m) after a righting
roll, and the MPC flipped the robot 0.06 s into its next walk. Ground truth: the simulator's state.
"""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import FallConfig, RobotSenses, SensingConfig
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.robot.go2 import FOOT_RADIUS_M
from quadrupedgpt.skills.sim_runner import SimSkillRunner, standing_sim


def _steps(runner: SimSkillRunner, seconds: float) -> None:
    """Hold the posture controller's targets, with no fall check (the robot is meant to go over)."""
    sim, senses = runner.sim, runner.senses
    for _ in range(round(seconds / sim.control_dt_s)):
        out = runner.controller.compute(runner.sensed())
        sim.apply_command(out)
        sim.step()
        senses.observe(out)


@pytest.fixture(scope="module")
def pushed_over():
    """A standing Go2 pushed sideways (120 N for 0.25 s: it lands on its back), left lying 1.5 s,
    then righted by stand_up."""
    sim = standing_sim()
    senses = RobotSenses(sim, SensingConfig(), seed=0)
    runner = SimSkillRunner(sim, senses=senses)
    _steps(runner, 0.25)
    sim.data.xfrc_applied[sim.base_id, :3] = [0.0, 120.0, 0.0]
    _steps(runner, 0.25)
    sim.data.xfrc_applied[sim.base_id, :3] = 0.0
    _steps(runner, 1.5)
    lying = {"down": senses.down, "tilt": float(np.arccos(sim.state().base_rot[2, 2])),
             "map_time": float(np.nanmax(senses.mapper.map.time_s))}
    result = runner.run("stand_up")
    yield runner, lying, result
    senses.close()


def test_a_fallen_robot_is_down_and_its_map_waits(pushed_over):
    runner, lying, _ = pushed_over
    assert lying["tilt"] > 2.0, "the push should have put the robot on its back"
    assert lying["down"]
    assert any(e.startswith("fallen") for e in runner.senses.events)
    # nothing fused for the last 1.5 s on its back (the last cell is from before or during the push)
    assert lying["map_time"] < 0.5 + 0.25 + 0.3


def test_back_on_its_feet_the_height_is_true_and_the_map_new(pushed_over):
    runner, _, result = pushed_over
    senses = runner.senses
    assert result.ok, result.reason
    assert not senses.down and senses.reanchors == 1
    truth, est = runner.sim.state(), runner.sensed()
    assert abs(est.base_pos[2] - truth.base_pos[2]) < 0.02
    assert np.abs(est.rpy[:2] - truth.rpy[:2]).max() < 0.05
    # the map starts afresh about the feet: nothing older than the restart, the feet on its ground
    cells = senses.mapper.map.time_s
    assert np.nanmin(cells) > result.start_s          # the robot still lay there when stand_up began
    ground = senses.mapper.ground(est.foot_pos[:, 0], est.foot_pos[:, 1])
    assert np.abs(ground - (est.foot_pos[:, 2] - FOOT_RADIUS_M)).max() < 0.01


def test_the_walk_after_the_recovery_keeps_its_feet(pushed_over):
    runner, _, _ = pushed_over
    senses, sim = runner.senses, runner.sim
    params = expert_params("flat")
    ctrl = MPCController(ground_height=senses.ground_height, joint_damping=sim.joint_damping,
                         speed_limit=senses.speed_limit)
    ctrl.reset(runner.sensed(), params)
    heights = []

    def walk(state):
        heights.append(state.base_pos[2] - sim.state().base_pos[2])
        return ctrl.compute(state, VelocityCommand(0.5, 0.0, 0.0), params)

    log = runner.drive(walk, 2.0)
    assert log.fell is None, log.fell
    assert np.abs(heights).max() < 0.03
    assert sim.state().base_lin_vel_body[0] > 0.3


def test_fall_config_is_checked():
    with pytest.raises(ConfigError, match="upright_tilt_rad"):
        FallConfig(down_tilt_rad=0.1, upright_tilt_rad=0.2)
