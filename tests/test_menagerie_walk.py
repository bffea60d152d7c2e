"""The controller on the official Go2 model (mujoco_menagerie's, with its soft foot contact and joint
damping of 2), from the robot's own senses: flat ground and the upward stairs without a fall, r_vxy
within 10 points of the project's own model on the same episodes. Skips itself where neither
``MENAGERIE_ROOT`` nor ``../shared/reference`` holds ``unitree_go2/go2.xml``."""

import os
from pathlib import Path

import numpy as np
import pytest

from quadrupedgpt.locomotion.episode import EpisodeConfig, run_episode
from quadrupedgpt.locomotion.presets import expert_params

SHARED = Path(__file__).resolve().parents[1] / ".." / "shared" / "reference"
ROOT = os.environ.get("MENAGERIE_ROOT") or (str(SHARED) if (SHARED / "unitree_go2" / "go2.xml").is_file() else None)
pytestmark = pytest.mark.skipif(ROOT is None or not (Path(ROOT) / "unitree_go2" / "go2.xml").is_file(),
                                reason="no official Go2 model (MENAGERIE_ROOT or ../shared/reference)")


@pytest.mark.slow
@pytest.mark.parametrize("terrain", ["flat", "upward_stairs"])
def test_the_official_model_walks_within_ten_points_of_the_own_model(terrain, monkeypatch):
    monkeypatch.setenv("MENAGERIE_ROOT", ROOT)
    params = expert_params(terrain)
    scores = {}
    for model in ("own", "menagerie"):
        runs = [run_episode(terrain, params, seed, EpisodeConfig(model=model, control_steps=200)) for seed in (0, 1)]
        assert not any(r.fell for r in runs), [r.fall_reason for r in runs]
        assert all(r.conditions == {"ground": "perceived", "state": "estimated", "model": model,
                                    "randomize": False} for r in runs)
        scores[model] = float(np.mean([r.metrics["r_vxy"] for r in runs]))
    assert scores["menagerie"] >= scores["own"] - 10.0, scores
