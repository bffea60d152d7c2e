"""Recipes that turn an :class:`ObjectSpec` into primitive parts (local frame, floor at z = 0).

Every part of an object lies inside its extents L x W x H (x, y, z), so the object's footprint is the
L x W rectangle (or the disc of diameter L for round things) and its top at H.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from quadrupedgpt.world.palette import rgba, shade
from quadrupedgpt.world.parts import Part, box, cylinder, yaw_quat
from quadrupedgpt.world.spec import ObjectSpec

#: Objects whose footprint is a disc of diameter L (the others: an L x W rectangle).
ROUND = frozenset({"plant", "ball"})


def _legs(L: float, W: float, h: float, t: float, colour: tuple, prefix: str = "leg") -> list[Part]:
    """Four square legs of side ``t`` and height ``h`` at the corners of an L x W rectangle."""
    dx, dy = L / 2 - t / 2, W / 2 - t / 2
    return [box(f"{prefix}{i}", (t, t, h), (sx * dx, sy * dy, h / 2), colour)
            for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))]


def _table(o: ObjectSpec) -> list[Part]:
    L, W, H = o.extents
    c = rgba(o.colour_name)
    top = 0.04
    return [box("top", (L, W, top), (0, 0, H - top / 2), c)] + _legs(L, W, H - top, 0.05, shade(c, 0.8))


def _chair(o: ObjectSpec) -> list[Part]:
    L, W, H = o.extents
    c = rgba(o.colour_name)
    seat_h, t = min(0.45, 0.5 * H), 0.04
    return ([box("seat", (L, W, t), (0, 0, seat_h - t / 2), c),
             box("back", (t, W, H - seat_h), (-L / 2 + t / 2, 0, (H + seat_h) / 2), shade(c, 0.85))]
            + _legs(L, W, seat_h - t, 0.04, shade(c, 0.7)))


def _sofa(o: ObjectSpec) -> list[Part]:
    L, W, H = o.extents
    c = rgba(o.colour_name)
    seat_h, back_t, arm_t, arm_h = 0.55 * H, 0.25 * W, min(0.15, 0.1 * L), 0.75 * H
    return [box("seat", (L - 2 * arm_t, W - back_t, seat_h), (0, back_t / 2, seat_h / 2), c),
            box("back", (L, back_t, H), (0, -W / 2 + back_t / 2, H / 2), shade(c, 0.85)),
            box("arm0", (arm_t, W - back_t, arm_h), (L / 2 - arm_t / 2, back_t / 2, arm_h / 2), shade(c, 0.9)),
            box("arm1", (arm_t, W - back_t, arm_h), (-L / 2 + arm_t / 2, back_t / 2, arm_h / 2), shade(c, 0.9))]


def _bed(o: ObjectSpec) -> list[Part]:
    """A low bed: a wooden base and a soft mattress (soft contact: a long time constant) with a pillow."""
    L, W, H = o.extents
    c = rgba(o.colour_name)
    base_h = 0.4 * H
    mat_h = H - base_h
    return [box("base", (L, W, base_h), (0, 0, base_h / 2), rgba("brown")),
            box("mattress", (L - 0.04, W - 0.04, mat_h), (0, 0, base_h + mat_h / 2), c,
                solref=(0.06, 1.0), solimp=(0.5, 0.95, 0.03, 0.5, 2.0)),
            box("pillow", (0.3, 0.6 * W, 0.02), (-L / 2 + 0.2, 0, H - 0.01), shade(c, 1.1))]


def _clothes(o: ObjectSpec) -> list[Part]:
    """A rumpled pile: a flat layer and a smaller, turned layer on top."""
    L, W, H = o.extents
    c = rgba(o.colour_name)
    top = box("fold", (0.6 * L, 0.6 * W, H / 2), (0.05 * L, 0, 0.75 * H), shade(c, 0.85))
    return [box("layer", (L, W, H / 2), (0, 0, H / 4), c),
            Part(top.name, top.kind, top.size, top.pos, top.rgba, quat=yaw_quat(0.35))]


def _box(o: ObjectSpec) -> list[Part]:
    L, W, H = o.extents
    c = rgba(o.colour_name)
    return [box("body", (L, W, H), (0, 0, H / 2), c),
            box("tape", (L - 0.002, 0.06, 0.002), (0, 0, H + 0.001), shade(c, 1.3))]


def _plant(o: ObjectSpec) -> list[Part]:
    L, _, H = o.extents
    r = L / 2
    pot_h = min(0.3, 0.35 * H)
    return [cylinder("pot", 0.55 * r, pot_h, 0.0, rgba("orange")),
            cylinder("stem", 0.03, H - pot_h - r, pot_h, rgba("brown")),
            Part("leaves", "sphere", (r,), (0.0, 0.0, H - r), rgba(o.colour_name))]


def _cabinet(o: ObjectSpec) -> list[Part]:
    L, W, H = o.extents
    c = rgba(o.colour_name)
    return [box("body", (L, W - 0.02, H), (0, -0.01, H / 2), c),
            box("door0", (L / 2 - 0.01, 0.02, H - 0.1), (L / 4, W / 2 - 0.01, H / 2), shade(c, 0.9)),
            box("door1", (L / 2 - 0.01, 0.02, H - 0.1), (-L / 4, W / 2 - 0.01, H / 2), shade(c, 0.9))]


def _ball(o: ObjectSpec) -> list[Part]:
    L = o.extents[0]
    return [Part("ball", "sphere", (L / 2,), (0.0, 0.0, L / 2), rgba(o.colour_name))]


RECIPES: Mapping[str, Callable[[ObjectSpec], list[Part]]] = {
    "table": _table, "chair": _chair, "sofa": _sofa, "bed": _bed, "clothes": _clothes,
    "box": _box, "plant": _plant, "cabinet": _cabinet, "ball": _ball,
}


def object_parts(o: ObjectSpec) -> list[Part]:
    """The local-frame parts of an object (see the module docstring)."""
    return RECIPES[o.category](o)
