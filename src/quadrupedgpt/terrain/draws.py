"""Terrains drawn from a seed: the benchmark terrains' per-seed variation and the terrain families that
span what a Go2 must walk (risers 0.05-0.16 m, treads 0.25-0.5 m, slopes up to +-0.5, uneven ground up
to 0.3 m, boxes up to 0.15 m).

Each benchmark terrain is a small distribution round the paper's terrain: a seed jitters every tread
(+-``TREAD_JITTER_M``) and riser (+-``RISER_JITTER_M``) of the stairs, the slope (+-``SLOPE_JITTER``),
or draws the uneven ground; the episode's seed also moves the start pose (see
:func:`quadrupedgpt.locomotion.episode.make_sim`). A family draws a whole terrain from its range;
``preset`` names the benchmark terrain whose expert behaviour parameters suit it.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.base import Terrain, check_seed
from quadrupedgpt.terrain.boxes import Boxes
from quadrupedgpt.terrain.kinds import Slope, Stairs
from quadrupedgpt.terrain.uneven import Uneven

TREAD_JITTER_M = 0.04
RISER_JITTER_M = 0.015
SLOPE_JITTER = 0.03

RISER_RANGE_M = (0.05, 0.16)
TREAD_RANGE_M = (0.25, 0.5)
SLOPE_RANGE = (0.05, 0.5)
UNEVEN_RANGE_M = (0.05, 0.3)
BOX_RANGE_M = (0.05, 0.15)


def rng_for(name: str, seed: int) -> np.random.Generator:
    """The generator of terrain ``name``'s draw ``seed`` (independent streams per name)."""
    return np.random.default_rng([check_seed(name, seed), zlib.crc32(name.encode())])


def benchmark_stairs(name: str, seed: int, step_height_m: float, platform_size_m: float) -> Stairs:
    return Stairs(step_width_m=0.5, step_height_m=step_height_m, platform_size_m=platform_size_m,
                  tread_jitter_m=TREAD_JITTER_M, riser_jitter_m=RISER_JITTER_M, seed=seed, name=name)


def benchmark_slope(name: str, seed: int, slope: float, platform_size_m: float) -> Slope:
    jitter = float(rng_for(name, seed).uniform(-SLOPE_JITTER, SLOPE_JITTER))
    return Slope(slope=round(slope + jitter, 4), platform_size_m=platform_size_m, name=name)


@dataclass(frozen=True)
class Family:
    """A kind of terrain over its range: ``draw(rng, seed, name)`` builds one; ``preset`` is the
    benchmark terrain whose expert parameters it walks with."""

    preset: str
    draw: Callable[[np.random.Generator, int, str], Terrain]


def _stairs(sign: float) -> Callable[[np.random.Generator, int, str], Terrain]:
    def draw(rng: np.random.Generator, seed: int, name: str) -> Terrain:
        return Stairs(step_width_m=round(float(rng.uniform(*TREAD_RANGE_M)), 3),
                      step_height_m=round(sign * float(rng.uniform(*RISER_RANGE_M)), 3),
                      tread_jitter_m=0.02, riser_jitter_m=0.005, seed=seed, platform_size_m=1.0, name=name)
    return draw


def _slope(sign: float) -> Callable[[np.random.Generator, int, str], Terrain]:
    def draw(rng: np.random.Generator, seed: int, name: str) -> Terrain:
        return Slope(slope=round(sign * float(rng.uniform(*SLOPE_RANGE)), 3), platform_size_m=1.0, name=name)
    return draw


FAMILIES: dict[str, Family] = {
    "stairs_up": Family("upward_stairs", _stairs(-1.0)),
    "stairs_down": Family("downward_stairs", _stairs(1.0)),
    "slope_up": Family("uphill_slope", _slope(-1.0)),
    "slope_down": Family("downhill_slope", _slope(1.0)),
    "uneven": Family("uneven_ground", lambda rng, seed, name: Uneven(
        min_height_m=0.0, max_height_m=round(float(rng.uniform(*UNEVEN_RANGE_M)), 3), seed=seed,
        platform_size_m=1.0, name=name)),
    "boxes": Family("boxes", lambda rng, seed, name: Boxes(
        max_height_m=round(float(rng.uniform(*BOX_RANGE_M)), 3), seed=seed, name=name)),
}


def draw_terrain(family: str, seed: int) -> Terrain:
    """Terrain ``seed`` of ``family`` (one of :data:`FAMILIES`), named ``<family>_<seed>``."""
    if family not in FAMILIES:
        raise TerrainError(f"unknown terrain family {family!r}; allowed: {', '.join(FAMILIES)}")
    name = f"{family}_{check_seed(family, seed)}"
    return FAMILIES[family].draw(rng_for(family, seed), seed, name)


def draw_terrains(count: int, first_seed: int = 0) -> list[tuple[str, Terrain]]:
    """``count`` terrains, the families in turn (so each gets ``count / len(FAMILIES)``), seeds from
    ``first_seed``: ``[(family, terrain), ...]``."""
    names = list(FAMILIES)
    return [(names[i % len(names)], draw_terrain(names[i % len(names)], first_seed + i)) for i in range(count)]


def benchmark_like(terrain: Terrain) -> str:
    """The benchmark terrain (or ``"boxes"``) whose expert parameters suit ``terrain``: its own name when
    it is one, else by kind and sign (stairs or slope rising outwards from the start walk up)."""
    from quadrupedgpt.terrain.kinds import Flat
    from quadrupedgpt.terrain.registry import BENCHMARK

    if terrain.name in BENCHMARK:
        return terrain.name
    if isinstance(terrain, Stairs):
        return "upward_stairs" if terrain.step_height_m < 0 else "downward_stairs"
    if isinstance(terrain, Slope):
        return "uphill_slope" if terrain.slope < 0 else "downhill_slope"
    if isinstance(terrain, Uneven):
        return "uneven_ground"
    if isinstance(terrain, Boxes):
        return "boxes"
    if isinstance(terrain, Flat):
        return "flat"
    raise TerrainError(f"no preset for a terrain of kind {terrain.kind!r}")


def describe_terrain(terrain: Terrain) -> str:
    """The terrain in words, as a person would describe it to the reasoner (sizes in cm)."""
    from quadrupedgpt.terrain.kinds import Flat

    if isinstance(terrain, Stairs):
        way = "upward" if terrain.step_height_m < 0 else "downward"
        return (f"{way} stairs, {abs(terrain.step_height_m) * 100:.0f} cm risers, "
                f"{terrain.step_width_m * 100:.0f} cm treads")
    if isinstance(terrain, Slope):
        way = "uphill" if terrain.slope < 0 else "downhill"
        return f"{way} slope, {abs(terrain.slope) * 100:.0f} cm rise per metre"
    if isinstance(terrain, Uneven):
        return f"uneven ground, bumps up to {terrain.max_height_m * 100:.0f} cm"
    if isinstance(terrain, Boxes):
        return f"flat ground with boxes up to {terrain.max_height_m * 100:.0f} cm high"
    if isinstance(terrain, Flat):
        return "flat ground"
    raise TerrainError(f"no words for a terrain of kind {terrain.kind!r}")
