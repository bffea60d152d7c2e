"""Location-Simulation-Selection: one decision of behaviour parameters for one terrain.

1. Location: ``reasoner.locate_ranges`` (its samples majority-voted per parameter) gives a level per
   parameter and a gait; parameters that fell back are searched over their full range (or medium).
2. Sampling: every permutation of the grid inside those ranges (:mod:`.sampling`).
3. Simulation: every candidate on the terrain's selection seeds through an executor, the full grid or
   successive halving (:mod:`.halving`).
4. Selection: the highest r_vxy, ties broken by the other metrics (:mod:`.selection`).
5. Edge search (past the paper, ``LSSConfig.edge_rounds``): a winner on the edge of a located range is
   compared with its neighbours one sampling interval beyond it (:mod:`.edge`).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

from quadrupedgpt.adaptation.cache import DecisionCache, decision_key
from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.edge import changes, edge_moves, grown, neighbours
from quadrupedgpt.adaptation.errors import AdaptationError
from quadrupedgpt.adaptation.executors import Executor, Progress
from quadrupedgpt.adaptation.halving import HalvingConfig, HalvingResult, successive_halving
from quadrupedgpt.adaptation.sampling import candidate_grid, count_candidates, with_centre
from quadrupedgpt.adaptation.selection import Score, rank, select_best
from quadrupedgpt.adaptation.simulate import SimJob, SimOutcome, score_candidates, simulate
from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.reasoning import ImageInput, RangeLocation, Reasoner
from quadrupedgpt.terrain import TERRAIN_NAMES, Terrain
from quadrupedgpt.terrain.draws import describe_terrain

log = logging.getLogger(__name__)


@dataclass
class LSSDecision:
    """What LSS decided and what it cost. ``metrics`` are the winner's selection-seed metrics.

    ``winner`` is the final choice; ``grid_winner``, ``grid_metrics`` and ``grid_simulated_steps`` are
    the located grid's own winner and cost, before edge search (the paper's LSS). ``winner_index``,
    ``rungs`` and ``top`` describe the grid. ``edge_search`` has one entry per round: the moves tried,
    the neighbours, their best and whether it was adopted. ``simulated_steps`` counts both stages.
    """

    terrain: str
    description: str
    levels: dict[str, str]
    gait: str
    fallback: dict[str, str]
    ranges: dict[str, list[float]]
    n_candidates: int
    winner: dict[str, Any]
    winner_index: int
    metrics: dict[str, float]
    falls: int
    simulated_steps: int
    full_grid_steps: int
    wall_s: float
    rungs: list[dict[str, int]] = field(default_factory=list)
    top: list[dict[str, Any]] = field(default_factory=list)
    cached: bool = False
    grid_winner: dict[str, Any] = field(default_factory=dict)
    grid_metrics: dict[str, float] = field(default_factory=dict)
    grid_simulated_steps: int = 0
    edge_search: list[dict[str, Any]] = field(default_factory=list)

    @property
    def params(self) -> BehaviorParams:
        return BehaviorParams.from_dict(self.winner)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LSSDecision:
        try:
            return cls(**data)
        except TypeError as exc:
            raise AdaptationError(f"bad cached LSS decision: {exc}") from None


def terrain_label(terrain: str | Terrain) -> str:
    return terrain if isinstance(terrain, str) else (terrain.name or type(terrain).__name__)


def describe(terrain: str | Terrain) -> str:
    """The text the reasoner reads: for a benchmark terrain its name ("upward_stairs" -> "upward
    stairs"), for any other terrain its kind and size in words ("upward stairs, 15 cm risers, 30 cm
    treads")."""
    if isinstance(terrain, str) or terrain.name in TERRAIN_NAMES:
        return terrain_label(terrain).replace("_", " ")
    return describe_terrain(terrain)


def planned_jobs(n_candidates: int, config: LSSConfig) -> int:
    """Episodes LSS will run at most (for a progress bar)."""
    k = len(config.selection_seeds)
    if config.halving is None:
        return n_candidates * k
    h = config.halving
    total, n = 0, n_candidates
    for i, _ in enumerate(h.rungs):
        early = i + 1 < len(h.rungs)
        if early and n == 1:
            continue                      # as successive halving: a lone candidate runs the last rung only
        total += n * h.seeds_used(early, k)
        n = h.survivors(n)
    return total


def grid_size(location: RangeLocation, config: LSSConfig) -> int:
    """Candidates LSS samples for ``location`` under ``config`` (the grid, and its centre if enabled)."""
    return count_candidates(location.ranges(config.fallback)) + int(config.centre_candidate)


def reasoner_identity(reasoner: Reasoner) -> dict[str, Any]:
    cfg = getattr(reasoner, "config", None)
    return {"name": reasoner.name, "model": getattr(cfg, "model", None) if reasoner.name != "offline" else None,
            "base_url": getattr(cfg, "base_url", None)}


def simulate_and_select(terrain: str | Terrain, candidates: Sequence[BehaviorParams], executor: Executor,
                        config: LSSConfig | None = None, progress: Progress | None = None,
                        sim: Callable[[SimJob], SimOutcome] = simulate) -> HalvingResult:
    """Simulation and selection over given candidates (the full grid, or successive halving)."""
    config = config or LSSConfig()

    halving = config.halving or HalvingConfig(rungs=(config.control_steps,), keep=0.5)

    def evaluate(indices: Sequence[int], steps: int, early: bool = False) -> list[Score]:
        seeds = config.selection_seeds[:halving.seeds_used(early, len(config.selection_seeds))]
        return score_candidates(executor, terrain, [candidates[i] for i in indices], seeds, steps, progress, sim,
                                from_step=halving.early_from_step if early else 0, episode=config.episode)

    return successive_halving(len(candidates), evaluate, halving, config.tie_tol)


def run_lss(terrain: str | Terrain, reasoner: Reasoner, executor: Executor, config: LSSConfig | None = None,
            description: str | None = None, image: ImageInput | None = None,
            cache: DecisionCache | None = None, progress: Progress | None = None,
            location: RangeLocation | None = None,
            sim: Callable[[SimJob], SimOutcome] = simulate,
            planned: Callable[[int], None] | None = None) -> LSSDecision:
    """Locate, sample, simulate, select and search past the ranges' edges. ``planned`` is told the
    episodes each edge-search round adds (the grid's are :func:`planned_jobs`). With a cache, a decision made before for the same terrain,
    description, reasoner, location, config and controller code is returned as it was stored."""
    t0 = time.perf_counter()
    config = config or LSSConfig()
    description = description or describe(terrain)
    if location is None:
        location = reasoner.locate_ranges(description, image)
    key = None
    if cache is not None:
        key = decision_key({"terrain": terrain if isinstance(terrain, str) else repr(terrain),
                            "description": description, "reasoner": reasoner_identity(reasoner),
                            "location": location.model_dump(mode="json", exclude={"reason", "warnings"}),
                            "config": config.to_dict()})
        hit = cache.get(key)
        if hit is not None:
            decision = LSSDecision.from_dict(hit)
            decision.cached = True
            log.info("LSS %s: cached decision", decision.terrain)
            return decision
    for name, why in location.fallback.items():
        log.warning("LSS %s: %s fell back (%s); searching its %s range", terrain_label(terrain), name, why,
                    config.fallback)
    ranges = location.ranges(config.fallback)
    if count_candidates(ranges) > config.max_candidates and location.fallback and config.fallback == "full":
        log.warning("LSS %s: full ranges for %s give %d candidates (> %d); searching their medium level",
                    terrain_label(terrain), sorted(location.fallback), count_candidates(ranges),
                    config.max_candidates)
        ranges = location.ranges("medium")
    candidates = candidate_grid(ranges, location.gait)
    if config.centre_candidate:
        candidates = with_centre(candidates, ranges, location.gait)
    if len(candidates) > config.max_candidates:
        raise AdaptationError(f"{len(candidates)} candidates exceed max_candidates={config.max_candidates}; "
                              "narrow the ranges or raise the limit")
    seeds = config.selection_seeds
    result = simulate_and_select(terrain, candidates, executor, config, progress, sim)
    last = result.rungs[-1]
    order = rank(list(last.scores), config.tie_tol)[:5]
    top = [{"index": last.indices[i], "params": candidates[last.indices[i]].to_dict(),
            **{k: round(v, 3) for k, v in last.scores[i].metrics.items()}, "falls": last.scores[i].falls}
           for i in order]
    assert last.indices[select_best(list(last.scores), config.tie_tol)] == result.winner
    winner, score, rounds = edge_search(terrain, candidates[result.winner], result.score, ranges, executor,
                                        config, progress, sim, planned)
    decision = LSSDecision(
        terrain=terrain_label(terrain), description=description,
        levels={k: v.value for k, v in location.levels.items()}, gait=location.gait.value,
        fallback=dict(location.fallback), ranges={k: [float(a), float(b)] for k, (a, b) in ranges.items()},
        n_candidates=len(candidates), winner=winner.to_dict(), winner_index=result.winner,
        metrics=dict(score.metrics), falls=score.falls,
        simulated_steps=result.simulated_steps + sum(r["simulated_steps"] for r in rounds),
        full_grid_steps=len(candidates) * len(seeds) * config.control_steps,
        wall_s=time.perf_counter() - t0,
        rungs=[{"steps": r.steps, "candidates": len(r.indices), "simulated_steps": sum(s.steps for s in r.scores)}
               for r in result.rungs],
        top=top, grid_winner=candidates[result.winner].to_dict(), grid_metrics=dict(result.score.metrics),
        grid_simulated_steps=result.simulated_steps, edge_search=rounds)
    if key is not None and cache is not None:
        cache.put(key, decision.to_dict())
    return decision


def edge_config(config: LSSConfig) -> LSSConfig:
    """``config`` as edge search simulates neighbours with: the early rung keeps ``edge_keep`` of them
    (at least three) instead of the grid's fraction."""
    if config.halving is None:
        return config
    h = config.halving
    return replace(config, halving=replace(h, keep=max(h.keep, config.edge_keep), min_keep=max(h.min_keep, 3)))


def edge_search(terrain: str | Terrain, winner: BehaviorParams, score: Score, ranges: dict[str, tuple[float, float]],
                executor: Executor, config: LSSConfig, progress: Progress | None = None,
                sim: Callable[[SimJob], SimOutcome] = simulate,
                planned: Callable[[int], None] | None = None) -> tuple[BehaviorParams, Score, list[dict[str, Any]]]:
    """Up to ``config.edge_rounds`` rounds of :mod:`.edge` from the grid's winner and its last-rung
    score (same seeds and steps as the neighbours' last rung). Returns the winner, its score and a log."""
    rounds: list[dict[str, Any]] = []
    searched = dict(ranges)
    directions: dict[str, float] | None = None
    near_config = edge_config(config)
    for _ in range(config.edge_rounds):
        moves = edge_moves(winner, searched, directions)
        if not moves:
            break
        near = neighbours(winner, moves)
        if planned is not None:
            planned(planned_jobs(len(near), near_config))
        res = simulate_and_select(terrain, near, executor, near_config, progress, sim)
        adopted = select_best([score, res.score], config.tie_tol) == 1     # a tie keeps the incumbent
        best = near[res.winner]
        rounds.append({"from": winner.to_dict(), "moves": {k: list(v) for k, v in moves.items()},
                       "candidates": len(near), "simulated_steps": res.simulated_steps, "best": best.to_dict(),
                       "best_metrics": {k: round(v, 3) for k, v in res.score.metrics.items()},
                       "best_falls": res.score.falls, "adopted": adopted})
        log.info("LSS %s: edge search over %s: best of %d neighbours r_vxy %.2f against %.2f (%s)",
                 terrain_label(terrain), sorted(moves), len(near), res.score.metrics["r_vxy"],
                 score.metrics["r_vxy"], "adopted" if adopted else "kept the winner")
        if not adopted:
            break
        directions = changes(winner, best)
        winner, score = best, res.score
        searched = grown(searched, winner)
    return winner, score, rounds
