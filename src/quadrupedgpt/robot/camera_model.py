"""What a depth camera is, below any use of it: pinhole intrinsics, the optical-to-MuJoCo frame change,
and a D435i-like depth noise model.

Optical frame: x right, y down, z forward. MuJoCo's camera frame: x right, y up, looking along -z, so
``R_mujoco = R_optical @ OPTICAL_TO_MUJOCO`` with ``OPTICAL_TO_MUJOCO = diag(1, -1, -1)``.

:class:`DepthModel` mimics an Intel RealSense D435i. Stereo depth z = f b / d from disparity d (px):
an error of ``subpixel`` px in d gives sigma_z(z) = z^2 * subpixel / (f_px * baseline), with f_px the
focal length in pixels of the sensor's native depth stream (385 px for the D435i at 640 x 480), whatever
the rendered image size. Returns exist only in [min_m, max_m] (with ``true_range_only``, only where
the true depth lies there too); a fraction ``dropout`` of the pixels
randomly returns nothing; and where the true disparity is not locally planar (a depth discontinuity,
the D435i's typical holes at object and step edges) a pixel returns nothing with probability
``edge_dropout``. On a plane the disparity f b / z is affine in the pixel coordinates, so its second
difference along a row or column is zero; a pixel is an *edge* pixel where the magnitude of either second
difference (in native disparity px) exceeds ``edge_disparity_px``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import ConfigError

OPTICAL_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])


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
    def from_fov(cls, width: int, height: int, fovy_deg: float) -> CameraIntrinsics:
        """Square pixels; vertical field of view ``fovy_deg`` (MuJoCo's convention)."""
        fy = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2)
        return cls(width, height, fy, fy, (width - 1) / 2, (height - 1) / 2)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


@dataclass(frozen=True)
class DepthModel:
    """D435i-like depth: valid range (m), optional noise (baseline m, subpixel disparity error px,
    native focal length px), ``dropout`` the fraction of valid pixels that randomly return nothing,
    ``edge_dropout`` the chance that a pixel at a depth discontinuity (second difference of the native
    disparity above ``edge_disparity_px``) returns nothing."""

    min_m: float = 0.1
    max_m: float = 10.0
    noise: bool = False
    baseline_m: float = 0.050
    subpixel: float = 0.08
    focal_px: float = 385.0
    dropout: float = 0.0
    edge_dropout: float = 0.0
    edge_disparity_px: float = 1.0
    # no return where the true depth is out of range (the sky): without it a far pixel's noise
    # (sigma grows with z^2: about 3 km at 860 m) can land it in range as a phantom point
    true_range_only: bool = False

    def __post_init__(self) -> None:
        if not 0 < self.min_m < self.max_m:
            raise ConfigError(f"depth range needs 0 < min_m < max_m, got {self.min_m}, {self.max_m}")
        if not 0.0 <= self.dropout < 1.0:
            raise ConfigError(f"dropout must lie in [0, 1), got {self.dropout}")
        if not 0.0 <= self.edge_dropout <= 1.0:
            raise ConfigError(f"edge_dropout must lie in [0, 1], got {self.edge_dropout}")
        if not self.edge_disparity_px > 0:
            raise ConfigError(f"edge_disparity_px must be positive, got {self.edge_disparity_px}")
        if not (self.baseline_m > 0 and self.focal_px > 0 and self.subpixel >= 0):
            raise ConfigError(f"need baseline_m > 0, focal_px > 0, subpixel >= 0, got {self.baseline_m}, "
                              f"{self.focal_px}, {self.subpixel}")

    def sigma_m(self, z_m: np.ndarray) -> np.ndarray:
        """Standard deviation (m) of the depth error at depth ``z_m``: z^2 subpixel / (f_px b)."""
        z = np.asarray(z_m, dtype=np.float64)
        return z ** 2 * self.subpixel / (self.focal_px * self.baseline_m)

    def edges(self, z: np.ndarray) -> np.ndarray:
        """(H, W) bool: pixels where the true disparity f b / z bends by more than
        ``edge_disparity_px`` (row or column second difference); no-return pixels count as far."""
        with np.errstate(divide="ignore", invalid="ignore"):
            disp = np.where(z > 0, self.focal_px * self.baseline_m / z, 0.0)
        out = np.zeros(z.shape, dtype=bool)
        t = self.edge_disparity_px
        out[1:-1, :] |= np.abs(disp[2:, :] - 2 * disp[1:-1, :] + disp[:-2, :]) > t
        out[:, 1:-1] |= np.abs(disp[:, 2:] - 2 * disp[:, 1:-1] + disp[:, :-2]) > t
        return out

    def apply(self, z: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Noisy, range-limited float32 depth (m) from the true depth ``z`` (m); 0 = no return."""
        z = z_true = z.astype(np.float64)
        edge = self.edges(z) if self.edge_dropout > 0 else None
        if self.noise:
            z = z + rng.standard_normal(z.shape) * self.sigma_m(z)
        valid = (z >= self.min_m) & (z <= self.max_m)
        if self.true_range_only:
            valid &= (z_true >= self.min_m) & (z_true <= self.max_m)
        if self.dropout > 0:
            valid &= rng.random(z.shape) >= self.dropout
        if edge is not None:
            valid &= ~(edge & (rng.random(z.shape) < self.edge_dropout))
        return np.where(valid, z, 0.0).astype(np.float32)


def backproject(depth: np.ndarray, fx: float, fy: float, cx: float, cy: float,
                min_depth_m: float, max_depth_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame points ``(N, 3)`` float32 and flat pixel indices ``(N,)`` of the valid depth pixels
    (``min_depth_m < d <= max_depth_m``; 0 and NaN are no return): ``p_c = d ((u - cx) / fx,
    (v - cy) / fy, 1)`` for pixel column u, row v (optical frame: x right, y down, z forward)."""
    d = np.asarray(depth, dtype=np.float32)
    with np.errstate(invalid="ignore"):
        valid = (d > min_depth_m) & (d <= max_depth_m)  # NaN compares False
    pixels = np.flatnonzero(valid)
    z = d.ravel()[pixels]
    W = d.shape[1]
    v, u = np.divmod(pixels, W)
    x = (u.astype(np.float32) - np.float32(cx)) * (z / np.float32(fx))
    y = (v.astype(np.float32) - np.float32(cy)) * (z / np.float32(fy))
    return np.stack([x, y, z], axis=1), pixels
