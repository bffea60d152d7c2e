"""Simulated proprioception: the IMU added to every model, SimSensors' readings and noise statistics,
and the foot kinematics that SimGo2.state() and the estimator share."""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError
from quadrupedgpt.robot.sensors import GRAVITY_MPS2, SensorNoise, SimSensors
from quadrupedgpt.robot.sim import SimGo2, build_model, go2_spec

DT = 0.005


def _rot(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """ZYX Euler angles to the body-to-world rotation, by hand."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


REFERENCE = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "unitree_go2" / "go2.xml"


def test_every_model_has_the_imu(monkeypatch):
    sources = ["own"]
    if REFERENCE.is_file():
        monkeypatch.setenv("MENAGERIE_ROOT", str(REFERENCE.parents[1]))
        sources.append("menagerie")
    for source in sources:
        model = build_model(source=source)
        for name in ("imu_gyro", "imu_acc"):
            assert model.sensor(name).dim[0] == 3
            assert model.site(int(model.sensor(name).objid[0])).name == "imu"


def test_accelerometer_of_a_base_held_still_and_tilted_reads_gravity_in_the_body_frame():
    """A base welded to the world at roll 0.3, pitch -0.2, yaw 1.0 (no free joint): the accelerometer's
    specific force is Rᵀ (0, 0, +g), worked out by hand from the Euler angles."""
    spec = go2_spec()
    spec.delete(spec.joint("root"))
    spec.delete(spec.key("home"))
    roll, pitch, yaw = 0.3, -0.2, 1.0
    R = _rot(roll, pitch, yaw)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, R.ravel())
    spec.body("base").quat = quat
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    acc = data.sensordata[model.sensor("imu_acc").adr[0]:][:3]
    expected = R.T @ np.array([0.0, 0.0, GRAVITY_MPS2])
    np.testing.assert_allclose(acc, expected, atol=1e-9)
    # the yaw does not enter: Rᵀ ẑ is the third row of R, (−sin p, sin r cos p, cos r cos p)
    np.testing.assert_allclose(acc / GRAVITY_MPS2, [-math.sin(pitch), math.sin(roll) * math.cos(pitch),
                                                   math.cos(roll) * math.cos(pitch)], atol=1e-9)


def test_gyro_reads_the_body_rate_of_a_rotating_free_base_and_free_fall_reads_no_force():
    sim = SimGo2(build_model())
    sim.model.opt.gravity[:] = 0.0
    sim.data.qpos[2] = 2.0                      # in the air: no contacts
    sim.data.qvel[3:6] = [0.4, -0.3, 0.7]       # body-frame angular velocity of the free joint
    mujoco.mj_forward(sim.model, sim.data)
    r = SimSensors(sim, SensorNoise.none()).read()
    np.testing.assert_allclose(r.gyro, [0.4, -0.3, 0.7], atol=1e-12)
    np.testing.assert_allclose(r.foot_force, 0.0)
    sim.model.opt.gravity[:] = [0, 0, -GRAVITY_MPS2]
    sim.data.qvel[:] = 0.0
    mujoco.mj_forward(sim.model, sim.data)      # falling freely: an accelerometer reads zero
    np.testing.assert_allclose(SimSensors(sim, SensorNoise.none()).read().accel, 0.0, atol=1e-9)


def test_noise_free_readings_are_the_simulator_exactly():
    sim = SimGo2(build_model())
    for _ in range(20):
        sim.step()
    r = SimSensors(sim, SensorNoise.none()).read()
    s = sim.state()
    np.testing.assert_array_equal(r.q, s.q)
    np.testing.assert_array_equal(r.dq, s.dq)
    np.testing.assert_allclose(r.foot_force, np.linalg.norm(s.foot_force, axis=1))
    assert r.imu_quat is None and r.time_s == pytest.approx(20 * DT)


def test_noise_statistics_match_the_config_and_are_reproducible():
    """Reading a still simulator 4000 times: gyro and accelerometer errors have the configured white
    noise σ = density / √dt around the drawn bias; encoders sit on the quantisation grid with σ² =
    σ_enc² + Δ²/12; foot forces scatter by σ_f around their drawn offsets."""
    sim = SimGo2(build_model())
    noise = SensorNoise()
    n = 4000
    sensors = SimSensors(sim, noise, np.random.default_rng(7))
    bias0 = sensors.gyro_bias.copy()
    truth_gyro = sim.data.sensordata[:3].copy()
    readings = [sensors.read() for _ in range(n)]
    gyro_err = np.array([r.gyro for r in readings]) - truth_gyro
    white = gyro_err - np.mean(gyro_err, axis=0)
    assert np.std(white, axis=0) == pytest.approx(np.full(3, noise.gyro_noise_density / math.sqrt(DT)), rel=0.05)
    # the bias walks by gyro_bias_walk √(n dt) ≈ 9e-5 rad/s in 20 s; its mean stays near the drawn one
    np.testing.assert_allclose(np.mean(gyro_err, axis=0), bias0, atol=5e-4)
    accel_err = np.array([r.accel for r in readings]) - sim.data.sensordata[3:6]
    assert np.std(accel_err, axis=0) == pytest.approx(np.full(3, noise.accel_noise_density / math.sqrt(DT)), rel=0.1)
    q = np.array([r.q for r in readings])
    np.testing.assert_allclose(np.round(q / noise.encoder_quantum_rad) * noise.encoder_quantum_rad, q, atol=1e-12)
    expected_q_std = math.sqrt(noise.encoder_noise_rad ** 2 + noise.encoder_quantum_rad ** 2 / 12)
    assert np.std(q - sim.state().q, axis=0).mean() == pytest.approx(expected_q_std, rel=0.1)
    force = np.array([r.foot_force for r in readings])
    assert np.std(force, axis=0) == pytest.approx(np.full(4, noise.foot_force_noise_n), rel=0.1)
    np.testing.assert_allclose(np.mean(force, axis=0) - np.linalg.norm(sim.foot_forces(), axis=1),
                               sensors.foot_offset, atol=0.2)
    again = SimSensors(SimGo2(build_model()), noise, np.random.default_rng(7))
    for r in readings[:50]:
        b = again.read()
        assert np.array_equal(r.gyro, b.gyro) and np.array_equal(r.q, b.q) and np.array_equal(r.foot_force, b.foot_force)


def test_noise_config_rejects_negative_values():
    with pytest.raises(ConfigError, match="gyro_bias_rps"):
        SensorNoise(gyro_bias_rps=-1.0)
    assert all(v == 0.0 for v in vars(SensorNoise.none()).values())


def test_sim_state_foot_kinematics_unchanged_by_the_shared_implementation():
    """SimGo2.state() reads its feet through robot.kinematics.FootKinematics: the same numbers, bit
    for bit, as the per-foot loop it replaced (xpos + xmat · offset, mj_jac at that point)."""
    sim = SimGo2(build_model())
    rng = np.random.default_rng(3)
    m, d = sim.model, sim.data
    offset = m.geom_pos[sim.foot_geoms]
    jac = np.zeros((3, m.nv))
    for _ in range(30):
        sim.apply_torques(rng.uniform(-5, 5, 12))
        sim.step()
        s = sim.state()
        for i in range(4):
            b = sim.foot_bodies[i]
            p = d.xpos[b] + d.xmat[b].reshape(3, 3) @ offset[i]
            mujoco.mj_jac(m, d, jac, None, p, b)
            assert np.array_equal(s.foot_pos[i], p)
            assert np.array_equal(s.foot_vel[i], jac @ d.qvel)
            assert np.array_equal(s.foot_jac[i], jac[:, sim._dadr[3 * i:3 * i + 3]])
