"""The benchmark terrains by name, and terrains built from plain dicts (config files, CLI JSON)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any

from quadrupedgpt.errors import TerrainError
from quadrupedgpt.terrain.base import Terrain
from quadrupedgpt.terrain.boxes import Boxes
from quadrupedgpt.terrain.draws import benchmark_slope, benchmark_stairs
from quadrupedgpt.terrain.kinds import Flat, Slope, Stairs
from quadrupedgpt.terrain.uneven import Uneven

KINDS: dict[str, type[Terrain]] = {cls.kind: cls for cls in (Flat, Slope, Stairs, Uneven, Boxes)}

# The paper's benchmark terrains (Table "terrains"), plus flat ground; a seed jitters each one's treads,
# risers or slope round the paper's values, or draws the uneven ground (terrain/draws.py).
BENCHMARK: dict[str, Callable[[int], Terrain]] = {
    "flat": lambda seed: Flat(name="flat"),
    "uphill_slope": lambda seed: benchmark_slope("uphill_slope", seed, -0.15, 0.6),
    "downhill_slope": lambda seed: benchmark_slope("downhill_slope", seed, 0.4, 0.8),
    "upward_stairs": lambda seed: benchmark_stairs("upward_stairs", seed, -0.1, 0.8),
    "downward_stairs": lambda seed: benchmark_stairs("downward_stairs", seed, 0.1, 1.0),
    # legged_gym's random ground has no platform; like the other tiles, the benchmark one gets a 1 m
    # start platform so that the robot starts standing on its four feet.
    "uneven_ground": lambda seed: Uneven(
        min_height_m=0.0, max_height_m=0.2, seed=seed, platform_size_m=1.0, name="uneven_ground"
    ),
}
TERRAIN_NAMES: tuple[str, ...] = tuple(BENCHMARK)


def get_terrain(name: str, seed: int = 0) -> Terrain:
    """The benchmark terrain called ``name``, draw ``seed`` (jittered treads, risers or slope; the uneven
    ground's bumps)."""
    if not isinstance(name, str) or name not in BENCHMARK:
        raise TerrainError(f"unknown terrain {name!r}; allowed: {', '.join(TERRAIN_NAMES)}")
    return BENCHMARK[name](seed)


def terrain_from_dict(params: Mapping[str, Any]) -> Terrain:
    """Build a terrain from ``{"kind": ..., <its fields>}``, or ``{"name": <benchmark name>, "seed": s}``.

    Example: ``terrain_from_dict({"kind": "slope", "slope": 0.2, "platform_size_m": 1.0})``.
    """
    if not isinstance(params, Mapping):
        raise TerrainError(f"a terrain must be given as a dict, got {type(params).__name__}")
    params = dict(params)
    if "kind" not in params:
        if "name" in params and set(params) <= {"name", "seed"}:
            return get_terrain(params["name"], params.get("seed", 0))
        raise TerrainError(
            f"a terrain dict needs a 'kind' (one of {', '.join(KINDS)}) or only a benchmark 'name'"
            f" (one of {', '.join(TERRAIN_NAMES)}); got keys {sorted(params)}"
        )
    kind = params.pop("kind")
    if kind not in KINDS:
        raise TerrainError(f"unknown terrain kind {kind!r}; allowed: {', '.join(KINDS)}")
    cls = KINDS[kind]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - set(fields))
    if unknown:
        raise TerrainError(f"unknown field(s) {unknown} for terrain kind {kind!r}; allowed: {sorted(fields)}")
    required = [
        n
        for n, f in fields.items()
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    missing = [n for n in required if n not in params]
    if missing:
        raise TerrainError(f"terrain kind {kind!r} needs field(s) {missing}")
    return cls(**params)
