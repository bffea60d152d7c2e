"""The robot's own model of itself: foot kinematics and joint bias torques at an estimated pose.

A private ``MjData`` of the project's own Go2 model (what a real robot's controller carries) is set to
qpos = (0, attitude, q) and qvel = (0, ω, q̇): the base at the origin and at rest in translation. Foot
positions and velocities are then relative to the base, R fk(q) and R (J q̇ + ω × r); the Jacobians do
not depend on the base position; and the bias torques (gravity, Coriolis and centrifugal) do not depend
on the base's linear velocity (Galilean invariance), so the estimator adds p and v afterwards. Nothing
here reads the simulator's data.
"""

from __future__ import annotations

from functools import lru_cache

import mujoco
import numpy as np

from quadrupedgpt.estimation.attitude import cross
from quadrupedgpt.robot.kinematics import FootKinematics


@lru_cache(maxsize=1)
def own_model() -> mujoco.MjModel:
    """The project's own Go2 model (no ground), compiled once per process."""
    from quadrupedgpt.robot.sim import go2_spec

    return go2_spec("own").compile()


class BodyKinematics:
    """Foot positions, velocities, sole velocities and Jacobians and the joint bias of one robot."""

    def __init__(self, model: mujoco.MjModel | None = None):
        self.model = own_model() if model is None else model
        self.data = mujoco.MjData(self.model)
        self.feet = FootKinematics(self.model)
        self._bias = np.zeros(self.model.nv)
        # from a foot's centre to the bottom of its sphere (world frame)
        self._down = np.zeros((4, 3))
        self._down[:, 2] = -self.model.geom_size[self.feet.foot_geoms, 0]

    def compute(self, quat: np.ndarray, gyro: np.ndarray, q: np.ndarray, dq: np.ndarray):
        """At attitude ``quat`` (4,), body rate ``gyro`` (3,) and joints ``q``, ``dq`` (12,), return
        ``(foot_rel, foot_vel_rel, sole_vel_rel, foot_jac, joint_bias)``: foot centres relative to the
        base (4, 3) and their velocities (4, 3), world frame; the velocities of the material points at
        the bottom of the foot spheres (4, 3) (zero for a foot that rolls without slipping on level
        ground, whatever the calf's rotation); Jacobians (4, 3, 3); bias torques (12,)."""
        m, d, f = self.model, self.data, self.feet
        d.qpos[0:3] = 0.0
        d.qpos[3:7] = quat
        d.qpos[f.qadr] = q
        d.qvel[0:3] = 0.0
        d.qvel[3:6] = gyro
        d.qvel[f.dadr] = dq
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        foot_rel, foot_vel, jac = f.feet(d)
        # sole point s = centre − r ẑ on the calf: v_s = v_centre + ω_calf × (−r ẑ)
        sole_vel = foot_vel + cross(d.cvel[f.foot_bodies, 0:3], self._down)   # cvel[:3]: ω of the calf
        mujoco.mj_rne(m, d, 0, self._bias)
        return foot_rel, foot_vel, sole_vel, jac, self._bias[f.dadr].copy()
