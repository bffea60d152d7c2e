"""Attitude from the IMU: a Mahony complementary filter on SO(3), batched over a leading axis N.

Quaternions are (w, x, y, z), base to world; arrays carry a leading batch axis N (N = 1: one robot).

Per step of dt seconds, with gyro ω (rad/s, body), specific force a (m/s², body) and bias estimate b:

    v̂ = Rᵀ ẑ                      (where the estimate puts "up" in the body frame)
    v  = (a − a_lin,body) / |…|    (where the accelerometer puts it; a_lin the base's own acceleration,
                                    world, from the leg odometry, when the caller gives it)
    e  = v × v̂ · w                 (w = 1 while | |a| − g | < accel_gate_mps2, else 0)
    ω' = ω − b + k_p e,   b ← b − k_i e dt,   q ← q ⊗ exp(ω' dt / 2)

Roll and pitch converge to gravity with time constant 1/k_p; yaw only integrates the gyro (it is not
observable from gravity), so a gyro z bias that the stand-still calibration (``StateEstimator.reset``
with several readings) did not remove drifts the yaw at that rate. The integral term estimates the
bias about the two horizontal axes only, slowly (time constant 2/k_p = 20 s): the state estimator
starts with the bias of its stand-still readings, zero after a single reading as ``RobotSenses``
gives, and a residual b tilts the estimate by b/k_p (a 5e-3 rad/s bias: 0.05 rad). So whenever the
robot stands still (:meth:`MahonyAttitude.still`: all feet down, joints still) the gyro reads its bias
and b follows it on all three axes: in the example task's run (seed 0) the tilt error while walking
fell from 0.028-0.029 rad RMS to 0.005 rad with the bias known.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.robot.sensors import GRAVITY_MPS2


@dataclass(frozen=True)
class AttitudeConfig:
    # 1/s: tilt correction rate (time constant 10 s). Faster corrections (0.5, 2) let the trot's
    # accelerations tilt the estimate: with kp 0.5 the closed loop lost 10 points of r_vxy on flat ground
    kp: float = 0.1
    ki: float = 0.0025              # 1/s²: bias learning rate (kp²/4: critically damped)
    accel_gate_mps2: float = 3.0    # no correction while | |a| − g | exceeds this (hard landings)
    # standing still (the caller says when), the gyro reads its bias: b follows it with this time
    # constant on all three axes, while no axis reads more than still_rate_rps above it
    still_bias_tau_s: float = 1.0
    still_rate_rps: float = 0.05

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "accel_gate_mps2", "still_bias_tau_s", "still_rate_rps"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise ConfigError(f"AttitudeConfig.{name} must be finite and >= 0, got {v!r}")


def _product_tensors() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Constant tensors that turn the products below into one einsum each: the Hamilton product
    (a ⊗ b)_i = Σ_jk H_ijk a_j b_k, the rotation matrix R_ab = Σ_jk M_abjk q_j q_k of a unit
    quaternion, and the cross product (a × b)_i = Σ_jk ε_ijk a_j b_k."""
    H = np.zeros((4, 4, 4))
    table = [(0, 0, 0, 1), (0, 1, 1, -1), (0, 2, 2, -1), (0, 3, 3, -1), (1, 0, 1, 1), (1, 1, 0, 1),
             (1, 2, 3, 1), (1, 3, 2, -1), (2, 0, 2, 1), (2, 1, 3, -1), (2, 2, 0, 1), (2, 3, 1, 1),
             (3, 0, 3, 1), (3, 1, 2, 1), (3, 2, 1, -1), (3, 3, 0, 1)]
    for i, j, k, sign in table:
        H[i, j, k] = sign
    eps = np.zeros((3, 3, 3))
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        eps[i, j, k], eps[i, k, j] = 1.0, -1.0
    # R = (w² − |v|²) I + 2 v vᵀ + 2 w [v]×, with q = (w, v)
    M = np.zeros((3, 3, 4, 4))
    for a in range(3):
        M[a, a, 0, 0] = 1.0
        for b in range(3):
            M[a, a, 1 + b, 1 + b] -= 1.0
            M[a, b, 1 + a, 1 + b] += 2.0
            for c in range(3):
                M[a, b, 0, 1 + c] += 2.0 * eps[a, c, b]
    return H, M, eps


_H, _M, _EPS = _product_tensors()


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """(N, 4) unit quaternions (w, x, y, z) to (N, 3, 3) rotation matrices."""
    return np.einsum("abjk,nj,nk->nab", _M, q, q)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b of (N, 4) quaternions."""
    return np.einsum("ijk,nj,nk->ni", _H, a, b)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of (N, 3) vectors."""
    return np.einsum("ijk,nj,nk->ni", _EPS, a, b)


