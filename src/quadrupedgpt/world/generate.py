"""Random furnished rooms from a seed: the worlds of the mapping benchmark.

One rectangular room of 6-10 m x 5-8 m; 0-2 flat terrain patches (grass, gravel, mattress, floor
carpet); 5-9 objects of random categories, colours and yaws. Things are placed by rejection sampling
on their bounding circles (radius r = hypot(L, W) / 2): every pair keeps ``gap_m`` between circles,
everything keeps ``wall_gap_m`` from the walls, so no two instances touch. A thing that finds no
spot in ``max_tries`` draws is left out (the room is full), so a world may hold fewer objects. The
robot starts on free floor (marker ``start``, drawn from a stream of its own: the layout of a seed
does not depend on it), turned at random.
"""

from __future__ import annotations

import numpy as np

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.world.palette import VIVID
from quadrupedgpt.world.spec import OBJECT_DEFAULTS, ObjectSpec, PatchSpec, RoomSpec, WorldSpec

_COLOURS = {
    "table": ("brown", "white", "black"), "chair": ("brown", "black", "white", "red"),
    "sofa": ("grey", "blue", "red", "green", "beige"), "bed": ("white", "blue", "pink", "yellow"),
    "clothes": VIVID, "box": ("brown", "beige", "white"), "plant": ("green",),
    "cabinet": ("white", "brown", "grey"), "ball": ("red", "blue", "yellow", "green", "orange"),
}
_PATCHES = ("grass", "gravel", "mattress", "floor")


ROBOT_RADIUS_M = 0.45      # the standing Go2's footprint (0.70 m x 0.38 m) as a circle, rounded up


def _circle(size: tuple[float, float, float]) -> float:
    return 0.5 * float(np.hypot(size[0], size[1]))


def generated_world(seed: int, n_objects: tuple[int, int] = (5, 9), n_patches: tuple[int, int] = (0, 2),
                    gap_m: float = 0.6, wall_gap_m: float = 0.3, max_tries: int = 400) -> WorldSpec:
    """A random room (see the module docstring); :class:`ConfigError` for a bad ``n_objects`` range."""
    if n_objects[0] < 0 or n_objects[1] < n_objects[0]:
        raise ConfigError(f"n_objects must be a range (lo <= hi), got {n_objects}")
    rng = np.random.default_rng(seed)
    room_size = np.round(rng.uniform([6.0, 5.0], [10.0, 8.0]), 1)
    lo, hi = np.zeros(2), room_size
    placed: list[tuple[np.ndarray, float]] = []

    def spot(radius: float) -> np.ndarray | None:
        for _ in range(max_tries):
            xy = rng.uniform(lo + radius + wall_gap_m, hi - radius - wall_gap_m)
            if all(np.linalg.norm(xy - c) >= radius + r + gap_m for c, r in placed):
                placed.append((xy, radius))
                return np.round(xy, 3)
        return None

    patches = []
    for _ in range(int(rng.integers(n_patches[0], n_patches[1] + 1))):
        kind = str(rng.choice(_PATCHES))
        size = (float(rng.uniform(1.0, 2.0)), float(rng.uniform(1.0, 2.0)),
                {"grass": 0.02, "gravel": 0.03, "mattress": 0.08, "floor": 0.0}[kind])
        xy = spot(_circle(size))
        if xy is None:
            continue
        patches.append(PatchSpec(kind, (float(xy[0]), float(xy[1])), size, yaw=float(rng.uniform(0, np.pi))))
    objects = []
    cats = tuple(OBJECT_DEFAULTS)
    for _ in range(int(rng.integers(n_objects[0], n_objects[1] + 1))):
        cat = str(rng.choice(cats))
        base = np.asarray(OBJECT_DEFAULTS[cat][0])
        size = tuple(float(s) for s in np.round(base * rng.uniform(0.85, 1.15, 3), 3))
        if cat in ("plant", "ball"):
            size = (size[0], size[0], size[2])
        xy = spot(_circle(size))
        if xy is None:
            continue
        objects.append(ObjectSpec(cat, (float(xy[0]), float(xy[1])), yaw=float(rng.uniform(0, np.pi)),
                                  size=size, colour=str(rng.choice(_COLOURS[cat]))))
    room = RoomSpec((0.0, 0.0), (float(hi[0]), float(hi[1])))
    # the robot's start: a free spot of its own stream, so that the layout of a seed does not depend on it
    rng = np.random.default_rng([seed, 1])
    start = None
    for _ in range(max_tries):
        xy = rng.uniform(lo + ROBOT_RADIUS_M + 0.1, hi - ROBOT_RADIUS_M - 0.1)
        if all(np.linalg.norm(xy - c) >= r + ROBOT_RADIUS_M + 0.15 for c, r in placed):
            start = np.round(xy, 3)
            break
    yaw = float(rng.uniform(-np.pi, np.pi))
    markers = {"start": (float(start[0]), float(start[1]), round(yaw, 3))} if start is not None else {}
    return WorldSpec(f"generated_{seed}", rooms=(room,), patches=tuple(patches), objects=tuple(objects),
                     markers=markers, seed=seed)
