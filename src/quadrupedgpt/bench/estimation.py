"""The state estimator on walks: open-loop drift and closed-loop walking on the estimate.

:func:`walk` runs the episode loop of :func:`~quadrupedgpt.locomotion.episode.run_episode` (same start,
metrics from the true state, same fall rule) with simulated sensors and a
:class:`~quadrupedgpt.estimation.state.StateEstimator` updated every physics step. ``state="truth"``:
the controller reads the simulator (the estimator runs alongside, open loop); ``state="estimate"``:
the controller reads the estimate (closed loop; its elevation map is still the terrain's).
With ``settle_steps`` the robot first stands still on a stiff joint PD (the encoders only) for that
many physics steps, and the readings of their second half calibrate the estimator (gyro bias, roll,
pitch); 200 steps (1 s) let the drop onto the feet die down (a yaw creep of ~4e-4 rad/s remains).

    python -m quadrupedgpt.bench.estimation drift      # 60 s walks, the estimator open loop
    python -m quadrupedgpt.bench.estimation closed     # 250 control steps, truth against estimate
    python -m quadrupedgpt.bench.estimation cost       # median time of one update
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.estimation.evaluate import DriftReport, compare
from quadrupedgpt.estimation.state import EstimatorConfig, StateEstimator
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.episode import EpisodeConfig, _fall_reason, make_sim
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.locomotion.presets import expert_params
from quadrupedgpt.locomotion.rewards import METRICS, step_metrics
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.sensors import SensorNoise, SimSensors
from quadrupedgpt.terrain import get_terrain

Schedule = Callable[[float], VelocityCommand]


def constant(vx: float = 1.0, vy: float = 0.0, wz: float = 0.0) -> Schedule:
    cmd = VelocityCommand(vx, vy, wz)
    return lambda t: cmd


def loops(vx: float = 0.5, wz: float = 0.5, straight_s: float = 2.0) -> Schedule:
    """Out and round: straight for ``straight_s``, then circles of radius vx / wz (left turns), so a
    long walk stays on an 8 m tile (up the pyramid and back down on slopes and stairs)."""
    straight, turning = VelocityCommand(vx), VelocityCommand(vx, 0.0, wz)
    return lambda t: straight if t < straight_s else turning


@dataclass(frozen=True)
class WalkConfig:
    terrain: str = "flat"
    seed: int = 0
    control_steps: int = 250
    state: str = "truth"                 # what the controller reads: truth | estimate
    noise: SensorNoise = field(default_factory=SensorNoise)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    settle_steps: int = 0
    imu_quat: bool = True                # the IMU's onboard attitude, as RobotSenses reads it
    sensor_seed: int = 0
    keep_pairs: bool = False             # keep every physics step's (reading, true state)


@dataclass
class WalkResult:
    fell: bool
    fall_reason: str | None
    steps: int
    metrics: dict[str, float]
    drift: DriftReport
    estimates: list[RobotState]
    truths: list[RobotState]
    update_s: np.ndarray                 # wall time of each estimator update
    step_s: np.ndarray                   # wall time of each mj_step, for scale
    pairs: list = field(default_factory=list)


def walk(cfg: WalkConfig, schedule: Schedule | None = None) -> WalkResult:
    """One walk (see the module docstring); ``schedule``: the command at each time (default 1 m/s)."""
    schedule = schedule or constant()
    terrain = get_terrain(cfg.terrain, seed=cfg.seed)
    params = expert_params(cfg.terrain)
    sim = make_sim(terrain, cfg.seed, params)
    sensors = SimSensors(sim, cfg.noise, np.random.default_rng(cfg.sensor_seed), imu_quat=cfg.imu_quat)
    est = StateEstimator(cfg.estimator)
    readings = [sensors.read()]
    hold = sim.state().q
    for _ in range(cfg.settle_steps):               # stand still on a stiff joint PD, encoders only
        r = readings[-1]
        sim.apply_torques(300.0 * (hold - r.q) - 8.0 * r.dq)
        sim.step()
        readings.append(sensors.read())
    truth = sim.state()
    # calibrate on the second half of the stand, after the drop onto the feet has died down
    estimate = est.reset(readings[len(readings) // 2:], truth.base_pos, float(truth.rpy[2]))
    pairs = [(r, truth) for r in readings[-1:]] if cfg.keep_pairs else []
    ctrl = MPCController(ground_height=terrain.height_at)
    use_est = {"truth": False, "estimate": True}[cfg.state]
    ctrl.reset(estimate if use_est else truth, params)
    substeps = round(1.0 / (EpisodeConfig().control_hz * sim.control_dt_s))
    per_step = np.zeros((cfg.control_steps, len(METRICS)))
    estimates, truths, cost, step_cost = [], [], [], []
    fell, reason, steps = False, None, 0
    t0 = sim.time_s
    for k in range(cfg.control_steps):
        cmd = schedule(sim.time_s - t0)
        for _ in range(substeps):
            sim.apply_command(ctrl.compute(estimate if use_est else truth, cmd, params))
            tic = time.perf_counter()
            sim.step()
            step_cost.append(time.perf_counter() - tic)
            reading = sensors.read()
            truth = sim.state()
            tic = time.perf_counter()
            estimate = est.update(reading)
            cost.append(time.perf_counter() - tic)
            if cfg.keep_pairs:
                pairs.append((reading, truth))
        estimates.append(estimate)
        truths.append(truth)
        m = step_metrics(truth.base_lin_vel_body[:2], float(truth.base_ang_vel[2]), cmd.as_array(),
                         ctrl.desired_contact(), truth.foot_force, truth.foot_vel)
        per_step[k] = m.as_tuple()
        steps = k + 1
        reason = _fall_reason(sim, truth, terrain, EpisodeConfig())
        if reason is not None:
            fell, per_step[k] = True, 0.0
            break
    metrics = {name: float(per_step[:, i].sum() / cfg.control_steps * 100) for i, name in enumerate(METRICS)}
    return WalkResult(fell, reason, steps, metrics, compare(estimates, truths), estimates, truths,
                      np.array(cost), np.array(step_cost), pairs)


def _drift(args: argparse.Namespace) -> None:
    noise = SensorNoise.none() if args.no_noise else SensorNoise()
    for terrain in args.terrains.split(","):
        schedule = constant() if terrain == "flat" else loops()
        res = walk(WalkConfig(terrain, args.seed, args.steps, "truth", noise, settle_steps=args.settle), schedule)
        print(terrain, "fell" if res.fell else "ok", res.steps, res.drift.summary(),
              f"update median {np.median(res.update_s) * 1e3:.3f} ms")


def _closed(args: argparse.Namespace) -> None:
    noise = SensorNoise.none() if args.no_noise else SensorNoise()
    for terrain in args.terrains.split(","):
        for state in ("truth", "estimate"):
            rows = [walk(WalkConfig(terrain, s, args.steps, state, noise, settle_steps=args.settle))
                    for s in range(args.seed, args.seed + args.seeds)]
            r = [x.metrics["r_vxy"] for x in rows]
            print(f"{terrain:14s} {state:8s} r_vxy {np.mean(r):5.1f} ({' '.join(f'{v:.1f}' for v in r)}) "
                  f"falls {sum(x.fell for x in rows)}/{len(rows)}")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m quadrupedgpt.bench.estimation")
    p.add_argument("what", choices=("drift", "closed", "cost"))
    p.add_argument("--terrains", default="flat,uphill_slope,upward_stairs,uneven_ground")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--steps", type=int, default=None, help="control steps (drift 3000, closed 250)")
    p.add_argument("--settle", type=int, default=0, help="physics steps standing still first")
    p.add_argument("--no-noise", action="store_true")
    args = p.parse_args(argv)
    if args.what == "cost":
        res = walk(WalkConfig("flat", args.seed, args.steps or 500))
        med, step = np.median(res.update_s), np.median(res.step_s)
        print(f"update: median {med * 1e3:.3f} ms over {res.update_s.size} updates "
              f"({med / step:.1f} x the median mj_step of the same run, {step * 1e3:.3f} ms)")
        return
    if args.steps is None:
        args.steps = 3000 if args.what == "drift" else 250
    (_drift if args.what == "drift" else _closed)(args)


if __name__ == "__main__":
    main()
