"""The state estimator against the simulator's truth: a short trot (noise-free and noisy sensors), a
robot standing still, contact hysteresis, the robot's own kinematics, and bad input."""

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.estimation.attitude import quat_to_rot, tilt_quat
from quadrupedgpt.estimation.evaluate import compare, evaluate_run
from quadrupedgpt.estimation.kinematics import BodyKinematics
from quadrupedgpt.estimation.odometry import OdometryConfig, contact_hysteresis
from quadrupedgpt.estimation.state import StateEstimator
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.episode import make_sim
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.robot.sensors import SensorNoise, SimSensors
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.terrain import get_terrain

WALK_STEPS = 400          # physics steps: 2 s of trotting at 1 m/s


@pytest.fixture(scope="module")
def trot():
    """A 2 s trot on flat ground driven by the true state, read by noise-free and noisy sensors at
    once; returns the estimates of one estimator per sensor set and the true states."""
    terrain, params = get_terrain("flat"), expert_params("flat")
    sim = make_sim(terrain, 0, params)
    ctrl = MPCController(ground_height=terrain.height_at)
    ctrl.reset(sim.state(), params)
    sensors = {"clean": SimSensors(sim, SensorNoise.none()),
               "noisy": SimSensors(sim, SensorNoise(), np.random.default_rng(1)),
               "quat": SimSensors(sim, SensorNoise.none(), imu_quat=True)}
    est = {k: StateEstimator() for k in sensors}
    truth = sim.state()
    for k, s in sensors.items():
        est[k].reset(s.read(), truth.base_pos, float(truth.rpy[2]))
    out = {k: [] for k in sensors}
    out["pairs"] = []
    truths = []
    cmd = VelocityCommand(1.0)
    for _ in range(WALK_STEPS):
        sim.apply_command(ctrl.compute(sim.state(), cmd, params))
        sim.step()
        truths.append(sim.state())
        for k, s in sensors.items():
            reading = s.read()
            out[k].append(est[k].update(reading))
            if k == "clean":
                out["pairs"].append((reading, truths[-1]))
    return out, truths


def test_noise_free_trot_tracks_velocity_and_height(trot):
    """Tolerances: the velocity follows the legs within a few cm/s (measured on the 2.5 ms physics:
    0.028 m/s horizontal and 0.033 m/s vertical RMSE over these 2 s with the start); the height
    estimate drifts by a few mm per second of trotting on flat ground (the feet still move a little in
    MuJoCo's soft contact after the filter holds them; measured within 5 mm over 3 s), so 1.5 cm;
    horizontal position and tilt, which the feet and gravity pin down, within 1 cm and 5 mrad."""
    est, truths = trot
    report = compare(est["clean"], truths)
    assert report.vel_xy_rmse_mps < 0.03
    assert report.vel_z_rmse_mps < 0.04
    assert report.height_err_max_m < 0.015
    assert report.xy_drift_final_m < 0.01
    assert report.tilt_rmse_rad < 0.005
    assert report.contact_agreement >= 0.985    # the 25 N threshold against the 1 N truth: a step per landing


def test_evaluate_run_replays_recorded_readings(trot):
    """A fresh estimator over the recorded (reading, truth) pairs, reset at the truth of the first,
    reports the same small errors; a bad still_steps is a clear error."""
    est, _ = trot
    report = evaluate_run(est["pairs"])
    assert report.vel_xy_rmse_mps < 0.03 and report.height_err_max_m < 0.015
    assert report.duration_s == pytest.approx((WALK_STEPS - 2) * 0.005)
    with pytest.raises(ConfigError, match="still_steps"):
        evaluate_run(est["pairs"][:3], still_steps=3)


def test_onboard_attitude_is_taken_as_it_is(trot):
    """With the robot's own imu_quat (noise-free here) the attitude is that quaternion, turned so that
    the yaw is the start yaw: off the truth only by the one step the IMU values lag."""
    est, truths = trot
    report = compare(est["quat"], truths)
    assert report.tilt_rmse_rad < 2e-3
    assert abs(report.yaw_drift_final_rad) < 2e-3
    assert compare(est["clean"], truths).tilt_rmse_rad > report.tilt_rmse_rad


def test_noisy_trot_stays_within_looser_bounds(trot):
    """With the default noise (uncalibrated gyro bias 5e-3 rad/s, accelerometer bias 0.05 m/s²,
    foot-force offsets and noise): velocity within 0.06 m/s RMSE, height within 3 cm (measured 1.6),
    tilt within 0.01 rad (a gyro bias b tilts the estimate by up to b·t before gravity corrects it)."""
    est, truths = trot
    report = compare(est["noisy"], truths)
    assert report.vel_rmse_mps < 0.06
    assert report.height_err_max_m < 0.03
    assert report.tilt_rmse_rad < 0.01
    assert report.contact_agreement > 0.97
    # the estimate is a RobotState the controller can read, contact by the estimator's own rule
    last = est["noisy"][-1]
    assert last.foot_jac.shape == (4, 3, 3) and last.joint_bias.shape == (12,)
    np.testing.assert_array_equal(last.foot_contact, last.foot_force[:, 2] > 1.0)


