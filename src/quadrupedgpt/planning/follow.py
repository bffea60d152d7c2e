"""Turn a waypoint into a body velocity command ``(vx, vy, wz)`` (m/s, m/s, rad/s; x forward, y left).

Heading error ``e`` to the waypoint: ``wz = clip(k_yaw e, ±max_wz)``; ``vx = max_vx cos(e)`` when
``|e| < turn_in_place_rad`` (else 0: turn first), slowed to ``k_v d`` within ``d`` m of the waypoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.mapping.geometry import Pose2D


@dataclass(frozen=True)
class FollowConfig:
    max_vx: float = 0.6
    max_wz: float = 1.2
    k_yaw: float = 2.0
    k_v: float = 1.0
    turn_in_place_rad: float = 0.8


def velocity_command(pose: Pose2D, waypoint_xy: np.ndarray | None,
                     config: FollowConfig = FollowConfig()) -> tuple[float, float, float]:
    """The command that drives the robot at ``pose`` towards ``waypoint_xy``; zeros if there is none."""
    if waypoint_xy is None:
        return (0.0, 0.0, 0.0)
    dx, dy = float(waypoint_xy[0]) - pose.x, float(waypoint_xy[1]) - pose.y
    d = math.hypot(dx, dy)
    if d < 1e-6:
        return (0.0, 0.0, 0.0)
    e = math.remainder(math.atan2(dy, dx) - pose.yaw, 2 * math.pi)
    wz = max(-config.max_wz, min(config.max_wz, config.k_yaw * e))
    vx = 0.0 if abs(e) >= config.turn_in_place_rad else min(config.max_vx, config.k_v * d) * math.cos(e)
    return (vx, 0.0, wz)
