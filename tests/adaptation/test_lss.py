"""The LSS pipeline wired end to end on a synthetic simulator (no physics): location, fallback per
parameter, grid size, the winner, the cache, the sim-to-real bridge."""

import logging
from dataclasses import replace

from quadrupedgpt.adaptation.bridge import lss_for_scene
from quadrupedgpt.adaptation.cache import DecisionCache
from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.executors import ExecutorConfig, make_executor
from quadrupedgpt.adaptation.halving import HalvingConfig
from quadrupedgpt.adaptation.lss import run_lss
from quadrupedgpt.adaptation.simulate import SimJob, SimOutcome
from quadrupedgpt.behavior import PARAM_SPECS
from quadrupedgpt.reasoning import make_reasoner, parse_range_location
from quadrupedgpt.reasoning.aggregation import majority_vote

SERIAL = make_executor(ExecutorConfig(workers=1))
TARGET = {"body_height_m": 0.35, "step_freq_hz": 2.2, "body_pitch_rad": 0.0, "swing_height_m": 0.18,
          "stance_width_m": 0.26}
SCALE = {n: spec.full_range[1] - spec.full_range[0] for n, spec in PARAM_SPECS.items()}


def fake_sim(job: SimJob) -> SimOutcome:
    """r_vxy falls off with the distance to TARGET; longer episodes read it more exactly."""
    p = job.params.to_dict()
    d = sum(abs(p[n] - v) / SCALE[n] for n, v in TARGET.items())
    vxy = 90.0 - 40.0 * d - 5.0 * (job.seed % 2) - 30.0 / job.control_steps * (hash(str(p)) % 3)
    metrics = {"r_vxy": vxy, "r_wz": 80.0, "r_cv": 90.0, "r_cf": 85.0}
    return SimOutcome(metrics, job.control_steps, False, None, ())


def test_stairs_up_offline_finds_the_synthetic_optimum():
    r = make_reasoner()
    cfg = LSSConfig(control_steps=100, halving=HalvingConfig(rungs=(10, 100), keep=0.1), edge_rounds=0)
    d = run_lss("upward_stairs", r, SERIAL, cfg, sim=fake_sim)
    assert d.levels["body_height_m"] == "high" and d.levels["swing_height_m"] == "high"
    assert d.n_candidates == 3 * 3 * 3 * 3 * 2 + 1      # the grid and the centre of the ranges
    assert d.winner == {**TARGET, "gait": "trot"}
    assert [r["candidates"] for r in d.rungs] == [163, 17]
    assert d.simulated_steps == 163 * 10 + 17 * 100
    full = run_lss("upward_stairs", r, SERIAL, LSSConfig(control_steps=100, halving=None, edge_rounds=0),
                   sim=fake_sim)
    assert full.winner == d.winner and full.simulated_steps == 163 * 100
    paper = run_lss("upward_stairs", r, SERIAL, LSSConfig(control_steps=100, halving=None, centre_candidate=False,
                                                          edge_rounds=0), sim=fake_sim)
    assert paper.n_candidates == 162 and paper.winner == d.winner
    # the optimum is inside the ranges; its width 0.26 m is the top of 0.21-0.29 m, so edge search looks
    # at 0.31 m (one neighbour, both rungs: 10 + 100 steps) and keeps the winner
    edged = run_lss("upward_stairs", r, SERIAL, replace(cfg, edge_rounds=1), sim=fake_sim)
    assert edged.winner == d.winner and edged.grid_simulated_steps == d.simulated_steps
    assert [(e["moves"], e["candidates"], e["adopted"]) for e in edged.edge_search] == [
        ({"stance_width_m": [0.05]}, 1, False)]
    assert edged.simulated_steps == d.simulated_steps + 100


class BadReasoner:
    """Answers with a missing parameter, an unknown level and a contradictory range."""

    name = "bad"

    def locate_ranges(self, terrain, image=None):
        raw = [{"body_height_m": "high", "step_freq_hz": "sideways", "body_pitch_rad": "neutral",
                "swing_height_m": {"level": "low", "range": [0.2, 0.25]}, "gait": "moonwalk"}] * 3
        return majority_vote([parse_range_location(x) for x in raw])

    def match_sim_terrain(self, description, image=None):
        from quadrupedgpt.reasoning import TerrainMatch
        return TerrainMatch(terrain="upward_stairs", reason="test")


