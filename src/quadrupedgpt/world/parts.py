"""Geometric parts (one MuJoCo geom each) and the rigid placement of a part group on the floor.

A recipe returns parts in the local frame of an object or patch (origin at the footprint centre on the
floor, x along the object's length); :func:`place` moves them to ``xy`` and rotates them by ``yaw``:
p_world = (x, y, 0) + R_z(yaw) p_local, q_world = q_z(yaw) * q_local.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class HeightField:
    """A MuJoCo height field: ``heights`` (nrow, ncol) in [0, 1], scaled by ``top_m``; half extents
    ``rx_m``, ``ry_m``; ``base_m`` the thickness below zero. Row index runs along +y, column along +x."""

    heights: np.ndarray
    rx_m: float
    ry_m: float
    top_m: float
    base_m: float = 0.05


@dataclass(frozen=True)
class Part:
    """One geom. ``kind`` in {"box", "cylinder", "sphere", "hfield"}; ``size`` is MuJoCo's size
    (half extents for a box; radius, half height for a cylinder; radius for a sphere).
    ``quat`` (w, x, y, z). Physics fields left ``None`` keep MuJoCo's defaults."""

    name: str
    kind: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    friction: tuple[float, float, float] | None = None
    solref: tuple[float, float] | None = None
    solimp: tuple[float, float, float, float, float] | None = None
    hfield: HeightField | None = None


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    """Unit quaternion (w, x, y, z) of a rotation by ``yaw`` rad about +z."""
    return (float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2)))


def quat_mul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    """Hamilton product a * b of quaternions (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def box(name: str, extents: tuple[float, float, float], centre: tuple[float, float, float],
        rgba: tuple[float, float, float, float], **physics) -> Part:
    """A box of full ``extents`` (m) centred at ``centre`` (local frame)."""
    return Part(name, "box", tuple(e / 2 for e in extents), centre, rgba, **physics)


def cylinder(name: str, radius: float, height: float, base_z: float,
             rgba: tuple[float, float, float, float], xy: tuple[float, float] = (0.0, 0.0)) -> Part:
    """An upright cylinder standing on ``base_z``."""
    return Part(name, "cylinder", (radius, height / 2), (xy[0], xy[1], base_z + height / 2), rgba)


def place(parts: list[Part], xy: tuple[float, float], yaw: float) -> list[Part]:
    """Rigidly move local-frame parts to the world: rotate by ``yaw`` about z, then shift by ``xy``."""
    c, s = np.cos(yaw), np.sin(yaw)
    q = yaw_quat(yaw)
    out = []
    for p in parts:
        x, y, z = p.pos
        pos = (float(xy[0] + c * x - s * y), float(xy[1] + s * x + c * y), float(z))
        out.append(replace(p, pos=pos, quat=quat_mul(q, p.quat)))
    return out
