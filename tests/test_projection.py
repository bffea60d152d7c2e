"""Depth -> world points -> voxels, against analytic geometry."""

import math

import numpy as np
import pytest

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.gridworld import GridWorld, look_pose
from quadrupedgpt.perception.frame import CameraIntrinsics, RGBDFrame
from quadrupedgpt.perception.projection import (
    PointCloud,
    ProjectionConfig,
    columns,
    frame_to_points,
    voxelize,
)

K = CameraIntrinsics(width=8, height=6, fx=4.0, fy=4.0, cx=3.5, cy=2.5)


def _frame(depth, T):
    return RGBDFrame(np.zeros(depth.shape + (3,), np.uint8), np.asarray(depth, np.float32), K, T)


def test_camera_looking_down_sees_the_floor_at_z0():
    # optical z = world -z, optical x = world x, optical y = world -y; camera 2 m above (1, 2)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = (1.0, 2.0, 2.0)
    cloud = frame_to_points(_frame(np.full((6, 8), 2.0), T))
    assert len(cloud) == 48
    np.testing.assert_allclose(cloud.points[:, 2], 0.0, atol=1e-6)
    # pixel (u=7, v=0): x = 1 + (7 - 3.5) * 2 / 4, y = 2 - (0 - 2.5) * 2 / 4
    k = int(np.flatnonzero(cloud.pixels == 7)[0])
    np.testing.assert_allclose(cloud.points[k], [2.75, 3.25, 0.0], atol=1e-6)


def test_horizontal_camera_sees_a_wall_at_its_depth():
    T = look_pose(0.5, -1.0, yaw=math.pi / 2, height_m=0.4, pitch_down_rad=0.0)  # looking north
    cloud = frame_to_points(_frame(np.full((6, 8), 3.0), T))
    np.testing.assert_allclose(cloud.points[:, 1], 2.0, atol=1e-5)   # y = -1 + 3
    # image x (right) points east when looking north; image y (down) is world -z
    k = int(np.flatnonzero(cloud.pixels == 0)[0])  # u = 0, v = 0: left, top
    np.testing.assert_allclose(cloud.points[k], [0.5 - 3.5 * 3 / 4, 2.0, 0.4 + 2.5 * 3 / 4], atol=1e-5)


def test_invalid_depth_pixels_are_dropped_and_all_invalid_gives_empty_cloud():
    T = look_pose(0, 0, 0, 0.4, 0.0)
    d = np.full((6, 8), 2.0)
    d[0, 0], d[0, 1], d[0, 2], d[0, 3] = np.nan, 0.0, -1.0, 99.0
    cloud = frame_to_points(_frame(d, T), ProjectionConfig(max_depth_m=5.0))
    assert len(cloud) == 44 and not set(cloud.pixels.tolist()) & {0, 1, 2, 3}
    assert len(frame_to_points(_frame(np.full((6, 8), np.nan), T))) == 0


@pytest.mark.parametrize("bad", ["shape", "nan_pose", "not_rotation", "empty"])
def test_bad_frames_are_perception_errors(bad):
    T = look_pose(0, 0, 0)
    depth = np.ones((6, 8))
    if bad == "shape":
        depth = np.ones((5, 8))
    elif bad == "nan_pose":
        T = T.copy()
        T[0, 3] = np.nan
    elif bad == "not_rotation":
        T = T.copy()
        T[:3, :3] *= 2.0
    elif bad == "empty":
        depth = np.ones((0, 0))
    with pytest.raises(PerceptionError):
        frame_to_points(RGBDFrame(None, depth, K, T))


def test_voxels_bin_by_cell_and_height_and_count_each_voxel_once():
    g = MapGeometry(40, 0.05, Pose2D(0, 0, 0))
    cfg = ProjectionConfig(min_z_m=-0.3, max_z_m=1.2)
    pts = np.array([[0.01, 0.01, 0.02], [0.02, 0.03, 0.04],   # same voxel: cell (20, 20), layer 6
                    [0.01, 0.01, 0.52],                      # same cell, layer 16
                    [-0.06, 0.11, 0.5],                      # cell (22, 18)
                    [0.0, 0.0, 1.5],                         # above max_z: dropped
                    [5.0, 0.0, 0.1]])                        # off the map: dropped
    vox = voxelize(PointCloud(pts, np.arange(6), (1, 6)), g, cfg)
    assert vox.keep.tolist() == [True, True, True, True, False, False]
    assert vox.rows.tolist() == [20, 20, 20, 22] and vox.cols.tolist() == [20, 20, 20, 18]
    assert vox.layers.tolist() == [6, 6, 16, 16]
    col = columns(vox, cfg.n_layers)
    counts = col.count(0, cfg.n_layers)
    assert counts[20 - col.r0, 20 - col.c0] == 2 and counts[22 - col.r0, 18 - col.c0] == 1
    assert col.count(cfg.layer_of(0.15), cfg.layer_of(1.0))[20 - col.r0, 20 - col.c0] == 1


def test_raycast_floor_depth_matches_the_analytic_value():
    w = GridWorld(200, 200, 0.05, (-5, -5))
    intr = CameraIntrinsics.from_fov(33, 25, 58)
    h, pitch = 0.4, 0.3
    depth, ids = w.raycast(intr, look_pose(0, 0, 0, h, pitch))
    # centre pixel: the optical axis meets the floor at optical depth h / sin(pitch)
    assert depth[12, 16] == pytest.approx(h / math.sin(pitch), rel=1e-5)
    cloud = frame_to_points(RGBDFrame(None, depth, intr, look_pose(0, 0, 0, h, pitch)))
    np.testing.assert_allclose(cloud.points[:, 2], 0.0, atol=1e-5)
    assert (ids[np.isfinite(depth)] == 0).all()


def test_bad_configs_are_config_errors():
    from quadrupedgpt.errors import ConfigError
    from quadrupedgpt.mapping.mapper import MapperConfig
    from quadrupedgpt.mapping.memory import MemoryConfig
    from quadrupedgpt.planning.costmap import CostConfig

    makers = [lambda: ProjectionConfig(min_depth_m=5.0, max_depth_m=1.0),
              lambda: ProjectionConfig(voxel_size_m=0), lambda: MapperConfig(obstacle_min_z_m=2.0),
              lambda: MemoryConfig(dilation_cells=-1), lambda: CostConfig(free_cost=1.5),
              lambda: MapGeometry(size_cells=2)]
    for make in makers:
        with pytest.raises(ConfigError):
            make()
