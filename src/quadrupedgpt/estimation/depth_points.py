"""Depth image to world points with height variances, and the robot's own body cut out of them.

A pixel ``(u, v)`` with depth ``d`` is the camera point ``p_c = d (x', y', 1)``, ``x' = (u - cx) / fx``,
``y' = (v - cy) / fy`` (:func:`~quadrupedgpt.robot.camera_model.backproject`), and the world point
``p_w = R_wc p_c + t_wc``. The depth error sigma_d(d) of the :class:`DepthModel` moves it along its ray,
so its height by ``sigma_d(d) * R_wc[2] . (x', y', 1)``.

The self-filter drops points within a radius of line segments (the legs: thigh joint to knee, knee to
foot, from the joint encoders and the estimated base pose), as a real mapper must: the camera sees a
foot that swings far forward on a slope.
"""

from __future__ import annotations

import numpy as np

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.robot.camera_model import CameraIntrinsics, DepthModel, backproject


def depth_points(depth: np.ndarray, intrinsics: CameraIntrinsics, cam_to_world: np.ndarray,
                 depth_model: DepthModel) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) of a depth image's valid returns and their height variances (N,) from the
    depth noise alone: ``(sigma_d(d) R_wc[2] . (x', y', 1))^2``; checks shape and pose."""
    d = np.asarray(depth)
    if d.shape != (intrinsics.height, intrinsics.width):
        raise PerceptionError(f"depth has shape {d.shape}, the intrinsics say "
                              f"{(intrinsics.height, intrinsics.width)} (rows, columns)")
    T = np.asarray(cam_to_world, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)) or \
            not np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-4):
        raise PerceptionError("cam_to_world must be a finite 4 x 4 rigid transform")
    pc, _ = backproject(d, intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy,
                        0.999 * depth_model.min_m, depth_model.max_m)
    pc = pc.astype(np.float64)
    pw = pc @ T[:3, :3].T + T[:3, 3]
    rise = (pc / pc[:, 2:3]) @ T[2, :3]                       # d height / d depth along each ray
    return pw, (depth_model.sigma_m(pc[:, 2]) * rise) ** 2


def near_segments(points: np.ndarray, segments: np.ndarray, radius_m: float) -> np.ndarray:
    """(N,) bool: points (N, 3) within ``radius_m`` of any segment ``segments[k] = (a, b)`` (K, 2, 3)."""
    near = np.zeros(len(points), dtype=bool)
    if len(segments) == 0 or len(points) == 0:
        return near
    a, b = segments[:, 0], segments[:, 1]
    # only points inside the ball around the segments' end points can be near one
    centre = segments.reshape(-1, 3).mean(axis=0)
    reach = np.linalg.norm(segments.reshape(-1, 3) - centre, axis=1).max() + radius_m
    close = np.flatnonzero(np.sum((points - centre) ** 2, axis=1) <= reach ** 2)
    if len(close) == 0:
        return near
    p = points[close][:, None, :]                                         # (M, 1, 3)
    ab = b - a
    s = np.clip(np.sum((p - a) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0.0, 1.0)
    dist2 = np.sum((a + s[..., None] * ab - p) ** 2, axis=2)              # (M, K)
    near[close] = np.any(dist2 <= radius_m ** 2, axis=1)
    return near
