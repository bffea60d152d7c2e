"""Minimum-jerk trajectories and the posture IK, against finite differences and MuJoCo's kinematics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import SkillError
from quadrupedgpt.robot.go2 import standing_pose
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.skills import poses as P
from quadrupedgpt.skills.motion import JointTrajectory, min_jerk


def test_min_jerk_endpoints_and_derivative():
    s = np.linspace(0, 1, 2001)
    b, db = min_jerk(s)
    assert b[0] == 0.0 and b[-1] == pytest.approx(1.0)
    assert db[0] == 0.0 and db[-1] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(np.gradient(b, s), db, atol=1e-5)
    assert db.max() == pytest.approx(1.875)


def test_trajectory_passes_keyframes_with_matching_velocity():
    rng = np.random.default_rng(0)
    kf = rng.uniform(-1, 1, (4, 12))
    traj = JointTrajectory(kf, np.array([0.5, 0.3, 0.7]))
    for t, k in ((0.0, 0), (0.5, 1), (0.8, 2), (1.5, 3), (9.0, 3)):
        np.testing.assert_allclose(traj.sample(t)[0], kf[k], atol=1e-12)
    ts = np.linspace(0.01, 1.49, 300)
    q = np.array([traj.sample(t)[0] for t in ts])
    dq = np.array([traj.sample(t)[1] for t in ts])
    np.testing.assert_allclose(np.gradient(q, ts, axis=0)[1:-1], dq[1:-1], atol=2e-2)
    assert np.abs(dq).max() <= traj.max_speed() + 1e-9


def test_bad_trajectories_are_skill_errors():
    with pytest.raises(SkillError, match="durations"):
        JointTrajectory(np.zeros((3, 12)), np.array([1.0]))
    with pytest.raises(SkillError, match=r"\(n, 12\)"):
        JointTrajectory(np.zeros((2, 11)), np.array([1.0]))


def test_stand_pose_matches_go2_standing_pose():
    np.testing.assert_allclose(P.pose_joints(P.STAND), standing_pose(P.STAND_HEIGHT_M), atol=1e-9)


@pytest.mark.parametrize("pose", [P.SIT, P.SQUAT, P.PAW_UP, P.SIT_PAW_UP, P.SHAKE_BASE.shifted(roll_rad=0.25)])
def test_pose_places_feet_where_asked(pose):
    """Forward kinematics in MuJoCo: put the base at the pose and the joints at the IK answer; each foot
    sphere's bottom must land on the requested stance-frame point. Tolerance 2.5 mm: the closed-form IK
    (robot/go2.py) puts the foot on the calf axis, the model has it 2 mm behind it."""
    sim = SimGo2(build_model())
    m, d = sim.model, sim.data
    d.qpos[sim._qadr] = P.pose_joints(pose, sim.joint_ranges)
    d.qpos[0:3] = [pose.x_m, pose.y_m, pose.height_m]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, P.rotation(pose.roll_rad, pose.pitch_rad).ravel())
    d.qpos[3:7] = quat
    mujoco.mj_kinematics(m, d)
    feet = d.geom_xpos[sim.foot_geoms] - np.array([0, 0, m.geom_size[sim.foot_geoms[0], 0]])
    np.testing.assert_allclose(feet, pose.feet(), atol=2.5e-3)


def test_unreachable_pose_is_a_skill_error():
    with pytest.raises(SkillError, match="out of reach"):
        P.pose_joints(P.BodyPose(height_m=0.6))
    with pytest.raises(SkillError, match="beyond their ranges"):
        P.pose_joints(P.BodyPose(height_m=0.08), SimGo2(build_model()).joint_ranges)


def test_contact_sheet_tiles_stills_with_labels():
    from quadrupedgpt.skills.pictures import contact_sheet

    stills = [(f"s{i}", np.full((30, 40, 3), 40 * i, np.uint8), i != 2) for i in range(5)]
    sheet = np.asarray(contact_sheet(stills, columns=3))
    assert sheet.shape == (2 * (30 + 22), 3 * 40, 3)
    assert np.all(sheet[22 + 5, 40 + 5] == 40) and np.all(sheet[52 + 22 + 5, 40 + 5] == 160)
    assert np.any(sheet[:22, 80:120, 0] > sheet[:22, 80:120, 1])   # the failed one is labelled in red
