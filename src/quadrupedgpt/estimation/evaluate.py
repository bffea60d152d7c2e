"""How far an estimate drifts from the truth: velocity, height, horizontal position, yaw, tilt, contact.

The odometry frame starts at the true start pose, so estimate and truth are compared as they are.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.state import EstimatorConfig, StateEstimator
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.sensors import SensorReading


@dataclass(frozen=True)
class DriftReport:
    """Errors of an estimated run against the truth (SI units; "per minute" = final error / duration)."""

    duration_s: float
    vel_rmse_mps: float          # 3D base velocity, world frame
    vel_xy_rmse_mps: float
    vel_z_rmse_mps: float
    height_err_final_m: float    # estimate − truth, base z
    height_err_max_m: float      # largest |estimate − truth|
    xy_drift_final_m: float      # horizontal distance between estimate and truth at the end
    xy_drift_per_min_m: float
    yaw_drift_final_rad: float   # estimate − truth, wrapped to (−π, π]
    yaw_drift_per_min_rad: float
    tilt_rmse_rad: float         # angle between the estimated and the true "up" in the body frame
    contact_agreement: float     # fraction of foot samples whose contact equals the truth (> 1 N)

    def summary(self) -> dict[str, float]:
        return {k: round(v, 4) for k, v in asdict(self).items()}


def compare(estimates: Sequence[RobotState], truths: Sequence[RobotState]) -> DriftReport:
    """The :class:`DriftReport` of paired estimated and true states (same times)."""
    if len(estimates) != len(truths) or not estimates:
        raise ConfigError(f"compare needs equally many estimates and truths (> 0); got {len(estimates)} "
                          f"and {len(truths)}")
    e_p = np.array([s.base_pos for s in estimates])
    t_p = np.array([s.base_pos for s in truths])
    dv = np.array([s.base_lin_vel for s in estimates]) - np.array([s.base_lin_vel for s in truths])
    dyaw = np.array([s.rpy[2] for s in estimates]) - np.array([s.rpy[2] for s in truths])
    dyaw = (dyaw + np.pi) % (2 * np.pi) - np.pi
    up_e = np.array([s.base_rot[2] for s in estimates])
    up_t = np.array([s.base_rot[2] for s in truths])
    tilt = np.arccos(np.clip(np.sum(up_e * up_t, axis=1), -1.0, 1.0))
    contact = np.mean([np.mean(e.foot_contact == t.foot_contact) for e, t in zip(estimates, truths)])
    duration = max(truths[-1].time_s - truths[0].time_s, 1e-9)
    xy = float(np.linalg.norm(e_p[-1, :2] - t_p[-1, :2]))
    dz = e_p[:, 2] - t_p[:, 2]
    rms = lambda a: float(np.sqrt(np.mean(np.sum(a ** 2, axis=-1))))
    return DriftReport(
        duration_s=float(duration), vel_rmse_mps=rms(dv), vel_xy_rmse_mps=rms(dv[:, :2]),
        vel_z_rmse_mps=rms(dv[:, 2:]), height_err_final_m=float(dz[-1]),
        height_err_max_m=float(np.max(np.abs(dz))), xy_drift_final_m=xy, xy_drift_per_min_m=xy * 60 / duration,
        yaw_drift_final_rad=float(dyaw[-1]), yaw_drift_per_min_rad=float(dyaw[-1] * 60 / duration),
        tilt_rmse_rad=float(np.sqrt(np.mean(tilt ** 2))), contact_agreement=float(contact))


def evaluate_run(pairs: Sequence[tuple[SensorReading, RobotState]], still_steps: int = 1,
                 config: EstimatorConfig | None = None) -> DriftReport:
    """Run a fresh estimator over recorded (reading, true state) pairs of one physics step each and
    report its drift. The first ``still_steps`` readings (the robot standing still) reset it at the true
    pose of the last of them; the report covers the pairs after."""
    if not 1 <= still_steps < len(pairs):
        raise ConfigError(f"still_steps must be in [1, {len(pairs) - 1}] for {len(pairs)} pairs, got {still_steps}")
    est = StateEstimator(config or EstimatorConfig())
    start = pairs[still_steps - 1][1]
    est.reset([r for r, _ in pairs[:still_steps]], start.base_pos, float(start.rpy[2]))
    estimates = [est.update(r) for r, _ in pairs[still_steps:]]
    return compare(estimates, [t for _, t in pairs[still_steps:]])
