"""Cost maps from the instance map under instruction-like cost tables, frontiers, and the Navigator."""

import math

import numpy as np
import pytest
from scipy import ndimage

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.gridworld import GridWorld, look_pose
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.mapper import Mapper
from quadrupedgpt.mapping.memory import InstanceMemory
from quadrupedgpt.perception.frame import CameraIntrinsics
from quadrupedgpt.planning.costmap import CostConfig, build_cost_map
from quadrupedgpt.planning.follow import velocity_command
from quadrupedgpt.planning.frontier import frontier_mask
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavigatorConfig, NavStatus
from quadrupedgpt.planning.planner import FMMPlanner

G = MapGeometry(200, 0.05)


def _box(x0, y0, x1, y1):
    """(row, col) slices of a world rectangle on G (cell edges at multiples of 5 cm)."""
    return (slice(int(round(y0 / 0.05)) + 100, int(round(y1 / 0.05)) + 100),
            slice(int(round(x0 / 0.05)) + 100, int(round(x1 / 0.05)) + 100))


def _explored_map(**patches) -> tuple[InstanceMap, InstanceMemory]:
    m = InstanceMap(G)
    m.explored[:] = True
    mem = InstanceMemory(m)
    for name, rect in patches.items():
        sl = _box(*rect)
        cells = np.zeros(G.shape, bool)
        cells[sl] = True
        mem.add(name, np.flatnonzero(cells))
    return m, mem


def _fraction_on(plan, cells: np.ndarray) -> float:
    """Fraction of the path's length over the given cells (points every 5 mm)."""
    pts = [a + np.outer(np.arange(0, 1, 0.005 / max(np.hypot(*(b - a)), 1e-9)), b - a)
           for a, b in zip(plan.path_xy[:-1], plan.path_xy[1:])]
    rc = G.world_to_cell(np.vstack(pts))
    return float(cells[rc[:, 0], rc[:, 1]].mean())


def test_avoid_the_stairs_detours_and_cheap_stairs_are_crossed():
    m, _ = _explored_map(stairs=(-0.5, -1.5, 0.5, 1.5))
    stairs = m.labelled("stairs")
    m.obstacle_voxels[stairs] = 5          # stairs are tall geometry; the label's cost decides
    planner = FMMPlanner()
    avoid = planner.plan_to_point(build_cost_map(m, {"stairs": 1.0}), (-3, 0), (3, 0))
    assert _fraction_on(avoid, stairs) == 0.0 and avoid.length_m > 6.5
    cross = planner.plan_to_point(build_cost_map(m, {"stairs": 0.2}), (-3, 0), (3, 0))
    assert _fraction_on(cross, stairs) > 0.1 and cross.length_m == pytest.approx(6.0, abs=0.1)


def test_go_through_the_grass_takes_the_grass_and_caution_keeps_off_it():
    m, _ = _explored_map(grass=(-2.0, 0.6, 2.0, 2.6))
    grass = ndimage.binary_dilation(m.labelled("grass"))   # a path along its edge counts as on it
    cfg = CostConfig(free_cost=0.5)       # plain floor is not free
    planner = FMMPlanner()
    through = planner.plan_to_point(build_cost_map(m, {"grass": 0.0}, cfg), (-3, 0), (3, 0))
    assert _fraction_on(through, grass) > 0.55 and through.length_m > 6.2
    assert through.path_xy[:, 1].max() > 0.6
    cautious = planner.plan_to_point(build_cost_map(m, {"grass": 0.9}, cfg), (-3, 0), (3, 0))
    assert _fraction_on(cautious, grass) == 0.0 and cautious.length_m == pytest.approx(6.0, abs=0.1)
    assert through.cost_m < cautious.cost_m


def test_cost_tables_are_checked_and_unknown_names_are_reported():
    m, _ = _explored_map(grass=(0, 0, 1, 1))
    cm = build_cost_map(m, {"Grass": 0.1, "lava": 1.0})
    assert cm.unused == ("lava",) and cm.cost[_box(0.4, 0.4, 0.6, 0.6)].max() == pytest.approx(0.1)
    for bad in ({"grass": 1.5}, {"grass": float("nan")}, {"grass": "low"}, {"": 0.2}):
        with pytest.raises(PlanningError):
            build_cost_map(m, bad)


def test_frontier_is_the_explored_border_next_to_unknown():
    explored = np.zeros((20, 20), bool)
    explored[5:15, 5:15] = True
    passable = np.ones((20, 20), bool)
    passable[5:15, 14] = False            # a wall on the east side: no frontier there
    front = frontier_mask(explored, passable, min_cells=1)
    ring = explored & ~np.pad(np.ones((8, 8), bool), 6)
    assert (front == (ring & passable)).all()
    explored[0, 0] = True                 # a lone explored speck is noise
    assert not frontier_mask(explored, passable, min_cells=3)[0, 0]


