"""Foot kinematics of a Go2 ``MjModel``: the one implementation that the simulator's true state
(``SimGo2.state``) and the state estimator's own model both use."""

from __future__ import annotations

import mujoco
import numpy as np

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.base import JOINT_NAMES, LEGS


class FootKinematics:
    """Indices of the Go2's joints and feet in ``model`` (joints FL, FR, RL, RR x hip, thigh, calf; a
    foot is the sphere geom named after its leg), and the feet's positions, velocities and Jacobians."""

    def __init__(self, model: mujoco.MjModel):
        m = model
        jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{n}_joint") for n in JOINT_NAMES]
        if min(jids) < 0:
            raise RobotError("model lacks Go2 joints named like FL_hip_joint")
        self.model = m
        self.joint_ids = np.array(jids)
        self.qadr = np.array([m.jnt_qposadr[j] for j in jids])
        self.dadr = np.array([m.jnt_dofadr[j] for j in jids])
        self.foot_geoms = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, leg) for leg in LEGS])
        if min(self.foot_geoms) < 0:
            raise RobotError("model lacks Go2 foot geoms named FL, FR, RL, RR")
        self.foot_bodies = m.geom_bodyid[self.foot_geoms]
        self.foot_offset = m.geom_pos[self.foot_geoms].copy()   # in the calf frame
        self._jac = np.zeros((4, 3, m.nv))
        self._leg_cols = (np.arange(4)[:, None, None], np.arange(3)[None, :, None], self.dadr.reshape(4, 1, 3))

    def foot_world(self, data: mujoco.MjData, leg: int) -> np.ndarray:
        """(3,) world position of a foot centre from ``data``'s body poses (xpos, xmat)."""
        b = self.foot_bodies[leg]
        return data.xpos[b] + data.xmat[b].reshape(3, 3) @ self.foot_offset[leg]

    def feet(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Foot centres from ``data``'s kinematics (xpos, xmat, cdof) and its ``qvel``: world positions
        (4, 3), world velocities J qvel (4, 3) and Jacobians d p_foot / d q_leg (4, 3, 3), world frame."""
        b = self.foot_bodies
        foot_pos = data.xpos[b] + (data.xmat[b].reshape(4, 3, 3) @ self.foot_offset[:, :, None])[:, :, 0]
        for i in range(4):
            mujoco.mj_jac(self.model, data, self._jac[i], None, foot_pos[i], b[i])
        return foot_pos, self._jac @ data.qvel, self._jac[self._leg_cols]
