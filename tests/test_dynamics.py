"""Varied dynamics: where each draw lands in the MuJoCo model, and the latency queue, by hand; the
episode's pre-roll that measures the link and the friction the MPC plans with."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from quadrupedgpt.bench.locomotion import benchmark_like, resolve_params
from quadrupedgpt.errors import ConfigError
from quadrupedgpt.estimation.senses import SensingConfig
from quadrupedgpt.locomotion.episode import SLOPE_MU_MARGIN, EpisodeConfig, planning_config, run_episode
from quadrupedgpt.locomotion.mpc_controller import MPCControllerConfig
from quadrupedgpt.robot.dynamics import PAYLOAD_POS_M, Dynamics, DynamicsRanges
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.terrain import get_terrain


def test_friction_payload_and_motor_strength_reach_the_model():
    nominal = build_model()
    varied = build_model(dynamics=Dynamics(foot_friction=0.45, payload_kg=3.0, motor_strength=0.9))
    feet = [mujoco.mj_name2id(varied, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("FL", "FR", "RL", "RR")]
    np.testing.assert_allclose(varied.geom_friction[feet, 0], 0.45)
    np.testing.assert_allclose(varied.geom_friction[feet, 1:], nominal.geom_friction[feet, 1:])
    assert varied.geom_priority[feet].min() > 0          # the foot's friction is the one MuJoCo uses
    base = mujoco.mj_name2id(varied, mujoco.mjtObj.mjOBJ_BODY, "base")
    m0, m1 = nominal.body_subtreemass[base], varied.body_subtreemass[base]
    assert m1 - m0 == pytest.approx(3.0)
    d0, d1 = mujoco.MjData(nominal), mujoco.MjData(varied)
    for m, d in ((nominal, d0), (varied, d1)):
        mujoco.mj_forward(m, d)
    # the whole robot's centre of mass moves towards the payload by m_p / (m0 + m_p) of the gap
    com0, com1 = d0.subtree_com[base], d1.subtree_com[base]
    payload = d1.xpos[base] + np.asarray(PAYLOAD_POS_M)
    np.testing.assert_allclose(com1, com0 + (payload - com0) * 3.0 / m1, atol=1e-9)
    np.testing.assert_allclose(varied.actuator_gear[:, 0], 0.9 * nominal.actuator_gear[:, 0])
    sim = SimGo2(varied)
    tau = np.linspace(-5, 5, 12)
    sim.apply_torques(tau)
    mujoco.mj_forward(sim.model, sim.data)
    np.testing.assert_allclose(sim.data.qfrc_actuator[sim._dadr], 0.9 * tau, atol=1e-9)


def test_latency_delays_torques_by_whole_steps():
    sim = SimGo2(build_model(), latency_steps=2)
    applied = []
    for k in range(5):
        sim.apply_torques(np.full(12, float(k + 1)))
        applied.append(float(sim.data.ctrl[0]))
        sim.step()
    assert applied == [1.0, 1.0, 1.0, 2.0, 3.0]      # the first command fills the queue
    sim.reset()
    sim.apply_torques(np.full(12, 7.0))
    assert sim.data.ctrl[0] == 7.0                    # reset empties it
    assert Dynamics(latency_s=0.012).latency_steps(0.005) == 2
    with pytest.raises(ConfigError, match="latency_steps"):
        SimGo2(build_model(), latency_steps=-1)


def test_ranges_draw_inside_and_repeat():
    ranges = DynamicsRanges()
    draws = [ranges.draw(np.random.default_rng(s)) for s in range(200)]
    for name, (lo, hi) in (("foot_friction", (0.4, 1.0)), ("payload_kg", (0.0, 5.0)),
                           ("motor_strength", (0.9, 1.1)), ("latency_s", (0.0, 0.02))):
        values = np.array([getattr(d, name) for d in draws])
        assert values.min() >= lo and values.max() <= hi
        assert values.max() - values.min() > 0.8 * (hi - lo)          # the draws fill the range
    assert ranges.draw(np.random.default_rng(5)) == ranges.draw(np.random.default_rng(5))
    assert Dynamics().nominal and not draws[0].nominal


@pytest.mark.parametrize(("make", "match"), [
    (lambda: DynamicsRanges(foot_friction=(1.0, 0.4)), "low <= high"),
    (lambda: DynamicsRanges(payload_kg=(0.0, 50.0)), "payload_kg"),
    (lambda: DynamicsRanges(latency_s="fast"), "two numbers"),
    (lambda: Dynamics(motor_strength=float("nan")), "motor_strength"),
    (lambda: Dynamics(foot_friction=True), "foot_friction"),
])
def test_bad_dynamics_are_clear_errors(make, match):
    with pytest.raises(ConfigError, match=match):
        make()


def test_the_robot_measures_a_20_ms_link_trotting_in_place_before_it_walks():
    """Downhill slope, seeds 0-2, a 20 ms link and otherwise nominal dynamics: the latency estimate is
    the link's 20 ms before the command comes (it is the prior, 0 ms, for the first 0.2 s) and the
    robot walks. Waiting the estimator's whole 0.4 s window, the unmodelled lag made the trot in place
    bounce and all three fell."""
    link = DynamicsRanges(foot_friction=(0.8, 0.8), payload_kg=(0.0, 0.0), motor_strength=(1.0, 1.0),
                          latency_s=(0.02, 0.02), sensor_noise=(1.0, 1.0))
    cfg = EpisodeConfig(randomize=link, sensing=SensingConfig(ground="truth", state="truth"))
    assert cfg.preroll_steps == 20
    for seed in (0, 1, 2):
        terrain = get_terrain("downhill_slope", seed=seed)
        seen, estimates = [], []
        r = run_episode(terrain, resolve_params("expert", benchmark_like(terrain)), seed, cfg, on_senses=seen.append,
                        on_control_step=lambda sim, seen=seen, estimates=estimates: estimates.append(seen[0].latency_s))
        assert estimates[8] == 0.0
        assert estimates[cfg.preroll_steps - 1] == pytest.approx(0.02)
        assert not r.fell and r.metrics["r_vxy"] > 75, seed
    with pytest.raises(ConfigError, match="preroll_s"):
        EpisodeConfig(preroll_s=-1.0)


def test_with_varied_dynamics_the_mpc_plans_with_the_lowest_friction_of_the_range():
    base = MPCControllerConfig()
    assert planning_config(base, None) == base
    planned = planning_config(base, DynamicsRanges(foot_friction=(0.4, 1.0)))
    assert planned.mpc.mu == 0.4 and planned.mpc.mu_slope_margin == SLOPE_MU_MARGIN
    assert planning_config(base, DynamicsRanges(foot_friction=(0.9, 1.0))).mpc.mu == base.mpc.mu


@pytest.mark.parametrize("latency_ms", [0, 5, 10, 15, 20])
def test_the_latency_estimate_is_the_links_delay_by_the_end_of_the_preroll(latency_ms):
    """Flat ground, the motors 10 % weak (the echo's scale is off): the estimate from the torque echo
    is the link's delay exactly, to the control step."""
    s = latency_ms / 1000.0
    link = DynamicsRanges(foot_friction=(0.8, 0.8), payload_kg=(0.0, 0.0), motor_strength=(0.9, 0.9),
                          latency_s=(s, s), sensor_noise=(1.0, 1.0))
    cfg = EpisodeConfig(randomize=link, control_steps=1, sensing=SensingConfig(ground="truth"))
    seen, estimates = [], []
    run_episode("flat", resolve_params("expert", "flat"), 3, cfg, on_senses=seen.append,
                on_control_step=lambda sim: estimates.append(seen[0].latency_s))
    assert estimates[cfg.preroll_steps - 1] == pytest.approx(s, abs=1e-9)
