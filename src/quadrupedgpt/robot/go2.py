"""Kinematic and inertial facts of the Unitree Go2, and analytic leg kinematics.

Numbers are those of the published Go2 model (checked against the MuJoCo model in the tests).
Leg frame: origin at the hip (abduction) joint, axes parallel to the base frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.robot.base import LEGS

HIP_OFFSETS = np.array([[0.1934, 0.0465, 0.0], [0.1934, -0.0465, 0.0],
                        [-0.1934, 0.0465, 0.0], [-0.1934, -0.0465, 0.0]])
LEG_SIDE = np.array([1.0, -1.0, 1.0, -1.0])  # +1 left legs, -1 right legs
THIGH_OFFSET_M = 0.0955   # lateral offset from the abduction axis to the thigh
THIGH_LENGTH_M = 0.213
CALF_LENGTH_M = 0.213     # knee to foot centre (foot sphere at -0.213 with x = -0.002)
FOOT_RADIUS_M = 0.022
TOTAL_MASS_KG = 15.206408
# Base-frame CoM of the whole robot and its composite inertia about the CoM, at the home pose.
COM_OFFSET_BODY = np.array([-0.0022, 0.0, -0.0214])
INERTIA_BODY = np.diag([0.170, 0.484, 0.535])
# Reachable base heights (m above the ground under it) for walking with some reserve in the legs.
MIN_BODY_HEIGHT_M = 0.14
MAX_BODY_HEIGHT_M = 0.36


@dataclass(frozen=True)
class LegIK:
    """Closed-form inverse kinematics of one Go2 leg (foot centre position in the leg frame)."""

    side: float

    def solve(self, p: np.ndarray) -> np.ndarray:
        """Joint angles (hip, thigh, calf) that place the foot centre at ``p`` (leg frame, m).
        Points out of reach are pulled onto the workspace boundary."""
        x, y, z = float(p[0]), float(p[1]), float(p[2])
        l0 = self.side * THIGH_OFFSET_M
        r_yz = max(math.hypot(y, z), abs(l0) + 1e-6)
        d = math.sqrt(max(r_yz ** 2 - l0 ** 2, 1e-12))     # length of the leg in the sagittal plane
        # rotate (l0, -d) onto (y, z) about the x axis
        hip = math.atan2(y, -z) - math.atan2(l0, d)
        L = min(max(math.hypot(x, d), 1e-4), THIGH_LENGTH_M + CALF_LENGTH_M - 1e-4)
        cos_k = (L ** 2 - THIGH_LENGTH_M ** 2 - CALF_LENGTH_M ** 2) / (2 * THIGH_LENGTH_M * CALF_LENGTH_M)
        knee = -math.acos(min(max(cos_k, -1.0), 1.0))
        alpha = math.atan2(-x, d)
        beta = math.atan2(CALF_LENGTH_M * math.sin(-knee), THIGH_LENGTH_M + CALF_LENGTH_M * math.cos(-knee))
        return np.array([hip, alpha + beta, knee])


def leg_ik(leg: int, p_leg: np.ndarray) -> np.ndarray:
    return LegIK(LEG_SIDE[leg]).solve(np.asarray(p_leg, dtype=float))


def standing_pose(body_height_m: float, stance_width_m: float = 2 * (0.0465 + THIGH_OFFSET_M),
                  foot_drop_m: np.ndarray | None = None) -> np.ndarray:
    """(12,) joint angles with the feet under the hips at ``stance_width_m`` apart, base at the height.
    ``foot_drop_m`` (4,) lowers (positive) or raises each foot relative to that height (uneven ground)."""
    q = np.empty(12)
    drop = np.zeros(4) if foot_drop_m is None else np.asarray(foot_drop_m, dtype=float)
    for i, _ in enumerate(LEGS):
        foot_body = np.array([HIP_OFFSETS[i, 0], LEG_SIDE[i] * stance_width_m / 2,
                              -body_height_m - drop[i] + FOOT_RADIUS_M])
        q[3 * i:3 * i + 3] = leg_ik(i, foot_body - HIP_OFFSETS[i])
    return q


def leg_points(q: np.ndarray) -> np.ndarray:
    """(4, 3, 3) base-frame positions of each leg's thigh joint, knee and foot centre from the joint
    angles ``q`` (12,) (FL, FR, RL, RR x hip, thigh, calf): with ``Rx``, ``Ry`` rotations about the
    base's x and y axes, ``thigh = hip + Rx(q_hip) (0, l0, 0)``,
    ``knee = thigh + Rx(q_hip) Ry(q_thigh) (0, 0, -L_thigh)``,
    ``foot = knee + Rx(q_hip) Ry(q_thigh + q_calf) (0, 0, -L_calf)`` (the foot's 2 mm x offset ignored)."""
    q = np.asarray(q, dtype=float).reshape(4, 3)
    h, t, k = q[:, 0], q[:, 1], q[:, 2]
    zero = np.zeros(4)
    # in the hip's frame before the abduction rotation
    thigh = np.stack([zero, LEG_SIDE * THIGH_OFFSET_M, zero], axis=1)
    knee = thigh + THIGH_LENGTH_M * np.stack([-np.sin(t), zero, -np.cos(t)], axis=1)
    foot = knee + CALF_LENGTH_M * np.stack([-np.sin(t + k), zero, -np.cos(t + k)], axis=1)
    pts = np.stack([thigh, knee, foot], axis=1)                       # (4, 3, 3)
    ch, sh = np.cos(h)[:, None], np.sin(h)[:, None]
    y, z = pts[..., 1], pts[..., 2]
    out = np.stack([pts[..., 0], ch * y - sh * z, sh * y + ch * z], axis=-1)
    return out + HIP_OFFSETS[:, None, :]
