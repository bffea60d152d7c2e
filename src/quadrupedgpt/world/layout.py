"""Lay a :class:`WorldSpec` out as labelled instances: each with a unique id, parts and a footprint.

Instance ids (uids) start at 1 in this order: the ground plane, walls (room walls first), patches,
objects; 0 means "no instance" everywhere in the project (segmentation background, empty map cell).
Pure computation: the same spec gives the same instances (grass and gravel bumps come from
``spec.seed``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.world.footprint import Footprint
from quadrupedgpt.world.objects import ROUND, object_parts
from quadrupedgpt.world.palette import rgba
from quadrupedgpt.world.parts import Part, box, place
from quadrupedgpt.world.patches import patch_parts
from quadrupedgpt.world.spec import RoomSpec, WallSpec, WorldSpec

FLOOR_MARGIN_M = 2.0


@dataclass(frozen=True)
class Instance:
    """One labelled thing in a world: ``attributes`` always holds ``colour`` (except the floor)."""

    uid: int
    category: str
    attributes: Mapping[str, str]
    footprint: Footprint
    parts: tuple[Part, ...] = field(repr=False, default=())


def room_walls(room: RoomSpec) -> list[WallSpec]:
    """The wall segments around a room (centre lines half a thickness outside the inner corners),
    split where doors are."""
    (x0, y0), (x1, y1) = room.min_xy, room.max_xy
    t = room.thickness_m
    sides = {  # side: (fixed coordinate, along-axis start, end, axis)
        "south": (y0 - t / 2, x0 - t, x1 + t, 0), "north": (y1 + t / 2, x0 - t, x1 + t, 0),
        "west": (x0 - t / 2, y0, y1, 1), "east": (x1 + t / 2, y0, y1, 1),
    }
    walls = []
    for side, (fixed, lo, hi, axis) in sides.items():
        centre = (lo + hi) / 2
        gaps = sorted((centre + d.offset_m - d.width_m / 2, centre + d.offset_m + d.width_m / 2)
                      for d in room.doors if d.side == side)
        cuts, start = [], lo
        for g0, g1 in gaps:
            if g0 > start:
                cuts.append((start, g0))
            start = max(start, g1)
        if hi > start:
            cuts.append((start, hi))
        for a, b in cuts:
            pa, pb = ((a, fixed), (b, fixed)) if axis == 0 else ((fixed, a), (fixed, b))
            walls.append(WallSpec(pa, pb, t, room.height_m, room.colour))
    return walls


def _wall_instance(uid: int, w: WallSpec) -> Instance:
    a, b = np.asarray(w.a, float), np.asarray(w.b, float)
    d = b - a
    length, yaw = float(np.hypot(*d)), float(np.arctan2(d[1], d[0]))
    mid = tuple((a + b) / 2)
    parts = place([box("panel", (length, w.thickness_m, w.height_m), (0, 0, w.height_m / 2), rgba(w.colour))],
                  mid, yaw)
    fp = Footprint.rectangle(mid, length, w.thickness_m, yaw, w.height_m)
    return Instance(uid, "wall", {"colour": w.colour}, fp, tuple(parts))


def world_bounds(spec: WorldSpec) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest xy (m) of everything in the spec, rooms included (at least 1 m x 1 m)."""
    pts = [np.zeros(2)]
    for r in spec.rooms:
        pts += [np.asarray(r.min_xy) - r.thickness_m, np.asarray(r.max_xy) + r.thickness_m]
    for w in spec.walls:
        pts += [np.asarray(w.a), np.asarray(w.b)]
    for thing in (*spec.patches, *spec.objects):
        half = 0.5 * float(np.hypot(*thing.extents[:2]))
        pts += [np.asarray(thing.xy) - half, np.asarray(thing.xy) + half]
    p = np.array(pts, float)
    lo, hi = p.min(0), p.max(0)
    return lo, np.maximum(hi, lo + 1.0)


def lay_out(spec: WorldSpec) -> dict[int, Instance]:
    """All instances of ``spec`` keyed by uid (see the module docstring for the numbering)."""
    lo, hi = world_bounds(spec)
    lo, hi = lo - FLOOR_MARGIN_M, hi + FLOOR_MARGIN_M
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    floor = Part("plane", "plane", (float(half[0]), float(half[1]), 0.5), (float(centre[0]), float(centre[1]), 0.0),
                 rgba("beige"))
    out: dict[int, Instance] = {1: Instance(1, "floor", {"colour": "beige"},
                                            Footprint.rectangle(tuple(centre), *(2 * half), 0.0, 0.0), (floor,))}
    walls = [w for r in spec.rooms for w in room_walls(r)] + list(spec.walls)
    for w in walls:
        uid = len(out) + 1
        out[uid] = _wall_instance(uid, w)
    rng = np.random.default_rng(spec.seed)
    for p in spec.patches:
        uid = len(out) + 1
        L, W, _ = p.extents
        parts = place(patch_parts(p, rng), p.xy, p.yaw)
        top = max(part.pos[2] + (part.size[2] if part.kind == "hfield" else part.size[-1]) for part in parts)
        fp = Footprint.rectangle(p.xy, L, W, p.yaw, top if p.kind != "floor" else 0.005)
        out[uid] = Instance(uid, p.kind, {"colour": p.colour_name}, fp, tuple(parts))
    for o in spec.objects:
        uid = len(out) + 1
        L, W, H = o.extents
        fp = Footprint.disc(o.xy, L / 2, H) if o.category in ROUND else Footprint.rectangle(o.xy, L, W, o.yaw, H)
        attrs = {"colour": o.colour_name, **dict(o.attributes)}
        out[uid] = Instance(uid, o.category, attrs, fp, tuple(place(object_parts(o), o.xy, o.yaw)))
    return out
