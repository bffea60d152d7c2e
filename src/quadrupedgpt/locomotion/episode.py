"""Evaluation episodes: the Go2 on a terrain, a velocity command, behaviour parameters, four metrics.

An episode is ``control_steps`` control steps at ``control_hz`` (250 at 50 Hz: 5 s), each of
``physics_steps_per_control`` physics steps at which the controller runs. The seed sets the terrain
draw (a benchmark terrain's jittered treads, risers or slope, or the uneven ground) and the start pose
(position within ±0.1 m, heading within ±0.3 rad). The robot first trots in place for ``PREROLL_S``
(outside the metric window) while its senses measure the command link's latency; the episode's
distance, times and metrics count from the command. With varied dynamics the MPC plans with the
range's lowest foot friction (:func:`planning_config`).
A fall ends the episode: base below ``fall_height_m`` above the ground, tilt beyond ``fall_tilt_rad``,
or the base touching the ground. So does a simulation that can no longer be trusted
(:func:`~quadrupedgpt.robot.health.unstable_reason`: a MuJoCo warning, a non-finite state, sensor
reading or torque), reported as ``unstable`` and never as a fall or a success. Metrics are percent of
the maximum episodic reward (a step after a fall or an unstable end earns nothing).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.estimation.senses import HeightFn, RobotSenses, SensingConfig
from quadrupedgpt.locomotion.controller import Controller, VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController, MPCControllerConfig
from quadrupedgpt.locomotion.rewards import METRICS, step_metrics
from quadrupedgpt.robot.dynamics import Dynamics, DynamicsRanges
from quadrupedgpt.robot.health import unstable_reason
from quadrupedgpt.robot.placement import place_standing
from quadrupedgpt.robot.sim import CONTROL_DT_S, SimGo2, build_model
from quadrupedgpt.terrain import Terrain, get_terrain

DYNAMICS_STREAM = 0x44594E  # the dynamics draw's stream (beside the start pose's), "DYN"
# trotting in place before the command, long enough for the latency estimate (live after 0.2 s):
# walking off at once on the estimator's 0 ms prior against a 20 ms link fell within 0.6 s on downhill
# slope seeds 0-2. Starting the gait at a standstill also walks uneven ground better (expert, nominal,
# seeds 0-9: r_vxy 80.5 with 1 fall, against 63.8 with 2 setting off at once)
PREROLL_S = 0.4
# with varied dynamics the MPC plans with the lowest foot friction of the range (no more than its own
# mu), and a foot on ground steeper than that allows with tan(slope) + this margin (MPCConfig)
SLOPE_MU_MARGIN = 0.2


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
    # what the controller senses: the ground (perceived elevation map, the terrain's truth, or blind) and
    # the base state (estimated from the IMU, encoders and feet, or the simulator's truth)
    sensing: SensingConfig = field(default_factory=SensingConfig)
    # the robot model: "own" (robot/assets/go2.xml) or "menagerie" (the official one, MENAGERIE_ROOT)
    model: str = "own"
    # the default MPC controller's settings (None: MPCControllerConfig()); ignored with a factory
    controller: MPCControllerConfig | None = None
    # the seed's start pose: position within +-start_offset_m of the start platform's centre, heading
    # within +-start_yaw_rad of +x
    start_offset_m: float = 0.1
    start_yaw_rad: float = 0.3
    # varied dynamics: drawn per episode from these ranges (the seed's own stream), or None: nominal
    randomize: DynamicsRanges | None = None
    # before the command the robot trots in place this long (s), outside the metric window: its gait
    # starts at a standstill and its senses measure the command link's latency before it walks
    preroll_s: float = PREROLL_S

    def __post_init__(self) -> None:
        if isinstance(self.preroll_s, bool) or not isinstance(self.preroll_s, (int, float)) \
                or not 0.0 <= self.preroll_s <= 5.0:
            raise ConfigError(f"preroll_s must be a number in [0, 5] s, got {self.preroll_s!r}")

    @property
    def preroll_steps(self) -> int:
        """Control steps of trotting in place before the command."""
        return round(self.preroll_s * self.control_hz)

    def conditions(self) -> dict:
        """What this episode's robot could sense and was: ground, state, model, randomize."""
        return {**self.sensing.describe(), "model": self.model, "randomize": self.randomize is not None}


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
    conditions: dict = field(default_factory=dict)    # EpisodeConfig.conditions()
    dynamics: dict = field(default_factory=dict)      # the drawn Dynamics
    unstable: str | None = None        # why the simulation stopped being trustworthy (None: it never did)
    events: list[str] = field(default_factory=list)   # what the senses noticed (RobotSenses.events)

    @property
    def ending(self) -> str:
        """``unstable``, ``fell`` or ``completed``."""
        return "unstable" if self.unstable else "fell" if self.fell else "completed"

    def summary(self) -> dict:
        return {"terrain": self.terrain, "seed": self.seed, "params": self.params, "steps": self.steps,
                "ending": self.ending, "unstable": self.unstable,
                "fell": self.fell, "fall_reason": self.fall_reason, "distance_m": round(self.distance_m, 3),
                "crossed_edge": self.crossed_edge, "edge_time_s": self.edge_time_s,
                **{k: round(v, 2) for k, v in self.metrics.items()},
                "conditions": self.conditions, "dynamics": self.dynamics, "events": self.events}


