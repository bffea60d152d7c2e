"""Which instance a goal means: the ordinal counts matching instances by distance from where the walk
started (nearest first, -1 the farthest); ``near`` picks the one nearest a reference category; until the
map can answer, the goal is not in memory and the navigator explores. Hand-built maps, known geometry."""

from __future__ import annotations

import numpy as np
import pytest

from quadrupedgpt.errors import PlanningError
from quadrupedgpt.mapping.geometry import MapGeometry, Pose2D
from quadrupedgpt.mapping.instance_map import InstanceMap
from quadrupedgpt.mapping.memory import InstanceMemory
from quadrupedgpt.navigation.task import NavRequest
from quadrupedgpt.planning.navigator import NavGoal, Navigator, NavStatus

G = MapGeometry(160, 0.05)          # 8 m x 8 m around the origin


def _cells(x0, y0, x1, y1) -> np.ndarray:
    """Flat cell indices of a world rectangle on G."""
    mask = np.zeros(G.shape, bool)
    mask[int(round(y0 / 0.05)) + 80:int(round(y1 / 0.05)) + 80, int(round(x0 / 0.05)) + 80:int(round(x1 / 0.05)) + 80] = True
    return np.flatnonzero(mask)


def _room(partly_explored: bool = False) -> tuple[InstanceMap, InstanceMemory]:
    """Clothes at 1 m east (blue), 2.5 m west (red) and 3 m north (blue); a bed next to the north ones."""
    m = InstanceMap(G)
    m.explored[:] = True
    if partly_explored:
        m.explored[:, :40] = False          # the west quarter unseen: frontiers left to explore
    mem = InstanceMemory(m)
    mem.add("clothes", _cells(0.9, -0.1, 1.2, 0.2), attributes={"colour": "blue"})
    mem.add("clothes", _cells(-2.6, -0.1, -2.3, 0.2), attributes={"colour": "red"})
    mem.add("clothes", _cells(-0.1, 2.9, 0.2, 3.2), attributes={"colour": "blue"})
    mem.add("bed", _cells(0.4, 2.6, 1.6, 3.6))
    return m, mem


def _goal_xy(goal: NavGoal, **room) -> tuple[NavStatus, np.ndarray | None]:
    m, mem = _room(**room)
    nav = Navigator(m, mem)
    nav.set_goal(goal, start_xy=np.zeros(2))
    step = nav.step(Pose2D(0.0, 0.0, 0.0), {"bed": 1.0})
    return step.status, step.goal_xy


@pytest.mark.parametrize("ordinal, centre", [(1, (1.05, 0.05)), (2, (-2.45, 0.05)), (3, (0.05, 3.05)),
                                             (-1, (0.05, 3.05))])
def test_the_ordinal_counts_the_matching_instances_from_the_walks_start(ordinal, centre):
    status, xy = _goal_xy(NavGoal("clothes", ordinal=ordinal))
    assert status is NavStatus.TO_GOAL
    assert xy == pytest.approx(centre, abs=0.06)


def test_the_ordinal_counts_only_instances_of_the_asked_colour():
    status, xy = _goal_xy(NavGoal("clothes", {"colour": "blue"}, ordinal=2))
    assert status is NavStatus.TO_GOAL and xy == pytest.approx((0.05, 3.05), abs=0.06)


def test_more_instances_asked_than_seen_means_exploring_not_the_nearest():
    status, _ = _goal_xy(NavGoal("clothes", {"colour": "blue"}, ordinal=3), partly_explored=True)
    assert status is NavStatus.EXPLORING
    status, _ = _goal_xy(NavGoal("clothes", {"colour": "blue"}, ordinal=3))    # all seen: nothing left
    assert status is NavStatus.EXHAUSTED


def test_near_picks_the_instance_nearest_the_reference_category():
    status, xy = _goal_xy(NavGoal("clothes", near="bed"))
    assert status is NavStatus.TO_GOAL and xy == pytest.approx((0.05, 3.05), abs=0.06)
    status, _ = _goal_xy(NavGoal("clothes", near="sofa"), partly_explored=True)   # no sofa seen yet
    assert status is NavStatus.EXPLORING


def test_an_ordinal_of_zero_is_refused():
    with pytest.raises(PlanningError, match="ordinal"):
        NavGoal("clothes", ordinal=0)


