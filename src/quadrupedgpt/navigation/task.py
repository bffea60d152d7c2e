"""From a navigate_to call to what the loop needs: the goal, the planning cost table and the table that
says what is hazardous.

A :class:`NavRequest` is the call's validated arguments (``skills.registry``: goal with category, colour,
ordinal, relation and attributes; through; avoid; cautious) and is used as given: nothing re-reads the
words to find the goal. :meth:`NavRequest.from_instruction` is for callers that hold only words (the
navigation benchmark): it asks the reasoner once.

``strategy``: ``costmap`` (the paper: the reasoner's cost per category from the instruction, with the
request's avoid categories forced to 1, its through categories to 0 and, when the request is cautious,
every challenging category (cost >= ``reasoning.models.CHALLENGING_COST``) to 1) or ``nocost`` (the
shortest-path baseline: every walkable category costs 0, everything else 1). In both, a category the
robot cannot walk on (furniture, walls, a ball) stays impassable whatever the table says, since geometry
is not negotiable. The hazard table is the costmap one in both, so the two strategies are measured
against the same wishes.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from quadrupedgpt.navigation.errors import NavigationError
from quadrupedgpt.navigation.heightmap import WALKABLE
from quadrupedgpt.planning.navigator import NavGoal
from quadrupedgpt.reasoning import Reasoner
from quadrupedgpt.reasoning.models import CHALLENGING_COST, Goal

STRATEGIES = ("costmap", "nocost")


@dataclass(frozen=True)
class NavRequest:
    """What navigate_to was asked: the words (for the reasoner's costs) and the validated target."""

    instruction: str
    goal: Goal
    through: tuple[str, ...] = ()
    avoid: tuple[str, ...] = ()
    cautious: bool = False

    @staticmethod
    def from_args(args: Mapping[str, Any]) -> NavRequest:
        """From a validated navigate_to call's arguments (``SkillCall.args``); NavigationError when the
        call has no goal (the planner gives every navigate_to one)."""
        goal = args.get("goal")
        if not goal:
            raise NavigationError(f"navigate_to({args.get('instruction', '')!r}) has no goal; say what to "
                                  "reach, e.g. 'find the red ball'")
        g = goal if isinstance(goal, Goal) else Goal.model_validate(dict(goal))
        return NavRequest(str(args.get("instruction") or g.category), g, tuple(args.get("through") or ()),
                          tuple(args.get("avoid") or ()), bool(args.get("cautious", False)))

    @staticmethod
    def from_instruction(reasoner: Reasoner, instruction: str) -> NavRequest:
        """Ask the reasoner once (``parse_goal``) for the target of ``instruction``."""
        target = reasoner.parse_goal(instruction)
        if target.goal is None or not target.goal.category:
            raise NavigationError(f"no goal found in {instruction!r}; say what to reach, e.g. 'find the red ball'")
        return NavRequest(instruction, target.goal, tuple(target.through), tuple(target.avoid), target.cautious)

    def nav_goal(self) -> NavGoal:
        g = self.goal
        attrs = {"colour": g.color} if g.color else {}
        return NavGoal(g.category, attrs, ordinal=g.ordinal, near=g.near)


@dataclass(frozen=True)
class NavTask:
    """``goal`` for the navigator, ``plan_costs`` for the cost map, ``hazard_costs`` for the metrics;
    ``through``: the categories the walk must cross on its way, in order (via-points, see
    :mod:`.through`); ``avoid``: the request's categories to keep off."""

    instruction: str
    goal: NavGoal
    plan_costs: dict[str, float] = field(default_factory=dict)
    hazard_costs: dict[str, float] = field(default_factory=dict)
    strategy: str = "costmap"
    through: tuple[str, ...] = ()
    avoid: tuple[str, ...] = ()

    @property
    def categories(self) -> list[str]:
        named = {self.goal.category or "", self.goal.near or "", *self.through, *self.avoid}
        return sorted(set(self.plan_costs) | named - {""})


def resolve_task(reasoner: Reasoner, request: NavRequest | str, categories: Iterable[str],
                 strategy: str = "costmap") -> NavTask:
    """Cost the ``categories`` the robot can perceive (``assign_costs`` on the request's words), then
    apply the request's avoid (1) and through (0) wishes; NavigationError for an unknown strategy or
    words without a goal (``request`` as words: :meth:`NavRequest.from_instruction`)."""
    if strategy not in STRATEGIES:
        raise NavigationError(f"unknown strategy {strategy!r}; allowed: {', '.join(STRATEGIES)}")
    if isinstance(request, str):
        request = NavRequest.from_instruction(reasoner, request)
    goal = request.nav_goal()
    named = [c for c in (goal.category, goal.near, *request.through, *request.avoid) if c]
    cats = sorted(set(categories) | set(named))
    table = dict(reasoner.assign_costs(cats, request.instruction).as_dict())
    if request.cautious:      # challenging ground is not walked (idempotent: the reasoner may have done so)
        table = {c: (1.0 if v >= CHALLENGING_COST else v) for c, v in table.items()}
    for c in request.through:
        table[c] = 0.0
    for c in request.avoid:
        table[c] = 1.0
    hazard = {c: (float(v) if c in WALKABLE else 1.0) for c, v in table.items()}
    if strategy == "costmap":
        plan = dict(hazard)
    else:
        plan = {c: (0.0 if c in WALKABLE else 1.0) for c in table}
    return NavTask(request.instruction, goal, plan, hazard, strategy, request.through, request.avoid)
