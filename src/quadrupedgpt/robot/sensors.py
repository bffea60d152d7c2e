"""What a Go2 senses: an IMU, 12 joint encoders and 4 foot-force sensors, and their simulation.

:class:`SensorReading` is the robot's whole proprioception at one instant, the input of the state
estimator (:mod:`quadrupedgpt.estimation.state`) on the simulated and on a real robot alike.
:func:`add_imu_sensors` puts a gyro and an accelerometer at the base's ``imu`` site of every model the
project builds; :class:`SimSensors` reads them, with the noise of :class:`SensorNoise`, each physics step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from quadrupedgpt.errors import ConfigError

if TYPE_CHECKING:
    from quadrupedgpt.robot.sim import SimGo2

GYRO_SENSOR, ACCEL_SENSOR, IMU_SITE = "imu_gyro", "imu_acc", "imu"
GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class SensorReading:
    """One sample of the Go2's proprioception (SI units; joints and feet in the project's order).

    Field by field, what a Go2's low-level state (``unitree_go.msg.dds_.LowState_``) gives:

    * ``time_s``: time of the sample (s); LowState ``tick`` (ms) / 1000.
    * ``gyro`` (3,): angular velocity of the base in the IMU (= base) frame, rad/s;
      ``imu_state.gyroscope``.
    * ``accel`` (3,): specific force in the base frame, m/s², a − g: (0, 0, +9.81) standing level;
      ``imu_state.accelerometer``.
    * ``imu_quat`` (4,) or None: the robot's own attitude estimate (w, x, y, z), base to world;
      ``imu_state.quaternion`` (also w, x, y, z). None when not available (simulation by default).
    * ``q``, ``dq``, ``tau_est`` (12,): joint angle (rad), velocity (rad/s), estimated torque (N m) in
      FL, FR, RL, RR x (hip, thigh, calf); ``motor_state[i].q``, ``.dq``, ``.tau_est``. LowState's motor
      order is FR, FL, RR, RL (indices 0-2 FR, 3-5 FL, 6-8 RR, 9-11 RL): a real-robot adapter swaps
      each pair of legs once when it builds a reading.
    * ``foot_force`` (4,): one scalar contact force per foot (N), FL, FR, RL, RR; LowState
      ``foot_force`` (int16 in sensor units, order FR, FL, RR, RL; a real adapter scales it to N).
    """

    time_s: float
    gyro: np.ndarray
    accel: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau_est: np.ndarray
    foot_force: np.ndarray
    imu_quat: np.ndarray | None = None


@dataclass(frozen=True)
class SensorNoise:
    """Sensor errors of a Go2-class robot (a consumer MEMS IMU such as the BMI088, geared motors with
    magnetic encoders, strain-gauge foot sensors). Each physics step of ``dt`` seconds:

    gyro = ω + b_g + n, n ~ N(0, gyro_noise_density² / dt); b_g drawn N(0, gyro_bias_rps²) per episode
    and walking by N(0, gyro_bias_walk² dt) each step. The accelerometer likewise (``accel_*``).
    q = round((q_true + N(0, encoder_noise_rad²)) / encoder_quantum_rad) · quantum; dq + N(0, dq_noise²);
    tau_est + N(0, tau_noise²); foot force = |F| + offset + N(0, foot_force_noise_n²), the offset drawn
    N(0, foot_force_offset_n²) per foot and episode. ``imu_quat_noise_rad``: white noise (per axis, a
    small rotation) of the simulated onboard attitude, when SimSensors makes one; its yaw also drifts
    with the integrated gyro z bias, as an IMU-only attitude filter's does.

    Defaults: BMI088 data sheet noise (gyro 0.014 °/s/√Hz, accelerometer 175 µg/√Hz) doubled for a
    walking robot's vibration; turn-on biases of a board calibrated at boot (0.3 °/s, 0.05 m/s²);
    a 16-bit encoder on the output shaft; Go2 foot sensors that read within ~5 N.
    """

    gyro_noise_density: float = 5e-4      # rad/s/√Hz: σ = 7.1e-3 rad/s per 5 ms sample
    gyro_bias_rps: float = 5e-3           # rad/s, per axis and episode
    gyro_bias_walk: float = 2e-5          # rad/s/√s
    accel_noise_density: float = 3.5e-3   # m/s²/√Hz: σ = 0.05 m/s² per sample
    accel_bias_mps2: float = 0.05         # m/s², per axis and episode
    accel_bias_walk: float = 1e-4         # m/s²/√s
    encoder_noise_rad: float = 5e-5
    encoder_quantum_rad: float = 2 * np.pi / 65536
    dq_noise_rps: float = 0.02
    tau_noise_nm: float = 0.1
    foot_force_noise_n: float = 3.0
    foot_force_offset_n: float = 3.0
    imu_quat_noise_rad: float = 2e-3

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
                raise ConfigError(f"SensorNoise.{f.name} must be a finite number >= 0, got {v!r}")

    def scaled(self, factor: float) -> SensorNoise:
        """Every noise and bias multiplied by ``factor`` (>= 0; the encoders' quantum stays)."""
        if not factor >= 0:
            raise ConfigError(f"a sensor noise factor must be >= 0, got {factor}")
        return dataclasses.replace(self, **{f.name: getattr(self, f.name) * factor for f in fields(self)
                                            if f.name != "encoder_quantum_rad"})

    @classmethod
    def none(cls) -> SensorNoise:
        """No noise, no bias, no quantisation: the sensors read the simulator exactly."""
        return cls(**{f.name: 0.0 for f in fields(cls)})


def add_imu_sensors(spec: mujoco.MjSpec) -> None:
    """Add a gyro (``imu_gyro``) and an accelerometer (``imu_acc``) at the site ``imu`` of ``spec``
    unless it has them. MuJoCo's accelerometer reads the specific force (+9.81 m/s² up at rest)."""
    if IMU_SITE not in {s.name for s in spec.sites}:
        raise ConfigError(f"the robot model has no site {IMU_SITE!r} for its IMU")
    have = {s.name for s in spec.sensors}
    for name, kind in ((GYRO_SENSOR, mujoco.mjtSensor.mjSENS_GYRO),
                       (ACCEL_SENSOR, mujoco.mjtSensor.mjSENS_ACCELEROMETER)):
        if name not in have:
            spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)


