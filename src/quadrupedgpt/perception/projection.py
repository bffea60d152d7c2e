"""Depth image -> point cloud in the world frame -> 5 cm voxels -> 2D columns, vectorised numpy.

A pixel ``(u, v)`` with depth ``d`` (metres along the optical axis) back-projects to the camera-frame
point ``p_c = d ((u - cx) / fx, (v - cy) / fy, 1)`` (optical frame: x right, y down, z forward) and to
the world point ``p_w = R p_c + t`` with ``[R | t]`` the frame's ``cam_to_world``. Depth 0, NaN, or
outside ``[min_depth_m, max_depth_m]`` means no return. Voxels are ``voxel_size_m`` cubes aligned with
the map grid in x, y and with ``z = min_z_m`` in height; summing occupied voxels over a height band
gives the 2D count per map cell (the paper's "summing along the vertical dimension").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.mapping.geometry import MapGeometry
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.robot.camera_model import backproject

__all__ = ["Columns", "PointCloud", "ProjectionConfig", "Voxels", "backproject", "check_frame", "columns",
           "frame_to_points", "voxelize"]


@dataclass(frozen=True)
class ProjectionConfig:
    """Depth range (D435i-like) and height range kept for mapping, in m (world z up, floor at 0)."""

    min_depth_m: float = 0.1
    max_depth_m: float = 5.0
    min_z_m: float = -0.3   # points below (holes, noise under the floor) are dropped
    max_z_m: float = 1.2    # points above (ceiling, lamps) are dropped
    voxel_size_m: float = 0.05

    def __post_init__(self) -> None:
        if not (0 <= self.min_depth_m < self.max_depth_m and math.isfinite(self.max_depth_m)):
            raise ConfigError(f"need 0 <= min_depth_m < max_depth_m, "
                                  f"got {self.min_depth_m}, {self.max_depth_m}")
        if not self.min_z_m < self.max_z_m:
            raise ConfigError(f"need min_z_m < max_z_m, got {self.min_z_m}, {self.max_z_m}")
        if not self.voxel_size_m > 0:
            raise ConfigError(f"voxel_size_m must be positive, got {self.voxel_size_m}")

    @property
    def n_layers(self) -> int:
        return int(math.ceil((self.max_z_m - self.min_z_m) / self.voxel_size_m))

    def layer_of(self, z_m: float) -> int:
        """The voxel layer index holding height ``z_m``."""
        return int(math.floor((z_m - self.min_z_m) / self.voxel_size_m + 1e-9))


@dataclass(frozen=True)
class PointCloud:
    """``points (N, 3)`` world m; ``pixels (N,)`` flat index ``v * W + u`` of the pixel each came from."""

    points: np.ndarray
    pixels: np.ndarray
    image_shape: tuple[int, int]

    def __len__(self) -> int:
        return int(self.points.shape[0])


def check_frame(frame: RGBDFrame) -> None:
    """Raise :class:`PerceptionError` unless depth, intrinsics and pose are consistent and finite."""
    depth = np.asarray(frame.depth)
    K = frame.intrinsics
    if depth.ndim != 2 or depth.size == 0:
        raise PerceptionError(f"depth must be a non-empty (H, W) array, got shape {depth.shape}")
    if depth.shape != (K.height, K.width):
        raise PerceptionError(f"depth shape {depth.shape} does not match the intrinsics {K.height}x{K.width}")
    if not (K.fx > 0 and K.fy > 0 and all(math.isfinite(v) for v in (K.fx, K.fy, K.cx, K.cy))):
        raise PerceptionError(f"invalid intrinsics {K!r}")
    T = np.asarray(frame.cam_to_world, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise PerceptionError(f"cam_to_world must be a finite 4x4 matrix, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0:
        raise PerceptionError("cam_to_world rotation is not a proper rotation matrix")


def frame_to_points(frame: RGBDFrame, config: ProjectionConfig = ProjectionConfig()) -> PointCloud:
    """The frame's valid depth as world points; an all-invalid depth gives an empty cloud."""
    check_frame(frame)
    K = frame.intrinsics
    pc, pixels = backproject(frame.depth, K.fx, K.fy, K.cx, K.cy, config.min_depth_m, config.max_depth_m)
    T = np.asarray(frame.cam_to_world, dtype=np.float64)
    # p_w = R p_c + t, written out per axis: a (N, 3) x (3, 3) BLAS call is slower here than three
    # fused multiply-adds and can stall on threads when the process is pinned to one core
    x, y, z = pc[:, 0], pc[:, 1], pc[:, 2]
    pw = np.empty_like(pc)
    R = T.astype(np.float32)
    for k in range(3):
        pw[:, k] = x * R[k, 0] + y * R[k, 1] + z * R[k, 2] + R[k, 3]
    return PointCloud(pw, pixels, (K.height, K.width))


@dataclass(frozen=True)
class Voxels:
    """Voxel indices of the kept points: ``rows, cols`` map cells, ``layers`` height bins, and
    ``keep (N,)`` the mask of cloud points that fell on the map and in the height range."""

    rows: np.ndarray
    cols: np.ndarray
    layers: np.ndarray
    keep: np.ndarray

    def __len__(self) -> int:
        return int(self.rows.shape[0])


def voxelize(cloud: PointCloud, geometry: MapGeometry,
             config: ProjectionConfig = ProjectionConfig()) -> Voxels:
    """Bin world points into map cells (x, y) and height layers of ``config.voxel_size_m`` (z)."""
    if len(cloud) == 0:
        e = np.zeros(0, np.int64)
        return Voxels(e, e, e, np.zeros(0, bool))
    rc = geometry.world_to_rc(cloud.points[:, :2])
    rows = np.floor(rc[:, 0] + 0.5).astype(np.int64)
    cols = np.floor(rc[:, 1] + 0.5).astype(np.int64)
    layers = np.floor((cloud.points[:, 2] - config.min_z_m) / config.voxel_size_m).astype(np.int64)
    M = geometry.size_cells
    keep = (rows >= 0) & (rows < M) & (cols >= 0) & (cols < M) & (layers >= 0) & (layers < config.n_layers)
    return Voxels(rows[keep], cols[keep], layers[keep], keep)


@dataclass(frozen=True)
class Columns:
    """Per-cell counts of distinct occupied voxels in a window ``[r0, r0 + h) x [c0, c0 + w)``."""

    r0: int
    c0: int
    occupied: np.ndarray  # (h, w, n_layers) bool

    def count(self, lo_layer: int, hi_layer: int) -> np.ndarray:
        """``(h, w)`` number of occupied voxels with layer in ``[lo_layer, hi_layer)``."""
        return self.occupied[:, :, max(lo_layer, 0):max(hi_layer, 0)].sum(axis=2)


def columns(voxels: Voxels, n_layers: int) -> Columns:
    """Mark each distinct voxel once (a dense window around the points) for height sums."""
    if len(voxels) == 0:
        return Columns(0, 0, np.zeros((0, 0, n_layers), bool))
    r0, c0 = int(voxels.rows.min()), int(voxels.cols.min())
    h, w = int(voxels.rows.max()) - r0 + 1, int(voxels.cols.max()) - c0 + 1
    occ = np.zeros((h, w, n_layers), bool)
    occ[voxels.rows - r0, voxels.cols - c0, voxels.layers] = True
    return Columns(r0, c0, occ)
