"""The base state from the robot's own senses: IMU, joint encoders, foot-force sensors.

Each physics step (200 Hz) :meth:`StateEstimator.update` turns a
:class:`~quadrupedgpt.robot.sensors.SensorReading` into a :class:`~quadrupedgpt.robot.base.RobotState`
in the *odometry frame*: world-aligned (z up, gravity known), equal to the world frame at the start pose
given to :meth:`StateEstimator.reset`, and drifting from it slowly afterwards (horizontal position and
yaw are unobservable from these sensors; the height is relative to the start and drifts too).

1. Contact: each foot's force with hysteresis, in at 25 N, out below 15 N (:class:`.OdometryConfig`;
   a Go2 trotting carries ~75 N per standing foot, a swinging foot reads its offset and noise, ~±6 N).
2. Attitude (:mod:`.attitude`): a Mahony filter on gyro and accelerometer, with the base's own
   acceleration (the odometry's velocity, differenced and low-passed) removed from the accelerometer;
   or the robot's own ``imu_quat`` when the reading has one (``use_imu_quat``), its yaw taken relative
   to its value at reset. Gyro bias: the mean gyro of the stand-still readings given to ``reset``
   (all three axes), refined online about the horizontal axes.
3. Kinematics (:mod:`.kinematics`): foot positions, velocities, Jacobians and joint bias torques from a
   private copy of the project's own Go2 model at the estimated attitude and the encoders' q, q̇.
4. Position and velocity (:mod:`.odometry`): the MIT Cheetah leg-inertial Kalman filter.

Batching: the attitude filter, the contact logic and the Kalman filter work on arrays with a leading
axis N (here N = 1); a batched estimator would keep those and run the per-robot MuJoCo kinematics
(step 3) over N ``MjData``. Cost: ``quadrupedgpt.bench.estimation`` measures it (median per update).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.errors import RobotError
from quadrupedgpt.estimation.attitude import AttitudeConfig, MahonyAttitude, cross, quat_mul, tilt_quat
from quadrupedgpt.estimation.kinematics import BodyKinematics
from quadrupedgpt.estimation.odometry import LegOdometry, OdometryConfig
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.sensors import GRAVITY_MPS2, IMU_SITE, SensorReading

_GRAVITY = np.array([0.0, 0.0, -GRAVITY_MPS2])
_SHAPES = {"gyro": (3,), "accel": (3,), "q": (12,), "dq": (12,), "tau_est": (12,), "foot_force": (4,)}


@dataclass(frozen=True)
class EstimatorConfig:
    attitude: AttitudeConfig = field(default_factory=AttitudeConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    use_imu_quat: bool = True          # take the reading's imu_quat as the attitude when it has one
    accel_lin_tau_s: float = 0.05      # low-pass of the base acceleration removed from the accelerometer
    max_dt_s: float = 0.05             # a longer gap between readings is an error
    # standing still for the gyro bias (MahonyAttitude.still): every foot in contact for still_s and
    # every joint slower than still_dq_rps (encoder rate noise 0.02 rad/s)
    still_s: float = 0.2
    still_dq_rps: float = 0.1


def check_reading(reading: SensorReading) -> None:
    """Raise :class:`RobotError` unless every field has its shape and is finite."""
    if not isinstance(reading, SensorReading):
        raise RobotError(f"expected a SensorReading, got {type(reading).__name__}")
    for name, shape in _SHAPES.items():
        value = getattr(reading, name)
        if np.shape(value) != shape:
            raise RobotError(f"SensorReading.{name} must have shape {shape}, got {np.shape(value)}")
    parts = [getattr(reading, n) for n in _SHAPES]
    if reading.imu_quat is not None:
        if np.shape(reading.imu_quat) != (4,):
            raise RobotError(f"SensorReading.imu_quat must have shape (4,) or be None, got {np.shape(reading.imu_quat)}")
        parts.append(reading.imu_quat)
    try:
        finite = np.isfinite(reading.time_s) and np.isfinite(np.concatenate(parts)).all()
    except TypeError:
        raise RobotError("SensorReading fields must be numbers") from None
    if not finite:
        bad = [n for n in ("time_s", *_SHAPES) if not np.all(np.isfinite(getattr(reading, n)))]
        raise RobotError(f"SensorReading has non-finite values in {', '.join(bad) or 'imu_quat'}")


class StateEstimator:
    """IMU + leg-kinematics state estimator (see the module docstring). ``model``: the robot's own
    model (default: the project's Go2)."""

    def __init__(self, config: EstimatorConfig = EstimatorConfig(), model=None):
        self.cfg = config
        self.kin = BodyKinematics(model)
        self.attitude = MahonyAttitude(config.attitude)
        self.odometry = LegOdometry(config.odometry)
        self._imu_offset = self.kin.model.site(IMU_SITE).pos[None].copy()   # IMU position, base frame
        self._time_s: float | None = None

    def reset(self, readings: SensorReading | Sequence[SensorReading], base_pos: np.ndarray,
              yaw_rad: float) -> RobotState:
        """Start the odometry frame with the base at ``base_pos`` (3,) and heading ``yaw_rad``.

        ``readings``: one reading, or the readings of a stand-still period (the robot on its feet, not
        moving); their mean accelerometer gives roll and pitch (level when it is not within 30 % of g,
        a robot just released and falling onto its feet), their mean gyro the gyro bias (with a single
        reading the bias starts at zero). Returns the state at the last reading."""
        readings = [readings] if isinstance(readings, SensorReading) else list(readings)
        if not readings:
            raise RobotError("StateEstimator.reset needs at least one sensor reading")
        for r in readings:
            check_reading(r)
        pos = np.asarray(base_pos, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)) or not np.isfinite(yaw_rad):
            raise RobotError(f"reset needs a finite base_pos (3,) and yaw, got {base_pos!r}, {yaw_rad!r}")
        last = readings[-1]
        accel = np.mean([r.accel for r in readings], axis=0)
        bias = np.mean([r.gyro for r in readings], axis=0) if len(readings) > 1 else np.zeros(3)
        # roll and pitch from gravity, unless the robot is not resting (just released: free fall)
        resting = abs(np.linalg.norm(accel) - GRAVITY_MPS2) < 0.3 * GRAVITY_MPS2
        quat = tilt_quat((accel if resting else np.array([0.0, 0.0, 1.0]))[None], np.array([float(yaw_rad)]))
        self._quat_offset = None
        if last.imu_quat is not None and self.cfg.use_imu_quat:
            # odometry attitude = turn about z · imu_quat, the turn making the yaw yaw_rad at reset
            imu = np.asarray(last.imu_quat, dtype=float)[None]
            q_yaw = tilt_quat(np.array([[0.0, 0.0, 1.0]]), np.array([float(yaw_rad)]))
            imu_yaw = tilt_quat(np.array([[0.0, 0.0, 1.0]]), np.array([_yaw(imu[0])]))
            self._quat_offset = quat_mul(q_yaw, imu_yaw * [1, -1, -1, -1])
            quat = quat_mul(self._quat_offset, imu)
        self.attitude.reset(quat, bias[None])
        return self._start_odometry(last, last.gyro - bias, pos)

    def reanchor(self, reading: SensorReading, feet_z: float) -> RobotState:
        """Restart the leg odometry at rest where the robot stands now: the horizontal position, the
        attitude and the gyro bias stay, the base height is set so that the feet's mean height is
        ``feet_z`` (odometry frame). For a robot back on its feet after a fall, whose odometry ran
        without trustworthy contacts while it rolled (its height estimate was off by 0.6 m in the
        example task after a righting roll); see ``RobotSenses``."""
        if self._time_s is None:
            raise RobotError("StateEstimator.reanchor before reset: call reset with the start pose first")
        check_reading(reading)
        if not np.isfinite(feet_z):
            raise RobotError(f"reanchor needs a finite feet height, got {feet_z!r}")
        rate = np.asarray(reading.gyro, dtype=float) - self.attitude.bias[0]
        return self._start_odometry(reading, rate, self.odometry.base_pos[0].copy(), feet_z)

    def _start_odometry(self, reading: SensorReading, rate: np.ndarray, pos: np.ndarray,
                        feet_z: float | None = None) -> RobotState:
        """Start the leg odometry at rest with the base at ``pos`` (with ``feet_z``: its height set so
        that the feet's mean height is that), at the current attitude; the state at ``reading``."""
        foot_rel, foot_vel, _, jac, joint_bias = self.kin.compute(self.attitude.quat[0], rate, reading.q,
                                                                  reading.dq)
        if feet_z is not None:
            pos[2] = float(feet_z) - float(np.mean(foot_rel[:, 2]))
        self.odometry.reset(pos[None], foot_rel[None])
        self._accel_lin = np.zeros((1, 3))
        self._prev_vel = np.zeros((1, 3))
        self._time_s = float(reading.time_s)
        self.odometry.contacts(np.asarray(reading.foot_force, dtype=float)[None], 0.0)
        return self._state(reading, rate, foot_rel, foot_vel, jac, joint_bias)

    def update(self, reading: SensorReading) -> RobotState:
        """Fold in one reading (the next physics step) and return the estimated state."""
        if self._time_s is None:
            raise RobotError("StateEstimator.update before reset: call reset with the start pose first")
        check_reading(reading)
        dt = float(reading.time_s) - self._time_s
        if not 0.0 < dt <= self.cfg.max_dt_s:
            raise RobotError(f"sensor readings must come forward in time by at most {self.cfg.max_dt_s} s; "
                             f"got dt = {dt} s (time {reading.time_s} after {self._time_s})")
        self._time_s = float(reading.time_s)
        odo = self.odometry
        contact = odo.contacts(np.asarray(reading.foot_force, dtype=float)[None], dt)
        # attitude: the base's own acceleration (from the odometry) comes off the accelerometer
        alpha = dt / (self.cfg.accel_lin_tau_s + dt)
        v = odo.base_vel.copy()
        self._accel_lin += alpha * ((v - self._prev_vel) / dt - self._accel_lin)
        self._prev_vel = v
        gyro, accel = np.asarray(reading.gyro, dtype=float)[None], np.asarray(reading.accel, dtype=float)[None]
        still = np.all(odo.stance_s >= self.cfg.still_s, axis=1) & \
            np.all(np.abs(np.asarray(reading.dq, dtype=float)) < self.cfg.still_dq_rps)
        self.attitude.still(gyro, still, dt)
        if self._quat_offset is not None and reading.imu_quat is not None:
            self.attitude.set_quat(quat_mul(self._quat_offset, np.asarray(reading.imu_quat, dtype=float)[None]))
            rate = gyro - self.attitude.bias
        else:
            rate = self.attitude.update(gyro, accel, dt, self._accel_lin if contact.any() else None)
        # accelerometer at the IMU site → base origin: remove the centripetal ω × (ω × r) (body frame)
        acc_body = accel - cross(rate, cross(rate, self._imu_offset))
        acc_world = (self.attitude.rot @ acc_body[:, :, None])[:, :, 0] + _GRAVITY
        w = rate[0]
        foot_rel, foot_vel, sole_vel, jac, bias = self.kin.compute(self.attitude.quat[0], w, reading.q, reading.dq)
        odo.step(acc_world, foot_rel[None], -sole_vel[None], (foot_vel - sole_vel)[None], dt)
        return self._state(reading, w, foot_rel, foot_vel, jac, bias)

    def _state(self, reading: SensorReading, rate: np.ndarray, foot_rel: np.ndarray, foot_vel: np.ndarray,
               jac: np.ndarray, bias: np.ndarray) -> RobotState:
        """The RobotState of the filters' current estimate (feet: base + kinematics relative to it)."""
        p, v = self.odometry.base_pos[0], self.odometry.base_vel[0]
        force = np.where(self.odometry.contact[0], np.asarray(reading.foot_force, dtype=float), 0.0)
        foot_force = np.zeros((4, 3))
        foot_force[:, 2] = force
        return RobotState(
            time_s=float(reading.time_s), base_pos=p.copy(), base_quat=self.attitude.quat[0].copy(),
            base_rot=self.attitude.rot[0].copy(), base_lin_vel=v.copy(), base_ang_vel=rate.copy(),
            q=np.array(reading.q, dtype=float), dq=np.array(reading.dq, dtype=float),
            foot_pos=p + foot_rel, foot_vel=v + foot_vel, foot_force=foot_force, foot_jac=jac,
            joint_bias=bias)


def _yaw(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
