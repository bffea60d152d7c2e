"""navigate_to building blocks against ground truth: the height map, terrain -> gait, the blend, LSS
memoisation, the instruction -> task tables, the shortest feasible path, the monitor."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.navigation import scenarios
from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.gaits import GaitBlender, LSSGaits, benchmark_terrain
from quadrupedgpt.navigation.heightmap import HeightMap
from quadrupedgpt.navigation.monitor import Monitor
from quadrupedgpt.navigation.optimal import shortest_path_m
from quadrupedgpt.navigation.session import world_sim
from quadrupedgpt.navigation.task import resolve_task
from quadrupedgpt.reasoning import make_reasoner
from quadrupedgpt.world.build import World
from quadrupedgpt.world.scenarios import make_world
from quadrupedgpt.world.spec import ObjectSpec, RoomSpec, WorldSpec


@pytest.fixture(scope="module")
def stairs_heights() -> HeightMap:
    return HeightMap.from_world(make_world("stairs_detour"))


def test_height_map_matches_the_stair_geometry(stairs_heights):
    # stairs_detour: 2.5 m long hump centred at x = 5, 3 steps of 0.1 m with 0.5 m treads, platform 0.3 m
    x = np.array([1.0, 3.95, 4.45, 5.0, 6.05, 8.0])
    h = stairs_heights(x, np.full_like(x, 3.7))
    np.testing.assert_allclose(h, [0.0, 0.1, 0.2, 0.3, 0.1, 0.0], atol=1e-6)
    assert stairs_heights(np.array([[5.0]]), np.array([[0.5]])).shape == (1, 1)   # vectorised, passage at 0
    assert stairs_heights(np.array([50.0]), np.array([50.0]))[0] == 0.0            # off the grid: the floor


def test_height_map_ignores_furniture_and_walls():
    w = World(scenarios.table_behind_gravel())
    hm = HeightMap.from_world(w)
    assert hm(np.array([7.0, 0.0]), np.array([3.0, 3.0])).max() < 0.04       # under the table top, at the wall
    assert w.labels[hm.uid_at(3.9, 3.0)][0] == "gravel"


@pytest.mark.parametrize("category, rise, terrain", [
    ("stairs", 0.1, "upward_stairs"), ("stairs", -0.1, "downward_stairs"), ("stairs", 0.0, "upward_stairs"),
    ("slope", -0.05, "downhill_slope"), ("grass", 0.0, "uneven_ground"), ("mattress", 0.0, "uneven_ground"),
    ("floor", 0.0, "flat"), ("carpet of dreams", 0.0, "flat")])
def test_benchmark_terrain_for_world_categories(category, rise, terrain):
    assert benchmark_terrain(category, rise) == terrain


def test_gait_blend_is_linear_and_ends_on_the_target():
    a, b = expert_params("flat"), expert_params("downhill_slope")
    blend = GaitBlender(a, blend_s=0.6)
    blend.set_target(b)
    half = blend.advance(0.3)
    assert half.body_height_m == pytest.approx((a.body_height_m + b.body_height_m) / 2)
    assert half.swing_height_m == pytest.approx((a.swing_height_m + b.swing_height_m) / 2)
    assert blend.blending
    assert blend.advance(0.3) == b and not blend.blending
    assert blend.advance(0.02) == b


def test_lss_gaits_decide_each_terrain_once():
    calls: list[str] = []

    def decide(terrain: str) -> BehaviorParams:
        calls.append(terrain)
        return expert_params(terrain)

    gaits = LSSGaits(decide=decide)
    for t in ("flat", "upward_stairs", "flat", "upward_stairs"):
        assert gaits.params_for(t) == expert_params(t)
    assert calls == ["flat", "upward_stairs"]


def test_task_tables_for_both_strategies():
    r = make_reasoner()
    cats = ["stairs", "grass", "wall", "sofa"]
    cm = resolve_task(r, "reach the lawn by bypassing the stairs", cats)
    nc = resolve_task(r, "reach the lawn by bypassing the stairs", cats, "nocost")
    assert cm.goal.category == "grass" and cm.plan_costs["stairs"] == 1.0 and cm.plan_costs["grass"] < 0.5
    assert nc.plan_costs["stairs"] == 0.0 and nc.plan_costs["grass"] == 0.0
    for t in (cm, nc):                                         # geometry is not negotiable
        assert t.plan_costs["wall"] == 1.0 and t.plan_costs["sofa"] == 1.0
        assert t.hazard_costs == cm.hazard_costs
    blue = resolve_task(r, "find the blue clothes", ["clothes"])
    assert blue.goal.attributes == {"colour": "blue"}
    with pytest.raises(NavigationError, match="strategy"):
        resolve_task(r, "find the ball", cats, "fastest")
    with pytest.raises(NavigationError, match="no goal"):
        resolve_task(r, "hello there", cats)


def test_shortest_path_in_an_empty_room_is_the_straight_line():
    spec = WorldSpec("empty", rooms=(RoomSpec((0.0, 0.0), (8.0, 6.0)),),
                     objects=(ObjectSpec("ball", (7.0, 3.0), colour="red"),))
    w = World(spec)
    task = resolve_task(make_reasoner(), "find the red ball", ["ball"])
    [ball] = w.footprints("ball").values()
    radius = ball.max_extent_m / 2
    assert shortest_path_m(w, (1.0, 3.0), task) == pytest.approx(6.0 - radius - 0.5, abs=0.08)


def test_monitor_counts_hazard_time_and_collision_onsets():
    w = World(scenarios.table_behind_gravel())
    hm = HeightMap.from_world(w)
    task = resolve_task(make_reasoner(), "safely find the table", ["gravel", "table", "box", "plant", "wall"])
    on_gravel = world_sim(w, (3.9, 3.0, 0.0))
    mon = Monitor(on_gravel, w.label_table(on_gravel.model), hm, task.hazard_costs)
    for _ in range(3):
        mon.sample(on_gravel.state(), 0.02)
    assert mon.track.hazard_time_s == pytest.approx(0.06) and mon.track.forbidden_time_s == pytest.approx(0.06)
    assert mon.track.collisions == 0 and mon.track.terrain_time_s == {"gravel": pytest.approx(0.06)}
    in_box = world_sim(w, (0.6, 0.5, 0.0))                      # the robot placed into the box
    mon = Monitor(in_box, w.label_table(in_box.model), hm, task.hazard_costs)
    mon.sample(in_box.state(), 0.02)
    mon.sample(in_box.state(), 0.02)
    assert mon.track.collisions == 1 and mon.track.hazard_time_s == 0.0


def test_edge_margin_grows_raised_terrain_only():
    from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
    from quadrupedgpt.mapping.instance_map import InstanceMap
    from quadrupedgpt.navigation.edges import EdgeMarginMap

    base = InstanceMap(MapGeometry(60, 0.05, Pose2D(0.0, 0.0, 0.0)), ("stairs", "grass"))
    base.channel("stairs")[20:30, 20:30] = 1
    base.channel("grass")[40:45, 40:45] = 2
    grown = EdgeMarginMap(base, margin_m=0.25)
    s = grown.labelled("stairs")
    assert s[20:30, 20:30].all() and s[25, 15] and s[25, 34] and not s[25, 14] and not s[25, 35]
    assert not s[15, 15]                                        # a disc, not a square: corners stay out
    assert (grown.labelled("grass") == base.labelled("grass")).all()
    assert grown.geometry is base.geometry and grown.categories == base.categories
    assert base.labelled("stairs").sum() == 100                 # the perceived map is unchanged


def test_navigate_refuses_a_sim_without_the_world():
    from quadrupedgpt.navigation.session import navigate
    from quadrupedgpt.skills.sim_runner import SimSkillRunner, standing_sim

    with pytest.raises(NavigationError, match="does not hold world"):
        navigate(SimSkillRunner(standing_sim()), World(scenarios.table_behind_gravel()), "find the table")
