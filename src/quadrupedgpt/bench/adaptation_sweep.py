"""The full grid with every episode's per-step reward kept, and a sweep of halving schedules over it.

Because an episode's first b steps are the same whatever its length, the r_vxy a rung of b steps would
see is the mean of the first b per-step rewards of the full episode. So one full-grid run prices any
successive-halving schedule exactly (by r_vxy alone, without the tie-breaks): which candidate it would
pick, how far below the full grid's winner that is, and how many steps it would simulate.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.executors import Executor, ExecutorConfig, Progress, make_executor
from quadrupedgpt.adaptation.halving import seeds_used
from quadrupedgpt.adaptation.lss import LSSDecision, run_lss
from quadrupedgpt.adaptation.sampling import candidate_grid, with_centre
from quadrupedgpt.adaptation.simulate import SimJob, SimOutcome, simulate
from quadrupedgpt.reasoning import RangeLocation, Reasoner

#: (rungs, keep) schedules priced by :func:`sweep`
SCHEDULES: tuple[tuple[tuple[int, ...], float], ...] = (
    ((25, 250), 0.25), ((50, 250), 0.1), ((50, 125, 250), 0.1), ((50, 125, 250), 0.25),
    ((25, 75, 250), 0.25), ((15, 50, 250), 1 / 3), ((15, 50, 125, 250), 1 / 3), ((100, 250), 0.1),
    ((40, 100, 250), 0.2), ((40, 100, 250), 0.15), ((75, 250), 0.1))


def full_grid(terrain: str, reasoner: Reasoner, executor: Executor, config: LSSConfig, description: str,
              location: RangeLocation, progress: Progress | None = None) -> tuple[LSSDecision, np.ndarray, np.ndarray]:
    """The full-grid decision, the per-step r_vxy (candidates × seeds × steps, 0 after a fall) and the
    steps each episode ran (candidates × seeds)."""
    config = replace(config, halving=None, edge_rounds=0)   # the grid alone: halving is priced against it
    candidates = candidate_grid(location.ranges(config.fallback), location.gait)
    if config.centre_candidate:
        candidates = with_centre(candidates, location.ranges(config.fallback), location.gait)
    jobs = [SimJob(terrain, p, s, config.control_steps, config.episode) for p in candidates
            for s in config.selection_seeds]
    t0 = time.perf_counter()
    outcomes: list[SimOutcome] = executor.map(simulate, jobs, progress)
    wall = time.perf_counter() - t0
    table = dict(zip(jobs, outcomes))
    decision = run_lss(terrain, reasoner, make_executor(ExecutorConfig(workers=1)), config, description,
                       location=location, sim=table.__getitem__)
    decision.wall_s = wall
    k, n = len(config.selection_seeds), config.control_steps
    per_step = np.zeros((len(candidates), k, n))
    steps = np.zeros((len(candidates), k), dtype=int)
    for j, o in enumerate(outcomes):
        per_step[j // k, j % k, :len(o.r_vxy_per_step)] = o.r_vxy_per_step
        steps[j // k, j % k] = o.steps
    return decision, per_step, steps


def _prefix_score(per_step: np.ndarray, b: int, from_step: int = 0) -> np.ndarray:
    w = min(from_step, b - 1)
    return per_step[:, :, w:b].sum(axis=2).mean(axis=1) / (b - w) * 100.0


def sweep(per_step: np.ndarray, steps: np.ndarray,
          schedules: Sequence[tuple[tuple[int, ...], float]] = SCHEDULES, min_keep: int = 2,
          early_seeds: int | None = None, early_from_step: int = 0) -> list[dict[str, Any]]:
    """Price each schedule on the full grid's episodes (see the module docstring); early rungs use the
    first ``early_seeds`` seeds and r_vxy from ``early_from_step`` on, as :class:`HalvingConfig`."""
    n_cand, k, horizon = per_step.shape
    full = _prefix_score(per_step, horizon)
    best = float(full.max())
    total = int(steps.sum())
    rows = []
    for rungs, keep in schedules:
        if rungs[-1] != horizon:
            continue
        alive = np.arange(n_cand)
        cost = 0
        for i, b in enumerate(rungs):
            early = i + 1 < len(rungs)
            ks = seeds_used(early_seeds, early, k)
            cost += int(np.minimum(steps[alive, :ks], b).sum())
            score = _prefix_score(per_step[alive][:, :ks], b, early_from_step if early else 0)
            order = alive[np.argsort(-score, kind="stable")]
            if early:
                alive = np.sort(order[:min(len(alive), max(min_keep, math.ceil(keep * len(alive))))])
        winner = int(order[0])
        rows.append({"rungs": list(rungs), "keep": round(keep, 3), "winner": winner,
                     "winner_r_vxy": float(full[winner]), "gap": best - float(full[winner]),
                     "steps": cost, "fraction": cost / max(1, total)})
    return rows


def rank_correlation(per_step: np.ndarray, budgets: Sequence[int] = (10, 25, 50, 100, 150)) -> dict[int, float]:
    """Spearman correlation between the r_vxy after b steps and after the whole episode."""
    from scipy.stats import spearmanr
    full = _prefix_score(per_step, per_step.shape[2])
    return {b: float(spearmanr(_prefix_score(per_step, b), full).correlation)
            for b in budgets if b < per_step.shape[2]}