def quat_exp(rotvec: np.ndarray) -> np.ndarray:
    """(N, 3) rotation vectors (axis · angle, rad) to (N, 4) quaternions."""
    angle = np.sqrt(np.sum(rotvec * rotvec, axis=-1, keepdims=True))
    half = 0.5 * angle
    # sin(θ/2)/θ, with its limit 1/2 at θ = 0
    s = np.where(angle > 1e-9, np.sin(half) / np.maximum(angle, 1e-12), 0.5)
    return np.concatenate([np.cos(half), s * rotvec], -1)


def tilt_quat(up_body: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """(N, 4) attitude whose body frame sees world "up" along ``up_body`` (N, 3) and has heading
    ``yaw`` (N,) rad (ZYX): the smallest rotation taking up_body to ẑ, then a turn about ẑ."""
    u = up_body / np.linalg.norm(up_body, axis=-1, keepdims=True)
    # R (body to world) with Rᵀ ẑ = u: a rotation that takes u to ẑ, about u × ẑ
    axis = np.cross(u, [0.0, 0.0, 1.0])
    angle = np.arctan2(np.linalg.norm(axis, axis=-1), u[:, 2])
    norm = np.maximum(np.linalg.norm(axis, axis=-1, keepdims=True), 1e-12)
    tilt = quat_exp(axis / norm * angle[:, None])
    R = quat_to_rot(tilt)
    turn = yaw - np.arctan2(R[:, 1, 0], R[:, 0, 0])      # premultiplying by Rz(α) adds α to the yaw
    return quat_mul(np.stack([np.cos(turn / 2), 0 * turn, 0 * turn, np.sin(turn / 2)], -1), tilt)


class MahonyAttitude:
    """Attitude and gyro bias of N robots (see the module docstring for the maths)."""

    def __init__(self, config: AttitudeConfig = AttitudeConfig()):
        self.cfg = config
        self.quat = np.array([[1.0, 0.0, 0.0, 0.0]])
        self.bias = np.zeros((1, 3))
        self.rot = quat_to_rot(self.quat)

    def reset(self, quat: np.ndarray, gyro_bias: np.ndarray) -> None:
        self.quat = np.array(quat, dtype=float).reshape(-1, 4)
        self.bias = np.array(gyro_bias, dtype=float).reshape(-1, 3)
        self.rot = quat_to_rot(self.quat)

    def update(self, gyro: np.ndarray, accel: np.ndarray, dt_s: float,
               accel_lin_world: np.ndarray | None = None) -> np.ndarray:
        """Advance by one step; return the bias-corrected body rate ω − b (N, 3). ``accel_lin_world``
        (N, 3): the base's own acceleration, removed from the accelerometer's gravity reading."""
        cfg = self.cfg
        R = self.rot
        up_est = R[:, 2, :]                                  # Rᵀ ẑ
        a = accel if accel_lin_world is None else accel - (accel_lin_world[:, None, :] @ R)[:, 0]
        norm = np.sqrt(np.sum(a * a, axis=-1, keepdims=True))
        gate = np.abs(np.sqrt(np.sum(accel * accel, axis=-1, keepdims=True)) - GRAVITY_MPS2) < cfg.accel_gate_mps2
        err = cross(a / np.maximum(norm, 1e-9), up_est) * gate
        rate = gyro - self.bias
        self.bias = self.bias - cfg.ki * dt_s * err
        q = quat_mul(self.quat, quat_exp((rate + cfg.kp * err) * dt_s))
        self.quat = q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))
        self.rot = quat_to_rot(self.quat)
        return rate

    def still(self, gyro: np.ndarray, still: np.ndarray, dt_s: float) -> None:
        """Zero-rate update: where ``still`` (N,) bool (the caller saw the robot standing still) and the
        gyro (N, 3) reads within ``still_rate_rps`` of the bias, the bias follows the gyro (low-pass)."""
        d = gyro - self.bias
        use = still & np.all(np.abs(d) < self.cfg.still_rate_rps, axis=-1)
        self.bias = self.bias + (dt_s / (self.cfg.still_bias_tau_s + dt_s)) * d * use[:, None]

    def set_quat(self, quat: np.ndarray) -> None:
        """Take an attitude from elsewhere (the robot's own ``imu_quat``)."""
        self.quat = np.asarray(quat, dtype=float).reshape(-1, 4)
        self.rot = quat_to_rot(self.quat)
