"""Real physics through the executors: the local pool and a local Ray instance pick the same winner
on a tiny grid of short episodes; episode results are deterministic."""

import pytest

from quadrupedgpt.adaptation.config import LSSConfig
from quadrupedgpt.adaptation.errors import ExecutorError
from quadrupedgpt.adaptation.executors import ExecutorConfig, make_executor
from quadrupedgpt.adaptation.lss import simulate_and_select
from quadrupedgpt.adaptation.simulate import SimJob, simulate
from quadrupedgpt.behavior import BehaviorParams

BASE = BehaviorParams(body_height_m=0.28, step_freq_hz=2.6, swing_height_m=0.09, stance_width_m=0.26)
# a tiny grid: the stairs need swing clearance, very low swing and a crouched body should lose
CANDIDATES = [BASE.replace(swing_height_m=0.03, body_height_m=0.15), BASE,
              BASE.replace(step_freq_hz=3.4), BASE.replace(body_pitch_rad=0.32)]
CONFIG = LSSConfig(control_steps=40, selection_seeds=(0, 1), halving=None)


@pytest.fixture(scope="module")
def local_result():
    ex = make_executor(ExecutorConfig("local", workers=2))
    try:
        return simulate_and_select("upward_stairs", CANDIDATES, ex, CONFIG)
    finally:
        ex.close()


def test_local_pool_matches_serial(local_result):
    serial = simulate_and_select("upward_stairs", CANDIDATES, make_executor(ExecutorConfig(workers=1)), CONFIG)
    assert serial.winner == local_result.winner
    for a, b in zip(serial.rungs[0].scores, local_result.rungs[0].scores):
        assert a.metrics == b.metrics      # the same episodes, bit for bit, in any process
    # every candidate on both seeds, each episode at most 40 steps
    assert local_result.simulated_steps <= 4 * 2 * 40


def test_ray_gives_the_same_winner(local_result):
    ray = pytest.importorskip("ray")
    ex = make_executor(ExecutorConfig("ray", workers=1))
    try:
        res = simulate_and_select("upward_stairs", CANDIDATES, ex, CONFIG)
    finally:
        ex.close()
        if ray.is_initialized():
            ray.shutdown()
    assert res.winner == local_result.winner
    for a, b in zip(res.rungs[0].scores, local_result.rungs[0].scores):
        assert a.metrics == b.metrics


def test_simulate_reports_steps_and_per_step_reward():
    out = simulate(SimJob("flat", BASE, 0, 10))
    assert out.steps == 10 and len(out.r_vxy_per_step) == 10 and not out.fell
    assert out.metrics["r_vxy"] == pytest.approx(sum(out.r_vxy_per_step) / 10 * 100)


def test_unknown_executor_is_a_config_error():
    with pytest.raises(ExecutorError, match="allowed: local, ray"):
        ExecutorConfig("dask")
