"""The estimator's guards against the simulator's truth: no foot in contact for a second (a robot
lifted or fallen) keeps the estimate bounded; a foot whose leg says it slid is not trusted; a robot
standing still learns its gyro bias."""

import dataclasses

import numpy as np
from quadrupedgpt.estimation.attitude import AttitudeConfig
from quadrupedgpt.estimation.odometry import OdometryConfig
from quadrupedgpt.estimation.state import EstimatorConfig, StateEstimator
from quadrupedgpt.robot.sensors import SensorNoise, SimSensors
from quadrupedgpt.robot.sim import SimGo2, build_model


def _standing(seed: int, noise: SensorNoise):
    """A Go2 on a stiff joint PD, settled on its feet, and a function stepping it one control step
    and returning the sensor reading."""
    sim = SimGo2(build_model())
    sensors = SimSensors(sim, noise, np.random.default_rng(seed))
    hold = sim.state().q

    def step():
        r = sensors.read()
        sim.apply_torques(300.0 * (hold - r.q) - 8.0 * r.dq)
        sim.step()
        return sensors.read()

    for _ in range(100):                    # the drop onto the feet
        step()
    return sim, sensors, step


def _run(config: EstimatorConfig, readings, start) -> list:
    est = StateEstimator(config)
    est.reset(readings[0], start.base_pos, float(start.rpy[2]))
    return [est.update(r) for r in readings[1:]]


def test_no_contact_for_a_second_keeps_the_estimate_bounded():
    """1 s of readings with every foot force zero (as a robot lifted off the ground, or lying fallen
    with its feet in the air, reads) and an accelerometer 0.3 m/s² off horizontally and 0.2 m/s²
    vertically (a tilt error of 0.03 rad leaks that much): the robot stands still in truth. The
    accelerometer alone runs away (v = 0.36 m/s after 1 s, p off by 18 cm); with the no-contact
    zero-velocity pseudo-measurement the velocity stays within 0.15 m/s and the position within 5 cm."""
    sim, _, step = _standing(3, SensorNoise.none())
    start = sim.state()
    readings = [step()]
    for _ in range(200):
        r = step()
        readings.append(dataclasses.replace(r, foot_force=np.zeros(4), accel=r.accel + [0.3, 0.0, 0.2]))
    truth = sim.state()
    guarded = _run(EstimatorConfig(), readings, start)[-1]
    free = _run(EstimatorConfig(odometry=OdometryConfig(no_contact_s=1e9)), readings, start)[-1]
    assert np.linalg.norm(truth.base_lin_vel) < 0.01
    assert np.linalg.norm(free.base_lin_vel) > 0.3                 # the runaway the guard stops
    assert np.linalg.norm(guarded.base_lin_vel - truth.base_lin_vel) < 0.15
    assert np.linalg.norm(guarded.base_pos - truth.base_pos) < 0.05
    assert np.linalg.norm(free.base_pos - truth.base_pos) > 0.1


def test_a_foot_whose_leg_says_it_slid_is_gated():
    """The robot stands still; the front-left leg's encoders report a slide: its thigh turning by
    0.5 rad over 0.25 s and back (the foot moving ~10 cm along the body and back). Ungated, the held
    foot drags the base estimate along; gated, that foot's position fails the chi-square test, the foot
    is re-anchored where its leg puts it and the base stays within 2.5 cm of the truth."""
    sim, _, step = _standing(4, SensorNoise.none())
    start = sim.state()
    readings = [step() for _ in range(40)]
    ramp = np.r_[np.linspace(0.0, 0.5, 50), np.linspace(0.5, 0.0, 50)]
    for k, a in enumerate(ramp):
        r = step()
        q, dq = r.q.copy(), r.dq.copy()
        q[1] += a
        dq[1] += (0.5 / 0.25) * (1 if k < 50 else -1)
        readings.append(dataclasses.replace(r, q=q, dq=dq))
    readings += [step() for _ in range(40)]
    truth = sim.state()
    gated = _run(EstimatorConfig(), readings, start)
    ungated = _run(EstimatorConfig(odometry=OdometryConfig(gate_chi2=1e12)), readings, start)
    err = lambda states: max(np.linalg.norm(s.base_pos - truth.base_pos) for s in states)
    assert err(ungated) > 0.03
    assert err(gated) < 0.025 and err(gated) < 0.7 * err(ungated)


def test_standing_still_learns_the_gyro_bias():
    """Reset with a single reading (as RobotSenses does: the gyro bias starts at zero), then 3 s
    standing still: the bias is learnt on all three axes (within 1e-3 rad/s of the sensor's own),
    where the Mahony integral alone leaves it off by more than 3e-3 rad/s (walking with it, the tilt
    settles at b / k_p = 0.05 rad per 5e-3 rad/s)."""
    sim, sensors, step = _standing(5, SensorNoise(gyro_bias_rps=5e-3))
    start = sim.state()
    readings = [step() for _ in range(600)]
    bias = {}
    for name, tau in (("still", 1.0), ("mahony", 1e9)):
        est = StateEstimator(EstimatorConfig(attitude=AttitudeConfig(still_bias_tau_s=tau)))
        est.reset(readings[0], start.base_pos, float(start.rpy[2]))
        for r in readings[1:]:
            est.update(r)
        bias[name] = np.abs(est.attitude.bias[0] - sensors.gyro_bias).max()
    assert bias["still"] < 1e-3 < 3e-3 < bias["mahony"]
