"""Successive halving: simulate every candidate briefly, keep the best fraction, simulate those longer.

With rungs ``(s_1, ..., s_n)`` control steps and keep fraction ``η``: rung 1 runs all N candidates for
s_1 steps, rung 2 the best ⌈η·N⌉ of them for s_2 steps (from the start: episodes are not resumed), and
so on; the last rung's best wins. Cost ≤ N·s_1 + ⌈ηN⌉·s_2 + …, against N·s_n for the full grid.
Example: N = 162, rungs (50, 125, 250), η = 0.1 (at least 2 kept) → 162·50 + 17·125 + 2·250 = 10 725
steps, 26 % of 162·250 = 40 500 (episodes that fall stop early, so both real counts are lower).

Short first rungs mislead: over the first ~30 steps (0.6 s) the robot is still accelerating on the start
platform, and on the stairs the r_vxy of those steps ranks candidates almost in reverse of their
full-episode r_vxy (brisk starters fall later). ``bench adaptation`` prices schedules on the full grid.

The objective is a callable, so the schedule can be tested on a synthetic one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from quadrupedgpt.adaptation.errors import AdaptationError
from quadrupedgpt.adaptation.selection import Score, select_best, top_k
from quadrupedgpt.errors import ConfigError

#: evaluate(candidate indices, control steps, early) -> one Score per index; ``early`` is True on every
#: rung but the last (see :class:`HalvingConfig`'s ``early_seeds`` and ``early_from_step``)
Objective = Callable[[Sequence[int], int, bool], Sequence[Score]]


def seeds_used(early_seeds: int | None, early: bool, n_seeds: int) -> int:
    """Selection seeds of ``n_seeds`` that a rung runs on: ``early_seeds`` on early rungs (None: all)."""
    return min(n_seeds, early_seeds) if early and early_seeds is not None else n_seeds


@dataclass(frozen=True)
class HalvingConfig:
    """Rung lengths in control steps (increasing; the last is the full episode) and the keep fraction.

    Early rungs (all but the last) run on the first ``early_seeds`` selection seeds only (None: all) and
    rank by the r_vxy of steps ``early_from_step`` onwards: the first ~0.6 s are spent accelerating on
    the start platform and rank candidates against their full-episode r_vxy on slopes and stairs (a
    rung no longer than ``early_from_step`` scores its last step only). The
    last rung scores every seed over the whole episode. The defaults (75-250 steps, a tenth kept, one
    seed, from step 30) were priced on the three-seed full grids of all five benchmark terrains: within
    1.4 points of the full grid's winner at 18-24 % of its steps, where 40-100-250 keeping a fifth missed
    by 4.1 points on the downhill slope (``bench adaptation`` prices schedules).
    """

    rungs: tuple[int, ...] = (75, 250)
    keep: float = 0.1
    min_keep: int = 2
    early_seeds: int | None = 1
    early_from_step: int = 30

    def __post_init__(self) -> None:
        if not self.rungs or any(b <= a for a, b in zip(self.rungs, self.rungs[1:])) or self.rungs[0] < 1:
            raise ConfigError(f"halving rungs must be increasing positive step counts, got {self.rungs}")
        if not 0.0 < self.keep < 1.0:
            raise ConfigError(f"halving keep fraction must be in (0, 1), got {self.keep}")
        if self.min_keep < 1:
            raise ConfigError("halving min_keep must be >= 1")
        if self.early_seeds is not None and self.early_seeds < 1:
            raise ConfigError(f"halving early_seeds must be >= 1 or None, got {self.early_seeds}")
        if self.early_from_step < 0:
            raise ConfigError(f"halving early_from_step must be >= 0, got {self.early_from_step}")

    def seeds_used(self, early: bool, n_seeds: int) -> int:
        """How many of ``n_seeds`` selection seeds a rung runs on (``early``: not the last rung)."""
        return seeds_used(self.early_seeds, early, n_seeds)

    def survivors(self, n: int) -> int:
        """How many of ``n`` candidates go on to the next rung."""
        return min(n, max(self.min_keep, math.ceil(self.keep * n)))

    def planned_steps(self, n: int) -> int:
        """Upper bound of the simulated steps for ``n`` candidates (no falls)."""
        total = 0
        for steps in self.rungs:
            total += n * steps
            n = self.survivors(n)
        return total


@dataclass(frozen=True)
class Rung:
    steps: int
    indices: tuple[int, ...]
    scores: tuple[Score, ...]


@dataclass(frozen=True)
class HalvingResult:
    winner: int                   # candidate index
    score: Score                  # its score on the last rung
    rungs: tuple[Rung, ...]

    @property
    def simulated_steps(self) -> int:
        return sum(s.steps for r in self.rungs for s in r.scores)


def successive_halving(n_candidates: int, evaluate: Objective, config: HalvingConfig = HalvingConfig(),
                       tie_tol: float = 1e-6) -> HalvingResult:
    """Run the schedule over candidates ``0 .. n_candidates-1`` and return the winner."""
    if n_candidates < 1:
        raise AdaptationError("successive halving needs at least one candidate")
    alive = list(range(n_candidates))
    rungs: list[Rung] = []
    for k, steps in enumerate(config.rungs):
        if len(alive) == 1 and k + 1 < len(config.rungs):
            continue                      # a lone candidate only needs the full episode
        scores = list(evaluate(alive, steps, k + 1 < len(config.rungs)))
        if len(scores) != len(alive):
            raise AdaptationError(f"objective returned {len(scores)} scores for {len(alive)} candidates")
        rungs.append(Rung(steps, tuple(alive), tuple(scores)))
        if k + 1 == len(config.rungs):
            break
        keep = top_k(scores, config.survivors(len(alive)), tie_tol)
        alive = sorted(alive[i] for i in keep)
    last = rungs[-1]
    best = select_best(last.scores, tie_tol)
    return HalvingResult(last.indices[best], last.scores[best], tuple(rungs))
