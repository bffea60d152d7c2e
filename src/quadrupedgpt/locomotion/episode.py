"""Evaluation episodes: the Go2 on a terrain, a velocity command, behaviour parameters, four metrics.

An episode is ``control_steps`` control steps at ``control_hz`` (250 at 50 Hz: 5 s), each of
``physics_steps_per_control`` physics steps at which the controller runs. The seed sets the terrain
instance (uneven ground) and a small perturbation of the start (yaw ±0.05 rad, position ±2 cm).
A fall ends the episode: base below ``fall_height_m`` above the ground, tilt beyond ``fall_tilt_rad``,
or the base touching the ground. Metrics are percent of the maximum episodic reward (a step after a
fall earns nothing).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.locomotion.controller import Controller, VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController, MPCControllerConfig
from quadrupedgpt.locomotion.rewards import METRICS, step_metrics
from quadrupedgpt.robot.go2 import HIP_OFFSETS, LEG_SIDE, standing_pose
from quadrupedgpt.robot.sim import SimGo2, build_model
from quadrupedgpt.terrain import Terrain, get_terrain


@dataclass(frozen=True)
class EpisodeConfig:
    control_steps: int = 250
    control_hz: float = 50.0
    command: VelocityCommand = field(default_factory=lambda: VelocityCommand(vx=1.0))
    fall_height_m: float = 0.10
    fall_tilt_rad: float = 1.0
    stop_at_edge: bool = False
    # after the metric window, keep walking up to this many control steps more (or until the tile
    # edge) to record whether and when the robot crosses to the edge; metrics use the window only
    crossing_steps: int = 0
    # the controller reads the terrain's heights (an elevation map) rather than walking blind
    perceptive: bool = True
    # the default MPC controller's settings (None: MPCControllerConfig()); ignored with a factory
    controller: MPCControllerConfig | None = None


@dataclass
class EpisodeResult:
    terrain: str
    params: dict
    seed: int
    steps: int
    fell: bool
    fall_reason: str | None
    distance_m: float
    crossed_edge: bool
    metrics: dict[str, float]          # percent of maximum
    per_step: np.ndarray               # (steps, 4) r_vxy, r_wz, r_cf, r_cv
    sim_time_s: float
    edge_time_s: float | None = None   # when the base first passed the tile edge (None: never)

    def summary(self) -> dict:
        return {"terrain": self.terrain, "seed": self.seed, "params": self.params, "steps": self.steps,
                "fell": self.fell, "fall_reason": self.fall_reason, "distance_m": round(self.distance_m, 3),
                "crossed_edge": self.crossed_edge, "edge_time_s": self.edge_time_s,
                **{k: round(v, 2) for k, v in self.metrics.items()}}


def make_sim(terrain: Terrain, seed: int, params: BehaviorParams) -> SimGo2:
    """The Go2 standing on the terrain's start platform, perturbed by ``seed``."""
    rng = np.random.default_rng(seed)
    dx, dy = rng.uniform(-0.02, 0.02, 2)
    yaw = float(rng.uniform(-0.05, 0.05))
    h = float(np.clip(params.body_height_m, 0.2, 0.34))
    # each foot on the ground under it; the base h above the mean of those heights
    c, s = np.cos(yaw), np.sin(yaw)
    feet = np.column_stack([HIP_OFFSETS[:, 0], LEG_SIDE * params.stance_width_m / 2])
    fx = dx + feet[:, 0] * c - feet[:, 1] * s
    fy = dy + feet[:, 0] * s + feet[:, 1] * c
    ground = np.asarray(terrain.height_at(fx, fy), dtype=float)
    base_ground = float(ground.mean())
    drop = np.clip(base_ground - ground, -0.08, 0.08)
    sim = SimGo2(build_model(terrain), start_pos=(dx, dy, base_ground))
    sim.reset(q=standing_pose(h, params.stance_width_m, drop), base_height_m=h + 0.005, yaw_rad=yaw)
    return sim


def run_episode(terrain: Terrain | str, params: BehaviorParams, seed: int = 0,
                config: EpisodeConfig = EpisodeConfig(),
                controller_factory: Callable[..., Controller] | None = None,
                on_control_step: Callable[[SimGo2], None] | None = None) -> EpisodeResult:
    """Run one episode and return its metrics; never raises on a fall."""
    if isinstance(terrain, str):
        terrain = get_terrain(terrain, seed=seed)
    sim = make_sim(terrain, seed, params)
    if controller_factory is None:
        ctrl = MPCController(config.controller or MPCControllerConfig(),
                             ground_height=terrain.height_at if config.perceptive else None)
    else:
        ctrl = controller_factory()
    state = sim.state()
    ctrl.reset(state, params)
    substeps = max(1, int(round(1.0 / (config.control_hz * sim.control_dt_s))))
    cmd = config.command
    cmd_arr = cmd.as_array()
    start_x = state.base_pos[0]
    per_step = np.zeros((config.control_steps, len(METRICS)))
    fell, reason, steps, at_edge, edge_time = False, None, 0, False, None
    for k in range(config.control_steps + config.crossing_steps):
        for _ in range(substeps):
            state = sim.state()
            sim.apply_torques(ctrl.compute(state, cmd, params))
            sim.step()
        state = sim.state()
        in_window = k < config.control_steps
        if in_window:
            m = step_metrics(state.base_lin_vel_body[:2], float(state.base_ang_vel[2]), cmd_arr,
                             ctrl.desired_contact(), state.foot_force, state.foot_vel)
            per_step[k] = m.as_tuple()
            steps = k + 1
        if on_control_step is not None:
            on_control_step(sim)
        reason = _fall_reason(sim, state, terrain, config)
        if reason is not None:
            fell = True
            if in_window:
                per_step[k] = 0.0
            break
        if edge_time is None and state.base_pos[0] - start_x >= terrain.edge_distance_m:
            edge_time = sim.time_s
            if config.stop_at_edge and in_window:
                at_edge = True
                break
        if not in_window and edge_time is not None:
            break
    distance = float(state.base_pos[0] - start_x)
    denom = steps if at_edge else config.control_steps
    metrics = {name: float(per_step[:, i].sum() / denom * 100) for i, name in enumerate(METRICS)}
    crossed = edge_time is not None
    return EpisodeResult(terrain.name or type(terrain).__name__, params.to_dict(), seed, steps, fell, reason,
                         distance, crossed, metrics, per_step[:steps], sim.time_s, edge_time)


def _fall_reason(sim: SimGo2, state, terrain: Terrain, config: EpisodeConfig) -> str | None:
    if not np.all(np.isfinite(state.base_pos)):
        return "simulation diverged"
    ground = float(terrain.height_at(state.base_pos[0], state.base_pos[1]))
    if state.base_pos[2] - ground < config.fall_height_m:
        return f"base {state.base_pos[2] - ground:.2f} m above the ground (< {config.fall_height_m})"
    up = state.base_rot[2, 2]
    if np.arccos(np.clip(up, -1, 1)) > config.fall_tilt_rad:
        return f"tilt beyond {config.fall_tilt_rad} rad"
    if sim.body_contact():
        return "base touched the ground"
    return None
