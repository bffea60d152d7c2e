"""Offline traversal costs: the lexicon's common sense, modified by the instruction.

Per category, in order of precedence:

1. hard obstacles (walls, water, holes, people, ...) stay at 1 whatever the instruction says;
2. categories the instruction asks to avoid or bypass get 1;
3. categories it asks to go through or walk on get 0;
4. with a cautious instruction ("safely", "carefully") every challenging category (base cost
   >= 0.3) gets 1 and mild ones (0 < cost < 0.3) double;
5. otherwise the lexicon cost. A word not in the lexicon is mapped to the nearest known category by
   sentence-embedding similarity when a matcher is installed; else it gets the conservative default
   :data:`UNKNOWN_COST` (treated as an obstacle: the robot does not walk over what it cannot name).
"""

from __future__ import annotations

from collections.abc import Sequence

from quadrupedgpt.reasoning.models import (
    CHALLENGING_COST,
    CategoryCost,
    CostAssignment,
    NavigationTarget,
    cautious_cost,
)
from quadrupedgpt.reasoning.offline.embedding import CategoryMatcher
from quadrupedgpt.reasoning.offline.lexicon import Entry, canonical, entries, normalise

UNKNOWN_COST = 1.0
CHALLENGING = CHALLENGING_COST


def _lookup(name: str, matcher: CategoryMatcher) -> tuple[Entry | None, str]:
    key = canonical(name)
    if key is not None:
        return entries()[key], ""
    near = matcher.nearest(name)
    if near is not None:
        return entries()[near[0]], f" (read as {near[0]}, similarity {near[1]:.2f})"
    return None, ""


def _mentioned(name: str, entry: Entry | None, listed: Sequence[str]) -> bool:
    keys = {normalise(name)} | ({entry.name} if entry else set())
    return any(normalise(x) in keys or canonical(x) in keys for x in listed)


def category_cost(name: str, target: NavigationTarget, matcher: CategoryMatcher) -> CategoryCost:
    """The cost of one category under a parsed instruction (see the module docstring)."""
    entry, note = _lookup(name, matcher)
    label = name.strip()[:60] or "unknown"
    if entry is not None and entry.hard:
        return CategoryCost(category=label, cost=1.0, reason=f"{entry.reason}{note}; never traversed")
    if _mentioned(name, entry, target.avoid):
        return CategoryCost(category=label, cost=1.0, reason="the instruction asks to avoid it")
    if _mentioned(name, entry, target.through):
        return CategoryCost(category=label, cost=0.0, reason="the instruction asks to go through it")
    if entry is None:
        return CategoryCost(category=label, cost=UNKNOWN_COST,
                            reason="unknown category: treated as an obstacle (conservative default)")
    cost, reason = entry.cost, entry.reason + note
    if target.cautious and cost > 0:
        cost, reason = cautious_cost(cost), (f"{reason}; the instruction asks for caution" if cost >= CHALLENGING
                                             else f"{reason}; cost doubled for caution")
    return CategoryCost(category=label, cost=round(cost, 4), reason=reason)


def assign_costs(categories: Sequence[str], target: NavigationTarget,
                 matcher: CategoryMatcher) -> CostAssignment:
    """Costs for every category, in the order given (duplicates removed)."""
    names = list(dict.fromkeys(c for c in categories if isinstance(c, str) and c.strip()))
    return CostAssignment(costs=[category_cost(c, target, matcher) for c in names])
