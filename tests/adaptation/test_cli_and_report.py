"""The ``lss`` command end to end on tiny episodes, config checks, and the benchmark report's
arithmetic on synthetic results."""

import json

import pytest

from quadrupedgpt.adaptation.config import LSSConfig, halving_for
from quadrupedgpt.adaptation.halving import HalvingConfig
from quadrupedgpt.bench.adaptation_report import ablation_plot, markdown
from quadrupedgpt.cli import main
from quadrupedgpt.errors import ConfigError


def test_lss_command_prints_and_writes_the_decision(tmp_path, capsys):
    out = tmp_path / "d.json"
    assert main(["lss", "--terrain", "flat", "--control-steps", "4", "--workers", "1", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    # the paper's 162-point grid and the centre of the located ranges
    assert "candidates: 163" in text and "winner:" in text and "rung    4 steps: 17 candidates" in text
    d = json.loads(out.read_text())
    assert d["n_candidates"] == 163 and d["levels"]["swing_height_m"] == "low"
    # rungs 1-4 steps (3/10, all), a tenth kept: 163 -> 17
    assert [r["candidates"] for r in d["rungs"]] == [163, 17]
    assert d["grid_simulated_steps"] <= 163 * 1 + 17 * 4
    assert set(d["metrics"]) == {"r_vxy", "r_wz", "r_cv", "r_cf"}
    # one round of edge search from the grid's winner; its steps are part of the decision's cost
    assert len(d["edge_search"]) <= 1
    edge = sum(r["simulated_steps"] for r in d["edge_search"])
    assert d["simulated_steps"] == d["grid_simulated_steps"] + edge
    if d["edge_search"]:
        r = d["edge_search"][0]
        assert r["from"] == d["grid_winner"] and r["candidates"] == 2 ** len(r["moves"]) - 1
        assert "edge search (" in text
        assert d["winner"] == (r["best"] if r["adopted"] else d["grid_winner"])
    paper = tmp_path / "paper.json"
    assert main(["lss", "--terrain", "flat", "--control-steps", "4", "--workers", "1", "--edge-rounds", "0",
                 "--json", str(paper)]) == 0
    p = json.loads(paper.read_text())
    assert p["edge_search"] == [] and p["winner"] == p["grid_winner"] == d["grid_winner"]
    assert p["simulated_steps"] == p["grid_simulated_steps"] == d["grid_simulated_steps"]


def test_lss_timing_bench_writes_its_table(tmp_path, capsys):
    rc = main(["bench", "lss-timing", "--terrains", "flat", "--control-steps", "4", "--workers", "1",
               "--out-dir", str(tmp_path)])
    d = json.loads((tmp_path / "lss_decisions" / "flat.json").read_text())
    assert rc == (0 if d["wall_s"] <= 60.0 else 1)            # the exit status says whether it was within 60 s
    text = (tmp_path / "lss_decision_timing.md").read_text()
    assert text == capsys.readouterr().out.rstrip("\n") + "\n"
    row = next(line for line in text.splitlines() if line.startswith("| flat |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "163" and int(cells[2]) == d["grid_simulated_steps"] and int(cells[4]) == d["simulated_steps"]
    assert float(cells[6]) == pytest.approx(d["wall_s"], abs=0.06)
    within = "within" if d["wall_s"] <= 60.0 else "**not** within"
    assert f"Every decision {within} 60 s: {d['wall_s']:.1f}-{d['wall_s']:.1f} s." in text
    assert "1 round(s) of edge search, 1 worker processes" in text


def test_lss_command_rejects_bad_flags(capsys):
    assert main(["lss", "--terrain", "flat", "--selection-seeds", "0"]) == 2
    assert "selection-seeds" in capsys.readouterr().err
    assert main(["lss", "--terrain", "flat", "--edge-rounds", "-1"]) == 2
    assert "--edge-rounds must be a whole number in 0..20" in capsys.readouterr().err


def test_config_checks_and_scaled_schedule():
    h = halving_for(250)
    assert (h.rungs, h.keep, h.early_seeds, h.early_from_step) == ((75, 250), 0.1, 1, 30)
    assert halving_for(100).rungs == (30, 100) and halving_for(100).early_from_step == 12
    with pytest.raises(ConfigError, match="last halving rung"):
        LSSConfig(control_steps=100, halving=HalvingConfig(rungs=(10, 250)))
    with pytest.raises(ConfigError):
        LSSConfig(selection_seeds=())
    with pytest.raises(ConfigError, match="edge_rounds"):
        LSSConfig(edge_rounds=-1)


def _method(vxy, falls=0):
    return {"metrics": {"r_vxy": vxy, "r_wz": 50.0, "r_cf": 60.0, "r_cv": 70.0}, "falls": falls, "episodes": 5,
            "params": [{"body_height_m": 0.3}]}


def _decision(vxy, steps):
    return {"metrics": {"r_vxy": vxy}, "simulated_steps": steps, "full_grid_steps": 40500, "wall_s": 10.0,
            "n_candidates": 162, "levels": {"body_height_m": "high"}, "fallback": {}, "gait": "trot"}


def test_report_gain_over_random_and_checks(tmp_path):
    res = {"terrain": "upward_stairs", "description": "upward stairs", "errors": {}, "eval_seeds": [1000, 1004],
           "methods": {"fixed": _method(50.0), "random": _method(40.0, falls=3), "expert": _method(55.0),
                       "auto": _method(62.0), "auto_prior": _method(62.0), "auto_lss": _method(60.5),
                       "auto_lss_grid": _method(58.0),
                       "determining": _method(62.0), "determining_range": _method(62.0),
                       "full_grid_lss": _method(61.0)},
           # edge search lifted the halving decision from 80.0 to 82.0 on the selection seeds for 1500 steps
           "decisions": {"halving": {**_decision(82.0, 10500), "grid_metrics": {"r_vxy": 80.0},
                                     "grid_simulated_steps": 9000},
                         "full_grid": _decision(81.5, 30000)},
           "sweep": [{"rungs": [50, 250], "keep": 0.1, "gap": 1.5, "fraction": 0.3}],
           "rank_correlation": {50: 0.4}, "load": {"halving": 2.0}}
    meta = {"command": "quadrupedgpt bench adaptation", "backend": "offline", "raw_steps_per_s_per_core": 1000.0,
            "workers": 2, "config": LSSConfig().to_dict(), "eval_seeds": 5, "random_sets": 10}
    text = markdown([res], meta, "plot.png")
    assert "| upward_stairs | Auto+LSS | **60.50 (+20.50)** | **50.00 (+0.00)** |" in text
    assert "| upward_stairs | Random (stand-in for Manual) | 40.00 | 50.00 | 60.00 | 70.00 | 3/5 |" in text
    # LSS 60.5 < Auto 62: flagged; halving's grid stage within 2 points of the full grid (1.5 below) at
    # 9000/30000 = 30% <= 1/3 of its steps (edge search is not part of that comparison)
    assert "| upward_stairs | **no** (-1.50) | yes (+10.50) | yes (+20.50) | yes (1.50 below) | yes (30%) |" in text
    assert "| upward_stairs | Auto+LSS, located ranges only | 58.00 | 50.00 | 60.00 | 70.00 | 0/5 |" in text
    # the speed table counts the whole decision: 10500 steps in 10 s
    assert "| upward_stairs | 162 | halving | 10500 | 26% | 10.0 | 1050 | 0.525 | 2.0 |" in text
    ablation_plot([res], tmp_path / "a.png")
    assert (tmp_path / "a.png").stat().st_size > 5000
