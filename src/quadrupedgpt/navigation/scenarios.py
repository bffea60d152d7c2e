"""Navigation worlds: the paper's two fixed scenes and the seeded benchmark episodes.

* :func:`lawn_behind_stairs`: "reach the lawn by bypassing the stairs" — a 0.2 m stair hump fills the
  room's width between the start and a lawn except a 1.3 m flat passage in the south.
* :func:`table_behind_gravel`: "safely find the table" — a gravel bed lies on the straight line to the
  table; the safe way goes round it.
* :func:`benchmark_episode` (seed): a room of 7-8.5 m x 5-6 m, a goal object near the far wall with a
  same-category distractor of another colour, a hazard patch across the middle with a flat passage on
  one side, and one of five instruction kinds (find X; reach X through Y; reach X avoiding Z; safely find
  X; go to the coloured X).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadrupedgpt.world.spec import ObjectSpec, PatchSpec, RoomSpec, WorldSpec

KINDS = ("find", "through", "avoid", "safely", "colour")
_GOALS = ("ball", "clothes", "box", "chair")
_COLOURS = ("red", "blue", "yellow", "green", "orange")


def lawn_behind_stairs(seed: int = 0) -> WorldSpec:
    return WorldSpec(
        "lawn_behind_stairs", rooms=(RoomSpec((0.0, 0.0), (8.0, 6.0)),),
        patches=(PatchSpec("stairs", (3.8, 3.65), size=(2.2, 4.7, 0.2), steps=2),
                 PatchSpec("grass", (6.7, 3.4), size=(1.6, 2.4, 0.02))),
        objects=(ObjectSpec("plant", (7.6, 0.5)), ObjectSpec("cabinet", (0.5, 5.6), yaw=0.0)),
        markers={"start": (1.0, 3.4, 0.0), "goal": (6.7, 3.4)}, seed=seed)


def table_behind_gravel(seed: int = 0) -> WorldSpec:
    return WorldSpec(
        "table_behind_gravel", rooms=(RoomSpec((0.0, 0.0), (8.0, 6.0)),),
        patches=(PatchSpec("gravel", (3.9, 3.0), size=(1.8, 3.2, 0.03)),),
        objects=(ObjectSpec("table", (7.0, 3.0), yaw=1.5708), ObjectSpec("box", (0.6, 0.5), colour="brown"),
                 ObjectSpec("plant", (7.5, 5.4))),
        markers={"start": (1.0, 3.0, 0.0), "goal": (7.0, 3.0)}, seed=seed)


@dataclass(frozen=True)
class Episode:
    """One benchmark episode: the world and the instruction, and the instruction's kind."""

    spec: WorldSpec
    instruction: str
    kind: str


def _hazard(kind: str, rng: np.random.Generator) -> str:
    return str(rng.choice({"find": ("stairs", "gravel", "mattress"), "through": ("grass", "gravel"),
                           "avoid": ("mattress", "gravel", "grass"), "safely": ("stairs", "gravel", "slope"),
                           "colour": ("stairs", "mattress", "slope")}[kind]))


def benchmark_episode(seed: int) -> Episode:
    """The seeded episode (see the module docstring); the kind cycles with the seed."""
    rng = np.random.default_rng(1000 + seed)
    kind = KINDS[seed % len(KINDS)]
    L, H = float(np.round(rng.uniform(7.0, 8.5), 1)), float(np.round(rng.uniform(5.0, 6.0), 1))
    y0 = H / 2
    hazard = _hazard(kind, rng)
    passage = float(rng.uniform(1.2, 1.5))
    south = bool(rng.integers(2))
    width = H - passage if kind != "through" else H - 0.05
    yc = (passage + H) / 2 if south else (H - passage) / 2
    if kind == "through":
        yc = H / 2
    rise = {"stairs": 0.2, "slope": 0.2, "mattress": 0.08, "gravel": 0.03, "grass": 0.02}[hazard]
    length = {"stairs": 2.3, "slope": 3.0}.get(hazard, float(rng.uniform(1.4, 2.0)))
    patch = PatchSpec(hazard, (L / 2, yc), size=(length, width, rise), steps=2)
    goal, colour = str(rng.choice(_GOALS)), str(rng.choice(_COLOURS))
    other = str(rng.choice([c for c in _COLOURS if c != colour]))
    gy = float(y0 + rng.uniform(-1.0, 1.0))
    objects = [ObjectSpec(goal, (L - 0.8, gy), colour=colour, yaw=float(rng.uniform(0, np.pi))),
               ObjectSpec(goal, (L - 0.7, 0.6 if gy > y0 else H - 0.6), colour=other),
               ObjectSpec("cabinet", (0.5, H - 0.3 if south else 0.3), yaw=0.0)]
    phrase = f"the {colour} {goal}"
    instruction = {"find": f"find {phrase}", "through": f"reach {phrase} through the {hazard}",
                   "avoid": f"reach {phrase} avoiding the {hazard}", "safely": f"safely find {phrase}",
                   "colour": f"go to {phrase}"}[kind]
    spec = WorldSpec(f"nav_{seed}", rooms=(RoomSpec((0.0, 0.0), (L, H)),), patches=(patch,),
                     objects=tuple(objects), markers={"start": (0.8, y0, 0.0), "goal": (L - 0.8, gy)},
                     seed=seed)
    return Episode(spec, instruction, kind)
