"""Edge search: the moves past a located range's edge (hand-computed on the range table), the
neighbours, and the pipeline walking to an optimum the reasoner's ranges missed (synthetic simulator)."""

import pytest

from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.edge import changes, edge_moves, grown, neighbours
from quadrupedgpt.adaptation.executors import ExecutorConfig, make_executor
from quadrupedgpt.adaptation.halving import HalvingConfig
from quadrupedgpt.adaptation.lss import edge_config, planned_jobs, run_lss
from quadrupedgpt.adaptation.simulate import SimJob, SimOutcome
from quadrupedgpt.behavior import PARAM_SPECS, BehaviorParams
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.reasoning import make_reasoner

SERIAL = make_executor(ExecutorConfig(workers=1))
SCALE = {n: spec.full_range[1] - spec.full_range[0] for n, spec in PARAM_SPECS.items()}
# the offline reasoner's uneven-ground location
UNEVEN = {"body_height_m": (0.30, 0.40), "step_freq_hz": (2.0, 2.5), "body_pitch_rad": (-0.08, 0.08),
          "swing_height_m": (0.16, 0.21), "stance_width_m": (0.29, 0.37)}


def params(**kw) -> BehaviorParams:
    base = {"body_height_m": 0.35, "step_freq_hz": 2.2, "body_pitch_rad": 0.0, "swing_height_m": 0.18,
            "stance_width_m": 0.34}
    return BehaviorParams(**{**base, **kw})


def test_moves_on_the_uneven_ground_location():
    # 2.4 Hz has no grid value above it below 2.5; 0.08 rad is the top; 0.16 m and 0.29 m the bottoms
    w = params(step_freq_hz=2.4, body_pitch_rad=0.08, swing_height_m=0.16, stance_width_m=0.29)
    moves = edge_moves(w, UNEVEN)
    assert moves == {"step_freq_hz": (0.2,), "body_pitch_rad": (0.08,), "swing_height_m": (-0.02,),
                     "stance_width_m": (-0.05,)}
    near = neighbours(w, moves)
    assert len(near) == 2 ** 4 - 1 and len(set(near)) == 15 and w not in near
    assert params(step_freq_hz=2.6, body_pitch_rad=0.08, swing_height_m=0.16, stance_width_m=0.24) in near
    assert params(step_freq_hz=2.6, body_pitch_rad=0.16, swing_height_m=0.14, stance_width_m=0.24) in near
    assert all(p.gait == w.gait and p.body_height_m == 0.35 for p in near)


def test_inside_the_ranges_or_at_the_table_limits_there_is_no_move():
    # 0.35 m, 2.2 Hz, 0 rad and 0.18 m have grid values on both sides; the width's range holds two grid
    # values (0.29, 0.34), both edges
    assert edge_moves(params(), UNEVEN) == {"stance_width_m": (0.05,)}
    full = {n: spec.full_range for n, spec in PARAM_SPECS.items()}
    top = params(body_height_m=0.45, step_freq_hz=4.0, body_pitch_rad=0.4, swing_height_m=0.25, stance_width_m=0.45)
    assert edge_moves(top, full) == {}                             # nothing past the full range
    bottom = params(body_height_m=0.10, step_freq_hz=1.5, body_pitch_rad=-0.4, swing_height_m=0.03,
                    stance_width_m=0.05)
    assert edge_moves(bottom, full) == {}
    # a range narrower than an interval: both ways out
    narrow = {**UNEVEN, "stance_width_m": (0.30, 0.32)}
    assert edge_moves(params(stance_width_m=0.31), narrow) == {"stance_width_m": (0.05, -0.05)}
    assert len(neighbours(params(stance_width_m=0.31), {"stance_width_m": (0.05, -0.05)})) == 2


def test_grown_ranges_hold_the_new_winner():
    g = grown(UNEVEN, params(step_freq_hz=2.6, stance_width_m=0.24))
    assert g["step_freq_hz"] == (2.0, 2.6) and g["stance_width_m"] == (0.24, 0.37)
    assert g["body_height_m"] == UNEVEN["body_height_m"]


def outside_sim(target):
    """r_vxy falls off linearly with the distance to ``target`` (no noise)."""
    def sim(job: SimJob) -> SimOutcome:
        p = job.params.to_dict()
        d = sum(abs(p[n] - v) / SCALE[n] for n, v in target.items())
        metrics = {"r_vxy": 90.0 - 40.0 * d, "r_wz": 80.0, "r_cv": 90.0, "r_cf": 85.0}
        return SimOutcome(metrics, job.control_steps, False, None, ())
    return sim


# inside the offline upward-stairs location but for the frequency, 3.0 Hz (located 2.0-2.5), and the
# stance width, 0.31 m (located 0.21-0.29)
TARGET = {"body_height_m": 0.35, "step_freq_hz": 3.0, "body_pitch_rad": 0.0, "swing_height_m": 0.18,
          "stance_width_m": 0.31}
HALVING = HalvingConfig(rungs=(10, 100), keep=0.1)


