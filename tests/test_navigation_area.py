"""The area a walk may use: cells outside it are explored obstacles for the navigator, so exploration
never leaves it (known geometry: a 4 m x 4 m map rotated by 90 degrees).

Before, the square map reached past the world's floor; in ``terrain_showcase`` the nearest frontier led
out of the door to the floor's edge, where the camera saw nothing and the senses stopped the robot
until the walk timed out (held-out tasks h20, h32, h38)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import InstanceMemory
from quadrupedgpt.navigation.config import NavConfig
from quadrupedgpt.navigation.edges import EdgeMarginMap, outside_area
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus

# 40 x 40 cells of 0.1 m, the map frame at world (1, 2) turned 90 degrees: map +x is world +y
GEOMETRY = MapGeometry(40, 0.1, Pose2D(1.0, 2.0, math.pi / 2))


def test_outside_area_is_the_cells_whose_centres_leave_the_rectangle():
    lo, hi = np.array([0.0, 1.0]), np.array([2.0, 2.5])
    out = outside_area(GEOMETRY, lo, hi)
    n = GEOMETRY.size_cells
    rr, cc = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    # cell (r, c) has its centre at map (c - 19.5, r - 19.5) * 0.1; the map's x is world y, its y world -x
    mx, my = (cc - 19.5) * 0.1, (rr - 19.5) * 0.1
    wx, wy = 1.0 - my, 2.0 + mx
    inside = (wx >= 0) & (wx <= 2.0) & (wy >= 1.0) & (wy <= 2.5)
    assert (out == ~inside).all()
    assert inside.sum() == 20 * 15          # 2 m x 1.5 m of 0.1 m cells


def test_the_navigator_explores_only_inside_the_area():
    m = InstanceMap(GEOMETRY)
    m.explored[:, :] = False
    rows, cols = np.meshgrid(np.arange(40), np.arange(40), indexing="ij")
    m.explored[(abs(rows - 20) <= 8) & (abs(cols - 20) <= 8)] = True     # a 1.7 m square seen round (1, 2)
    # the seen square spans world x 0.15..1.75 m, y 1.25..2.85 m; its border ring is the frontier
    wide = Navigator(EdgeMarginMap(m), InstanceMemory(m))
    wide.set_goal(NavGoal("sofa"))
    assert wide.step(Pose2D(1.0, 2.0)).status is NavStatus.EXPLORING      # frontier all round
    # an area inside what was seen: the frontier lies outside it, nothing is left to explore
    outside = outside_area(GEOMETRY, np.array([0.3, 1.4]), np.array([1.6, 2.7]))
    fenced = EdgeMarginMap(m, outside=outside)
    assert fenced.explored[outside].all() and fenced.obstacles()[outside].all()
    assert not m.explored[outside].all() and not m.obstacles().any()       # the map itself is unchanged
    nav = Navigator(fenced, InstanceMemory(m))
    nav.set_goal(NavGoal("sofa"))
    assert nav.step(Pose2D(1.0, 2.0)).status is NavStatus.EXHAUSTED
    # an area reaching past the square's west side keeps that frontier, and the target lies inside it
    lo, hi = np.array([-0.5, 1.4]), np.array([1.6, 2.7])
    nav = Navigator(EdgeMarginMap(m, outside=outside_area(GEOMETRY, lo, hi)), InstanceMemory(m))
    nav.set_goal(NavGoal("sofa"))
    step = nav.step(Pose2D(1.0, 2.0))
    assert step.status is NavStatus.EXPLORING
    assert lo[0] <= step.goal_xy[0] < 0.3 and lo[1] <= step.goal_xy[1] <= hi[1]


def test_bad_area_settings_are_refused():
    with pytest.raises(ValueError, match="shape"):
        EdgeMarginMap(InstanceMap(GEOMETRY), outside=np.zeros((3, 3), bool))
    with pytest.raises(ConfigError, match="area_margin_m"):
        NavConfig(area_margin_m=2.0)
