"""The ``Robot`` protocol that the MuJoCo Go2 implements and a real Go2 can implement.

Conventions: world z up; base frame x forward, y left; quaternions (w, x, y, z); joint order
FL, FR, RL, RR x (hip, thigh, calf) everywhere (:data:`JOINT_NAMES`); feet in the order FL, FR, RL, RR.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

LEGS = ("FL", "FR", "RL", "RR")
JOINTS_PER_LEG = ("hip", "thigh", "calf")
JOINT_NAMES = tuple(f"{leg}_{j}" for leg in LEGS for j in JOINTS_PER_LEG)


def rpy_of(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (ZYX Euler, rad) of a rotation matrix (3, 3); positive pitch is nose down."""
    return np.array([math.atan2(R[2, 1], R[2, 2]), -math.asin(min(max(R[2, 0], -1.0), 1.0)),
                     math.atan2(R[1, 0], R[0, 0])])


@dataclass(frozen=True)
class RobotState:
    """A snapshot of everything a controller may read. Arrays are float64 and in SI units.

    base_pos: (3,) world position of the base frame origin.
    base_quat: (4,) world orientation (w, x, y, z).
    base_rot: (3, 3) rotation matrix, base frame to world frame.
    base_lin_vel: (3,) linear velocity of the base origin in the world frame.
    base_ang_vel: (3,) angular velocity in the base frame (what a gyro reads).
    q, dq: (12,) joint positions (rad) and velocities (rad/s) in JOINT_NAMES order.
    foot_pos: (4, 3) world positions of the foot centres.
    foot_vel: (4, 3) world velocities of the foot centres.
    foot_force: (4, 3) contact force on each foot in the world frame (zeros in the air).
    foot_jac: (4, 3, 3) d foot_pos_world / d q_leg for each leg (world frame, base held fixed).
    time_s: time since start.
    joint_bias: (12,) joint torques that hold the legs against gravity and Coriolis forces (zeros
        where the robot cannot tell; the simulator reads them from its model).
    """

    time_s: float
    base_pos: np.ndarray
    base_quat: np.ndarray
    base_rot: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    foot_pos: np.ndarray
    foot_vel: np.ndarray
    foot_force: np.ndarray
    foot_jac: np.ndarray
    joint_bias: np.ndarray = field(default_factory=lambda: np.zeros(12))

    @property
    def base_lin_vel_body(self) -> np.ndarray:
        return self.base_rot.T @ self.base_lin_vel

    @cached_property
    def rpy(self) -> np.ndarray:
        """Roll, pitch, yaw (ZYX Euler, rad). Positive pitch is nose down."""
        return rpy_of(self.base_rot)

    @property
    def foot_contact(self) -> np.ndarray:
        """(4,) bool: a foot is in contact when its normal force exceeds 1 N."""
        return self.foot_force[:, 2] > 1.0


@runtime_checkable
class Robot(Protocol):
    """A quadruped the controller can drive with joint torques."""

    torque_limits: np.ndarray  # (12,) N m, JOINT_NAMES order
    joint_ranges: np.ndarray   # (12, 2) rad
    control_dt_s: float        # physics / command period

    def state(self) -> RobotState: ...

    def apply_torques(self, tau: np.ndarray) -> None:
        """Set joint torques (12,), clipped to ``torque_limits``; they act until the next call."""

    def step(self) -> None:
        """Advance by ``control_dt_s`` (the simulator steps physics; a real robot waits)."""
