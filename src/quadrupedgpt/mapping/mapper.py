"""One map update per RGB-D frame: project, voxelise, sum over height, remember instances.

Per frame: depth -> world points (:mod:`quadrupedgpt.perception.projection`) -> 5 cm voxels. A cell is
*explored* when any kept voxel lies in its column (closed morphologically to fill gaps between far,
sparse points) or it lies under the robot; its *obstacle evidence* is the largest number of distinct
voxels ever seen in the band ``[obstacle_min_z_m, obstacle_max_z_m)`` above the floor (the floor and
low terrain lie below, ceilings above). Each detection's points are split into connected groups on
the map (cells closer than about ``2 p`` join) so two objects of one category stay two; each group is
one detection for the :class:`~quadrupedgpt.mapping.memory.InstanceMemory`. Compact solid instances
are then filled to the convex hull of their cells (:mod:`quadrupedgpt.mapping.fill`): the camera sees
an object's faces, never its inside.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.mapping.detections import Detections, as_detections
from quadrupedgpt.mapping.fill import FillConfig, hull_cells, should_fill
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import InstanceMemory, MemoryConfig, View
from quadrupedgpt.perception.frame import RGBDFrame
from quadrupedgpt.perception.projection import (
    PointCloud,
    ProjectionConfig,
    check_frame,
    columns,
    frame_to_points,
    voxelize,
)


@dataclass(frozen=True)
class MapperConfig:
    """Heights in m above the floor (z = 0); radii in m; counts in cells or voxels."""

    projection: ProjectionConfig = field(default_factory=ProjectionConfig)
    memory: MemoryConfig = field(default_factory=MemoryConfig)
    obstacle_min_z_m: float = 0.15
    obstacle_max_z_m: float = 1.0
    explored_closing_cells: int = 2
    robot_radius_m: float = 0.3
    self_filter_radius_m: float = 0.25   # points this close to the robot (its own body) are dropped
    min_detection_cells: int = 2
    # labels come from points nearer than this; farther ones still count for obstacles and the explored
    # area. With noisy depth (a real D435i: sigma ~ z^2 * 4 mm/m^2, 4 cm at 3 m, 10 cm at 5 m) about 3 m
    # keeps footprints tight; with exact simulated depth the whole range is best
    semantic_max_depth_m: float = 5.0
    fill_gaps_cells: int = 2      # closing of each detection's cells: far points land cells apart
    fill: FillConfig = field(default_factory=FillConfig)   # convex hull of compact solid objects
    crop_max_px: int = 64

    def __post_init__(self) -> None:
        p = self.projection
        if not p.min_z_m <= self.obstacle_min_z_m < self.obstacle_max_z_m <= p.max_z_m:
            raise ConfigError("need projection.min_z_m <= obstacle_min_z_m < obstacle_max_z_m <= "
                                  f"projection.max_z_m, got {self.obstacle_min_z_m}, {self.obstacle_max_z_m}")


@dataclass(frozen=True)
class MapUpdate:
    """What one update did: valid depth points, points kept on the map, instances seen and created."""

    n_points: int
    n_kept: int
    robot_cell: tuple[int, int]
    instance_ids: tuple[int, ...] = ()
    new_instance_ids: tuple[int, ...] = ()


def robot_pose_from_camera(cam_to_world: np.ndarray) -> Pose2D:
    """The camera's ground position, heading = its optical axis (z) projected on the floor."""
    T = np.asarray(cam_to_world, dtype=float)
    fwd = T[:3, 2]
    yaw = math.atan2(fwd[1], fwd[0]) if abs(fwd[0]) + abs(fwd[1]) > 1e-9 else 0.0
    return Pose2D(float(T[0, 3]), float(T[1, 3]), yaw)


