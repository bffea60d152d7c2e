"""Named colours (RGBA in [0, 1]) for world objects, and small shading helpers."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

COLOURS: Mapping[str, tuple[float, float, float, float]] = MappingProxyType({
    "red": (0.80, 0.12, 0.10, 1.0),
    "green": (0.18, 0.55, 0.20, 1.0),
    "blue": (0.10, 0.25, 0.80, 1.0),
    "yellow": (0.92, 0.80, 0.15, 1.0),
    "orange": (0.95, 0.50, 0.10, 1.0),
    "purple": (0.50, 0.20, 0.60, 1.0),
    "pink": (0.95, 0.55, 0.70, 1.0),
    "white": (0.92, 0.92, 0.90, 1.0),
    "black": (0.08, 0.08, 0.09, 1.0),
    "grey": (0.50, 0.50, 0.52, 1.0),
    "brown": (0.50, 0.32, 0.18, 1.0),
    "beige": (0.85, 0.78, 0.65, 1.0),
})

#: Colours a random generator may give to clothes, boxes, balls, sofas.
VIVID = ("red", "green", "blue", "yellow", "orange", "purple", "pink", "white", "black", "grey")


def rgba(name: str) -> tuple[float, float, float, float]:
    """The RGBA of a palette colour (raises ``KeyError`` for unknown names; specs check first)."""
    return COLOURS[name]


def shade(colour: tuple[float, float, float, float], factor: float) -> tuple[float, float, float, float]:
    """Scale RGB by ``factor`` (clipped to [0, 1]), keep alpha: a darker or lighter part of one object."""
    r, g, b, a = colour
    return (min(1.0, r * factor), min(1.0, g * factor), min(1.0, b * factor), a)