class SimSensors:
    """Reads a :class:`SensorReading` from a :class:`~quadrupedgpt.robot.sim.SimGo2`, once per physics
    step (each :meth:`read` advances the bias random walks by one ``control_dt_s``).

    Timing: the IMU values are those MuJoCo computed in the last step's forward pass, at the start of
    that step (t − dt, like the foot contacts ``SimGo2.state()`` reports); the accelerometer therefore
    reads the acceleration that carried the base over the step. Encoders read the joints at t.
    ``imu_quat=True`` adds a simulated onboard attitude (the site's orientation, with the noise and yaw
    drift of :class:`SensorNoise`). Deterministic for a given ``rng`` state.
    """

    def __init__(self, sim: SimGo2, noise: SensorNoise = SensorNoise(),
                 rng: np.random.Generator | None = None, imu_quat: bool = False):
        m = sim.model
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n) for n in (GYRO_SENSOR, ACCEL_SENSOR)]
        if min(ids) < 0:
            raise ConfigError("the model has no IMU sensors; build it with robot.sim.build_model")
        self._gyro_adr, self._acc_adr = (int(m.sensor_adr[i]) for i in ids)
        self._site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, IMU_SITE)
        self.sim, self.noise, self.imu_quat = sim, noise, imu_quat
        self.rng = np.random.default_rng(0) if rng is None else rng
        self.dt_s = sim.control_dt_s
        self.gyro_bias = self.rng.normal(0.0, noise.gyro_bias_rps, 3)
        self.accel_bias = self.rng.normal(0.0, noise.accel_bias_mps2, 3)
        self.foot_offset = self.rng.normal(0.0, noise.foot_force_offset_n, 4)
        self._yaw_drift = 0.0

    def read(self) -> SensorReading:
        n, d, dt, rng = self.noise, self.sim.data, self.dt_s, self.rng
        sqdt = np.sqrt(dt)
        self.gyro_bias = self.gyro_bias + rng.normal(0.0, n.gyro_bias_walk * sqdt, 3)
        self.accel_bias = self.accel_bias + rng.normal(0.0, n.accel_bias_walk * sqdt, 3)
        gyro = d.sensordata[self._gyro_adr:self._gyro_adr + 3] + self.gyro_bias \
            + rng.normal(0.0, n.gyro_noise_density / sqdt, 3)
        accel = d.sensordata[self._acc_adr:self._acc_adr + 3] + self.accel_bias \
            + rng.normal(0.0, n.accel_noise_density / sqdt, 3)
        q = d.qpos[self.sim._qadr] + rng.normal(0.0, n.encoder_noise_rad, 12)
        if n.encoder_quantum_rad > 0:
            q = np.round(q / n.encoder_quantum_rad) * n.encoder_quantum_rad
        dq = d.qvel[self.sim._dadr] + rng.normal(0.0, n.dq_noise_rps, 12)
        tau = d.qfrc_actuator[self.sim._dadr] + rng.normal(0.0, n.tau_noise_nm, 12)
        force = np.linalg.norm(self.sim.foot_forces(), axis=1) + self.foot_offset \
            + rng.normal(0.0, n.foot_force_noise_n, 4)
        quat = self._attitude(rng) if self.imu_quat else None
        return SensorReading(float(d.time), gyro, accel, q, dq, tau, force, quat)

    def _attitude(self, rng: np.random.Generator) -> np.ndarray:
        """The site's orientation turned by white noise and by the yaw the gyro z bias has drifted."""
        self._yaw_drift += float(self.gyro_bias[2]) * self.dt_s
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.sim.data.site_xmat[self._site])
        err = rng.normal(0.0, self.noise.imu_quat_noise_rad, 3) + [0.0, 0.0, self._yaw_drift]
        dq = np.empty(4)
        mujoco.mju_axisAngle2Quat(dq, err / max(np.linalg.norm(err), 1e-12), float(np.linalg.norm(err)))
        out = np.empty(4)
        mujoco.mju_mulQuat(out, dq, quat)      # a world-frame error rotation
        return out
