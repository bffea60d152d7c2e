"""Scripted camera poses for mapping without a walking robot: a head camera that stops on a grid of
free spots and turns on the spot.

Spots lie on a square grid of ``spacing_m`` inside the rooms, each at least ``clearance_m`` from every
instance footprint that a robot cannot stand on (walls, objects, stairs, slopes; flat patches and
the floor are fine). The spots are visited row by row (boustrophedon); at each the camera turns
through ``n_yaw`` headings 360/n_yaw degrees apart, ``height_m`` above the floor, ``pitch_down_deg``
below the horizon (the Go2 head camera: ~0.34 m, 15 degrees). Optionally the camera then circles
each object, looking at it, so that every side of every object is seen where there is room.
"""

from __future__ import annotations

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.perception.camera_pose import pose_from_yaw_pitch
from quadrupedgpt.world.build import World

STANDABLE = frozenset({"floor", "grass", "gravel", "mattress"})


def free_spots(world: World, spacing_m: float = 1.5, clearance_m: float = 0.5) -> np.ndarray:
    """(N, 2) grid points (m) inside the rooms with ``clearance_m`` to every obstacle footprint."""
    if spacing_m <= 0 or clearance_m < 0:
        raise ConfigError(f"need spacing_m > 0 and clearance_m >= 0, got {spacing_m}, {clearance_m}")
    rooms = world.spec.rooms
    boxes = [(np.asarray(r.min_xy), np.asarray(r.max_xy)) for r in rooms] or [world.bounds]
    pts = []
    for lo, hi in boxes:
        n = np.maximum(np.floor((hi - lo) / spacing_m).astype(int), 1)
        off = lo + ((hi - lo) - (n - 1) * spacing_m) / 2
        for row in range(n[1]):
            xs = off[0] + np.arange(n[0]) * spacing_m
            xs = xs if row % 2 == 0 else xs[::-1]
            pts += [(x, off[1] + row * spacing_m) for x in xs]
    p = np.array(pts, float).reshape(-1, 2)
    return p[_clear(world, p, clearance_m)]


def _clear(world: World, points: np.ndarray, clearance_m: float) -> np.ndarray:
    """Which points lie inside a room (if the world has rooms) with ``clearance_m`` to every obstacle."""
    p = np.asarray(points, float).reshape(-1, 2)
    rooms = world.spec.rooms
    keep = np.zeros(len(p), bool) if rooms else np.ones(len(p), bool)
    for r in rooms:
        keep |= np.all((p >= r.min_xy) & (p <= r.max_xy), axis=1)
    for inst in world.instances.values():
        if inst.category not in STANDABLE:
            keep &= inst.footprint.distance(p) >= clearance_m
    return keep


def orbit_views(world: World, distance_m: float = 0.7, n_views: int = 8,
                clearance_m: float = 0.4) -> list[tuple[float, float, float]]:
    """(x, y, yaw) views that circle each object: ``n_views`` points ``distance_m`` outside its
    footprint's bounding circle, facing its centre, kept where they have ``clearance_m``."""
    out = []
    for inst in world.instances.values():
        if inst.category in STANDABLE or inst.category == "wall":
            continue
        c = inst.footprint.centroid_xy
        r = float(np.max(np.linalg.norm(inst.footprint.polygon - c, axis=1))) + distance_m
        a = 2 * np.pi * np.arange(n_views) / n_views
        pts = c + r * np.c_[np.cos(a), np.sin(a)]
        for (x, y), ok, ang in zip(pts, _clear(world, pts, clearance_m), a, strict=True):
            if ok:
                out.append((float(x), float(y), float(ang + np.pi)))
    return out


def scripted_poses(world: World, spacing_m: float = 1.5, clearance_m: float = 0.5, n_yaw: int = 8,
                   height_m: float = 0.34, pitch_down_deg: float = 15.0,
                   max_spots: int | None = None, orbit: bool = False) -> list[np.ndarray]:
    """Camera-to-world poses (4 x 4, optical convention) for the tour described in the module; with
    ``orbit`` the tour ends by circling every object (:func:`orbit_views`)."""
    if n_yaw < 1:
        raise ConfigError(f"n_yaw must be at least 1, got {n_yaw}")
    spots = free_spots(world, spacing_m, clearance_m)
    if max_spots is not None:
        spots = spots[np.linspace(0, len(spots) - 1, min(max_spots, len(spots))).astype(int)] if len(spots) else spots
    if len(spots) == 0:
        raise ConfigError(f"world {world.name!r} has no free spot with {clearance_m} m clearance")
    pitch = np.deg2rad(pitch_down_deg)
    views = [(x, y, 2 * np.pi * k / n_yaw) for x, y in spots for k in range(n_yaw)]
    if orbit:
        views += orbit_views(world)
    return [pose_from_yaw_pitch((x, y, height_m), yaw, pitch) for x, y, yaw in views]
