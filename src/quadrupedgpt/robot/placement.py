"""Standing the Go2 at a pose: the one way every simulation places its robot.

:func:`place_standing` resets a :class:`~quadrupedgpt.robot.sim.SimGo2` with its feet under the hips
``stance_width_m`` apart, the base ``body_height_m`` above the ground under the feet and turned by
``yaw_rad``. With ``ground`` (a height function ``(x, y) -> z`` of the terrain) each foot stands on the
ground under it: the base sits over the feet's mean height and each foot is lowered or raised to its
own ground (at most ``MAX_FOOT_DROP_M``), so that the robot starts on stairs or rough ground without
falling into it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from quadrupedgpt.robot.go2 import HIP_OFFSETS, LEG_SIDE, THIGH_OFFSET_M, standing_pose

#: the standing posture every skill, walk and world starts from (the skills' ``STAND``)
STAND_HEIGHT_M = 0.30
STANCE_WIDTH_M = 2 * (0.0465 + THIGH_OFFSET_M)     # feet straight under the thigh joints
CLEARANCE_M = 0.005                                 # the base starts this much higher (the feet drop onto the ground)
MAX_FOOT_DROP_M = 0.08

HeightFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


def foot_xy(x: float, y: float, yaw_rad: float, stance_width_m: float = STANCE_WIDTH_M) -> np.ndarray:
    """(4, 2) world positions of the feet of a robot standing at ``(x, y, yaw_rad)``."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    feet = np.column_stack([HIP_OFFSETS[:, 0], LEG_SIDE * stance_width_m / 2])
    return np.column_stack([x + feet[:, 0] * c - feet[:, 1] * s, y + feet[:, 0] * s + feet[:, 1] * c])


def place_standing(sim, x: float, y: float, yaw_rad: float = 0.0, body_height_m: float = STAND_HEIGHT_M,
                   stance_width_m: float = STANCE_WIDTH_M, ground: HeightFn | None = None) -> None:
    """Reset ``sim`` with the robot standing at ``(x, y, yaw_rad)`` (see the module docstring)."""
    drop = np.zeros(4)
    base_ground = 0.0
    if ground is not None:
        feet = foot_xy(x, y, yaw_rad, stance_width_m)
        heights = np.asarray(ground(feet[:, 0], feet[:, 1]), dtype=float)
        base_ground = float(heights.mean())
        drop = np.clip(base_ground - heights, -MAX_FOOT_DROP_M, MAX_FOOT_DROP_M)
    sim.start_pos = np.array([float(x), float(y), base_ground])
    sim.reset(q=standing_pose(body_height_m, stance_width_m, drop), base_height_m=body_height_m + CLEARANCE_M,
              yaw_rad=float(yaw_rad))