def episode_dynamics(seed: int, ranges: DynamicsRanges | None) -> Dynamics:
    """The varied dynamics of episode ``seed`` (nominal without ``ranges``), from a stream of its own."""
    return Dynamics() if ranges is None else ranges.draw(np.random.default_rng([seed, DYNAMICS_STREAM]))


def planning_config(config: MPCControllerConfig, ranges: DynamicsRanges | None) -> MPCControllerConfig:
    """The controller ``config`` as a robot deployed over the dynamics ``ranges`` runs it: its MPC
    plans with no more friction than the lowest foot friction of the range, and a foot on ground
    steeper than that allows with what the slope needs plus ``SLOPE_MU_MARGIN``. Nominal (``ranges``
    None): ``config`` unchanged. Over issue 14's range (seeds 0-9 of the six benchmark terrains) this
    took the falls from 10 to 5; a flat mu of 0.4 fell on downhill slopes, which need about 0.4."""
    if ranges is None:
        return config
    mpc = config.mpc
    margin = SLOPE_MU_MARGIN if mpc.mu_slope_margin is None else mpc.mu_slope_margin
    return replace(config, mpc=replace(mpc, mu=min(mpc.mu, ranges.foot_friction[0]), mu_slope_margin=margin))


def make_sim(terrain: Terrain, seed: int, params: BehaviorParams, offset_m: float = 0.1,
             yaw_rad: float = 0.3, dynamics: Dynamics = Dynamics(), source: str = "own") -> SimGo2:
    """The Go2 (model ``source``) standing on the terrain's start platform, moved by ``seed`` within
    ``offset_m`` and turned within ``yaw_rad``, with ``dynamics``."""
    rng = np.random.default_rng(seed)
    dx, dy = rng.uniform(-offset_m, offset_m, 2)
    yaw = float(rng.uniform(-yaw_rad, yaw_rad))
    h = float(np.clip(params.body_height_m, 0.2, 0.34))
    model = build_model(terrain, source=source, dynamics=None if dynamics.nominal else dynamics)
    sim = SimGo2(model, latency_steps=dynamics.latency_steps(CONTROL_DT_S))
    place_standing(sim, float(dx), float(dy), yaw, h, params.stance_width_m, ground=terrain.height_at)
    return sim


