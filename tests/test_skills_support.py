"""Level is judged on the feet's support plane: the slope of the plane through the feet worked out by
hand, and the MuJoCo Go2 standing up with its front feet on a step (pitched against gravity, level on
its feet) counts as standing."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from quadrupedgpt.robot.placement import STAND_HEIGHT_M
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.skills.measure import (
    BodyMeasure,
    PostureThresholds,
    classify_posture,
    is_level,
    support_slope,
)
from quadrupedgpt.skills.poses import STAND, pose_joints
from quadrupedgpt.skills.registry import Posture
from quadrupedgpt.skills.sim_runner import SimSkillRunner

# feet 0.38 m apart along the body, 0.28 m across (FL, FR, RL, RR)
FEET = np.array([[0.19, 0.14, 0.0], [0.19, -0.14, 0.0], [-0.19, 0.14, 0.0], [-0.19, -0.14, 0.0]])


def test_support_slope_by_hand():
    front_up = FEET + [[0, 0, 0.06], [0, 0, 0.06], [0, 0, 0], [0, 0, 0]]
    roll, pitch = support_slope(front_up, yaw=0.0)
    assert roll == pytest.approx(0.0, abs=1e-12)
    assert pitch == pytest.approx(-math.atan(0.06 / 0.38))          # nose up: negative pitch
    left_up = FEET + [[0, 0, 0.05], [0, 0, 0], [0, 0, 0.05], [0, 0, 0]]
    assert support_slope(left_up, 0.0)[0] == pytest.approx(math.atan(0.05 / 0.28))
    # the same feet seen by a body turned 90 degrees left: the raised left side is now in front
    turned = left_up[:, [1, 0, 2]] * [-1, 1, 1]
    r, p = support_slope(turned, math.pi / 2)
    assert r == pytest.approx(math.atan(0.05 / 0.28)) and p == pytest.approx(0.0, abs=1e-12)
    assert support_slope(front_up[:2], 0.0) == (0.0, 0.0)            # two feet define no plane


def test_level_on_the_support_not_against_gravity():
    def measure(pitch: float, support_pitch: float) -> BodyMeasure:
        # the four feet on a plane of that pitch (front feet up for a negative, nose-up pitch)
        feet = FEET + np.column_stack([np.zeros((4, 2)), -np.tan(support_pitch) * FEET[:, 0]])
        m = BodyMeasure(0.0, 0.30, 0.0, pitch, 0.3, 0.3, np.zeros(4), abs(pitch), feet, 0.0)
        assert m.support_pitch_rad == pytest.approx(support_pitch) and m.support_roll_rad == pytest.approx(0.0)
        return m

    th = PostureThresholds()
    on_step = measure(-0.16, -0.157)
    assert is_level(on_step, th) and classify_posture(on_step, th) is Posture.STANDING
    assert not is_level(measure(-0.16, 0.0), th)                       # pitched on flat feet
    assert not is_level(measure(-0.5, -0.5), th)                       # parallel to a support too steep


def _step_scene(height: float):
    def add(spec: mujoco.MjSpec) -> None:
        spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05])
        # a step from x = 0.05 m on: the front feet (x = +0.19) stand on it, the rear ones (-0.19) not
        spec.worldbody.add_geom(name="step", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 1.0, height / 2],
                                pos=[0.55, 0.0, height / 2])
    return add


def test_stand_up_with_the_front_feet_on_a_step():
    h = 0.06
    sim = SimGo2(build_model(add_scene=_step_scene(h)))
    # dropped in the standing pose from just above the step: the front feet land on it, the rear fall
    sim.reset(q=pose_joints(STAND, sim.joint_ranges), base_height_m=STAND_HEIGHT_M + h + 0.01)
    runner = SimSkillRunner(sim)
    runner.hold(1.0)
    res = runner.run("stand_up")
    st = sim.state()
    assert st.foot_contact.all()
    feet_z = st.foot_pos[:, 2]
    assert feet_z[:2].mean() - feet_z[2:].mean() == pytest.approx(h, abs=0.01)   # front feet on the step
    m = runner.measure()
    assert m.pitch_rad < -0.1                                           # nose up against gravity
    assert m.support_pitch_rad == pytest.approx(-math.atan(h / 0.38), abs=0.03)
    assert res.ok, res.reason
    assert runner.posture() is Posture.STANDING
