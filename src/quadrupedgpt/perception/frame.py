"""One RGB-D observation with its camera model and pose: the hand-off from sensing to mapping."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels; image width x height."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, fovy_deg: float) -> "CameraIntrinsics":
        """Square pixels; vertical field of view ``fovy_deg`` (MuJoCo's convention)."""
        fy = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2)
        return cls(width, height, fy, fy, (width - 1) / 2, (height - 1) / 2)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


@dataclass(frozen=True)
class RGBDFrame:
    """rgb (H, W, 3) uint8; depth (H, W) float32 metres along the optical axis, 0 or NaN = no return;
    cam_to_world (4, 4): pose of the camera in the world, optical frame x right, y down, z forward.
    ``labels`` (sim only): per-pixel segmentation ids and the id -> (category, instance, attributes)
    table, which the oracle segmenter reads.
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: CameraIntrinsics
    cam_to_world: np.ndarray
    time_s: float = 0.0
    seg_ids: np.ndarray | None = None
    labels: dict[int, tuple[str, int, dict]] = field(default_factory=dict)