def test_bad_reasoner_output_falls_back_per_parameter(caplog):
    cfg = LSSConfig(control_steps=20, halving=HalvingConfig(rungs=(2, 20), keep=0.01), max_candidates=20000)
    with caplog.at_level(logging.WARNING):
        d = run_lss("upward_stairs", BadReasoner(), SERIAL, cfg, sim=fake_sim)
    assert set(d.fallback) == {"step_freq_hz", "swing_height_m", "stance_width_m"}
    assert d.levels["body_height_m"] == "high" and d.ranges["body_height_m"] == [0.30, 0.40]
    assert d.ranges["step_freq_hz"] == [1.5, 4.0] and d.ranges["stance_width_m"] == [0.05, 0.45]
    assert d.gait == "trot"
    assert d.n_candidates == 3 * 13 * 3 * 12 * 9 + 1
    assert any("fell back" in rec.getMessage() for rec in caplog.records)
    medium = run_lss("upward_stairs", BadReasoner(), SERIAL, LSSConfig(control_steps=20, fallback="medium",
                     halving=cfg.halving), sim=fake_sim)
    assert medium.ranges["step_freq_hz"] == [2.5, 3.0] and medium.n_candidates == 3 * 3 * 3 * 3 * 2 + 1
    # too many candidates under "full": the fell-back parameters are narrowed to medium, with a warning
    capped = run_lss("upward_stairs", BadReasoner(), SERIAL, LSSConfig(control_steps=20, max_candidates=1000,
                     halving=cfg.halving), sim=fake_sim)
    assert capped.n_candidates == 163 and any("medium level" in rec.getMessage() for rec in caplog.records)


def test_decision_cache_reuses_and_separates(tmp_path):
    calls = []

    def counting(job):
        calls.append(job)
        return fake_sim(job)

    cache = DecisionCache(tmp_path)
    r = make_reasoner()
    cfg = LSSConfig(control_steps=20, halving=HalvingConfig(rungs=(2, 20), keep=0.05))
    first = run_lss("uphill_slope", r, SERIAL, cfg, cache=cache, sim=counting)
    n = len(calls)
    again = run_lss("uphill_slope", r, SERIAL, cfg, cache=cache, sim=counting)
    assert again.cached and not first.cached and len(calls) == n and again.winner == first.winner
    other = run_lss("downhill_slope", r, SERIAL, cfg, cache=cache, sim=counting)
    assert not other.cached and len(calls) > n and len(list(tmp_path.glob("*.json"))) == 2


def test_scene_bridge_runs_lss_on_the_matched_terrain():
    cfg = LSSConfig(control_steps=20, halving=HalvingConfig(rungs=(2, 20), keep=0.05))
    match, d = lss_for_scene("a concrete staircase going up to the porch", make_reasoner(), SERIAL, cfg,
                             sim=fake_sim)
    assert match.terrain == "upward_stairs" and d.terrain == "upward_stairs"
    assert d.description.startswith("a concrete staircase")
    assert d.levels["swing_height_m"] == "high" and d.levels["body_height_m"] == "high"


def test_robust_selection_runs_early_rungs_on_the_first_seed_only():
    jobs = []

    def recording(job: SimJob) -> SimOutcome:
        jobs.append((job.control_steps, job.seed))
        return fake_sim(job)

    cfg = LSSConfig(control_steps=100, selection_seeds=(0, 1, 2),
                    halving=HalvingConfig(rungs=(10, 40, 100), keep=0.2, early_seeds=1, early_from_step=5),
                    edge_rounds=0)
    d = run_lss("upward_stairs", make_reasoner(), SERIAL, cfg, sim=recording)
    # 163 candidates on seed 0 for 10 steps, ceil(0.2 * 163) = 33 on seed 0 for 40, 7 on all three for 100
    assert sorted(set(jobs)) == [(10, 0), (40, 0), (100, 0), (100, 1), (100, 2)]
    assert [jobs.count((10, 0)), jobs.count((40, 0)), jobs.count((100, 1))] == [163, 33, 7]
    assert d.winner == {**TARGET, "gait": "trot"} and d.rungs[-1]["candidates"] == 7
