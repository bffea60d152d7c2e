"""The RealSense adapter against pyrealsense2's own intrinsics and deprojection (skipped without it)."""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.errors import PerceptionError
from quadrupedgpt.perception.projection import ProjectionConfig, frame_to_points
from quadrupedgpt.robot.realsense import frame_from_arrays, intrinsics_from_rs

rs = pytest.importorskip("pyrealsense2", reason="pyrealsense2 (the [go2] extra) or libusb-1.0 is missing",
                         exc_type=ImportError)


def d435i_colour_intrinsics() -> rs.intrinsics:
    """Values of the kind a D435i reports for its 640 x 480 colour stream."""
    intr = rs.intrinsics()
    intr.width, intr.height = 640, 480
    intr.fx, intr.fy, intr.ppx, intr.ppy = 615.9, 616.2, 322.4, 238.7
    intr.model = rs.distortion.inverse_brown_conrady
    intr.coeffs = [0.0, 0.0, 0.0, 0.0, 0.0]
    return intr


def test_intrinsics_carry_over():
    K = intrinsics_from_rs(d435i_colour_intrinsics())
    assert (K.width, K.height) == (640, 480)
    assert (K.fx, K.fy, K.cx, K.cy) == pytest.approx((615.9, 616.2, 322.4, 238.7))


def test_back_projection_matches_rs2_deproject_pixel_to_point():
    intr = d435i_colour_intrinsics()
    K = intrinsics_from_rs(intr)
    rng = np.random.default_rng(3)
    depth_raw = rng.integers(300, 4000, (480, 640)).astype(np.uint16)   # millimetres
    depth_raw[::7, ::5] = 0                                              # holes: no return
    frame = frame_from_arrays(np.zeros((480, 640, 3), np.uint8), depth_raw, 0.001, K, np.eye(4))
    cloud = frame_to_points(frame, ProjectionConfig(min_depth_m=0.1, max_depth_m=5.0))
    assert len(cloud) == np.count_nonzero(depth_raw)
    pick = rng.choice(len(cloud), 300, replace=False)
    for k in pick:
        v, u = divmod(int(cloud.pixels[k]), 640)
        expected = rs.rs2_deproject_pixel_to_point(intr, [float(u), float(v)], float(depth_raw[v, u]) * 0.001)
        np.testing.assert_allclose(cloud.points[k], expected, rtol=1e-5, atol=1e-6)


def test_projection_round_trip_with_rs2_project_point_to_pixel():
    intr = d435i_colour_intrinsics()
    K = intrinsics_from_rs(intr)
    u, v = rs.rs2_project_point_to_pixel(intr, [0.3, -0.2, 1.7])
    assert u == pytest.approx(K.fx * 0.3 / 1.7 + K.cx) and v == pytest.approx(K.fy * -0.2 / 1.7 + K.cy)


def test_bad_arrays_are_perception_errors():
    K = intrinsics_from_rs(d435i_colour_intrinsics())
    with pytest.raises(PerceptionError, match="aligned depth"):
        frame_from_arrays(np.zeros((480, 640, 3), np.uint8), np.zeros((240, 320), np.uint16), 0.001, K, np.eye(4))
    with pytest.raises(PerceptionError, match="uint8"):
        frame_from_arrays(np.zeros((480, 640, 3)), np.zeros((480, 640), np.uint16), 0.001, K, np.eye(4))


def test_distortion_is_warned_about(caplog):
    intr = d435i_colour_intrinsics()
    intr.coeffs = [0.12, -0.25, 0.0, 0.0, 0.1]
    with caplog.at_level("WARNING"):
        intrinsics_from_rs(intr)
    assert "distortion" in caplog.text
