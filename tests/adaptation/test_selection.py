"""Selection and its tie-breaks, and successive halving, on synthetic results."""

import pytest

from quadrupedgpt.adaptation.halving import HalvingConfig, successive_halving
from quadrupedgpt.adaptation.selection import Score, rank, select_best, top_k
from quadrupedgpt.errors import ConfigError


def s(vxy, wz=50.0, cv=50.0, cf=50.0, falls=0, steps=0):
    return Score({"r_vxy": vxy, "r_wz": wz, "r_cv": cv, "r_cf": cf}, falls, 1, steps)


def test_highest_vxy_wins():
    assert select_best([s(60), s(80), s(70)]) == 1


def test_ties_broken_by_wz_then_cv_then_cf_then_falls_then_index():
    assert select_best([s(80, wz=60), s(80, wz=70)]) == 1
    assert select_best([s(80, cv=60), s(80, cv=70)]) == 1
    assert select_best([s(80, cf=60), s(80, cf=70)]) == 1
    assert select_best([s(80, falls=2), s(80, falls=1)]) == 1
    assert select_best([s(80), s(80)]) == 0


def test_tolerance_makes_near_values_ties():
    scores = [s(80.0, wz=50), s(80.3, wz=40)]
    assert select_best(scores) == 1
    assert select_best(scores, tie_tol=0.5) == 0


def test_rank_and_top_k_agree():
    scores = [s(50), s(90, wz=10), s(90, wz=20), s(70), s(90, wz=20, cv=60)]
    assert rank(scores) == [4, 2, 1, 3, 0]
    assert top_k(scores, 2) == [4, 2]
    assert top_k(scores, 10) == rank(scores)


def test_empty_selection_is_an_error():
    from quadrupedgpt.adaptation.errors import AdaptationError
    with pytest.raises(AdaptationError):
        select_best([])


def synthetic(quality):
    """Score at budget b: the true quality minus a bias that shrinks with b and is 0 at b = 250."""
    calls = []

    def evaluate(indices, steps, early=False):
        calls.append((tuple(indices), steps))
        return [s(quality[i] - 5.0 * ((i * 7) % 5) * (1 / steps - 1 / 250), steps=steps) for i in indices]
    return evaluate, calls


def test_halving_finds_the_best_with_the_planned_budget():
    quality = [50 + (i * 37) % 100 * 0.3 for i in range(100)]
    best = max(range(100), key=lambda i: quality[i])
    evaluate, calls = synthetic(quality)
    cfg = HalvingConfig(rungs=(10, 50, 250), keep=0.25)
    res = successive_halving(100, evaluate, cfg)
    assert res.winner == best
    assert [len(i) for i, _ in calls] == [100, 25, 7]
    assert res.simulated_steps == 100 * 10 + 25 * 50 + 7 * 250 == cfg.planned_steps(100)
    assert res.simulated_steps < 100 * 250 / 3
    assert best in res.rungs[1].indices and best in res.rungs[2].indices


def test_halving_single_candidate_runs_only_the_last_rung():
    evaluate, calls = synthetic([60.0])
    res = successive_halving(1, evaluate, HalvingConfig(rungs=(10, 250)))
    assert res.winner == 0 and calls == [((0,), 250)]


def test_halving_config_is_checked():
    with pytest.raises(ConfigError):
        HalvingConfig(rungs=(100, 50))
    with pytest.raises(ConfigError):
        HalvingConfig(keep=1.5)
    assert HalvingConfig(keep=0.25, min_keep=2).survivors(3) == 2


def test_early_rungs_use_the_first_seeds_and_score_past_the_start():
    import numpy as np

    from quadrupedgpt.adaptation.simulate import SimOutcome, outcomes_to_score
    from quadrupedgpt.bench.adaptation_sweep import sweep

    # r_vxy from step 2 of a 4-step episode: (0.5 + 1.0) / 2 = 75 %; without per-step data: as it was
    o = SimOutcome({"r_vxy": 50.0, "r_wz": 1.0, "r_cv": 1.0, "r_cf": 1.0}, 4, False, None, (0.0, 0.5, 0.5, 1.0))
    assert outcomes_to_score([o], from_step=2, control_steps=4).metrics["r_vxy"] == pytest.approx(75.0)
    assert outcomes_to_score([o]).metrics["r_vxy"] == 50.0
    bare = SimOutcome({"r_vxy": 50.0, "r_wz": 1.0, "r_cv": 1.0, "r_cf": 1.0}, 4, False, None, ())
    assert outcomes_to_score([bare], from_step=2, control_steps=4).metrics["r_vxy"] == 50.0
    # a grid where the first 10 steps rank candidates in reverse (a brisk start, a worse episode):
    # scored from step 0 the 20-step rung drops the best candidate, from step 10 it keeps it
    n, k, horizon = 10, 2, 100
    per_step = np.zeros((n, k, horizon))
    for c in range(n):
        per_step[c, :, :10] = 1.0 - c / n          # candidate 0 starts briskest
        per_step[c, :, 10:] = 0.5 + 0.04 * c       # candidate 9 is the best over the episode
    steps = np.full((n, k), horizon)
    plain, = sweep(per_step, steps, (((20, 100), 0.2),))
    late, = sweep(per_step, steps, (((20, 100), 0.2),), early_seeds=1, early_from_step=10)
    assert plain["winner"] != 9 and plain["gap"] > 0
    assert late["winner"] == 9 and late["gap"] == 0.0
    # cost: 10 candidates x 1 seed x 20 steps, then 2 survivors x 2 seeds x 100 steps, of 10 x 2 x 100
    assert late["steps"] == 10 * 20 + 2 * 2 * 100 and late["fraction"] == pytest.approx(600 / 2000)
