"""Swing-foot trajectories and Raibert-style foot placement.

Swing of duration T from lift-off p₀ to touch-down p_f, progress s = t/T ∈ [0, 1]:

    p_xy(s) = p₀ + (p_f − p₀) b(s),                 b(s) = 3s² − 2s³
    p_z(s)  = z₀ + (z_f − z₀) b(s) + h_f · 16 s²(1 − s)²

so the apex above the lift-off/touch-down height is the swing height h_f, with zero vertical speed
at both ends. Foot placement (in the world frame, heading-aligned):

    p_f = p_hip(t_td) + v_cmd T_stance / 2 + k_v (v − v_cmd) + ½ √(h/g) (v × ω_cmd)
"""

from __future__ import annotations

import numpy as np

GRAVITY = 9.81


def swing_reference(p0: np.ndarray, pf: np.ndarray, s: float, duration_s: float,
                    height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Desired position and velocity of a swing foot at progress ``s``."""
    s = min(max(float(s), 0.0), 1.0)
    b, db = 3 * s ** 2 - 2 * s ** 3, 6 * s - 6 * s ** 2
    bump, dbump = 16 * s ** 2 * (1 - s) ** 2, 32 * s * (1 - s) * (1 - 2 * s)
    delta = pf - p0
    pos = p0 + delta * b
    pos[2] += height_m * bump
    vel = delta * db / duration_s
    vel[2] += height_m * dbump / duration_s
    return pos, vel


def raibert_foothold(hip_td_xy: np.ndarray, v_xy: np.ndarray, v_cmd_xy: np.ndarray, wz_cmd: float,
                     stance_s: float, height_m: float, k_v: float = 0.08) -> np.ndarray:
    """Touch-down point(s) (..., 2) in the world frame for hip(s) expected at ``hip_td_xy`` at touch-down."""
    centrifugal = 0.5 * np.sqrt(height_m / GRAVITY) * np.array([v_xy[1] * wz_cmd, -v_xy[0] * wz_cmd])
    return hip_td_xy + v_cmd_xy * stance_s / 2 + k_v * (v_xy - v_cmd_xy) + centrifugal