def test_navigator_statuses_and_bad_input():
    m, mem = _explored_map(ball=(2.0, 2.0, 2.2, 2.2))
    m.obstacle_voxels[_box(1.5, 1.5, 2.7, 1.6)] = 1    # wall the ball in
    m.obstacle_voxels[_box(1.5, 2.6, 2.7, 2.7)] = 1
    m.obstacle_voxels[_box(1.5, 1.5, 1.6, 2.7)] = 1
    m.obstacle_voxels[_box(2.6, 1.5, 2.7, 2.7)] = 1
    nav = Navigator(m, mem)
    assert nav.step(Pose2D(0, 0)).status is NavStatus.NO_GOAL
    nav.set_goal(NavGoal("ball"))
    out = nav.step(Pose2D(-3, 0))
    assert out.status is NavStatus.UNREACHABLE and "unreachable" in out.message and out.waypoint_xy is None
    nav.set_goal(NavGoal("sofa"))
    out = nav.step(Pose2D(-3, 0))
    assert out.status is NavStatus.EXHAUSTED and "sofa" in out.message   # all explored, no frontier
    nav.set_goal(NavGoal(xy=(3.0, -2.0)))
    out = nav.step(Pose2D(-3, 0))
    assert out.status is NavStatus.TO_GOAL and np.hypot(*(out.plan.path_xy[-1] - (3, -2))) <= 0.45 + 0.05
    vx, _, wz = out.command(Pose2D(-3, 0, 0.0))          # the waypoint lies ahead, a little to the right
    assert vx > 0 and wz < 0
    reached = nav.step(Pose2D(2.7, -2.1))
    assert reached.status is NavStatus.REACHED and reached.command(Pose2D(2.7, -2.1)) == (0.0, 0.0, 0.0)
    with pytest.raises(PlanningError, match="not on the map"):
        nav.step(Pose2D(40.0, 0.0))
    nav.set_goal(NavGoal(xy=(30.0, 0.0)))
    with pytest.raises(PlanningError, match="not on the map"):
        nav.step(Pose2D(0.0, 0.0))
    with pytest.raises(PlanningError):
        NavGoal()


def test_velocity_command_turns_then_drives_towards_the_waypoint():
    vx, vy, wz = velocity_command(Pose2D(0, 0, 0), np.array([1.0, 0.0]))
    assert vx == pytest.approx(0.6) and vy == 0.0 and wz == pytest.approx(0.0)
    vx, _, wz = velocity_command(Pose2D(0, 0, 0), np.array([0.0, 1.0]))   # 90 deg left: turn first
    assert vx == 0.0 and wz == pytest.approx(1.2)
    assert velocity_command(Pose2D(0, 0, 0), None) == (0.0, 0.0, 0.0)


def test_frontier_exploration_finds_a_goal_hidden_behind_a_wall():
    w = GridWorld(220, 220, 0.05, (-5.5, -5.5))
    for rect in [(-5.5, -5.5, 5.5, -5), (-5.5, 5, 5.5, 5.5), (-5.5, -5.5, -5, 5.5), (5, -5.5, 5.5, 5.5),
                 (1, -5, 1.2, 2)]:                        # room, and a wall with a gap in the north
        w.add_wall(*rect)
    bed = w.add("bed", 2.5, -4.0, 4.0, -2.5, 0.3)
    intr = CameraIntrinsics.from_fov(96, 72, 58)
    pose = Pose2D(-3.0, -3.0, 0.0)
    mapper = Mapper.at_start(pose)
    nav = Navigator(mapper.map, mapper.memory, NavigatorConfig())
    nav.set_goal(NavGoal("bed"))
    statuses = []
    for k in range(60):
        frame = w.render(intr, look_pose(pose.x, pose.y, pose.yaw, 0.4, 0.3))
        masks, attrs = w.masks(frame)
        mapper.update(frame, masks, robot_pose=pose, attributes=attrs)
        if k == 0:
            assert len(mapper.memory) == 0                # the bed is out of sight at the start
        step = nav.step(pose, {"bed": 1.0})
        statuses.append(step.status)
        if step.status is NavStatus.REACHED:
            break
        assert step.status in (NavStatus.EXPLORING, NavStatus.TO_GOAL), step.message
        nxt = step.plan.lookahead(pose.xy, 0.6)
        d = nxt - pose.xy
        pose = Pose2D(nxt[0], nxt[1], math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-9 else pose.yaw)
        cell = np.floor((nxt - (-5.5, -5.5)) / 0.05).astype(int)
        assert w.heights[cell[1], cell[0]] == 0.0          # never inside a wall or the bed
    assert statuses[-1] is NavStatus.REACHED and NavStatus.EXPLORING in statuses
    ys, xs = np.nonzero(w.footprint(bed))
    bed_xy = np.stack([xs, ys], 1) * 0.05 - 5.5 + 0.025
    assert np.hypot(*(bed_xy - pose.xy).T).min() <= 0.5 + 0.05


def test_two_goal_instances_the_navigator_heads_for_the_nearer_one():
    m, mem = _explored_map()
    for rect in ((3.0, 3.0, 3.4, 3.4), (-1.0, -3.4, -0.6, -3.0)):
        cells = np.zeros(G.shape, bool)
        cells[_box(*rect)] = True
        mem.add("chair", np.flatnonzero(cells))
    assert len(mem.find("chair")) == 2
    nav = Navigator(m, mem)
    nav.set_goal(NavGoal("chair"))
    out = nav.step(Pose2D(-1.0, 0.0), {"chair": 1.0})
    near = min(mem.find("chair"), key=lambda i: abs(i.centroid_rc(200)[0] - (-3.2 / 0.05 + 99.5)))
    assert out.status is NavStatus.TO_GOAL and out.instance_id == near.id
    np.testing.assert_allclose(out.goal_xy, (-0.8, -3.2), atol=1e-9)     # its centroid
    assert out.plan.path_xy[-1, 1] < -2.0