def run_episode(terrain: Terrain | str, params: BehaviorParams, seed: int = 0,
                config: EpisodeConfig = EpisodeConfig(),
                controller_factory: Callable[[HeightFn | None], Controller] | None = None,
                on_control_step: Callable[[SimGo2], None] | None = None,
                on_senses: Callable[[RobotSenses], None] | None = None) -> EpisodeResult:
    """Run one episode and return its metrics; never raises on a fall or an unstable simulation.
    ``controller_factory(ground)`` builds another controller on the sensed ground (a height function,
    or None when blind); ``on_control_step(sim)`` runs after each control step; ``on_senses(senses)``
    once, with the episode's :class:`RobotSenses` before it starts (benchmarks that watch the map)."""
    if isinstance(terrain, str):
        terrain = get_terrain(terrain, seed=seed)
    dynamics = episode_dynamics(seed, config.randomize)
    sim = make_sim(terrain, seed, params, config.start_offset_m, config.start_yaw_rad, dynamics, config.model)
    senses = RobotSenses(sim, config.sensing, truth_ground=terrain.height_at, seed=seed,
                         noise_scale=dynamics.sensor_noise)
    try:
        if controller_factory is None:
            ctrl = MPCController(planning_config(config.controller or MPCControllerConfig(), config.randomize),
                                 ground_height=senses.ground_height,
                                 joint_damping=sim.joint_damping, speed_limit=senses.speed_limit)
        else:
            ctrl = controller_factory(senses.ground_height)
        if on_senses is not None:
            on_senses(senses)
        sensed = senses.start()
        ctrl.reset(sensed, params)
        result = _walk(sim, senses, ctrl, terrain, params, seed, config, dynamics, on_control_step)
        result.events = list(senses.events)
        return result
    finally:
        senses.close()


def _control_step(sim: SimGo2, senses: RobotSenses, ctrl: Controller, cmd: VelocityCommand,
                  params: BehaviorParams, sensed, substeps: int):
    """One control step (``substeps`` controller periods); returns the sensed state and why the
    simulation stopped being trustworthy (None: it did not)."""
    for _ in range(substeps):
        unstable = unstable_reason(sim.data, sensed)     # a controller fed NaN may never return
        if unstable is not None:
            return sensed, unstable
        try:
            out = ctrl.compute(sensed, cmd, params)
            sim.apply_command(out)
            sim.step()
            sensed = senses.observe(out)
        except RobotError as exc:             # a motor command or a sensor reading not finite
            return sensed, str(exc)
        if hasattr(ctrl, "latency_s"):
            ctrl.latency_s = senses.latency_s
    return sensed, unstable_reason(sim.data)


def _walk(sim: SimGo2, senses: RobotSenses, ctrl: Controller, terrain: Terrain, params: BehaviorParams,
          seed: int, config: EpisodeConfig, dynamics: Dynamics,
          on_control_step: Callable[[SimGo2], None] | None) -> EpisodeResult:
    substeps = max(1, int(round(1.0 / (config.control_hz * sim.control_dt_s))))
    cmd = config.command
    cmd_arr = cmd.as_array()
    sensed = senses.state
    per_step = np.zeros((config.control_steps, len(METRICS)))
    fell, reason, steps, at_edge, edge_time, unstable = False, None, 0, False, None, None
    standing = VelocityCommand()
    for _ in range(config.preroll_steps):          # trot in place: the senses measure the link
        sensed, unstable = _control_step(sim, senses, ctrl, standing, params, sensed, substeps)
        if unstable is not None:
            break
        if on_control_step is not None:
            on_control_step(sim)
        reason = _fall_reason(sim, sim.state(), terrain, config)
        if reason is not None:
            fell = True
            break
    state = sim.state()                      # the truth: the judge's
    start_x = state.base_pos[0]
    good = state                       # the last state read from a trustworthy simulation
    t0 = sim.time_s
    walk_steps = 0 if fell or unstable else config.control_steps + config.crossing_steps
    for k in range(walk_steps):
        sensed, unstable = _control_step(sim, senses, ctrl, cmd, params, sensed, substeps)
        if unstable is not None:
            if k < config.control_steps:
                per_step[k:] = 0.0
                steps = k + 1
            break
        state = good = sim.state()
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
            edge_time = sim.time_s - t0
            if config.stop_at_edge and in_window:
                at_edge = True
                break
        if not in_window and edge_time is not None:
            break
    distance = float(good.base_pos[0] - start_x)
    denom = steps if at_edge else config.control_steps
    metrics = {name: float(per_step[:, i].sum() / denom * 100) for i, name in enumerate(METRICS)}
    crossed = edge_time is not None
    return EpisodeResult(terrain.name or type(terrain).__name__, params.to_dict(), seed, steps, fell, reason,
                         distance, crossed, metrics, per_step[:steps], sim.time_s - t0, edge_time,
                         config.conditions(), dynamics.to_dict(), unstable)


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
