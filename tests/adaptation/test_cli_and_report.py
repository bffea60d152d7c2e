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
    assert d["simulated_steps"] <= 163 * 1 + 17 * 4
    assert set(d["metrics"]) == {"r_vxy", "r_wz", "r_cv", "r_cf"}


def test_lss_command_rejects_bad_flags(capsys):
    assert main(["lss", "--terrain", "flat", "--selection-seeds", "0"]) == 2
    assert "selection-seeds" in capsys.readouterr().err


def test_config_checks_and_scaled_schedule():
    h = halving_for(250)
    assert (h.rungs, h.keep, h.early_seeds, h.early_from_step) == ((75, 250), 0.1, 1, 30)
    assert halving_for(100).rungs == (30, 100) and halving_for(100).early_from_step == 12
    with pytest.raises(ConfigError, match="last halving rung"):
        LSSConfig(control_steps=100, halving=HalvingConfig(rungs=(10, 250)))
    with pytest.raises(ConfigError):
        LSSConfig(selection_seeds=())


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
                       "determining": _method(62.0), "determining_range": _method(62.0),
                       "full_grid_lss": _method(61.0)},
           "decisions": {"halving": _decision(80.0, 9000), "full_grid": _decision(81.5, 30000)},
           "sweep": [{"rungs": [50, 250], "keep": 0.1, "gap": 1.5, "fraction": 0.3}],
           "rank_correlation": {50: 0.4}, "load": {"halving": 2.0}}
    meta = {"command": "quadrupedgpt bench adaptation", "backend": "offline", "raw_steps_per_s_per_core": 1000.0,
            "workers": 2, "config": LSSConfig().to_dict(), "eval_seeds": 5, "random_sets": 10}
    text = markdown([res], meta, "plot.png")
    assert "| upward_stairs | Auto+LSS | **60.50 (+20.50)** | **50.00 (+0.00)** |" in text
    assert "| upward_stairs | Random (stand-in for Manual) | 40.00 | 50.00 | 60.00 | 70.00 | 3/5 |" in text
    # LSS 60.5 < Auto 62: flagged; within 2 points of the full grid (1.5 below); 9000/30000 = 30% <= 1/3
    assert "| upward_stairs | **no** (-1.50) | yes (+10.50) | yes (+20.50) | yes (1.50 below) | yes (30%) |" in text
    assert "| upward_stairs | 162 | halving | 9000 | 22% | 10.0 | 900 | 0.450 | 2.0 |" in text
    ablation_plot([res], tmp_path / "a.png")
    assert (tmp_path / "a.png").stat().st_size > 5000
