"""Edge search (past the paper): when the grid's winner sits on the edge of a located range, look one
sampling interval beyond it.

The reasoner locates a level per parameter; the paper samples only inside it. A level off by one is
then invisible to the simulation: the best the grid can do is its edge nearest the better region, and
the winner sits there. Edge search reads that as evidence. For every parameter whose winner value has
no grid value above it inside the searched range (the *top* edge) the value one interval higher is a
move, likewise below for the *bottom* edge, as long as the moved value stays inside the parameter's full
range. The neighbours are the winner with every non-empty combination of its moves (at most
2^5 - 1 = 31). They go through the grid's halving schedule, except that a third of them (at least
three) survive the early rung instead of a tenth: the early rung ranks neighbours, which differ by one
interval, poorly, and a tenth of 15 is two. The best of them replaces the winner only if it beats it on
the same seeds and steps (ties keep the grid's winner). Then the searched ranges grow to hold the new
winner and, up to ``LSSConfig.edge_rounds`` times, the search goes on from it along the direction it
came: only the parameters that just moved, and only the same way (at most 2^m - 1 neighbours for m
moved parameters). A winner inside its ranges, or one that no neighbour beats, ends the search.

Example: uneven ground, located step frequency 2.0-2.5 Hz (grid 2.0, 2.2, 2.4) and stance width
0.29-0.37 m (grid 0.29, 0.34). A winner at 2.4 Hz and 0.29 m sits on the top edge of the frequency and
the bottom edge of the width: moves +0.2 Hz and -0.05 m, neighbours (2.6, 0.29), (2.4, 0.24) and
(2.6, 0.24).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

from quadrupedgpt.adaptation.sampling import Ranges
from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, BehaviorParams

_EPS = 1e-9


def edge_moves(winner: BehaviorParams, ranges: Ranges,
               directions: Mapping[str, float] | None = None) -> dict[str, tuple[float, ...]]:
    """Per parameter on an edge of ``ranges``: the outward steps (one, or two for a range narrower than
    an interval) that stay inside the full range. Parameters inside their range are left out. With
    ``directions`` (parameter -> signed change), only those parameters are moved, and only with the
    sign of their change."""
    moves: dict[str, tuple[float, ...]] = {}
    for name in NUMERIC_PARAMS:
        if directions is not None and not directions.get(name):
            continue
        spec = PARAM_SPECS[name]
        lo, hi = (float(x) for x in ranges[name])
        full_lo, full_hi = spec.full_range
        v = float(getattr(winner, name))
        steps = []
        if v + spec.interval > hi + _EPS and v + spec.interval <= full_hi + _EPS:
            steps.append(spec.interval)
        if v - spec.interval < lo - _EPS and v - spec.interval >= full_lo - _EPS:
            steps.append(-spec.interval)
        if directions is not None:
            steps = [d for d in steps if d * directions[name] > 0]
        if steps:
            moves[name] = tuple(steps)
    return moves


def changes(before: BehaviorParams, after: BehaviorParams) -> dict[str, float]:
    """Parameter -> signed change from ``before`` to ``after`` (unchanged parameters left out)."""
    out = {}
    for name in NUMERIC_PARAMS:
        d = round(float(getattr(after, name)) - float(getattr(before, name)), 6)
        if d:
            out[name] = d
    return out


def neighbours(winner: BehaviorParams, moves: Mapping[str, tuple[float, ...]]) -> list[BehaviorParams]:
    """``winner`` with every non-empty combination of ``moves`` applied (same gait), in a fixed order."""
    names = list(moves)
    out = []
    for combo in itertools.product(*((0.0, *moves[n]) for n in names)):
        if not any(combo):
            continue
        changes = {n: round(float(getattr(winner, n)) + d, 6) for n, d in zip(names, combo) if d}
        out.append(winner.replace(**changes))
    return out


def grown(ranges: Ranges, params: BehaviorParams) -> dict[str, tuple[float, float]]:
    """``ranges`` grown just enough to hold ``params``."""
    out = {}
    for name in NUMERIC_PARAMS:
        lo, hi = (float(x) for x in ranges[name])
        v = float(getattr(params, name))
        out[name] = (min(lo, v), max(hi, v))
    return out
