"""The paper's four evaluation metrics, each per step in [0, 1] (PAPER_FACTS "Evaluation").

    r_vxy = exp(−|v_xy − v_xy^cmd|² / σ_vxy)                      σ_vxy = 0.25
    r_wz  = exp(−(ω_z − ω_z^cmd)² / σ_wz)                         σ_wz  = 0.25
    r_cf  = Σ_f (1 − C_f) exp(−|F_f|² / σ_cf) / Σ_f (1 − C_f)     σ_cf  = 100 N²
    r_cv  = Σ_f C_f exp(−|v_f,xy|² / σ_cv) / Σ_f C_f              σ_cv  = 10 (m/s)²

v_xy and ω_z are base-frame (yaw-aligned) velocities; C_f is the smoothed desired contact of foot f;
F_f its contact force, v_f,xy its planar velocity. A term whose weights sum to zero (no foot meant to
swing, or none meant to stand) counts as perfect (1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SIGMA_VXY = 0.25
SIGMA_WZ = 0.25
SIGMA_CF = 100.0
SIGMA_CV = 10.0
METRICS = ("r_vxy", "r_wz", "r_cf", "r_cv")


@dataclass(frozen=True)
class StepMetrics:
    r_vxy: float
    r_wz: float
    r_cf: float
    r_cv: float

    def as_tuple(self) -> tuple[float, float, float, float]:
        return self.r_vxy, self.r_wz, self.r_cf, self.r_cv


def _weighted(weights: np.ndarray, values: np.ndarray) -> float:
    total = float(weights.sum())
    return 1.0 if total < 1e-9 else float((weights * values).sum() / total)


def step_metrics(v_xy_body: np.ndarray, wz: float, cmd: np.ndarray, desired_contact: np.ndarray,
                 foot_force: np.ndarray, foot_vel: np.ndarray) -> StepMetrics:
    """Metrics of one control step. ``cmd`` = (v_x, v_y, ω_z); ``desired_contact`` (4,);
    ``foot_force`` and ``foot_vel`` (4, 3) in the world frame."""
    v_err = np.sum((np.asarray(v_xy_body)[:2] - cmd[:2]) ** 2)
    r_vxy = float(np.exp(-v_err / SIGMA_VXY))
    r_wz = float(np.exp(-(wz - cmd[2]) ** 2 / SIGMA_WZ))
    c = np.clip(np.asarray(desired_contact, dtype=float), 0.0, 1.0)
    r_cf = _weighted(1 - c, np.exp(-np.sum(foot_force ** 2, axis=1) / SIGMA_CF))
    r_cv = _weighted(c, np.exp(-np.sum(foot_vel[:, :2] ** 2, axis=1) / SIGMA_CV))
    return StepMetrics(r_vxy, r_wz, r_cf, r_cv)
