"""Offline reading of a navigation instruction: goal, categories to go through or avoid, caution.

Order of reading: avoid phrases first ("avoid X", "bypass X", "without stepping on X", "do not walk on
X", "go around X"), then through phrases ("through X", "across X", "walk on X", "cross X"), then the
goal ("find X", "go to X", "reach X", "look for X", finally a bare "to X"). Each phrase read is masked
so that it is not read twice. Caution words ("safely", "carefully") set ``cautious``. The goal's
noun phrase gives category, colour, ordinal ("the second", "the last") and ``near`` ("the clothes
nearest the bed"); a later "the one nearest the bed" or "the second one" refines the goal.
"""

from __future__ import annotations

import re

from quadrupedgpt.reasoning.models import Goal, NavigationTarget
from quadrupedgpt.reasoning.offline.text import noun_list, noun_phrase, phrase_until_boundary, reference

_MOTION = r"(?:go|walk|run|move|head|come|get|navigate|travel|proceed|return|trot|step|climb)"
AVOID = re.compile(
    r"\b(?:avoid|bypass|steer clear of|stay (?:off|away from|clear of)|keep (?:off|away from|clear of)|"
    r"away from|" + _MOTION + r" around|"
    r"without (?:step on|touch|cross|" + _MOTION + r" (?:on|through|over|across))|"
    r"(?:do not|never|not) (?:step on|touch|cross|" + _MOTION + r" (?:on|onto|through|over|across)|"
    r"through|over|on)|(?:instead of|rather than) (?:" + _MOTION + r" )?(?:through|over|on|across))\s+")
THROUGH = re.compile(
    r"\b(?:through|across|via|along|over(?! to\b)|cross|traverse|climb|climb up|climb down|"
    r"descend|ascend|(?:walk|step|stay|go|run|move|trot|keep) (?:on|onto|over(?! to\b)|up|down))\s+")
GOAL = re.compile(
    r"\b(?:find|reach|approach|locate|look for|search for|seek|fetch|" + _MOTION +
    r" (?:back to|over to|up to|to|towards|toward|into|next to|near))\s+")
BARE_GOAL = re.compile(r"\b(?:to|towards|toward|into)\s+")
CAUTION = re.compile(r"\b(?:safe|safely|careful|carefully|cautious|cautiously|gently|slowly|"
                     r"with care|be safe)\b")
_DIRECTIONS = frozenset({"up", "down", "upstairs", "downstairs"})


def _mask(text: str, start: int, end: int) -> str:
    """``text`` with ``[start, end)`` blanked to a comma and spaces (offsets stay those of ``text``)."""
    n = end - start
    return text[:start] + (" ," + " " * (n - 2) if n >= 2 else " " * n) + text[end:]


def _extract(pattern: re.Pattern[str], text: str, *, single: bool,
             span: list[tuple[int, int]] | None = None) -> tuple[list[str] | Goal | None, str]:
    """Read every phrase after ``pattern`` (or the first, ``single``, whose span in ``text`` goes into
    ``span``); return it and the masked text (same length as ``text``)."""
    found: list[str] = []
    goal: Goal | None = None
    while True:
        m = pattern.search(text)
        if m is None:
            break
        phrase, end = phrase_until_boundary(text, m.end())
        text = _mask(text, m.start(), max(end, m.end()))
        if single:
            goal = noun_phrase(phrase)
            if goal is not None:
                if span is not None:
                    span.append((m.end(), end))
                break
            continue
        for name in noun_list(phrase):
            if name not in found and name not in _DIRECTIONS:
                found.append(name)
    return (goal if single else found), text


def has_navigation(text: str) -> bool:
    """Whether the (normalised) text has any goal, through, avoid or caution phrase."""
    return any(p.search(text) for p in (AVOID, THROUGH, GOAL, CAUTION))


def _refine(goal: Goal, text: str) -> Goal:
    """``goal`` with what a later "the one nearest the bed" / "the second one" in ``text`` adds."""
    for piece in re.split(r"\s*,\s*", text):
        ref = reference(piece)
        if ref is None:
            continue
        ordinal, color, near, attributes = ref
        goal = goal.model_copy(update={
            "ordinal": ordinal if ordinal is not None else goal.ordinal,
            "color": color or goal.color, "near": near or goal.near,
            "attributes": list(dict.fromkeys(goal.attributes + attributes))})
    return Goal.model_validate(goal.model_dump())


def goal_span(text: str) -> tuple[int, int] | None:
    """Where in the normalised ``text`` the goal's noun phrase is (as read by :func:`parse_navigation`)."""
    span: list[tuple[int, int]] = []
    _, rest = _extract(AVOID, text, single=False)
    _, rest = _extract(THROUGH, rest, single=False)
    goal, _ = _extract(GOAL, rest, single=True, span=span)
    if goal is None:
        _extract(BARE_GOAL, rest, single=True, span=span)
    return span[0] if span else None


def parse_navigation(text: str) -> NavigationTarget:
    """The target of a normalised navigation instruction (see the module docstring)."""
    cautious = bool(CAUTION.search(text))
    avoid, rest = _extract(AVOID, text, single=False)
    through, rest = _extract(THROUGH, rest, single=False)
    goal, masked = _extract(GOAL, rest, single=True)
    if goal is None:
        goal, masked = _extract(BARE_GOAL, rest, single=True)
    assert isinstance(avoid, list) and isinstance(through, list)
    through = [c for c in through if c not in avoid]  # avoiding wins: the safer reading
    if isinstance(goal, Goal):
        goal = _refine(goal, masked)
    return NavigationTarget(goal=goal if isinstance(goal, Goal) else None, through=through,
                            avoid=avoid, cautious=cautious)
