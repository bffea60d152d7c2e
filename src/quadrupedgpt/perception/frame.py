"""One RGB-D observation with its camera model and pose: the hand-off from sensing to mapping.

:class:`CameraIntrinsics` lives in :mod:`quadrupedgpt.robot.camera_model` (the robot's depth camera
needs it below perception) and is re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.robot.camera_model import CameraIntrinsics

__all__ = ["CameraIntrinsics", "RGBDFrame"]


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
