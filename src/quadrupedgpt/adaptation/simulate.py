"""Simulation jobs: one candidate on one terrain seed for a number of control steps.

:func:`simulate` is the picklable top-level function that executors run. :func:`score_candidates`
runs every (candidate, seed) pair through an executor and averages each candidate over its seeds.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from quadrupedgpt.adaptation.executors import Executor, Progress
from quadrupedgpt.adaptation.selection import METRIC_ORDER, Score
from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.terrain import Terrain, get_terrain

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SimJob:
    terrain: str | Terrain          # a benchmark name (instance drawn by ``seed``) or a terrain object
    params: BehaviorParams
    seed: int
    control_steps: int = 250
    episode: EpisodeConfig = EpisodeConfig()


@dataclass(frozen=True)
class SimOutcome:
    metrics: dict[str, float]       # percent of maximum over ``control_steps``
    steps: int                      # control steps simulated (fewer after a fall)
    fell: bool
    fall_reason: str | None
    r_vxy_per_step: tuple[float, ...]


def simulate(job: SimJob) -> SimOutcome:
    """Run one episode; a simulation error counts as a fall at step 0 (logged), never a crash."""
    terrain = get_terrain(job.terrain, seed=job.seed) if isinstance(job.terrain, str) else job.terrain
    try:
        r = run_episode(terrain, job.params, job.seed, replace(job.episode, control_steps=job.control_steps))
    except Exception as exc:  # noqa: BLE001 - a candidate that breaks the simulator loses, LSS goes on
        log.warning("candidate %s on seed %d failed: %s", job.params.to_dict(), job.seed, exc)
        return SimOutcome({m: 0.0 for m in METRIC_ORDER}, 0, True, f"error: {exc}"[:200], ())
    return SimOutcome({m: float(r.metrics[m]) for m in METRIC_ORDER}, r.steps, r.fell, r.fall_reason,
                      tuple(float(x) for x in r.per_step[:, 0]))


def outcomes_to_score(outcomes: Sequence[SimOutcome], from_step: int = 0, control_steps: int = 0) -> Score:
    """The mean over episodes; with ``from_step`` > 0, r_vxy is that of steps ``from_step`` ..
    ``control_steps`` - 1 only (a step after a fall earns nothing; an outcome without per-step rewards
    keeps its whole-episode r_vxy)."""
    metrics = [o.metrics for o in outcomes]
    if from_step > 0 and control_steps > 1:
        w = min(from_step, control_steps - 1)
        metrics = [{**o.metrics, "r_vxy": float(sum(o.r_vxy_per_step[w:control_steps]) / (control_steps - w) * 100)}
                   if o.r_vxy_per_step or o.steps == 0 else o.metrics for o in outcomes]
    return Score.mean_of(metrics, sum(o.fell for o in outcomes), sum(o.steps for o in outcomes))


def score_candidates(executor: Executor, terrain: str | Terrain, candidates: Sequence[BehaviorParams],
                     seeds: Sequence[int], control_steps: int, progress: Progress | None = None,
                     sim: Callable[[SimJob], SimOutcome] = simulate, from_step: int = 0,
                     episode: EpisodeConfig = EpisodeConfig()) -> list[Score]:
    """One :class:`Score` per candidate: its mean over ``seeds`` of ``control_steps``-step episodes
    (r_vxy from step ``from_step`` on, see :func:`outcomes_to_score`), episodes as ``episode``."""
    jobs = [SimJob(terrain, p, s, control_steps, episode) for p in candidates for s in seeds]
    outcomes = executor.map(sim, jobs, progress)
    k = len(seeds)
    return [outcomes_to_score(outcomes[i * k:(i + 1) * k], from_step, control_steps) for i in range(len(candidates))]


def mean_metrics(scores: Sequence[Score]) -> dict[str, float]:
    """The mean of several scores' metrics (the Random baseline averages ten parameter sets)."""
    return {m: float(np.mean([s.metrics[m] for s in scores])) for m in METRIC_ORDER}
