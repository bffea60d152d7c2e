"""A robot-centred 2.5D elevation map fused from depth images and an estimated camera pose.

After elevation_mapping (Fankhauser et al., ANYmal) and grid_map. The grid is ``n x n`` cells of
``cell_m`` (4 m x 4 m of 4 cm by default), aligned with the odometry/world axes; rows run along y and
columns along x, as in :class:`~quadrupedgpt.terrain.grid.HeightGrid`. Cell ``(r, c)`` covers
``x in [(c0 + c) cell_m, (c0 + c + 1) cell_m)`` and ``y in [(r0 + r) cell_m, ...)`` for the map's integer
offset ``(r0, c0)``. :meth:`ElevationMap.move_to` re-centres it on the robot by whole cells: cells that
stay on the map keep their contents at their world positions (the stair under the body, out of the
camera's view), cells that enter are cleared.

Per cell: ``height`` (m, NaN where never observed), ``variance`` (m^2, at the cell's last update),
``time_s`` (of that update, NaN if never), ``assumed`` (holds only a prior, :meth:`assume_plane`).
Fusion (:mod:`.elevation_fusion`): the top surface of each frame's points in a cell (the points within
``surface_band_m`` of the highest) is one measurement, fused by a 1-D Kalman update with a
Mahalanobis gate; the variance grows by ``process_noise_m2_per_s`` per second since the cell's last
update. Why 4 cm cells: the terrains' own height fields are sampled every 5 cm (risers are ramps 5 cm
wide), the controller samples the ground 2-3 cm apart (edges, normals, shin clearance), and 2 cm
cells halved the RMSE on the stairs (the error sits on the risers) at 3 to 8 times the cost of an
update and of the nearest-cell fill (``python -m quadrupedgpt.bench.elevation_cost``).

Measurement variance of a depth point: that of its height from the depth noise
(:func:`~.depth_points.depth_points`) plus ``model_sigma_m^2`` (the spread of heights within a cell
and other model error) plus ``pose_variance_m2`` (the estimated pose's height
uncertainty).

Queries (finite world x, y broadcast together, like ``terrain.height_at``; :mod:`.elevation_query`):
:meth:`height_at` is NaN (or a caller's fallback) where the cell under the point was never observed;
:meth:`filled_height_at` fills every unobserved cell with its nearest observed cell's height (a step
stays a step) and interpolates bilinearly between cell centres: the query for a controller;
:meth:`observed_at` says whether the cell under a point was ever observed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.depth_points import depth_points, near_segments
from quadrupedgpt.estimation.elevation_fusion import FusionCounts, kalman_update, top_surface_per_cell
from quadrupedgpt.estimation.elevation_query import bilinear, cell_of, nearest_index
from quadrupedgpt.robot.camera_model import CameraIntrinsics, DepthModel


@dataclass(frozen=True)
class ElevationMapConfig:
    """``size_m`` side of the square map, ``cell_m`` its cell (a whole number of cells per side);
    ``gate_sigma`` the Mahalanobis gate; ``surface_band_m`` the band below a cell's highest point of
    a frame whose points make its surface; ``process_noise_m2_per_s`` the variance growth of a cell per
    second; ``model_sigma_m`` and ``pose_variance_m2`` are added to each depth point's variance."""

    size_m: float = 4.0
    cell_m: float = 0.04
    gate_sigma: float = 3.0
    surface_band_m: float = 0.03
    process_noise_m2_per_s: float = 1e-4
    model_sigma_m: float = 0.005
    pose_variance_m2: float = 0.0

    def __post_init__(self) -> None:
        if not (0.005 <= self.cell_m <= 0.5 and self.size_m >= 4 * self.cell_m):
            raise ConfigError(f"need 0.005 <= cell_m <= 0.5 and size_m >= 4 cells, got cell_m={self.cell_m},"
                              f" size_m={self.size_m}")
        if abs(self.size_m / self.cell_m - round(self.size_m / self.cell_m)) > 1e-6:
            raise ConfigError(f"size_m={self.size_m} must be a whole number of cells of {self.cell_m} m")
        if not (self.gate_sigma > 0 and self.process_noise_m2_per_s >= 0 and self.model_sigma_m >= 0
                and self.pose_variance_m2 >= 0 and self.surface_band_m >= 0):
            raise ConfigError("need gate_sigma > 0 and process_noise_m2_per_s, model_sigma_m, "
                              "pose_variance_m2, surface_band_m >= 0")

    @property
    def n_cells(self) -> int:
        """Cells per side."""
        return round(self.size_m / self.cell_m)


