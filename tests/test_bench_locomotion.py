"""``quadrupedgpt bench locomotion``: seeds, controller overrides for ablations, and their errors."""

import json

import pytest

from quadrupedgpt.bench.locomotion import controller_config, evaluate
from quadrupedgpt.cli import main
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion.episode import EpisodeConfig
from quadrupedgpt.locomotion.mpc_controller import MPCControllerConfig


def test_controller_overrides_replace_fields_and_reject_unknown_ones():
    assert controller_config(None) == MPCControllerConfig()
    cfg = controller_config('{"local_normal_m": null, "swing_joint_kp": 90, "mpc": {"mu": 0.5}}')
    assert cfg.local_normal_m is None and cfg.swing_joint_kp == 90 and cfg.mpc.mu == 0.5
    assert cfg.mpc.horizon == MPCControllerConfig().mpc.horizon and cfg.edge_slope == MPCControllerConfig().edge_slope
    with pytest.raises(ConfigError, match="local_normal_m"):          # the allowed fields are listed
        controller_config({"local_normals": 0.03})
    with pytest.raises(ConfigError, match="MPCConfig.*horizon"):
        controller_config({"mpc": {"muu": 0.5}})
    with pytest.raises(ConfigError, match="JSON"):
        controller_config("{local_normal_m: 1")


def test_first_seed_runs_those_seeds_and_overrides_reach_the_controller():
    """Seed 1009 of uneven ground with an LSS winner's parameters, on the terrain's heights and the
    simulator's state: the per-foot friction pyramids cross it, one pyramid about the body plane for
    every foot falls (as in tests/test_locomotion_friction.py)."""
    params = json.dumps({"body_height_m": 0.3, "step_freq_hz": 2.4, "body_pitch_rad": 0.0, "swing_height_m": 0.16,
                         "stance_width_m": 0.29, "gait": "trot"})
    truth = EpisodeConfig(start_offset_m=0.02, start_yaw_rad=0.05, sensing=SensingConfig(ground="truth", state="truth"))
    default = evaluate(["uneven_ground"], params, 1, 1, first_seed=1009, episode=truth)
    plane = evaluate(["uneven_ground"], params, 1, 1, first_seed=1009, controller={"local_normal_m": None}, episode=truth)
    assert default["uneven_ground"]["episodes"] == 1 and default["uneven_ground"]["falls"] == 0
    assert plane["uneven_ground"]["falls"] == 1


def test_cli_writes_the_ablation_table_apart_and_reports_bad_overrides(tmp_path, capsys):
    rc = main(["bench", "locomotion", "--terrains", "flat", "--seeds", "1", "--first-seed", "2", "--workers", "1",
               "--controller", '{"mpc": {"mu": 0.5}}', "--out-dir", str(tmp_path), "--json", str(tmp_path / "t.json")])
    assert rc == 0
    assert (tmp_path / "locomotion_expert_controller.md").exists()
    assert not (tmp_path / "locomotion_expert.md").exists()
    assert json.loads((tmp_path / "t.json").read_text())["flat"]["falls"] == 0
    rc = main(["bench", "locomotion", "--terrains", "flat", "--controller", '{"friction": 1}',
               "--out-dir", str(tmp_path)])
    assert rc == 2 and "unknown MPCControllerConfig field(s) ['friction']" in capsys.readouterr().err
