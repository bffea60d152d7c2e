"""The project's Go2 model: parity with the official model, kinematics, the Robot protocol."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.robot import go2
from quadrupedgpt.robot.base import JOINT_NAMES, Robot
from quadrupedgpt.robot.sim import SimGo2, build_model, go2_spec, own_model_path

REFERENCE = Path(__file__).resolve().parents[1] / ".." / "shared" / "reference" / "unitree_go2" / "go2.xml"
needs_reference = pytest.mark.skipif(not REFERENCE.is_file(), reason="shared/reference/unitree_go2 is absent")


def _home_feet(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    return np.array([data.geom(leg).xpos for leg in ("FL", "FR", "RL", "RR")])


@needs_reference
def test_parity_with_the_official_model():
    ours = mujoco.MjModel.from_xml_path(str(own_model_path()))
    ref = mujoco.MjModel.from_xml_path(str(REFERENCE))
    assert ours.body_mass.sum() == pytest.approx(ref.body_mass.sum(), rel=0.01)
    for name in JOINT_NAMES:
        np.testing.assert_allclose(ours.joint(f"{name}_joint").range, ref.joint(f"{name}_joint").range)
        np.testing.assert_allclose(ours.actuator(name).ctrlrange, ref.actuator(name).ctrlrange)
    np.testing.assert_allclose(_home_feet(ours), _home_feet(ref), atol=0.005)


@needs_reference
def test_menagerie_option_maps_its_actuator_order(monkeypatch):
    monkeypatch.setenv("MENAGERIE_ROOT", str(REFERENCE.parents[1]))
    sim = SimGo2(build_model(source="menagerie"))
    # our joint order FL, FR, RL, RR; the official motors are FR, FL, RR, RL
    names = [sim.model.actuator(int(a)).name for a in sim._act]
    assert names == list(JOINT_NAMES)
    assert sim.total_mass == pytest.approx(go2.TOTAL_MASS_KG, rel=0.01)


def test_menagerie_without_root_is_a_clear_error(monkeypatch):
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    with pytest.raises(ConfigError, match="MENAGERIE_ROOT"):
        go2_spec("menagerie")
    with pytest.raises(ConfigError, match="allowed"):
        go2_spec("urdf")


def test_facts_match_the_compiled_model():
    sim = SimGo2(build_model())
    assert sim.total_mass == pytest.approx(go2.TOTAL_MASS_KG, rel=1e-6)
    np.testing.assert_allclose(sim.torque_limits, np.tile([23.7, 23.7, 45.43], 4))
    for i, leg in enumerate(("FL", "FR", "RL", "RR")):
        np.testing.assert_allclose(sim.model.body(f"{leg}_hip").pos, go2.HIP_OFFSETS[i])


@pytest.mark.parametrize("height,width", [(0.20, 0.20), (0.30, 0.28), (0.35, 0.35)])
def test_leg_ik_places_the_feet(height, width):
    sim = SimGo2(build_model())
    sim.reset(q=go2.standing_pose(height, width), base_height_m=height)
    s = sim.state()
    feet_body = (s.base_rot.T @ (s.foot_pos - s.base_pos).T).T
    # the IK ignores the foot sphere's 2 mm x offset on the calf: 3 mm tolerance
    np.testing.assert_allclose(feet_body[:, 2], -height + go2.FOOT_RADIUS_M, atol=3e-3)
    np.testing.assert_allclose(np.abs(feet_body[:, 1]), width / 2, atol=3e-3)
    np.testing.assert_allclose(feet_body[:, 0], go2.HIP_OFFSETS[:, 0], atol=3e-3)


def test_state_accessors_and_jacobian():
    sim = SimGo2(build_model())
    assert isinstance(sim, Robot)
    s0 = sim.state()
    assert s0.q.shape == (12,) and s0.foot_pos.shape == (4, 3) and s0.foot_jac.shape == (4, 3, 3)
    np.testing.assert_allclose(s0.foot_pos[:, 2], go2.FOOT_RADIUS_M, atol=0.003)
    # finite-difference check of the foot Jacobian of the FR leg
    dq = np.array([0.01, -0.02, 0.015])
    q = sim.data.qpos.copy()
    sim.data.qpos[sim._qadr[3:6]] += dq
    mujoco.mj_kinematics(sim.model, sim.data)
    moved = sim._foot_world(1)
    sim.data.qpos[:] = q
    mujoco.mj_forward(sim.model, sim.data)
    np.testing.assert_allclose(moved - s0.foot_pos[1], s0.foot_jac[1] @ dq, atol=5e-4)


def test_standing_still_feet_carry_the_weight():
    sim = SimGo2(build_model())
    sim.reset(q=go2.standing_pose(0.28, 0.28))
    for _ in range(100):
        s = sim.state()
        sim.apply_torques(60 * (go2.standing_pose(0.28, 0.28) - s.q) - 2 * s.dq)
        sim.step()
    f = sim.state().foot_force
    assert f[:, 2].sum() == pytest.approx(go2.TOTAL_MASS_KG * 9.81, rel=0.1)
    assert not sim.body_contact()


def test_torques_are_clipped_and_checked():
    sim = SimGo2(build_model())
    sim.apply_torques(np.full(12, 100.0))
    np.testing.assert_allclose(sim.data.ctrl, np.tile([23.7, 23.7, 45.43], 4))
    with pytest.raises(RobotError, match="12 finite"):
        sim.apply_torques(np.full(12, np.nan))
    with pytest.raises(RobotError):
        sim.apply_torques(np.zeros(3))


def test_head_camera_is_d435_like():
    model = build_model()
    cam = model.camera("head_rgbd")
    assert cam.fovy[0] == pytest.approx(58.0)
    # horizontal field of view of a 16:10 image at fovy 58 deg is about 87 deg
    h_fov = 2 * np.degrees(np.arctan(np.tan(np.radians(29)) * 848 / 480))
    assert 80 < h_fov < 95