def test_standing_still_does_not_drift():
    """Standing 2 s on a stiff joint PD with noisy sensors, calibrated on the first 0.5 s: position
    within 5 mm, velocity within 2 cm/s, yaw within 3 mrad at the end (a residual gyro bias of
    σ/√100 ≈ 7e-4 rad/s gives ~1 mrad in 1.5 s)."""
    sim = SimGo2(build_model())
    sensors = SimSensors(sim, SensorNoise(), np.random.default_rng(5))
    hold = sim.state().q
    for _ in range(100):                    # the drop onto the feet
        r = sensors.read()
        sim.apply_torques(300.0 * (hold - r.q) - 8.0 * r.dq)
        sim.step()
    readings = []
    for _ in range(100):
        readings.append(sensors.read())
        sim.apply_torques(300.0 * (hold - readings[-1].q) - 8.0 * readings[-1].dq)
        sim.step()
    start = sim.state()
    est = StateEstimator()
    est.reset(readings + [sensors.read()], start.base_pos, float(start.rpy[2]))
    for _ in range(300):
        r = sensors.read()
        sim.apply_torques(300.0 * (hold - r.q) - 8.0 * r.dq)
        sim.step()
        e = est.update(sensors.read())
    t = sim.state()
    assert np.linalg.norm(e.base_pos - t.base_pos) < 0.005
    assert np.linalg.norm(e.base_lin_vel) < 0.02
    assert abs(e.rpy[2] - t.rpy[2]) < 0.003


def test_contact_hysteresis_on_a_hand_made_force_sequence():
    force = np.array([0, 20, 30, 20, 16, 14, 20, 26, 15.5, 15.0])
    contact, out = np.array(False), []
    for f in force:
        contact = contact_hysteresis(f, contact, on_n=25.0, off_n=15.0)
        out.append(bool(contact))
    assert out == [False, False, True, True, True, False, False, True, True, False]
    with pytest.raises(ConfigError, match="contact_off_n"):
        OdometryConfig(contact_on_n=10.0, contact_off_n=20.0)


def test_own_model_kinematics_match_the_simulator_and_ignore_base_translation():
    """At the true attitude, body rate and joints, the estimator's private model gives the simulator's
    foot positions relative to the base and foot velocities relative to the base velocity; its bias
    torques, computed with the base at rest in translation, equal the simulator's (Galilean
    invariance)."""
    sim = SimGo2(build_model())
    rng = np.random.default_rng(2)
    d = sim.data
    d.qpos[2] = 1.0                             # in the air, no contacts
    d.qpos[sim._qadr] += rng.uniform(-0.3, 0.3, 12)
    quat = rng.normal(size=4)
    d.qpos[3:7] = quat / np.linalg.norm(quat)
    d.qvel[:] = rng.uniform(-1, 1, sim.model.nv)
    mujoco.mj_forward(sim.model, d)
    s = sim.state()
    rel, vel, sole, jac, bias = BodyKinematics().compute(s.base_quat, s.base_ang_vel, s.q, s.dq)
    np.testing.assert_allclose(s.base_pos + rel, s.foot_pos, atol=1e-12)
    np.testing.assert_allclose(s.base_lin_vel + vel, s.foot_vel, atol=1e-12)
    np.testing.assert_allclose(jac, s.foot_jac, atol=1e-12)
    np.testing.assert_allclose(bias, s.joint_bias, atol=1e-9)
    # the sole point: centre velocity + ω_calf × (0, 0, −r)
    calf_w = d.cvel[sim.foot_bodies, 0:3]
    np.testing.assert_allclose(sole - vel, np.cross(calf_w, [0.0, 0.0, -0.022]), atol=1e-12)


def test_start_attitude_from_gravity():
    """tilt_quat: the body frame sees 'up' where the accelerometer says, with the given heading."""
    up = np.array([[0.1, -0.2, 0.97]])
    q = tilt_quat(up, np.array([0.7]))
    R = quat_to_rot(q)[0]
    np.testing.assert_allclose(R[2], up[0] / np.linalg.norm(up), atol=1e-12)
    assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(0.7, abs=1e-12)


def test_bad_input_is_a_clear_error():
    sim = SimGo2(build_model())
    sensors = SimSensors(sim, SensorNoise.none())
    est = StateEstimator()
    good = sensors.read()
    with pytest.raises(RobotError, match="before reset"):
        est.update(good)
    est.reset(good, sim.state().base_pos, 0.0)
    sim.step()
    good = sensors.read()
    bad_gyro = dataclasses.replace(good, gyro=np.array([0.0, np.nan, 0.0]))
    with pytest.raises(RobotError, match="non-finite values in gyro"):
        est.update(bad_gyro)
    with pytest.raises(RobotError, match=r"SensorReading.q must have shape \(12,\)"):
        est.update(dataclasses.replace(good, q=np.zeros(11)))
    with pytest.raises(RobotError, match="forward in time"):
        est.update(dataclasses.replace(good, time_s=-1.0))
    with pytest.raises(RobotError, match="base_pos"):
        est.reset(good, np.zeros(2), 0.0)
    est.update(good)                            # a good reading after the rejected ones still works
