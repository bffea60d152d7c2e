"""The robot's state messages (``LowState_``, ``SportModeState_``) filled from the simulation.

Values are the simulator's, without sensor noise: the IMU at its site (quaternion w, x, y, z; gyro and
accelerometer in the body frame), the joint encoders and motor torques, the foot contact forces (in
newtons, as int16: the real sensors report raw counts), the base's world position and velocity as the
sport-mode odometry. Legs and motors are in Unitree's order (FR, FL, RR, RL): the swap is
:data:`~quadrupedgpt.robot.sport_state.UNITREE_JOINTS`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from quadrupedgpt.robot.base import RobotState, rpy_of
from quadrupedgpt.robot.go2_dds import messages as M
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.robot.go2_dds.crc import lowstate_crc
from quadrupedgpt.robot.sensors import SensorReading
from quadrupedgpt.robot.sport_state import UNITREE_JOINTS, UNITREE_TO_OURS, quat_to_rot
from quadrupedgpt.skills.measure import BodyMeasure


def fill_imu(imu: Any, reading: SensorReading) -> None:
    imu.quaternion = [float(v) for v in reading.imu_quat]
    imu.gyroscope = [float(v) for v in reading.gyro]
    imu.accelerometer = [float(v) for v in reading.accel]
    imu.rpy = [float(v) for v in rpy_of(quat_to_rot(reading.imu_quat))]
    imu.temperature = 30


def foot_forces(reading: SensorReading) -> list[int]:
    return [int(np.clip(round(float(f)), -32768, 32767)) for f in reading.foot_force[UNITREE_TO_OURS]]


def fill_lowstate(msg: Any, reading: SensorReading) -> None:
    """Everything but ``tick`` and ``crc`` (:func:`stamp_lowstate`) from one sensor reading."""
    msg.head = list(api.LOWCMD_HEAD)
    fill_imu(msg.imu_state, reading)
    q, dq, tau = reading.q[UNITREE_JOINTS], reading.dq[UNITREE_JOINTS], reading.tau_est[UNITREE_JOINTS]
    for i, m in enumerate(msg.motor_state[:12]):
        m.mode, m.q, m.dq, m.tau_est, m.temperature = api.MOTOR_MODE_SERVO, float(q[i]), float(dq[i]), \
            float(tau[i]), 30
        m.q_raw, m.dq_raw = m.q, m.dq
    msg.foot_force = msg.foot_force_est = foot_forces(reading)
    msg.bms_state.soc, msg.power_v = 100, 28.0


def stamp_lowstate(msg: Any, tick_ms: int) -> Any:
    msg.tick = tick_ms & 0xFFFFFFFF
    msg.crc = lowstate_crc(msg)
    return msg


def sport_state(state: RobotState, body: BodyMeasure, reading: SensorReading, mode: int, walking: bool,
                swing_height_m: float) -> Any:
    """One ``SportModeState_``: odometry = the base's world pose; feet in the body frame."""
    msg = M.SportModeState_()
    sec = int(state.time_s)
    msg.stamp = M.TimeSpec_(sec=sec, nanosec=int((state.time_s - sec) * 1e9))
    fill_imu(msg.imu_state, reading)
    msg.mode, msg.gait_type = mode, api.GAIT_TROT if walking else api.GAIT_IDLE
    msg.foot_raise_height = swing_height_m if walking else 0.0
    msg.position = [float(v) for v in state.base_pos]
    msg.body_height = float(body.height_m)
    msg.velocity = [float(v) for v in state.base_lin_vel]
    msg.yaw_speed = float(reading.gyro[2])
    msg.foot_force = foot_forces(reading)
    R = state.base_rot
    feet = (state.foot_pos - state.base_pos) @ R
    speeds = (state.foot_vel - state.base_lin_vel) @ R
    msg.foot_position_body = [float(v) for v in feet[UNITREE_TO_OURS].ravel()]
    msg.foot_speed_body = [float(v) for v in speeds[UNITREE_TO_OURS].ravel()]
    return msg
