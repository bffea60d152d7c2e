"""The Go2's sport-mode state (DDS topic ``rt/sportmodestate``) as a typed snapshot.

Unitree's message (``unitree_go.msg.dds_.SportModeState_``) carries the odometry position and velocity,
the body height, the IMU (quaternion w, x, y, z; gyroscope in the body frame), the sport-mode id, raw
foot-force readings and the feet in the body frame. Unitree orders legs FR, FL, RR, RL; this module
reorders them to the project's FL, FR, RL, RR (:data:`UNITREE_TO_OURS`; motors :data:`UNITREE_JOINTS`),
the one place that does so for the real robot and for the sim bridge.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from quadrupedgpt.errors import RobotError
from quadrupedgpt.robot.base import RobotState, rpy_of

UNITREE_TO_OURS = np.array([1, 0, 3, 2])   # our leg i is Unitree's leg UNITREE_TO_OURS[i]
#: our joint k is Unitree's motor UNITREE_JOINTS[k] (the same swap, per joint; it is its own inverse)
UNITREE_JOINTS = (3 * UNITREE_TO_OURS[:, None] + np.arange(3)).ravel()


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True)
class SportState:
    """One sport-mode message. ``received_s``: local monotonic time of arrival; ``position``/``velocity``:
    odometry frame (m, m/s); ``quat`` (w, x, y, z); ``gyro`` body frame (rad/s); ``feet_body`` (4, 3) m
    and ``foot_force_raw`` (4,) unscaled sensor counts, both in FL, FR, RL, RR order."""

    received_s: float
    mode: int
    error_code: int
    body_height_m: float
    position: np.ndarray
    velocity: np.ndarray
    yaw_speed_rps: float
    quat: np.ndarray
    gyro: np.ndarray
    feet_body: np.ndarray
    foot_force_raw: np.ndarray

    @classmethod
    def from_msg(cls, msg: Any, received_s: float) -> SportState:
        """Read a ``SportModeState_`` (or any object with its fields)."""
        try:
            imu = msg.imu_state
            quat = np.asarray(imu.quaternion, dtype=float)
            feet = np.asarray(msg.foot_position_body, dtype=float).reshape(4, 3)[UNITREE_TO_OURS]
            state = cls(received_s=float(received_s), mode=int(msg.mode), error_code=int(msg.error_code),
                        body_height_m=float(msg.body_height), position=np.asarray(msg.position, dtype=float),
                        velocity=np.asarray(msg.velocity, dtype=float), yaw_speed_rps=float(msg.yaw_speed),
                        quat=quat, gyro=np.asarray(imu.gyroscope, dtype=float), feet_body=feet,
                        foot_force_raw=np.asarray(msg.foot_force, dtype=float)[UNITREE_TO_OURS])
        except (AttributeError, TypeError, ValueError) as err:
            raise RobotError(f"malformed sport-mode state message: {err}") from err
        if state.quat.shape != (4,) or not np.isfinite(state.quat).all() or np.linalg.norm(state.quat) < 0.5:
            raise RobotError(f"sport-mode state has an invalid IMU quaternion {state.quat.tolist()}")
        return state

    @property
    def rot(self) -> np.ndarray:
        return quat_to_rot(self.quat)

    @property
    def rpy(self) -> np.ndarray:
        """Roll, pitch, yaw (ZYX, rad; positive pitch is nose down), computed from the quaternion."""
        return rpy_of(self.rot)

    def feet_world(self) -> np.ndarray:
        """(4, 3) foot positions in the odometry frame."""
        return self.position + self.feet_body @ self.rot.T

    def to_robot_state(self, time_s: float) -> RobotState:
        """The project's :class:`RobotState`. Sport mode reports no joint angles, foot velocities, contact
        forces in newtons or Jacobians: those arrays are zeros (``joint_bias`` too)."""
        R = self.rot
        return RobotState(time_s=time_s, base_pos=self.position.copy(), base_quat=self.quat.copy(), base_rot=R,
                          base_lin_vel=self.velocity.copy(), base_ang_vel=self.gyro.copy(), q=np.zeros(12),
                          dq=np.zeros(12), foot_pos=self.feet_world(), foot_vel=np.zeros((4, 3)),
                          foot_force=np.zeros((4, 3)), foot_jac=np.zeros((4, 3, 3)))
