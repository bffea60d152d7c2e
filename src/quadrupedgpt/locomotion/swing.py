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


def clearance_profile(height_fn, p0: np.ndarray, pf: np.ndarray, n: int = 13,
                      foot_radius_m: float = 0.022, margin_m: float = 0.03) -> tuple[np.ndarray, np.ndarray]:
    """Lowest safe foot-centre heights along the straight xy path p₀→p_f of a swing.

    ``height_fn(x, y)`` is the elevation map. Returns ``(u, z_min)``: path fractions u ∈ [0, 1] and,
    at each, the highest ground within a foot radius + margin of that point (along the path) plus the
    foot radius and the margin, so that a foot above ``z_min`` clears step edges and slope crests.
    """
    u = np.linspace(0.0, 1.0, n)
    xy = p0[None, :2] + u[:, None] * (pf[:2] - p0[:2])[None, :]
    ground = np.asarray(height_fn(xy[:, 0], xy[:, 1]), dtype=float).reshape(n)
    length = float(np.linalg.norm(pf[:2] - p0[:2]))
    reach = int(np.ceil((foot_radius_m + margin_m) / max(length / (n - 1), 1e-6)))
    reach = min(max(reach, 1), n - 1)
    padded = np.concatenate([np.full(reach, ground[0]), ground, np.full(reach, ground[-1])])
    dilated = np.max(np.lib.stride_tricks.sliding_window_view(padded, 2 * reach + 1), axis=1)
    return u, dilated + foot_radius_m + margin_m


def swing_reference_clear(p0: np.ndarray, pf: np.ndarray, s: float, duration_s: float, height_m: float,
                          profile: tuple[np.ndarray, np.ndarray] | None,
                          release: float = 0.85) -> tuple[np.ndarray, np.ndarray]:
    """:func:`swing_reference`, lifted wherever it would pass below the clearance ``profile``.

    The lift is in full force up to progress ``release`` and fades out linearly to touch-down, so the
    foot still lands at p_f. The vertical speed is the derivative of the lifted height.
    """
    pos, vel = swing_reference(p0, pf, s, duration_s, height_m)
    if profile is None:
        return pos, vel

    def lifted(si: float) -> float:
        si = min(max(si, 0.0), 1.0)
        z_nom = swing_reference(p0, pf, si, duration_s, height_m)[0][2]
        b = 3 * si ** 2 - 2 * si ** 3
        z_min = float(np.interp(b, *profile))
        w = 1.0 if si <= release else max(0.0, (1.0 - si) / (1.0 - release))
        return z_nom + w * max(0.0, z_min - z_nom)

    z = lifted(s)
    if z > pos[2] + 1e-9:
        ds = 0.02
        vel[2] = (lifted(s + ds) - lifted(s - ds)) / (2 * ds * duration_s) if 0 < s < 1 else 0.0
        pos[2] = z
    return pos, vel