class ElevationMap:
    """The map; see the module docstring. Starts empty, centred on ``center_xy`` (m)."""

    def __init__(self, config: ElevationMapConfig = ElevationMapConfig(),
                 center_xy: tuple[float, float] = (0.0, 0.0)):
        self.config = config
        n = config.n_cells
        self.height = np.full((n, n), np.nan)
        self.variance = np.full((n, n), np.inf)
        self.time_s = np.full((n, n), np.nan)
        self.assumed = np.zeros((n, n), dtype=bool)
        self.origin_rc = self._origin_for(center_xy)
        self.frames_fused = 0
        self.frames_empty = 0
        self._filled: np.ndarray | None = None
        self._fill_index: tuple[np.ndarray, np.ndarray] | bool | None = None

    # -- geometry --------------------------------------------------------------------------------
    def _origin_for(self, xy: tuple[float, float]) -> tuple[int, int]:
        x, y = float(xy[0]), float(xy[1])
        if not (np.isfinite(x) and np.isfinite(y)):
            raise ConfigError(f"map centre must be finite, got {xy!r}")
        half = self.config.n_cells // 2
        return int(np.floor(y / self.config.cell_m)) - half, int(np.floor(x / self.config.cell_m)) - half

    @property
    def observed(self) -> np.ndarray:
        """(n, n) bool: cells measured at least once (since they entered the map); cells that hold
        only an assumed prior (:meth:`assume_plane`) are not observed."""
        return np.isfinite(self.height) & ~self.assumed

    def move_to(self, center_xy: tuple[float, float]) -> None:
        """Re-centre on ``center_xy`` (m) by whole cells; cells leaving the map are dropped, cells
        entering it are cleared, the rest keep their world positions."""
        r0, c0 = self._origin_for(center_xy)
        dr, dc = r0 - self.origin_rc[0], c0 - self.origin_rc[1]
        if dr == 0 and dc == 0:
            return
        for name, fill in (("height", np.nan), ("variance", np.inf), ("time_s", np.nan), ("assumed", False)):
            setattr(self, name, _shifted(getattr(self, name), dr, dc, fill))
        self.origin_rc = (r0, c0)
        self._invalidate()

    def clear(self) -> None:
        """Forget every cell (the map's position stays): what a robot does when its pose estimate was
        lost, e.g. rolling over after a fall, so that no cell stays registered at the old pose."""
        self.height[:] = np.nan
        self.variance[:] = np.inf
        self.time_s[:] = np.nan
        self.assumed[:] = False
        self._invalidate()

    # -- fusion ----------------------------------------------------------------------------------
    def fuse_points(self, points: np.ndarray, variance: np.ndarray | float, time_s: float) -> FusionCounts:
        """Fuse world points ``(N, 3)`` (m) with height variances ``(N,)`` (m^2; or one for all) taken
        at ``time_s``: per cell the top surface (mean of the points within ``surface_band_m`` of the
        highest), then the Kalman update. Points off the map or not
        finite are ignored. Foot contacts go through here too (small variance)."""
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ConfigError(f"points must be an (N, 3) array, got shape {p.shape}")
        var = np.broadcast_to(np.asarray(variance, dtype=float), (len(p),))
        if np.any(~(var > 0)):
            raise ConfigError("point variances must be positive")
        if not np.isfinite(time_s):
            raise ConfigError(f"time_s must be finite, got {time_s}")
        n, cell = self.config.n_cells, self.config.cell_m
        with np.errstate(invalid="ignore"):
            c = np.floor(p[:, 0] / cell) - self.origin_rc[1]
            r = np.floor(p[:, 1] / cell) - self.origin_rc[0]
            keep = (c >= 0) & (c < n) & (r >= 0) & (r < n) & np.isfinite(p[:, 2])
        if not keep.any():
            return FusionCounts()
        flat = r[keep].astype(np.int64) * n + c[keep].astype(np.int64)
        cells, z, var_z = top_surface_per_cell(flat, p[keep, 2], var[keep], n * n, self.config.surface_band_m)
        new = not np.all(np.isfinite(self.height.ravel()[cells]))
        fused, replaced = kalman_update(self.height.ravel(), self.variance.ravel(), self.time_s.ravel(),
                                        cells, z, var_z, float(time_s), self.config.gate_sigma,
                                        self.config.process_noise_m2_per_s)
        self.assumed.ravel()[cells] = False
        self._invalidate(new_cells=new)
        return FusionCounts(int(keep.sum()), fused, replaced)

    def assume_plane(self, center_xy: tuple[float, float], yaw_rad: float, half_length_m: float,
                     half_width_m: float, plane: tuple[float, float, float], sigma_m: float,
                     time_s: float) -> int:
        """A prior where nothing was measured yet: the unobserved cells (empty or assumed before)
        whose centres lie in the rectangle of ``half_length_m`` x ``half_width_m`` about
        ``center_xy``, turned by ``yaw_rad``, take the height ``a + b x + c y`` of
        ``plane = (a, b, c)`` with variance ``sigma_m^2`` (elevation_mapping's planar initialisation
        under the robot, whose camera cannot see the ground beneath and just ahead of it). They stay
        unobserved for :meth:`observed_at` and :meth:`height_at`, and the first measurement fuses
        with (or, gated, replaces) the prior. Returns the number of cells set."""
        if not (sigma_m > 0 and half_length_m >= 0 and half_width_m >= 0):
            raise ConfigError("assume_plane needs sigma_m > 0 and non-negative half sizes")
        # the window of cells that can lie in the rectangle (its bounding circle)
        cell, n = self.config.cell_m, self.config.n_cells
        reach = float(np.hypot(half_length_m, half_width_m))
        r0, c0 = self.origin_rc
        lo_r = max(int(np.floor((center_xy[1] - reach) / cell)) - r0, 0)
        hi_r = min(int(np.floor((center_xy[1] + reach) / cell)) - r0 + 1, n)
        lo_c = max(int(np.floor((center_xy[0] - reach) / cell)) - c0, 0)
        hi_c = min(int(np.floor((center_xy[0] + reach) / cell)) - c0 + 1, n)
        if lo_r >= hi_r or lo_c >= hi_c:
            return 0
        X = ((c0 + np.arange(lo_c, hi_c) + 0.5) * cell)[None, :]
        Y = ((r0 + np.arange(lo_r, hi_r) + 0.5) * cell)[:, None]
        dx, dy = X - center_xy[0], Y - center_xy[1]
        c, s = np.cos(yaw_rad), np.sin(yaw_rad)
        win = (slice(lo_r, hi_r), slice(lo_c, hi_c))
        inside = (np.abs(c * dx + s * dy) <= half_length_m) & (np.abs(-s * dx + c * dy) <= half_width_m)
        cells = inside & (self.assumed[win] | ~np.isfinite(self.height[win]))
        if not cells.any():
            return 0
        a, b, k = plane
        new = not np.all(np.isfinite(self.height[win][cells]))
        self.height[win][cells] = (a + b * X + k * Y)[cells]
        self.variance[win][cells] = sigma_m ** 2
        self.time_s[win][cells] = time_s
        self.assumed[win][cells] = True
        self._invalidate(new_cells=bool(new))
        return int(cells.sum())

    def fuse_depth(self, depth: np.ndarray, intrinsics: CameraIntrinsics, cam_to_world: np.ndarray,
                   time_s: float, depth_model: DepthModel, exclude_segments: np.ndarray | None = None,
                   exclude_radius_m: float = 0.045) -> FusionCounts:
        """Fuse a depth image (H, W) in m along the optical axis (0 or NaN: no return) seen from
        ``cam_to_world`` (4, 4, optical frame: the estimated base pose times the camera mount).
        Points within ``exclude_radius_m`` of a segment of ``exclude_segments`` (K, 2, 3) world m (the
        robot's own legs) are dropped. A frame with no valid return leaves the map unchanged, counts
        in ``frames_empty`` and returns ``points == 0``; a shape other than the intrinsics' is a
        :class:`PerceptionError`."""
        pw, var = depth_points(depth, intrinsics, cam_to_world, depth_model)
        if len(pw) == 0:
            self.frames_empty += 1
            return FusionCounts()
        cfg = self.config
        var += cfg.model_sigma_m ** 2 + cfg.pose_variance_m2
        if exclude_segments is not None:
            keep = ~near_segments(pw, np.asarray(exclude_segments, dtype=float), exclude_radius_m)
            pw, var = pw[keep], var[keep]
        counts = self.fuse_points(pw, var, time_s)
        self.frames_fused += 1
        return counts

    # -- queries -------------------------------------------------------------------------------
    def filled(self) -> np.ndarray:
        """(n, n) heights with every cell without a value (neither measured nor assumed) set to the
        nearest such cell's height (all NaN while the map is empty); recomputed on demand after a
        change, the nearest-cell indices only when the set of cells with a value changed."""
        if self._filled is None:
            if self._fill_index is None:
                self._fill_index = nearest_index(self.height)
            self._filled = self.height if self._fill_index is False else self.height[self._fill_index]
        return self._filled

    def observed_at(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Whether the cell under each point was observed (False off the map)."""
        r, c, inside = cell_of(x, y, self.origin_rc, self.config.cell_m, self.config.n_cells)
        return inside & np.isfinite(self.height[r, c]) & ~self.assumed[r, c]

    def known_at(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Whether the cell under each point has a height, observed or assumed (False off the map)."""
        r, c, inside = cell_of(x, y, self.origin_rc, self.config.cell_m, self.config.n_cells)
        return inside & np.isfinite(self.height[r, c])

    def filled_height_at(self, x: ArrayLike, y: ArrayLike, empty_m: float = np.nan) -> np.ndarray:
        """Ground height (m) from the filled grid, bilinear between cell centres; beyond the map the
        edge cells' heights; ``empty_m`` everywhere while the map has no observation at all."""
        grid = self.filled()
        if not np.isfinite(grid[0, 0]):
            return np.full(np.broadcast(np.asarray(x), np.asarray(y)).shape, float(empty_m))
        return bilinear(grid, self.origin_rc, self.config.cell_m, x, y)

    def height_at(self, x: ArrayLike, y: ArrayLike,
                  fallback: float | Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> np.ndarray:
        """As :meth:`filled_height_at` where the cell under the point was observed; elsewhere NaN, or
        ``fallback`` (a height in m, or a function ``(x, y) -> z`` such as the feet's ground plane)."""
        z = self.filled_height_at(x, y)
        seen = self.observed_at(x, y)
        if fallback is None:
            return np.where(seen, z, np.nan)
        other = fallback(*np.broadcast_arrays(x, y)) if callable(fallback) else fallback
        return np.where(seen, z, other)

    def variance_at(self, x: ArrayLike, y: ArrayLike, time_s: float) -> np.ndarray:
        """Height variance (m^2) of the cell under each point at ``time_s`` (with the process noise
        since its last update); inf where unobserved or off the map."""
        r, c, inside = cell_of(x, y, self.origin_rc, self.config.cell_m, self.config.n_cells)
        age = np.maximum(time_s - self.time_s[r, c], 0.0)
        with np.errstate(invalid="ignore"):
            v = self.variance[r, c] + self.config.process_noise_m2_per_s * age
        return np.where(inside & np.isfinite(v), v, np.inf)

    def cell_centers(self) -> tuple[np.ndarray, np.ndarray]:
        """(n,) x of the columns' centres and (n,) y of the rows' centres (m)."""
        k = np.arange(self.config.n_cells) + 0.5
        return (self.origin_rc[1] + k) * self.config.cell_m, (self.origin_rc[0] + k) * self.config.cell_m

    def _invalidate(self, new_cells: bool = True) -> None:
        """Values changed; ``new_cells``: the set of cells with a value may have changed too."""
        self._filled = None
        if new_cells:
            self._fill_index = None


def _shifted(a: np.ndarray, dr: int, dc: int, fill: float) -> np.ndarray:
    """``out[r, c] = a[r + dr, c + dc]`` where that lies on the grid, ``fill`` elsewhere."""
    n_r, n_c = a.shape
    out = np.full_like(a, fill)
    if abs(dr) < n_r and abs(dc) < n_c:
        out[max(0, -dr):n_r - max(0, dr), max(0, -dc):n_c - max(0, dc)] = \
            a[max(0, dr):n_r - max(0, -dr), max(0, dc):n_c - max(0, -dc)]
    return out