@pytest.mark.parametrize("rounds, freq, width", [(0, 2.4, 0.26), (1, 2.6, 0.31), (2, 2.8, 0.31), (3, 3.0, 0.31),
                                                 (6, 3.0, 0.31)])
def test_edge_search_walks_out_of_the_located_range(rounds, freq, width):
    jobs, extra = [], []

    def recording(job):
        jobs.append(job)
        return outside_sim(TARGET)(job)

    cfg = LSSConfig(control_steps=100, halving=HALVING, edge_rounds=rounds)
    d = run_lss("upward_stairs", make_reasoner(), SERIAL, cfg, sim=recording, planned=extra.append)
    assert d.ranges["step_freq_hz"] == [2.0, 2.5] and d.ranges["stance_width_m"] == [0.21, 0.29]
    assert d.grid_winner == {**TARGET, "step_freq_hz": 2.4, "stance_width_m": 0.26, "gait": "trot"}
    assert d.winner == {**TARGET, "step_freq_hz": freq, "stance_width_m": width, "gait": "trot"}
    assert d.metrics["r_vxy"] == pytest.approx(outside_sim(TARGET)(SimJob("x", d.params, 0, 100)).metrics["r_vxy"])
    adopted = [r["adopted"] for r in d.edge_search]
    # every round that improves is adopted; the search stops at the first that does not (or at the limit)
    assert adopted == [True] * min(rounds, 3) + ([False] if rounds > 3 else [])
    # round 1 moves the frequency and the width up (3 neighbours) and adopts both moves, (2.6, 0.31);
    # round 2 follows both moves (3 neighbours) and adopts the frequency's alone, (2.8, 0.31): the width's
    # move to 0.36 m never pays; from then on only the frequency moves (1 neighbour)
    expected = [({"step_freq_hz": [0.2], "stance_width_m": [0.05]}, 3)] * 2 + [({"step_freq_hz": [0.2]}, 1)] * 2
    for r, (moves, n) in zip(d.edge_search, expected, strict=False):
        assert r["moves"] == moves and r["candidates"] == n
        assert r["best"]["stance_width_m"] == 0.31
    # cost: the grid's, then each round's neighbours through edge search's schedule; the bar was told
    assert d.simulated_steps == d.grid_simulated_steps + sum(r["simulated_steps"] for r in d.edge_search)
    assert len(jobs) == planned_jobs(d.n_candidates, cfg) + sum(extra)
    assert extra == [planned_jobs(r["candidates"], edge_config(cfg)) for r in d.edge_search]


def test_neighbours_keep_a_third_past_the_early_rung():
    cfg = LSSConfig(control_steps=100, halving=HALVING)
    near = edge_config(cfg).halving
    assert near.rungs == HALVING.rungs and near.early_seeds == HALVING.early_seeds
    # the grid keeps a tenth (at least 2): 2 of 15; the neighbours a third (at least 3): 5 of 15, 3 of 7
    assert HALVING.survivors(15) == 2 and near.survivors(15) == 5 and near.survivors(7) == 3
    assert near.survivors(31) == 11
    assert edge_config(LSSConfig(halving=None)).halving is None
    with pytest.raises(ConfigError, match="edge_keep"):
        LSSConfig(edge_keep=1.0)


def test_follow_up_moves_keep_the_direction_of_the_last_change():
    w = params(step_freq_hz=2.6, stance_width_m=0.24)
    grown_ranges = grown(UNEVEN, w)
    came = changes(params(step_freq_hz=2.4, stance_width_m=0.29), w)
    assert came == {"step_freq_hz": 0.2, "stance_width_m": -0.05}
    assert edge_moves(w, grown_ranges, came) == {"step_freq_hz": (0.2,), "stance_width_m": (-0.05,)}
    # a parameter that did not move is not searched again; one on an edge that moved the other way neither
    assert edge_moves(w, grown_ranges, {"step_freq_hz": 0.2}) == {"step_freq_hz": (0.2,)}
    assert edge_moves(w, grown_ranges, {"stance_width_m": 0.05}) == {}


def test_a_tie_keeps_the_grids_winner():
    # the optimum sits on the grid's edge: neighbours past it are worse, so the first round ends the search
    inside = {**TARGET, "step_freq_hz": 2.4, "stance_width_m": 0.26}
    d = run_lss("upward_stairs", make_reasoner(), SERIAL,
                LSSConfig(control_steps=100, halving=HALVING, edge_rounds=3), sim=outside_sim(inside))
    assert d.winner == d.grid_winner == {**inside, "gait": "trot"}
    assert [r["adopted"] for r in d.edge_search] == [False]
    flat = {"r_vxy": 50.0, "r_wz": 80.0, "r_cv": 90.0, "r_cf": 85.0}
    d = run_lss("upward_stairs", make_reasoner(), SERIAL, LSSConfig(control_steps=100, halving=HALVING),
                sim=lambda job: SimOutcome(flat, job.control_steps, False, None, ()))
    assert d.winner == d.grid_winner and not d.edge_search[0]["adopted"]
