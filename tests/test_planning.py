"""Fast-marching planning on hand-made grids, against known optima."""

import math

import numpy as np
import pytest
from scipy import ndimage

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.mapping.geometry import MapGeometry
from quadrupedgpt.planning.costmap import from_grid
from quadrupedgpt.planning.fmm import speed_from_cost
from quadrupedgpt.planning.planner import FMMPlanner
from quadrupedgpt.planning.reference import reference_cost

G = MapGeometry(200, 0.05)   # 10 m x 10 m, map frame = world; cell (r, c) centre ((c - 99.5) s, (r - 99.5) s)


def _plan(cost, start, goal, radius_m=0.0):
    return FMMPlanner().plan_to_point(from_grid(cost, G, radius_m), start, goal)


def _dense(path_xy, step_m=0.002):
    """Points every 2 mm along the polyline (an independent check, not the planner's own traversal)."""
    pts = [path_xy[0]]
    for a, b in zip(path_xy[:-1], path_xy[1:]):
        n = max(int(np.hypot(*(b - a)) / step_m), 1)
        pts.append(a + np.outer(np.arange(1, n + 1) / n, b - a))
    return np.vstack([np.atleast_2d(p) for p in pts])


def _cells_on(path_xy):
    return G.world_to_cell(_dense(path_xy))


@pytest.mark.parametrize("goal", [(4.0, 0.0), (4.0, 1.5), (-1.0, 4.2)])
def test_open_grid_path_is_the_straight_line(goal):
    start = np.array([-4.0, -0.5])
    plan = _plan(np.zeros(G.shape), start, goal)
    opt = math.hypot(goal[0] - start[0], goal[1] - start[1])
    assert plan.length_m == pytest.approx(opt, rel=0.05)
    assert plan.length_m <= opt + 0.1            # no octile staircase (that would be up to 8 % longer)
    np.testing.assert_allclose(plan.path_xy[0], start)
    assert np.hypot(*(plan.path_xy[-1] - goal)) <= 0.05


def test_around_a_wall_corner_the_path_matches_the_visibility_optimum():
    cost = np.zeros(G.shape)
    cost[:150, 100:104] = 1.0        # wall x in [0.025, 0.225), y < 2.525; open above
    start, goal = np.array([-3.0, 0.0]), np.array([3.0, 0.0])
    plan = _plan(cost, start, goal)
    c1, c2 = np.array([0.025, 2.525]), np.array([0.225, 2.525])   # the wall's top corners
    opt = np.hypot(*(c1 - start)) + 0.2 + np.hypot(*(goal - c2))
    assert opt <= plan.length_m + 0.05 and plan.length_m == pytest.approx(opt, rel=0.05)
    cells = _cells_on(plan.path_xy)
    assert not cost[cells[:, 0], cells[:, 1]].any()


def test_cost_one_cells_are_never_crossed_and_inflation_keeps_the_radius():
    rng = np.random.default_rng(3)
    cost = np.zeros(G.shape)
    for _ in range(25):
        r, c = rng.integers(10, 190, 2)
        cost[r:r + rng.integers(3, 25), c:c + rng.integers(3, 25)] = 1.0
    cost[90:110, 5:15] = cost[90:110, 185:195] = 0.0
    for radius in (0.0, 0.3):
        plan = _plan(cost, (-4.5, 0.0), (4.5, 0.0), radius)
        cells = _cells_on(plan.path_xy)
        assert not cost[cells[:, 0], cells[:, 1]].any()
        if radius:
            clearance = ndimage.distance_transform_edt(cost < 1) * G.cell_size_m
            # every cell the path enters, past the robot's own cleared disc, has its centre more than
            # the radius from an obstacle cell's centre
            away = np.hypot(*(G.rc_to_world(cells) - plan.path_xy[0]).T) > 0.3 + G.cell_size_m
            assert clearance[cells[away, 0], cells[away, 1]].min() > radius


def test_graded_costs_match_the_reference_optimum():
    cost = np.zeros(G.shape)
    cost[20:180, 80:120] = 0.6                  # a slow band across the whole way
    cost[60:140, 40:160] = 0.3                  # a faster strip through it
    cost[95:105, 60:140] = 1.0                  # with a wall in the middle
    start, goal = (-4.0, -2.0), (4.0, 2.5)
    plan = _plan(cost, start, goal)
    w = 1.0 / speed_from_cost(cost)
    w[cost >= 1] = np.inf
    s_cell = tuple(G.world_to_cell(np.array(start)))
    g_cell = tuple(G.world_to_cell(plan.path_xy[-1]))
    ref = reference_cost(w, s_cell, g_cell) * G.cell_size_m
    assert 0.97 * ref <= plan.cost_m <= 1.05 * ref


def test_unreachable_goal_and_bad_points_are_planning_errors():
    cost = np.zeros(G.shape)
    cost[140:160, 140:160] = 1.0
    cost[145:155, 145:155] = 0.0                  # a walled-in pocket
    with pytest.raises(PlanningError, match="unreachable"):
        _plan(cost, (-3.0, 0.0), (2.5, 2.5))
    with pytest.raises(PlanningError, match="not on the map"):
        _plan(cost, (-30.0, 0.0), (1.0, 1.0))
    with pytest.raises(PlanningError, match="not on the map"):
        _plan(cost, (0.0, 0.0), (1.0, np.nan))
    with pytest.raises(PlanningError):
        from_grid(np.full(G.shape, 2.0), G)


def test_a_robot_touching_a_wall_can_still_leave():
    cost = np.zeros(G.shape)
    cost[:, 110:114] = 1.0
    plan = _plan(cost, (0.35, 0.0), (-3.0, 0.0), radius_m=0.3)   # 0.15 m from the wall face
    assert plan.length_m == pytest.approx(3.35, abs=0.2)


def test_plan_lookahead_and_waypoints_walk_along_the_path():
    plan = _plan(np.zeros(G.shape), (-2.0, 0.0), (2.0, 0.0))
    np.testing.assert_allclose(plan.lookahead(np.array([-2.0, 0.1]), 0.6), [-1.4, 0.0], atol=0.05)
    wp = plan.waypoints(1.0)
    assert len(wp) == 4 and np.hypot(*(wp[-1] - plan.path_xy[-1])) < 1e-9
    gaps = np.hypot(*np.diff(np.vstack([plan.path_xy[:1], wp]), axis=0).T)
    np.testing.assert_allclose(gaps[:3], 1.0, atol=1e-6)
