"""The paper's aggregation of several LMM samples: majority vote per parameter (LSS), average (Auto).

Majority vote counts only samples that did not fall back for a parameter. With no majority (three
different levels) the median level wins, the natural choice on an ordered scale; ties between two
levels with equal votes go to the one nearer medium. A parameter falls back only when every sample
fell back for it. The gait is voted the same way (ties: trot if tied, else the first sample's).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, Gait, Level
from quadrupedgpt.errors import ReasonerError
from quadrupedgpt.reasoning.models import ParamPrediction, RangeLocation

_ORDER = list(Level)


def _vote_levels(votes: list[Level]) -> Level:
    counts = Counter(votes)
    best = max(counts.values())
    top = [lv for lv, n in counts.items() if n == best]
    if best == 1 and len(votes) >= 3:
        idx = sorted(lv.index for lv in votes)
        return _ORDER[idx[len(idx) // 2]]
    return min(top, key=lambda lv: (abs(lv.index - Level.MEDIUM.index), lv.index))


def majority_vote(samples: Sequence[RangeLocation]) -> RangeLocation:
    """One location from several: per-parameter majority vote over the non-fallback samples."""
    if not samples:
        raise ReasonerError("majority_vote needs at least one sample")
    levels: dict[str, Level] = {}
    fallback: dict[str, str] = {}
    warnings: list[str] = []
    for name in NUMERIC_PARAMS:
        votes = [s.levels[name] for s in samples if name not in s.fallback]
        if votes:
            levels[name] = _vote_levels(votes)
        else:
            levels[name] = Level.MEDIUM
            fallback[name] = "; ".join(dict.fromkeys(s.fallback[name] for s in samples))[:160]
            warnings.append(f"{name}: every sample fell back; medium / full range")
    gaits = Counter(s.gait for s in samples)
    best = max(gaits.values())
    tied = [g for g, n in gaits.items() if n == best]
    gait = Gait.TROT if Gait.TROT in tied else tied[0]
    return RangeLocation(levels=levels, gait=gait, fallback=fallback,
                         reason=samples[0].reason, warnings=warnings)


def average_params(samples: Sequence[ParamPrediction]) -> ParamPrediction:
    """One prediction from several: the mean per parameter over the samples that gave a number.

    The mean of values inside the table stays inside it. The gait is the most common one.
    """
    if not samples:
        raise ReasonerError("average_params needs at least one sample")
    values: dict[str, float] = {}
    fallback: dict[str, str] = {}
    for name in NUMERIC_PARAMS:
        good = [s.values[name] for s in samples if name not in s.fallback]
        if good:
            values[name] = round(sum(good) / len(good), 6)
        else:
            values[name] = round(sum(PARAM_SPECS[name].level_range(Level.MEDIUM)) / 2, 6)
            fallback[name] = "every sample fell back"
    gaits = Counter(s.gait for s in samples)
    gait = max(gaits, key=lambda g: (gaits[g], g == Gait.TROT))
    warnings = [w for s in samples for w in s.warnings]
    return ParamPrediction(values=values, gait=gait, prior=samples[0].prior, fallback=fallback,
                           reason=samples[0].reason, warnings=warnings)
