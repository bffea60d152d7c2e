"""The elevation map's fusion and bookkeeping on hand-computed values: the Kalman update of two
measurements, the Mahalanobis gate, process noise, the top surface per cell, re-centring, unobserved
cells, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError, PerceptionError
from quadrupedgpt.estimation.elevation import ElevationMap, ElevationMapConfig
from quadrupedgpt.robot.camera_model import CameraIntrinsics, DepthModel

CFG = ElevationMapConfig(size_m=2.0, cell_m=0.05, gate_sigma=3.0, process_noise_m2_per_s=0.0)


def test_two_measurements_give_the_weighted_mean_and_the_reduced_variance() -> None:
    m = ElevationMap(CFG)
    m.fuse_points([[0.12, -0.33, 0.10]], 0.02 ** 2, time_s=0.0)
    m.fuse_points([[0.13, -0.31, 0.13]], 0.01 ** 2, time_s=0.0)   # same cell, 1.34 sigma apart
    v1, v2 = 0.02 ** 2, 0.01 ** 2
    assert m.height_at(0.125, -0.325) == pytest.approx((0.10 * v2 + 0.13 * v1) / (v1 + v2))   # 0.124
    assert m.variance_at(0.125, -0.325, 0.0) == pytest.approx(v1 * v2 / (v1 + v2))
    assert m.observed.sum() == 1 and m.time_s[m.observed][0] == 0.0


def test_the_gate_replaces_an_outlier_and_process_noise_widens_it() -> None:
    m = ElevationMap(CFG)
    m.fuse_points([[0.0, 0.0, 0.0]], 0.01 ** 2, 0.0)
    counts = m.fuse_points([[0.0, 0.0, 0.05]], 0.01 ** 2, 1.0)   # 3.5 sigma of sqrt(P + R): replaced
    assert (counts.fused, counts.replaced) == (0, 1)
    assert m.height_at(0.0, 0.0) == pytest.approx(0.05) and m.variance_at(0, 0, 1.0) == pytest.approx(1e-4)
    # with process noise q = 1e-4 m^2/s over 2 s the prior is 3e-4: 0.05 off is 2.5 sigma, fused
    noisy = ElevationMap(ElevationMapConfig(size_m=2.0, cell_m=0.05, process_noise_m2_per_s=1e-4))
    noisy.fuse_points([[0.0, 0.0, 0.0]], 1e-4, 0.0)
    assert noisy.variance_at(0.0, 0.0, 2.0) == pytest.approx(3e-4)
    counts = noisy.fuse_points([[0.0, 0.0, 0.05]], 1e-4, 2.0)
    assert (counts.fused, counts.replaced) == (1, 0)
    assert noisy.height_at(0.0, 0.0) == pytest.approx(0.05 * 3e-4 / 4e-4)
    assert noisy.variance_at(0.0, 0.0, 2.0) == pytest.approx(3e-4 * 1e-4 / 4e-4)


def test_a_frame_keeps_the_top_surface_per_cell_with_its_variance() -> None:
    m = ElevationMap(CFG)         # surface band 3 cm: the points within 3 cm of a cell's highest
    pts = [[0.51, 0.51, 0.02], [0.52, 0.53, 0.30], [0.54, 0.52, 0.28], [0.53, 0.54, 0.10],
           [0.61, 0.51, -0.2]]
    counts = m.fuse_points(pts, [1e-4, 4e-4, 2e-4, 1e-4, 1e-4], 0.0)
    assert (counts.points, counts.cells) == (5, 2)
    assert m.height_at(0.525, 0.525) == pytest.approx(0.29)                 # mean of 0.30 and 0.28
    assert m.variance_at(0.525, 0.525, 0.0) == pytest.approx(3e-4)
    assert m.height_at(0.625, 0.525) == pytest.approx(-0.2)
    top = ElevationMap(ElevationMapConfig(size_m=2.0, cell_m=0.05, surface_band_m=0.0))
    top.fuse_points(pts, [1e-4, 4e-4, 2e-4, 1e-4, 1e-4], 0.0)
    assert top.height_at(0.525, 0.525) == pytest.approx(0.30) and top.variance_at(0.525, 0.525, 0) == 4e-4


def test_recentring_keeps_cells_at_their_world_positions_and_clears_new_ones() -> None:
    m = ElevationMap(CFG)            # 40 x 40 cells of 5 cm, x and y in [-1, 1)
    xs = np.array([-0.9, -0.4, 0.3, 0.8])
    pts = np.column_stack([xs + 0.025, np.full(4, 0.225), 0.1 * np.arange(1, 5)])
    m.fuse_points(pts, 1e-4, 0.0)
    m.move_to((0.5, 0.0))            # 10 cells along +x: x in [-0.5, 1.5)
    assert m.origin_rc == (-20, -10)
    assert np.isnan(m.height_at(pts[0, 0], pts[0, 1]))             # left the map
    np.testing.assert_allclose(m.height_at(pts[1:, 0], pts[1:, 1]), pts[1:, 2])
    assert m.observed.sum() == 3
    assert not m.observed[:, -10:].any()                           # the cells that entered are clear
    m.fuse_points([[-0.4, 0.2, 5.0]], 1e-4, 0.0)                    # still the same world cell
    m.move_to((0.51, 0.02))                                        # less than a cell: nothing moves
    assert m.origin_rc == (-20, -10)
    m.move_to((10.0, 0.0))
    assert not m.observed.any()


def test_unobserved_cells_are_nan_flagged_filled_or_a_fallback() -> None:
    m = ElevationMap(CFG)
    assert np.isnan(m.filled_height_at(0.0, 0.0)) and m.filled_height_at(0.0, 0.0, empty_m=0.3) == 0.3
    m.fuse_points([[-0.3, 0.0, 0.0], [0.3, 0.0, 0.2]], 1e-4, 0.0)
    x = np.array([-0.3, -0.1, 0.1, 0.3, 5.0])
    np.testing.assert_array_equal(m.observed_at(x, 0.0), [True, False, False, True, False])
    assert np.isnan(m.height_at(x, 0.0)[[1, 2, 4]]).all()
    np.testing.assert_allclose(m.height_at(x, 0.0, fallback=-1.0)[[1, 2, 4]], -1.0)
    np.testing.assert_allclose(m.height_at(x, 0.0, fallback=lambda x, y: x)[[1, 2]], [-0.1, 0.1])
    # nearest observed cell: the step stays a step halfway; off the map the edge cells' heights
    np.testing.assert_allclose(m.filled_height_at(x, 0.0)[:4], [0.0, 0.0, 0.2, 0.2])
    assert m.filled_height_at(5.0, 0.0) == pytest.approx(0.2)
    assert m.filled_height_at(np.zeros((2, 3)), 0.0).shape == (2, 3)


def test_an_empty_frame_leaves_the_map_unchanged_and_bad_input_errors() -> None:
    m = ElevationMap(CFG)
    m.fuse_points([[0.0, 0.0, 0.1]], 1e-4, 0.0)
    before = m.height.copy(), m.variance.copy(), m.time_s.copy()
    K = CameraIntrinsics.from_fov(16, 12, 58.0)
    for depth in (np.full((12, 16), np.nan), np.zeros((12, 16)), np.full((12, 16), 50.0)):
        counts = m.fuse_depth(depth, K, np.eye(4), 1.0, DepthModel(min_m=0.2, max_m=3.0))
        assert counts.points == 0 and counts.cells == 0
    assert m.frames_empty == 3 and m.frames_fused == 0
    for a, b in zip(before, (m.height, m.variance, m.time_s)):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(PerceptionError, match=r"shape \(16, 12\).*\(12, 16\)"):
        m.fuse_depth(np.ones((16, 12)), K, np.eye(4), 1.0, DepthModel())
    with pytest.raises(PerceptionError, match="rigid"):
        m.fuse_depth(np.ones((12, 16)), K, np.full((4, 4), np.nan), 1.0, DepthModel())
    with pytest.raises(ConfigError, match=r"\(N, 3\)"):
        m.fuse_points(np.ones((3, 2)), 1e-4, 0.0)
    with pytest.raises(ConfigError, match="positive"):
        m.fuse_points(np.ones((1, 3)), 0.0, 0.0)
    with pytest.raises(ConfigError, match="whole number"):
        ElevationMapConfig(size_m=1.0, cell_m=0.03)


def test_an_assumed_plane_fills_only_unmeasured_cells_and_yields_to_measurements() -> None:
    m = ElevationMap(CFG)
    m.fuse_points([[0.025, 0.025, 0.3]], 1e-4, 0.0)
    # a 0.4 x 0.2 m rectangle turned by 90 deg: 0.2 m along x, 0.4 m along y
    n = m.assume_plane((0.0, 0.0), np.pi / 2, 0.2, 0.1, (0.1, 0.5, 0.0), 0.05, 0.0)
    assert n == 4 * 8 - 1                                     # 4 x 8 cells, the measured one kept
    assert m.filled_height_at(0.025, 0.025) == pytest.approx(0.3)
    assert m.filled_height_at(-0.075, 0.175) == pytest.approx(0.1 + 0.5 * -0.075)
    assert not m.observed_at(-0.075, 0.175) and np.isnan(m.height_at(-0.075, 0.175))
    assert m.observed_at(0.025, 0.025) and m.observed.sum() == 1
    # a measurement 0.1 m off a prior of sigma 0.05 m (gate 3): fused, nearly all weight on it
    m.fuse_points([[-0.075, 0.175, 0.0]], 1e-4, 0.0)
    k = 0.05 ** 2 / (0.05 ** 2 + 1e-4)
    assert m.height_at(-0.075, 0.175) == pytest.approx(0.0625 * (1 - k))
    assert m.observed_at(-0.075, 0.175)


def test_the_filled_grid_follows_new_values_and_new_cells() -> None:
    m = ElevationMap(CFG)
    m.fuse_points([[-0.3, 0.0, 0.0], [0.3, 0.0, 0.2]], 1e-4, 0.0)
    assert m.filled_height_at(-0.2, 0.0) == pytest.approx(0.0)            # filled from x = -0.3
    m.fuse_points([[-0.3, 0.0, 0.5]], 1e-4, 0.0)                           # gated: replaced, same cells
    assert m.filled_height_at(-0.2, 0.0) == pytest.approx(0.5)
    m.fuse_points([[-0.125, 0.0, -0.1]], 1e-4, 0.0)                        # a new cell nearer
    assert m.filled_height_at(-0.175, 0.0) == pytest.approx(-0.1)
