""""Through" measured on hand-made tracks (exact fractions), the high_step gait choice, and the
via-points on a hand-made map."""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import InstanceMemory
from quadrupedgpt.navigation.gaits import LSSGaits, benchmark_terrain
from quadrupedgpt.navigation.loop import Ending
from quadrupedgpt.navigation.through import (
    ThroughPlanner,
    entered_exited,
    map_shares,
    path_share,
    truth_crossings,
)
from quadrupedgpt.planning.navigator import NavigatorConfig, NavStatus
from quadrupedgpt.world.footprint import Footprint

BED = Footprint.rectangle((2.0, 0.0), 1.0, 1.0, 0.0, 0.2)      # x 1.5..2.5, y -0.5..0.5
LINE = np.c_[np.linspace(0.0, 4.0, 41), np.zeros(41)]            # 0 -> 4 m in 0.1 m steps


def test_truth_share_entered_and_exited_on_a_straight_track():
    t = truth_crossings({"bed": [BED], "grass": []}, ["bed", "grass"], LINE)
    assert t["bed"] == {"share": 0.25, "entered": True, "exited": True}
    assert t["grass"] == {"share": 0.0, "entered": False, "exited": False}


def test_truth_track_that_stops_on_the_bed_entered_but_did_not_exit():
    t = truth_crossings({"bed": [BED]}, ["bed"], LINE[:21])       # 0 -> 2 m: the last 0.5 m on the bed
    assert t["bed"] == {"share": 0.25, "entered": True, "exited": False}


def test_truth_track_along_the_edge_of_the_footprint_never_enters():
    beside = np.c_[np.linspace(0.0, 4.0, 41), np.full(41, 0.6)]
    assert truth_crossings({"bed": [BED]}, ["bed"], beside)["bed"] == {"share": 0.0, "entered": False,
                                                                       "exited": False}


def test_entered_exited_needs_outside_then_inside_then_outside():
    assert entered_exited(np.array([1, 1, 0], bool)) == (False, False)     # started on it
    assert entered_exited(np.array([0, 1, 1], bool)) == (True, False)
    assert entered_exited(np.array([0, 1, 0], bool)) == (True, True)
    assert entered_exited(np.array([], bool)) == (False, False)


def test_path_share_weights_segments_by_length():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [4.0, 0.0]])
    assert path_share(xy, np.array([False, True])) == 0.75
    assert path_share(xy[:1], np.zeros(0, bool)) == 0.0


def _map_with_bed() -> InstanceMap:
    m = InstanceMap(MapGeometry(size_cells=120, cell_size_m=0.05))    # +-3 m around the origin
    xy = np.stack(np.meshgrid(np.arange(-3, 3, 0.05) + 0.025, np.arange(-3, 3, 0.05) + 0.025), -1).reshape(-1, 2)
    cells = m.geometry.world_to_cell(xy[BED.contains(xy)])
    m.channel(m.add_category("bed"))[cells[:, 0], cells[:, 1]] = 1     # one instance, id 1 (a live view)
    m.explored[:] = True
    return m


def test_map_share_reads_the_robot_own_channel_under_the_track():
    m = _map_with_bed()
    s = map_shares(m, ["bed", "grass"], LINE[:31])                    # 0 -> 3 m
    assert s["bed"] == pytest.approx(1.0 / 3.0, abs=0.04) and s["grass"] == 0.0


def test_via_point_lies_inside_the_bed_and_is_reached_there():
    m = _map_with_bed()
    planner = ThroughPlanner(["bed"], m, InstanceMemory(m), NavigatorConfig())
    step = planner.step(Pose2D(0.5, 0.0, 0.0), {"bed": 0.0}, 0.0)
    assert step is not None and step.status is NavStatus.TO_GOAL and "through the bed" in step.message
    via = planner._via_xy
    assert BED.contains(via[None])[0] and BED.distance(np.array([[1.5, via[1]]]))[0] == 0.0
    assert 1.5 + 0.45 <= via[0] <= 2.05                              # depth_m (0.6, or the most there is)
    assert planner.step(Pose2D(float(via[0]), float(via[1]), 0.0), {"bed": 0.0}, 1.0) is None
    assert planner.done == ["bed"] and planner.failed is None


def test_through_fails_when_the_bed_is_walled_in_or_not_reached_in_time():
    m = _map_with_bed()
    walled = ThroughPlanner(["bed"], m, InstanceMemory(m), NavigatorConfig())
    assert walled.step(Pose2D(0.5, 0.0, 0.0), {"bed": 1.0}, 0.0) is None
    assert walled.failed is not None and "not reachable" in walled.failed
    slow = ThroughPlanner(["bed"], m, InstanceMemory(m), NavigatorConfig())
    assert slow.step(Pose2D(0.5, 0.0, 0.0), {"bed": 0.0}, 0.0) is not None
    assert slow.step(Pose2D(0.6, 0.0, 0.0), {"bed": 0.0}, 30.0) is None
    assert "did not get onto the bed within 25 s" in slow.failed
    unseen = ThroughPlanner(["grass"], m, InstanceMemory(m), NavigatorConfig())
    assert unseen.step(Pose2D(0.5, 0.0, 0.0), {}, 0.0) is None and unseen.failed is None
    assert "never seen" in unseen.check_at_goal({"grass": 0.0})
    assert Ending.THROUGH_NOT_DONE.value == "through_not_done"


@pytest.mark.parametrize("category, rise, raised, step, terrain", [
    ("floor", 0.0, 0.0, 0.2, "high_step"),         # the bed's edge within 1 m ahead
    ("bed", 0.0, 0.2, 0.0, "high_step"),           # on the mattress
    ("bed", -0.2, 0.2, -0.2, "high_step"),         # stepping down from it
    ("floor", 0.0, 0.0, 0.8, "flat"),              # a wall ahead is no step
    ("grass", 0.01, 0.0, 0.01, "uneven_ground"),
    ("stairs", 0.2, 0.0, 0.2, "upward_stairs"),    # stairs keep their own presets
    ("stairs", -0.1, 0.2, -0.1, "downward_stairs"),
])
def test_high_step_is_chosen_by_the_measured_step(category, rise, raised, step, terrain):
    assert benchmark_terrain(category, rise, raised, step) == terrain


def test_high_step_preset_is_inside_the_ranges_and_lss_gives_it_without_a_search():
    p = expert_params("high_step")
    assert 0.16 <= p.swing_height_m <= 0.21 and p.body_height_m <= 0.36
    gaits = LSSGaits(decide=lambda t: pytest.fail(f"searched {t}"))
    assert gaits.params_for("high_step") == p
