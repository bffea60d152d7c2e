"""Fall recovery on the MuJoCo Go2: stand_up rights a robot dropped on its side or back.

The fall is an initial condition: the base orientation is set in ``qpos`` before the first step and the
robot settles for 1.5 s (joints passive, or held only by weak 20 N m/rad springs, a limp robot: with
fully passive joints the Go2 never rests on its side, it rolls onto its back or props itself on its
legs). From then on only the skill's joint torques act. Ground truth comes from ``MjData`` at every
physics step.
"""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.skills.motion import PostureGains
from quadrupedgpt.skills.recovery import RecoveryConfig, recover
from quadrupedgpt.skills.recovery_pictures import fallen_sim as dropped
from quadrupedgpt.skills.sim_runner import SimSkillConfig, SimSkillRunner, standing_sim

MAX_RECOVERY_S = 8.0


class Truth:
    """Per physics step: base position, roll, pitch, joint angles, applied actuator forces."""

    def __init__(self) -> None:
        self.pos, self.roll, self.pitch, self.q, self.force = [], [], [], [], []

    def __call__(self, sim) -> None:
        d, R = sim.data, sim.data.xmat[sim.base_id].reshape(3, 3)
        self.pos.append(d.xpos[sim.base_id].copy())
        self.roll.append(np.arctan2(R[2, 1], R[2, 2]))
        self.pitch.append(-np.arcsin(R[2, 0]))
        self.q.append(d.qpos[sim._qadr].copy())
        self.force.append(d.actuator_force.copy())


def runner_for(sim, **config) -> tuple[SimSkillRunner, Truth]:
    truth = Truth()
    cfg = SimSkillConfig(callback_hz=1.0 / sim.control_dt_s, **config)
    return SimSkillRunner(sim, cfg, on_step=truth), truth


@pytest.mark.parametrize("case, roll, kp, start", [
    ("left side down", -1.57, 20.0, lambda r: -1.8 < r < -1.3),
    ("right side down", 1.57, 20.0, lambda r: 1.3 < r < 1.8),
    ("on its back", np.pi, 0.0, lambda r: abs(r) > 3.0),
    ("propped on its legs", 1.57, 0.0, lambda r: 0.45 < abs(r) < 0.7),
])
def test_stand_up_rights_a_fallen_robot(case, roll, kp, start):
    sim = dropped(roll, kp)
    runner, truth = runner_for(sim)
    roll0 = runner.measure().roll_rad
    assert start(roll0), f"{case}: settled at roll {roll0:.2f}"
    assert runner.posture() is None
    res = runner.run("stand_up")
    assert res.ok, f"{case}: {res.reason}"
    assert res.data["posture"] == "standing" and res.data["recovery_moves"][-1]["move"] == "crouch_stand"
    pos, q, force = np.asarray(truth.pos), np.asarray(truth.q), np.asarray(truth.force)
    assert pos[-1, 2] > 0.27 and abs(truth.roll[-1]) < 0.05 and abs(truth.pitch[-1]) < 0.05
    assert res.end_s - res.start_s < MAX_RECOVERY_S
    # physics only: forces within the motor limits, no jump of the base or the joints between steps
    assert np.all(np.abs(force) <= sim.model.actuator_ctrlrange[:, 1] + 1e-9)
    assert np.abs(np.diff(pos, axis=0)).max() < 0.02
    assert np.abs(np.diff(q, axis=0)).max() / sim.control_dt_s < 15.0


def test_stand_up_from_the_nose_crouches_first():
    """Dropped nose first, the Go2 rests on its head and front legs; a plain stand would leave it
    pitched, so stand_up goes through the crouch."""
    sim = dropped(0.0, 20.0, pitch_rad=1.3)
    runner, truth = runner_for(sim)
    assert runner.measure().pitch_rad > 0.35 and runner.posture() is None
    res = runner.run("stand_up")
    assert res.ok, res.reason
    assert [mv["move"] for mv in res.data["recovery_moves"]] == ["crouch_stand"]
    assert truth.pos[-1][2] > 0.27 and abs(truth.pitch[-1]) < 0.05


def test_upright_stand_up_is_unchanged():
    """Standing or sitting, stand_up is the plain 1.5 s move to the stance, with no righting."""
    sim = standing_sim()
    runner, _ = runner_for(sim)
    runner.hold(0.3)
    res = runner.run("stand_up")
    assert res.ok and "recovery_moves" not in res.data
    assert res.end_s - res.start_s == pytest.approx(1.5 + runner.config.settle_s, abs=0.01)
    assert runner.run("sit_down").ok
    res = runner.run("stand_up")
    assert res.ok and "recovery_moves" not in res.data and res.data["posture"] == "standing"


def test_a_recovery_that_cannot_succeed_ends_and_says_why():
    """With joints far too weak to lift the legs, the loop stops at its move limit or its timeout."""
    sim = dropped(1.57, 20.0)
    weak, _ = runner_for(sim, gains=PostureGains(kp=(4.0, 4.0, 4.0), kd=(0.3, 0.3, 0.3)))
    res = weak.run("stand_up")
    assert not res.ok and "recovery" in res.reason
    assert res.end_s - res.start_s < 4 * 2.5 + 1.0
    sim = dropped(np.pi)
    runner, _ = runner_for(sim)
    out, m = recover(runner, RecoveryConfig(timeout_s=0.5))
    assert not out.ok and "timed out" in out.reason and m.height_m < 0.2
    assert out.data["recovery_s"] < 0.5 + 2.0

