"""Recipes for terrain patches (local frame, floor at z = 0), with physics where it matters.

- floor: a 5 mm carpet/tile box (plain contact).
- grass: a height field of smooth bumps up to ``h`` (random heights on a 0.2 m grid, bilinearly
  interpolated, as legged_gym's uneven terrain), friction 0.5 instead of MuJoCo's 1.0.
- gravel: a height field of sharp, independent bumps up to ``h`` on a 4 cm grid, friction 0.9.
- mattress: a box of thickness ``h`` with soft contact: solref (0.08 s, 1.0), solimp (0.3, 0.95, 0.04),
  so a foot sinks in a few centimetres (MuJoCo's defaults are 0.02 s and (0.9, 0.95, 0.001)).
- stairs: ``steps`` steps up along +x, a platform of rise ``h``, the same steps down; all treads and
  the platform are L / (2 steps - 1) long, each step ``h / steps`` high (nested boxes).
- slope: a height field ramp up over L/3, a platform of L/3, a ramp down: slope = h / (L/3).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from quadrupedgpt.world.palette import rgba, shade
from quadrupedgpt.world.parts import HeightField, Part, box
from quadrupedgpt.world.spec import PatchSpec

LIFT_M = 0.002  # height fields sit this far above the ground plane so that their zero level is visible
HFIELD_CELL_M = 0.05


def _grid(L: float, W: float, cell: float) -> tuple[int, int]:
    return max(2, round(W / cell) + 1), max(2, round(L / cell) + 1)


def _normalised(h: np.ndarray) -> np.ndarray:
    span = float(h.max() - h.min())
    return (h - h.min()) / span if span > 0 else np.zeros_like(h)


def _hfield(name: str, heights: np.ndarray, L: float, W: float, top: float, colour: tuple,
            **physics) -> Part:
    hf = HeightField(_normalised(heights), L / 2, W / 2, max(top, 1e-3))
    return Part(name, "hfield", (L / 2, W / 2, hf.top_m, hf.base_m), (0.0, 0.0, LIFT_M), colour,
                hfield=hf, **physics)


def _floor(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    L, W, _ = p.extents
    return [box("carpet", (L, W, 0.005), (0, 0, 0.0025), rgba(p.colour_name))]


def _grass(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    L, W, h = p.extents
    nr, nc = _grid(L, W, HFIELD_CELL_M)
    cr, cc = _grid(L, W, 0.2)
    coarse = rng.uniform(0.0, 1.0, size=(cr, cc))
    rows, cols = np.linspace(0, cr - 1, nr), np.linspace(0, cc - 1, nc)
    tmp = np.array([np.interp(cols, np.arange(cc), r) for r in coarse])
    fine = np.array([np.interp(rows, np.arange(cr), tmp[:, j]) for j in range(nc)]).T
    return [_hfield("turf", fine, L, W, h, rgba(p.colour_name), friction=(0.5, 0.005, 0.0001))]


def _gravel(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    L, W, h = p.extents
    nr, nc = _grid(L, W, 0.04)
    return [_hfield("stones", rng.uniform(0.0, 1.0, size=(nr, nc)), L, W, h, rgba(p.colour_name),
                    friction=(0.9, 0.005, 0.0001))]


def _mattress(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    L, W, h = p.extents
    return [box("pad", (L, W, h), (0, 0, h / 2), rgba(p.colour_name),
                solref=(0.08, 1.0), solimp=(0.3, 0.95, 0.04, 0.5, 2.0))]


def _stairs(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    L, W, h = p.extents
    n = p.steps
    run, rise = L / (2 * n - 1), h / n
    c = rgba(p.colour_name)
    return [box(f"step{i}", (L - 2 * i * run, W, rise), (0, 0, rise * (i + 0.5)), shade(c, 1.0 + 0.08 * i))
            for i in range(n)]


def _slope(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    L, W, h = p.extents
    nr, nc = _grid(L, W, HFIELD_CELL_M)
    x = np.linspace(0.0, L, nc)
    profile = np.clip(np.minimum(x, L - x) / (L / 3), 0.0, 1.0)
    return [_hfield("ramp", np.tile(profile, (nr, 1)), L, W, h, rgba(p.colour_name))]


RECIPES: Mapping[str, Callable[[PatchSpec, np.random.Generator], list[Part]]] = {
    "floor": _floor, "grass": _grass, "gravel": _gravel, "mattress": _mattress,
    "stairs": _stairs, "slope": _slope,
}


def patch_parts(p: PatchSpec, rng: np.random.Generator) -> list[Part]:
    """The local-frame parts of a patch; ``rng`` draws the bumps of grass and gravel."""
    return RECIPES[p.kind](p, rng)
