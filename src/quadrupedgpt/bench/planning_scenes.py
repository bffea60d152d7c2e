"""Scenes for ``bench planning``: hand-made 20 m x 20 m cost grids with known optima, and a ray-cast
room (grid world) whose frames time the map update and whose map feeds the pictures."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.gridworld import GridWorld

GEOMETRY = MapGeometry(400, 0.05)  # 20 m x 20 m; map frame = world frame


@dataclass(frozen=True)
class GridScene:
    """A cost grid, start and goal (world m), robot radius, and the analytic optimum length if known."""

    name: str
    cost: np.ndarray
    start: tuple[float, float]
    goal: tuple[float, float]
    radius_m: float = 0.0
    optimum_m: float | None = None
    note: str = ""


def _rect(cost: np.ndarray, x0: float, y0: float, x1: float, y1: float, value: float) -> None:
    s, k = GEOMETRY.cell_size_m, GEOMETRY.size_cells // 2
    cost[int(round(y0 / s)) + k:int(round(y1 / s)) + k, int(round(x0 / s)) + k:int(round(x1 / s)) + k] = value


def grid_scenes(seed: int = 0) -> list[GridScene]:
    """Open straight and oblique lines, a wall corner (visibility optimum), clutter, rooms with doors,
    and graded terrain bands (reference optimum)."""
    z = np.zeros(GEOMETRY.shape)
    out = [GridScene("open_straight", z, (-9.0, 0.0), (9.0, 0.0), 0.0, 18.0, "straight line"),
           GridScene("open_oblique", z, (-9.0, -6.0), (9.0, 5.0), 0.0, math.hypot(18, 11), "straight line")]
    wall = z.copy()
    _rect(wall, 0.0, -10.0, 0.2, 4.0, 1.0)
    opt = math.hypot(9.0, 4.0) + 0.2 + math.hypot(8.8, 4.0)
    out.append(GridScene("wall_corner", wall, (-9.0, 0.0), (9.0, 0.0), 0.0, opt,
                         "visibility graph: via (0, 4)"))
    rng = np.random.default_rng(seed)
    clutter = z.copy()
    for _ in range(60):
        x, y = rng.uniform(-8, 8, 2)
        w, h = rng.uniform(0.2, 1.5, 2)
        _rect(clutter, x, y, x + w, y + h, 1.0)
    _rect(clutter, -9.6, -0.6, -8.4, 0.6, 0.0)
    _rect(clutter, 8.4, -0.6, 9.6, 0.6, 0.0)
    out.append(GridScene("clutter_r0.3", clutter, (-9.0, 0.0), (9.0, 0.0), 0.3, None,
                         "60 random boxes, inflated"))
    rooms = z.copy()
    for x, door_y in ((-3.0, 6.0), (3.0, -6.0)):
        _rect(rooms, x, -10.0, x + 0.2, 10.0, 1.0)
        _rect(rooms, x, door_y - 0.6, x + 0.2, door_y + 0.6, 0.0)
    out.append(GridScene("rooms_doors_r0.3", rooms, (-9.0, 0.0), (9.0, 0.0), 0.3, None, "two walls, doors"))
    graded = z.copy()
    _rect(graded, -10, -10, 10, 10, 0.2)         # floor
    _rect(graded, -2.0, -6.0, 2.0, 6.0, 0.8)      # a stair hump: slow
    _rect(graded, -6.0, 3.0, 6.0, 9.0, 0.0)       # grass the user asked to cross: free
    _rect(graded, 4.0, -9.0, 5.0, 2.0, 1.0)       # sofa
    out.append(GridScene("graded_terrain", graded, (-9.0, 0.0), (9.0, 0.0), 0.3, None,
                         "floor 0.2, stairs 0.8, grass 0"))
    return out


def room_world() -> GridWorld:
    """A 12 m x 10 m room around the origin (the paper's safe-versus-fast figure, in a grid world):
    stairs on the straight line, grass and a mattress to the north, gravel south, a sofa and a table."""
    w = GridWorld(240, 280, 0.05, (-7.0, -6.0))
    for rect in [(-7.0, -6.0, 7.0, -5.8), (-7.0, 5.8, 7.0, 6.0),
                 (-7.0, -6.0, -6.8, 6.0), (6.8, -6.0, 7.0, 6.0)]:
        w.add_wall(*rect)
    w.add("stairs", 0.5, -2.0, 2.0, 2.0, 0.3)
    w.add("grass", -2.5, 2.2, 3.5, 4.0, 0.0)
    w.add("mattress", 3.5, 2.2, 5.0, 4.0, 0.08)
    w.add("gravel", -1.0, -4.5, 3.0, -2.6, 0.0)
    w.add("sofa", -3.5, -5.6, -1.5, -4.7, 0.8, colour="grey")
    w.add("table", 4.5, -1.0, 5.5, 0.2, 0.75)
    w.add("ball", 5.8, -0.1, 6.1, 0.2, 0.3, colour="red")
    return w


def room_poses() -> list[Pose2D]:
    """Scripted camera poses in the room: a full turn (12 headings) at four spots."""
    spots = [(-5.0, 0.0), (-2.0, 1.0), (-2.0, -2.0), (3.0, 0.5)]
    return [Pose2D(x, y, 2 * math.pi * k / 12) for x, y in spots for k in range(12)]
