"""The named worlds: the paper's scenarios, a frontier-exploration test, a terrain showcase, and the
seeded random rooms. ``WORLDS`` is the one registry: name -> function(seed) -> :class:`WorldSpec`.

Markers: ``start`` = (x, y, yaw) of the robot, ``goal`` = (x, y) of the target, ``user`` = (x, y)
of the person to greet.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.world.build import World
from quadrupedgpt.world.generate import generated_world
from quadrupedgpt.world.spec import Door, ObjectSpec, PatchSpec, RoomSpec, WallSpec, WorldSpec


def stairs_detour(seed: int = 0) -> WorldSpec:
    """A 10 m x 6 m hall: the straight line from start to the red ball crosses a 0.3 m stair hump
    (3 steps of 0.1 m, treads 0.5 m) that fills the hall's width except a 1.4 m flat passage in the
    south. Shortest path over the stairs ~8 m; the flat detour ~9.6 m."""
    return WorldSpec(
        "stairs_detour", rooms=(RoomSpec((0.0, 0.0), (10.0, 6.0)),),
        patches=(PatchSpec("stairs", (5.0, 3.7), size=(2.5, 4.6, 0.3), steps=3),),
        objects=(ObjectSpec("ball", (9.0, 3.0), colour="red"),
                 ObjectSpec("plant", (9.4, 5.4)), ObjectSpec("cabinet", (0.6, 5.6), yaw=0.0),
                 ObjectSpec("box", (2.5, 0.5), colour="brown")),
        markers={"start": (1.0, 3.0, 0.0), "goal": (9.0, 3.0)}, seed=seed)


def jittered_start(start: tuple[float, float, float], seed: int, xy_m: float = 0.2,
                   yaw_rad: float = 0.3) -> tuple[float, float, float]:
    """``start`` moved by up to ``xy_m`` in x and y and turned by up to ``yaw_rad``, drawn from ``seed``;
    seed 0 keeps it exactly."""
    if seed == 0:
        return start
    dx, dy, dyaw = np.random.default_rng([seed, 7]).uniform(-1.0, 1.0, 3) * (xy_m, xy_m, yaw_rad)
    return (round(float(start[0] + dx), 3), round(float(start[1] + dy), 3), round(float(start[2] + dyaw), 3))


def bed_grass_clothes(seed: int = 0) -> WorldSpec:
    """The example task's room (8 m x 6 m): "squat down, stand up, greet me, then walk through the bed
    and grass, find the blue clothes, and sit next to them". A low bed and a grass patch lie in a row
    between the start and the blue clothes; red and yellow clothes are distractors. The seed draws the
    grass bumps and, for seeds other than 0, moves the robot's start by up to 0.2 m and turns it by up
    to 0.3 rad, so that seeds approach the bed differently."""
    return WorldSpec(
        "bed_grass_clothes", rooms=(RoomSpec((0.0, 0.0), (8.0, 6.0)),),
        patches=(PatchSpec("grass", (5.5, 3.0), size=(1.8, 2.0, 0.02)),),
        objects=(ObjectSpec("bed", (3.4, 3.0), size=(1.9, 1.4, 0.2), colour="white"),
                 ObjectSpec("clothes", (7.1, 3.0), colour="blue"),
                 ObjectSpec("clothes", (6.8, 5.2), colour="red", yaw=0.6),
                 ObjectSpec("clothes", (5.6, 0.8), colour="yellow", yaw=1.2),
                 ObjectSpec("sofa", (2.0, 5.45), colour="grey"),
                 ObjectSpec("table", (4.8, 5.3)), ObjectSpec("chair", (4.8, 4.5), yaw=1.5708),
                 ObjectSpec("plant", (7.5, 0.5)), ObjectSpec("cabinet", (0.5, 0.3))),
        markers={"start": jittered_start((1.0, 3.0, 0.0), seed), "goal": (7.1, 3.0), "user": (0.8, 1.6)},
        seed=seed)


def frontier_wall(seed: int = 0) -> WorldSpec:
    """Two halves of an 8 m x 6 m room split by a wall at x = 4 with a 1.2 m opening in the north:
    the red ball (the goal) lies behind the wall, invisible from the start."""
    return WorldSpec(
        "frontier_wall", rooms=(RoomSpec((0.0, 0.0), (8.0, 6.0)),),
        walls=(WallSpec((4.0, 0.0), (4.0, 4.8)),),
        objects=(ObjectSpec("ball", (6.5, 1.0), colour="red"), ObjectSpec("chair", (1.5, 5.0)),
                 ObjectSpec("sofa", (6.0, 5.4), colour="blue"), ObjectSpec("table", (2.0, 3.5))),
        markers={"start": (1.0, 1.0, 0.0), "goal": (6.5, 1.0)}, seed=seed)


def terrain_showcase(seed: int = 0) -> WorldSpec:
    """Every patch kind and object category in one 10 m x 8 m room with a door (for pictures/tests)."""
    return WorldSpec(
        "terrain_showcase", rooms=(RoomSpec((0.0, 0.0), (10.0, 8.0), doors=(Door("east", 0.0, 1.0),)),),
        patches=(PatchSpec("grass", (1.5, 1.5)), PatchSpec("gravel", (4.5, 1.5)),
                 PatchSpec("mattress", (7.5, 1.5)), PatchSpec("floor", (8.5, 4.0), colour="red"),
                 PatchSpec("stairs", (2.0, 6.5), size=(2.5, 1.6, 0.3)),
                 PatchSpec("slope", (6.0, 6.8), size=(4.0, 1.6, 0.3))),
        objects=(ObjectSpec("table", (1.5, 4.0)), ObjectSpec("chair", (3.0, 4.0), yaw=3.1416),
                 ObjectSpec("sofa", (5.0, 4.2), colour="blue"), ObjectSpec("bed", (8.6, 6.5)),
                 ObjectSpec("clothes", (4.3, 3.0), colour="blue"), ObjectSpec("box", (6.5, 3.2)),
                 ObjectSpec("plant", (9.5, 0.5)), ObjectSpec("cabinet", (0.5, 7.7)),
                 ObjectSpec("ball", (7.2, 4.5), colour="yellow")),
        markers={"start": (5.0, 0.3, 1.5708)}, seed=seed)


WORLDS: Mapping[str, Callable[[int], WorldSpec]] = {
    "stairs_detour": stairs_detour,
    "bed_grass_clothes": bed_grass_clothes,
    "frontier_wall": frontier_wall,
    "terrain_showcase": terrain_showcase,
    "generated": generated_world,
}


def make_world(name: str, seed: int = 0) -> World:
    """The laid-out world ``name`` (``generated`` draws a new room per seed)."""
    if name not in WORLDS:
        raise ConfigError(f"unknown world {name!r}; known: {', '.join(WORLDS)}")
    return World(WORLDS[name](seed))
