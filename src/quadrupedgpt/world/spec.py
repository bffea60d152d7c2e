"""The declarative world spec: rooms, walls, objects and terrain patches, as frozen dataclasses.

All lengths are metres, angles radians, positions in the world frame (z up). An object or patch is
described by its footprint centre ``xy``, its full extents ``size`` along its own x, y, z axes and a
yaw about z. Nothing here touches MuJoCo; :mod:`quadrupedgpt.world.build` turns a spec into geoms.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.world.palette import COLOURS

#: Furniture and things, with their default full extents (x, y, z) in metres and default colour.
OBJECT_DEFAULTS: Mapping[str, tuple[tuple[float, float, float], str]] = MappingProxyType({
    "table": ((1.2, 0.7, 0.75), "brown"),
    "chair": ((0.45, 0.45, 0.9), "brown"),
    "sofa": ((1.8, 0.85, 0.8), "grey"),
    "bed": ((1.9, 1.4, 0.25), "white"),
    "clothes": ((0.5, 0.4, 0.06), "blue"),
    "box": ((0.5, 0.4, 0.4), "brown"),
    "plant": ((0.5, 0.5, 0.9), "green"),
    "cabinet": ((0.8, 0.45, 1.0), "white"),
    "ball": ((0.3, 0.3, 0.3), "red"),
})

#: Terrain patches: default full extents (x, y, height or bump amplitude) and colour.
PATCH_DEFAULTS: Mapping[str, tuple[tuple[float, float, float], str]] = MappingProxyType({
    "floor": ((2.0, 2.0, 0.0), "beige"),
    "grass": ((2.0, 2.0, 0.02), "green"),
    "gravel": ((2.0, 2.0, 0.03), "grey"),
    "mattress": ((1.5, 1.5, 0.08), "white"),
    "stairs": ((2.5, 1.6, 0.3), "grey"),
    "slope": ((4.0, 1.6, 0.3), "grey"),
})

STRUCTURE_CATEGORIES = ("floor", "wall")
CATEGORIES = tuple(dict.fromkeys((*STRUCTURE_CATEGORIES, *PATCH_DEFAULTS, *OBJECT_DEFAULTS)))


def _check_colour(colour: str) -> None:
    if colour not in COLOURS:
        raise ConfigError(f"unknown colour {colour!r}; allowed: {', '.join(COLOURS)}")


@dataclass(frozen=True)
class ObjectSpec:
    """A piece of furniture or a thing standing on the floor.

    ``size``: full extents (x, y, z) in m, ``None`` = the category default; ``colour`` a palette name;
    ``attributes`` extra text attributes (for example ``{"material": "wood"}``).
    """

    category: str
    xy: tuple[float, float]
    yaw: float = 0.0
    size: tuple[float, float, float] | None = None
    colour: str | None = None
    attributes: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.category not in OBJECT_DEFAULTS:
            raise ConfigError(f"unknown object category {self.category!r}; allowed: {', '.join(OBJECT_DEFAULTS)}")
        if self.colour is not None:
            _check_colour(self.colour)
        if self.size is not None and (len(self.size) != 3 or min(self.size) <= 0):
            raise ConfigError(f"object size must be three positive extents in m, got {self.size!r}")

    @property
    def extents(self) -> tuple[float, float, float]:
        return tuple(self.size) if self.size is not None else OBJECT_DEFAULTS[self.category][0]

    @property
    def colour_name(self) -> str:
        return self.colour or OBJECT_DEFAULTS[self.category][1]


@dataclass(frozen=True)
class PatchSpec:
    """A terrain patch on the floor: floor, grass, gravel, mattress, stairs or slope.

    ``size``: (x, y, h): for grass and gravel h is the bump amplitude, for the mattress its thickness,
    for stairs and slopes the rise of the central platform (stairs and slopes go up along +x, stay
    flat, and come down again, so both ends are at floor level). ``steps``: stair steps per side.
    """

    kind: str
    xy: tuple[float, float]
    size: tuple[float, float, float] | None = None
    yaw: float = 0.0
    colour: str | None = None
    steps: int = 3

    def __post_init__(self) -> None:
        if self.kind not in PATCH_DEFAULTS:
            raise ConfigError(f"unknown patch kind {self.kind!r}; allowed: {', '.join(PATCH_DEFAULTS)}")
        if self.colour is not None:
            _check_colour(self.colour)
        if self.size is not None and (len(self.size) != 3 or min(self.size[:2]) <= 0 or self.size[2] < 0):
            raise ConfigError(f"patch size must be (x > 0, y > 0, h >= 0) in m, got {self.size!r}")
        if self.steps < 1:
            raise ConfigError(f"stairs need at least one step per side, got {self.steps}")

    @property
    def extents(self) -> tuple[float, float, float]:
        return tuple(self.size) if self.size is not None else PATCH_DEFAULTS[self.kind][0]

    @property
    def colour_name(self) -> str:
        return self.colour or PATCH_DEFAULTS[self.kind][1]


@dataclass(frozen=True)
class Door:
    """A gap in one side of a room: side in {"south", "north", "west", "east"}, centre offset along
    that side from the room's centre line (m), width (m)."""

    side: str
    offset_m: float = 0.0
    width_m: float = 0.9

    def __post_init__(self) -> None:
        if self.side not in ("south", "north", "west", "east"):
            raise ConfigError(f"door side must be south, north, west or east, got {self.side!r}")


@dataclass(frozen=True)
class WallSpec:
    """A straight wall from ``a`` to ``b`` (xy, m)."""

    a: tuple[float, float]
    b: tuple[float, float]
    thickness_m: float = 0.1
    height_m: float = 1.0
    colour: str = "white"


@dataclass(frozen=True)
class RoomSpec:
    """An axis-aligned room given by its inner corners; walls of ``thickness_m`` stand outside."""

    min_xy: tuple[float, float]
    max_xy: tuple[float, float]
    doors: tuple[Door, ...] = ()
    height_m: float = 1.0
    thickness_m: float = 0.1
    colour: str = "white"

    def __post_init__(self) -> None:
        if self.max_xy[0] <= self.min_xy[0] or self.max_xy[1] <= self.min_xy[1]:
            raise ConfigError(f"room max corner {self.max_xy} must lie above and right of {self.min_xy}")


@dataclass(frozen=True)
class WorldSpec:
    """A whole world. ``markers`` name poses or points for tasks: ``{"start": (x, y, yaw), ...}``."""

    name: str
    rooms: tuple[RoomSpec, ...] = ()
    walls: tuple[WallSpec, ...] = ()
    patches: tuple[PatchSpec, ...] = ()
    objects: tuple[ObjectSpec, ...] = ()
    markers: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    seed: int = 0
