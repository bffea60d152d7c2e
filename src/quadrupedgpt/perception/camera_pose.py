"""Camera poses as 4 x 4 ``cam_to_world`` matrices in the optical convention (x right, y down, z forward),
and the conversion to MuJoCo's camera frame (x right, y up, looking along -z).

R_mujoco = R_optical diag(1, -1, -1): the same x axis, y and z flipped.
"""

from __future__ import annotations

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.robot.camera_model import OPTICAL_TO_MUJOCO

__all__ = ["OPTICAL_TO_MUJOCO", "check_pose", "look_at", "pose_from_yaw_pitch"]


def pose_from_yaw_pitch(position: np.ndarray | tuple[float, float, float], yaw: float,
                        pitch_down: float = 0.0) -> np.ndarray:
    """Camera at ``position`` (m) looking along heading ``yaw`` (rad, from +x towards +y), tilted
    ``pitch_down`` rad below the horizon. Forward f = (cos p cos y, cos p sin y, -sin p), right
    r = (sin y, -cos y, 0), down d = f x r; R = [r d f]."""
    f = np.array([np.cos(pitch_down) * np.cos(yaw), np.cos(pitch_down) * np.sin(yaw), -np.sin(pitch_down)])
    r = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    return _pose(np.asarray(position, float), r, np.cross(f, r), f)


def look_at(eye: np.ndarray | tuple[float, float, float], target: np.ndarray | tuple[float, float, float],
            up: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Camera at ``eye`` looking at ``target`` with image-up as close to ``up`` as possible."""
    eye, target, up_v = (np.asarray(v, float) for v in (eye, target, up))
    f = target - eye
    if np.linalg.norm(f) < 1e-9:
        raise ConfigError("look_at needs a target different from the eye position")
    f /= np.linalg.norm(f)
    r = np.cross(f, up_v)
    if np.linalg.norm(r) < 1e-9:
        raise ConfigError("look_at: the viewing direction is parallel to 'up'; pick another up vector")
    r /= np.linalg.norm(r)
    return _pose(eye, r, np.cross(f, r), f)


def _pose(p: np.ndarray, r: np.ndarray, d: np.ndarray, f: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = r, d, f, p
    return T


def check_pose(cam_to_world: np.ndarray) -> np.ndarray:
    """Validate a 4 x 4 rigid transform (finite, orthonormal rotation with det +1) and return it."""
    T = np.asarray(cam_to_world, float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ConfigError(f"camera pose must be a finite 4 x 4 matrix, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ConfigError("camera pose rotation must be orthonormal with determinant +1")
    return T
