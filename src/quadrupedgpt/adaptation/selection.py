"""Selection: the candidate with the highest linear-velocity tracking reward r_vxy.

Ties are broken by the other metrics in turn: r_wz, then r_cv, then r_cf (percent of maximum), then
fewer falls, then the lower candidate index (so a decision is deterministic). Two values within
``tie_tol`` points of each other count as tied. The rule is applied as successive filters: keep the
candidates within ``tie_tol`` of the best r_vxy, of those the ones within ``tie_tol`` of the best
r_wz, and so on, so it is well defined even though "within a tolerance" is not transitive.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.adaptation.errors import AdaptationError

METRIC_ORDER = ("r_vxy", "r_wz", "r_cv", "r_cf")


@dataclass(frozen=True)
class Score:
    """A candidate's metrics (percent of maximum) averaged over its episodes, and its falls."""

    metrics: Mapping[str, float]
    falls: int = 0
    episodes: int = 1
    steps: int = 0                       # simulated control steps spent on this score
    per_seed: tuple[float, ...] = field(default=())   # r_vxy per selection seed

    @classmethod
    def mean_of(cls, results: Sequence[Mapping[str, float]], falls: int, steps: int) -> Score:
        """The mean of several episodes' metrics."""
        if not results:
            raise AdaptationError("a score needs at least one episode")
        metrics = {m: float(np.mean([r[m] for r in results])) for m in METRIC_ORDER}
        return cls(metrics, falls, len(results), steps, tuple(float(r["r_vxy"]) for r in results))


def select_best(scores: Sequence[Score], tie_tol: float = 1e-6) -> int:
    """Index of the winning score (see the module docstring)."""
    if not scores:
        raise AdaptationError("nothing to select from: no candidate was simulated")
    alive = list(range(len(scores)))
    for metric in METRIC_ORDER:
        best = max(scores[i].metrics[metric] for i in alive)
        alive = [i for i in alive if scores[i].metrics[metric] >= best - tie_tol]
    fewest = min(scores[i].falls for i in alive)
    return min(i for i in alive if scores[i].falls == fewest)


def rank(scores: Sequence[Score], tie_tol: float = 1e-6) -> list[int]:
    """All indices, best first, by repeated :func:`select_best` (O(n²) but n is a few hundred)."""
    left = list(range(len(scores)))
    order: list[int] = []
    while left:
        k = select_best([scores[i] for i in left], tie_tol)
        order.append(left.pop(k))
    return order


def top_k(scores: Sequence[Score], k: int, tie_tol: float = 1e-6) -> list[int]:
    """The ``k`` best indices, best first (a cheaper route than a full :func:`rank`: sort by the metric
    tuple, then settle the order inside the tolerance with :func:`rank` on a short list)."""
    k = max(1, min(k, len(scores)))
    coarse = sorted(range(len(scores)), key=lambda i: tuple(-scores[i].metrics[m] for m in METRIC_ORDER))
    # candidates tied with the k-th by r_vxy may still come first after the tie-breaks
    cutoff = scores[coarse[k - 1]].metrics["r_vxy"] - tie_tol
    pool = [i for i in coarse if scores[i].metrics["r_vxy"] >= cutoff]
    ordered = rank([scores[i] for i in pool], tie_tol)
    return [pool[j] for j in ordered][:k]
