"""The robot's elevation mapping loop: depth frames and foot contacts into one :class:`ElevationMap`.

:meth:`ElevationMapper.start` (before the controller's first query; elevation_mapping's planar
initialisation): the ground of the *start area* (a rectangle of ``prior_half_length_m`` x
``prior_half_width_m`` about the base), which the camera cannot see (it sees from 0.48 m ahead of
the base), is assumed on the plane through the feet (:func:`feet_plane`, variance
``prior_sigma_m^2``); those cells stay *unobserved* for :meth:`observed_at`. Until a cell is
measured, the plane is re-fitted whenever a foot stands still inside the start area, from each
foot's latest such contact: in the episodes the robot starts with its feet 5 mm above the ground.

Why: without a prior, the nearest-cell fill puts a step halfway between the front feet and the first
tread seen (on the stairs the first edge lies 0.5 m from the start) and the front feet stepped onto
it: 3 falls in 10 stairs episodes. A plane that followed the feet *anywhere* tilted as the front feet
climbed the first step and turned the unseen lower tread before it into a ramp: 10 falls in 20 on
the upward stairs.

Each depth frame (:meth:`add_depth`): re-centre the map on the base, then fuse the frame with
``T_world_cam = T_world_base @ T_base_cam`` (the *estimated* base pose times the camera's mount,
:func:`~quadrupedgpt.robot.depth_camera.mount_transform`), the legs cut out of it given the joint
angles (on a slope the camera sees a foot swinging far forward; a map with that foot in it put a
14 cm bump where the foot was to land). A foot standing in contact (:meth:`add_feet`) is a height
measurement of the ground under it, its centre minus the foot radius with variance
``foot_sigma_m^2``, where nothing was measured before (under the body at the start, where the camera
never looked): where the camera has measured, its heights are within millimetres, while a foot's
height carries the estimator's drift on a robot and, in simulation, a foot that lands hard can stick
up to 4 cm deep in the height field (on the 0.4 slope a foot stuck 3.8 cm deep; fused, that dip
made the controller take the slope for an edge, and the Go2 fell).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.elevation import ElevationMap, ElevationMapConfig
from quadrupedgpt.estimation.elevation_fusion import FusionCounts
from quadrupedgpt.robot.depth_camera import DepthCameraConfig, mount_transform
from quadrupedgpt.robot.go2 import FOOT_RADIUS_M, leg_points


@dataclass(frozen=True)
class ElevationMapperConfig:
    """The map, the camera, and how feet, legs and the start prior enter (m)."""

    map: ElevationMapConfig = field(default_factory=ElevationMapConfig)
    camera: DepthCameraConfig = field(default_factory=DepthCameraConfig)
    foot_sigma_m: float = 0.01
    foot_speed_mps: float = 0.1
    self_radius_m: float = 0.045
    prior_half_length_m: float = 0.5
    prior_half_width_m: float = 0.3
    prior_sigma_m: float = 0.05

    def __post_init__(self) -> None:
        if not (self.foot_sigma_m > 0 and self.prior_sigma_m > 0 and self.self_radius_m >= 0
                and self.prior_half_length_m >= 0 and self.prior_half_width_m >= 0):
            raise ConfigError("need foot_sigma_m, prior_sigma_m > 0 and non-negative radius and sizes")


class ElevationMapper:
    """Holds the map and the camera's mount; :meth:`ground` is the query a controller takes."""

    def __init__(self, config: ElevationMapperConfig | None = None):
        self.config = config = config or ElevationMapperConfig()
        self.map = ElevationMap(config.map)
        self.mount = mount_transform(config.camera)
        self.intrinsics = config.camera.intrinsics
        self.contacts = np.zeros((4, 3))             # each foot's latest contact in the start area
        self._start: tuple[float, float, float] | None = None    # start area centre x, y and yaw

    def start(self, foot_pos: np.ndarray, base_to_world: np.ndarray, time_s: float) -> None:
        """Centre on the base and assume the plane through the feet (4, 3) in the start area; the
        feet become measurements only through :meth:`add_feet` (call it next if they stand)."""
        T = _pose(base_to_world)
        feet = np.asarray(foot_pos, dtype=float)
        if feet.shape != (4, 3) or not np.all(np.isfinite(feet)):
            raise ConfigError(f"need finite foot_pos (4, 3), got shape {feet.shape}")
        self.map.move_to((T[0, 3], T[1, 3]))
        self._start = (float(T[0, 3]), float(T[1, 3]), float(np.arctan2(T[1, 0], T[0, 0])))
        self.contacts = feet - np.array([0.0, 0.0, FOOT_RADIUS_M])
        self._assume_start_area(time_s)

    def restart(self, foot_pos: np.ndarray, base_to_world: np.ndarray, time_s: float) -> None:
        """Forget the whole map and :meth:`start` again where the robot stands (after its pose estimate
        was re-anchored: the old cells were registered at a pose that no longer holds)."""
        self.map.clear()
        self.start(foot_pos, base_to_world, time_s)

    def _assume_start_area(self, time_s: float) -> None:
        x0, y0, yaw = self._start
        cfg = self.config
        self.map.assume_plane((x0, y0), yaw, cfg.prior_half_length_m, cfg.prior_half_width_m,
                              feet_plane(self.contacts, yaw), cfg.prior_sigma_m, time_s)

    def _in_start_area(self, xy: np.ndarray) -> np.ndarray:
        x0, y0, yaw = self._start
        c, s = np.cos(yaw), np.sin(yaw)
        dx, dy = xy[:, 0] - x0, xy[:, 1] - y0
        return (np.abs(c * dx + s * dy) <= self.config.prior_half_length_m) & \
            (np.abs(-s * dx + c * dy) <= self.config.prior_half_width_m)

    def add_depth(self, depth: np.ndarray, base_to_world: np.ndarray, time_s: float,
                  q: np.ndarray | None = None) -> FusionCounts:
        """Fuse one depth frame (H, W) m taken at ``time_s`` with the base at ``base_to_world`` (4, 4);
        with the joint angles ``q`` (12,) the legs (thigh joint-knee-foot segments, within
        ``self_radius_m``) are cut out of the frame first."""
        T = _pose(base_to_world)
        legs = None
        if q is not None:
            pts = leg_points(q) @ T[:3, :3].T + T[:3, 3]                     # (4, 3, 3) world
            legs = np.concatenate([pts[:, 0:2], pts[:, 1:3]])                # (8, 2, 3) segments
        self.map.move_to((T[0, 3], T[1, 3]))
        return self.map.fuse_depth(depth, self.intrinsics, T @ self.mount, time_s, self.config.camera.depth,
                                   exclude_segments=legs, exclude_radius_m=self.config.self_radius_m)

    def add_feet(self, foot_pos: np.ndarray, contact: ArrayLike, time_s: float,
                 foot_vel: np.ndarray | None = None) -> FusionCounts:
        """Fuse the ground under the feet in ``contact`` (4,) bool (FL, FR, RL, RR), from foot centres
        (4, 3) (world m), into cells no depth frame or foot has measured yet; with ``foot_vel``
        (4, 3) m/s only feet slower than ``foot_speed_mps`` (standing, not landing or slipping: an
        impact presses a foot a centimetre into the ground)."""
        feet = np.asarray(foot_pos, dtype=float)
        on = np.asarray(contact, dtype=bool)
        if feet.shape != (4, 3) or on.shape != (4,):
            raise ConfigError(f"need foot_pos (4, 3) and contact (4,), got {feet.shape} and {on.shape}")
        if foot_vel is not None:
            on = on & (np.linalg.norm(np.asarray(foot_vel, dtype=float), axis=1) < self.config.foot_speed_mps)
        if not on.any():
            return FusionCounts()
        ground = feet - np.array([0.0, 0.0, FOOT_RADIUS_M])
        new = on & ~self.map.observed_at(ground[:, 0], ground[:, 1])
        counts = self.map.fuse_points(ground[new], self.config.foot_sigma_m ** 2, time_s)
        if self._start is not None:
            inside = on & self._in_start_area(ground[:, :2])
            if inside.any():
                self.contacts[inside] = ground[inside]
                self._assume_start_area(time_s)
        return counts

    def ground(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Filled ground height (m) at world points: what ``MPCController(ground_height=...)`` takes."""
        return self.map.filled_height_at(x, y)

    def observed_at(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Whether the ground at world points was ever seen or stood on (not merely assumed)."""
        return self.map.observed_at(x, y)


def feet_plane(points: np.ndarray, yaw_rad: float) -> tuple[float, float, float]:
    """The plane ``z = a + b x + c y`` through the centroid of the feet's ground points (4, 3) (FL, FR,
    RL, RR) with its slopes from pair averages in the heading frame (front pair against rear pair
    along the heading, left pair against right pair across it), as the controller's blind ground
    plane: a least-squares fit would tilt with the diagonal pairs of a trot that stand at different
    heights (one pair still at the start's height, the other just landed)."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    fwd = points[:, 0] * c + points[:, 1] * s
    left = -points[:, 0] * s + points[:, 1] * c
    z = points[:, 2]

    def pair_slope(coord: np.ndarray, first: list[int], second: list[int]) -> float:
        run = coord[first].mean() - coord[second].mean()
        return 0.0 if abs(run) < 0.05 else float((z[first].mean() - z[second].mean()) / run)

    k_fwd, k_left = pair_slope(fwd, [0, 1], [2, 3]), pair_slope(left, [0, 2], [1, 3])
    b, k = k_fwd * c - k_left * s, k_fwd * s + k_left * c
    centre = points.mean(axis=0)
    return float(centre[2] - b * centre[0] - k * centre[1]), float(b), float(k)


def _pose(base_to_world: np.ndarray) -> np.ndarray:
    T = np.asarray(base_to_world, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ConfigError(f"base_to_world must be a finite 4 x 4 transform, got shape {T.shape}")
    return T
