"""Terrains as data: a frozen dataclass of parameters per kind, built into a MuJoCo height field.

>>> terrain = get_terrain("upward_stairs")
>>> terrain.add_to_spec(spec)            # ground geom, skybox, material, lights
>>> terrain.height_at(1.0, 0.0), terrain.start_height, terrain.edge_distance_m
"""

from quadrupedgpt.terrain.base import Terrain
from quadrupedgpt.terrain.grid import HeightGrid
from quadrupedgpt.terrain.kinds import Flat, Slope, Stairs
from quadrupedgpt.terrain.registry import BENCHMARK, KINDS, TERRAIN_NAMES, get_terrain, terrain_from_dict
from quadrupedgpt.terrain.uneven import Uneven

__all__ = [
    "BENCHMARK",
    "KINDS",
    "TERRAIN_NAMES",
    "Flat",
    "HeightGrid",
    "Slope",
    "Stairs",
    "Terrain",
    "Uneven",
    "get_terrain",
    "terrain_from_dict",
]