class Mapper:
    """Owns the :class:`InstanceMap` and the :class:`InstanceMemory`; call :meth:`update` per frame."""

    def __init__(self, geometry: MapGeometry, config: MapperConfig = MapperConfig()) -> None:
        self.config = config
        self.map = InstanceMap(geometry)
        self.memory = InstanceMemory(self.map, config.memory)
        self.frames = 0

    @classmethod
    def at_start(cls, start: Pose2D, size_cells: int = 400, cell_size_m: float = 0.05,
                 config: MapperConfig = MapperConfig()) -> Mapper:
        """A map centred on the robot's start pose, its x axis along the start heading (paper)."""
        return cls(MapGeometry(size_cells, cell_size_m, start), config)

    def update(self, frame: RGBDFrame, detections: Detections = None, robot_pose: Pose2D | None = None,
               attributes: Mapping[str, Mapping[str, str]] | None = None) -> MapUpdate:
        """Fuse one frame. ``detections``: ``{category: (H, W) bool}`` or a list of Detection;
        ``robot_pose`` defaults to the camera's ground pose. Raises :class:`PerceptionError` on bad
        input (shapes, non-finite pose, robot off the map); an all-invalid depth updates only the pose."""
        check_frame(frame)
        H, W = frame.depth.shape
        dets = as_detections(detections, (H, W), attributes)
        pose = robot_pose if robot_pose is not None else robot_pose_from_camera(frame.cam_to_world)
        cell = self.map.cell_of(pose)  # checks before anything changes
        cfg, g = self.config, self.map.geometry
        cloud = frame_to_points(frame, cfg.projection)
        n_points = len(cloud)
        if cfg.self_filter_radius_m > 0 and n_points:   # the robot's own legs and body are not obstacles
            dist = np.hypot(cloud.points[:, 0] - pose.x, cloud.points[:, 1] - pose.y)
            off = dist >= cfg.self_filter_radius_m
            cloud = PointCloud(cloud.points[off], cloud.pixels[off], cloud.image_shape)
        vox = voxelize(cloud, g, cfg.projection)
        self.map.set_position(pose)
        self._mark_robot_disk(cell)
        self.frames += 1
        if len(vox) == 0:
            return MapUpdate(n_points, 0, cell)
        cols = columns(vox, cfg.projection.n_layers)
        h, w = cols.occupied.shape[:2]
        win = (slice(cols.r0, cols.r0 + h), slice(cols.c0, cols.c0 + w))
        lo, hi = (cfg.projection.layer_of(z) for z in (cfg.obstacle_min_z_m, cfg.obstacle_max_z_m))
        np.maximum(self.map.obstacle_voxels[win], cols.count(lo, hi), out=self.map.obstacle_voxels[win])
        seen = cols.occupied.any(axis=2)
        k = cfg.explored_closing_cells
        if k > 0:
            seen = ndimage.binary_closing(np.pad(seen, k), np.ones((3, 3), bool), iterations=k)[k:-k, k:-k]
        self.map.explored[win] |= seen
        pixels = cloud.pixels[vox.keep]
        flat = vox.rows * g.size_cells + vox.cols
        near = np.asarray(frame.depth).reshape(-1)[pixels] <= cfg.semantic_max_depth_m
        before = set(self.memory.instances)
        touched: list[int] = []
        for det in dets:
            sel = det.mask.reshape(-1)[pixels] & near
            for cells, pix in self._groups(flat[sel], pixels[sel]):
                view = self._view(frame, pix, W)
                touched.append(self.memory.add(det.category, cells, view, det.attributes).id)
        self._fill(touched)
        alive = [i for i in dict.fromkeys(touched) if i in self.memory.instances]
        new = tuple(i for i in alive if i not in before)
        return MapUpdate(n_points, len(vox), cell, tuple(alive), new)

    def _fill(self, touched: list[int]) -> None:
        """Fill each touched, compact and solid instance to its convex hull. A fill may join another
        touched instance into this one; that one is then gone and skipped."""
        g, cfg = self.map.geometry, self.config
        for i in dict.fromkeys(touched):
            inst = self.memory.instances.get(i)
            if inst is not None and should_fill(inst.cells, self.map.obstacle_voxels, g.cell_size_m, cfg.fill):
                self.memory.grow(i, hull_cells(inst.cells, g.size_cells))

    def _mark_robot_disk(self, cell: tuple[int, int]) -> None:
        g = self.map.geometry
        r = int(math.ceil(self.config.robot_radius_m / g.cell_size_m))
        r0, r1 = max(cell[0] - r, 0), min(cell[0] + r + 1, g.size_cells)
        c0, c1 = max(cell[1] - r, 0), min(cell[1] + r + 1, g.size_cells)
        rr, cc = np.ogrid[r0:r1, c0:c1]
        self.map.explored[r0:r1, c0:c1] |= (rr - cell[0]) ** 2 + (cc - cell[1]) ** 2 <= r * r

    def _groups(self, flat: np.ndarray, pixels: np.ndarray):
        """Split one mask's points into groups of cells connected through a dilation by p."""
        if flat.size == 0:
            return
        M, p = self.map.geometry.size_cells, self.config.memory.dilation_cells
        cells, inverse = np.unique(flat, return_inverse=True)
        r, c = np.divmod(cells, M)
        r0, c0 = int(r.min()), int(c.min())
        win = np.zeros((int(r.max()) - r0 + 1 + 2 * p, int(c.max()) - c0 + 1 + 2 * p), bool)
        win[r - r0 + p, c - c0 + p] = True
        q = (p + 1) // 2  # grow each side by q: cells with a gap of up to 2q cells join
        grown = ndimage.binary_dilation(win, np.ones((2 * q + 1, 2 * q + 1), bool)) if q > 0 else win
        labels, n = ndimage.label(grown, np.ones((3, 3), bool))
        lab = labels[r - r0 + p, c - c0 + p]
        point_lab = lab[inverse.reshape(-1)]
        for k in range(1, n + 1):
            mine = lab == k
            if mine.sum() >= self.config.min_detection_cells:
                yield self._closed(cells[mine]), pixels[point_lab == k]

    def _closed(self, cells: np.ndarray) -> np.ndarray:
        """Fill gaps of up to ``2 fill_gaps_cells`` cells inside one detection (binary closing)."""
        k = self.config.fill_gaps_cells
        if k <= 0:
            return cells
        M = self.map.geometry.size_cells
        r, c = np.divmod(cells, M)
        r0, c0 = int(r.min()) - k, int(c.min()) - k
        win = np.zeros((int(r.max()) - r0 + 1 + k, int(c.max()) - c0 + 1 + k), bool)
        win[r - r0, c - c0] = True
        win = ndimage.binary_closing(win, np.ones((3, 3), bool), iterations=k)
        wr, wc = np.nonzero(win)
        rr, cc = wr + r0, wc + c0
        ok = (rr >= 0) & (rr < M) & (cc >= 0) & (cc < M)
        return rr[ok] * M + cc[ok]

    def _view(self, frame: RGBDFrame, pixels: np.ndarray, width: int) -> View:
        v, u = np.divmod(pixels, width)
        u0, v0, u1, v1 = int(u.min()), int(v.min()), int(u.max()) + 1, int(v.max()) + 1
        crop = None
        rgb = np.asarray(frame.rgb) if frame.rgb is not None else None
        if rgb is not None and rgb.ndim == 3 and rgb.shape[:2] == frame.depth.shape:
            step = max(1, int(math.ceil(max(u1 - u0, v1 - v0) / self.config.crop_max_px)))
            crop = rgb[v0:v1:step, u0:u1:step].copy()
        return View((u0, v0, u1, v1), crop, float(frame.time_s), self.frames)