def test_the_walk_takes_the_plans_goal_as_it_is():
    request = NavRequest.from_args({"instruction": "go to the second clothes",
                                    "goal": {"category": "clothes", "color": "blue", "ordinal": 2}})
    goal = request.nav_goal()
    assert (goal.category, dict(goal.attributes), goal.ordinal) == ("clothes", {"colour": "blue"}, 2)
    assert goal.describe() == "'blue clothes' #2"


def test_an_ordinal_with_a_relation_counts_from_the_reference():
    # from the bed (x 0.4..1.6, y 2.6..3.6): the north clothes touch it (0.2 m), the east ones are 2.4 m away
    status, xy = _goal_xy(NavGoal("clothes", {"colour": "blue"}, ordinal=2, near="bed"))
    assert status is NavStatus.TO_GOAL and xy == pytest.approx((1.05, 0.05), abs=0.06)


def test_the_requests_wishes_override_the_reasoners_table():
    from quadrupedgpt.navigation.task import resolve_task
    from quadrupedgpt.reasoning import make_reasoner
    from quadrupedgpt.reasoning.models import Goal

    cats = ["grass", "gravel", "mattress", "table"]
    plain = resolve_task(make_reasoner(), NavRequest("go to the table", Goal(category="table")), cats).plan_costs
    # the words say nothing, the validated arguments do: through 0, avoid 1, cautious makes challenging ground 1
    wished = resolve_task(make_reasoner(), NavRequest("go to the table", Goal(category="table"), ("gravel",),
                                                      ("grass",), True), cats).plan_costs
    assert plain["gravel"] > 0 and plain["grass"] < 1 and 0.3 <= plain["mattress"] < 1
    assert wished["gravel"] == 0.0 and wished["grass"] == 1.0 and wished["mattress"] == 1.0


def test_what_was_seen_instead_says_how_many_when_an_ordinal_asks_for_more():
    from quadrupedgpt.planning.navigator import seen_instead

    _, mem = _room()
    assert seen_instead(mem, NavGoal("clothes", {"colour": "blue"}, ordinal=3)) == "saw only 2 blue clothes"
    assert seen_instead(mem, NavGoal("clothes", near="sofa")) == "saw 3 clothes but no sofa"


def test_a_goal_the_robot_may_stand_on_is_approached_closer_than_furniture():
    m, mem = _room()
    nav = Navigator(m, mem)
    nav.set_goal(NavGoal("clothes", {"colour": "red"}), start_xy=np.zeros(2))   # cells x -2.6..-2.3
    assert nav.step(Pose2D(-1.95, 0.05, 0.0), {}).status is NavStatus.TO_GOAL          # 0.35 m: not yet
    assert nav.step(Pose2D(-2.1, 0.05, 0.0), {}).status is NavStatus.REACHED           # 0.2 m
    m.obstacle_voxels.ravel()[mem.find("bed")[0].cells] = 5      # the bed is furniture: impassable
    nav.set_goal(NavGoal("bed"), start_xy=np.zeros(2))                                  # cells y 2.6..3.6
    assert nav.step(Pose2D(1.0, 2.2, 0.0), {"bed": 1.0}).status is NavStatus.REACHED    # 0.4 m is enough


def test_a_bed_the_robot_could_climb_is_reached_from_beside_it_like_furniture():
    m, mem = _room()                      # the bed's cells passable (a bed the Go2 may climb)
    nav = Navigator(m, mem)
    nav.set_goal(NavGoal("bed"), start_xy=np.zeros(2))                                  # cells y 2.6..3.6
    # 0.4 m before its edge is reached (furniture's radius, not the 0.25 m of clothes on the floor) ...
    assert nav.step(Pose2D(1.0, 2.2, 0.0), {"bed": 0.0}).status is NavStatus.REACHED
    # ... and 1.6 m before it is not
    assert nav.step(Pose2D(1.0, 1.0, 0.0), {"bed": 0.0}).status is NavStatus.TO_GOAL
    # clothes on the floor are still walked up to: 0.35 m from them is not there yet
    nav.set_goal(NavGoal("clothes", {"colour": "red"}), start_xy=np.zeros(2))
    assert nav.step(Pose2D(-1.95, 0.05, 0.0), {}).status is NavStatus.TO_GOAL
