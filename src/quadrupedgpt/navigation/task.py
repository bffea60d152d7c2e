"""From an instruction to what the loop needs: the goal, the planning cost table and the table that
says what is hazardous.

``strategy``: ``costmap`` (the paper: the reasoner's cost per category, through/avoid/safely wishes
included) or ``nocost`` (the shortest-path baseline: every walkable category costs 0, everything else
1). In both, a category the robot cannot walk on (furniture, walls, a ball) stays impassable whatever
the table says, since geometry is not negotiable. The hazard table is the reasoner's in both, so the
two strategies are measured against the same wishes.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.heightmap import WALKABLE
from quadrupedgpt.planning.navigator import NavGoal
from quadrupedgpt.reasoning import Reasoner

STRATEGIES = ("costmap", "nocost")


@dataclass(frozen=True)
class NavTask:
    """``goal`` for the navigator, ``plan_costs`` for the cost map, ``hazard_costs`` for the metrics."""

    instruction: str
    goal: NavGoal
    plan_costs: dict[str, float] = field(default_factory=dict)
    hazard_costs: dict[str, float] = field(default_factory=dict)
    strategy: str = "costmap"

    @property
    def categories(self) -> list[str]:
        return sorted(set(self.plan_costs) | {self.goal.category or ""} - {""})


def resolve_task(reasoner: Reasoner, instruction: str, categories: Iterable[str],
                 strategy: str = "costmap") -> NavTask:
    """Parse the goal (``parse_goal``) and cost the ``categories`` the robot can perceive
    (``assign_costs``); :class:`NavigationError` for an unknown strategy or an instruction without
    a goal."""
    if strategy not in STRATEGIES:
        raise NavigationError(f"unknown strategy {strategy!r}; allowed: {', '.join(STRATEGIES)}")
    target = reasoner.parse_goal(instruction)
    if target.goal is None or not target.goal.category:
        raise NavigationError(f"no goal found in {instruction!r}; say what to reach, e.g. 'find the red ball'")
    cats = sorted(set(categories) | {target.goal.category})
    table = dict(reasoner.assign_costs(cats, instruction).as_dict())
    hazard = {c: (float(v) if c in WALKABLE else 1.0) for c, v in table.items()}
    if strategy == "costmap":
        plan = dict(hazard)
    else:
        plan = {c: (0.0 if c in WALKABLE else 1.0) for c in table}
    attrs = {"colour": target.goal.color} if target.goal.color else {}
    return NavTask(instruction, NavGoal(target.goal.category, attrs), plan, hazard, strategy)
