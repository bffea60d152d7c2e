"""What a controller reads of the simulated Go2: its own senses by default, the simulator's truth only as
a labelled ablation.

Per control step (:meth:`RobotSenses.observe`, after each ``SimGo2.step``):

1. the IMU, joint encoders and foot-force sensors (:class:`~quadrupedgpt.robot.sensors.SimSensors`,
   noise scaled by the episode's ``sensor_noise``) feed the state estimator
   (:class:`~quadrupedgpt.estimation.state.StateEstimator`), whose :class:`RobotState` in the odometry
   frame is what the controller reads (``state="estimated"``), or the simulator's exact state
   (``state="truth"``);
2. the motor drivers' torque echo gives the command link's latency
   (:class:`~quadrupedgpt.estimation.latency.LatencyEstimator`), which the MPC plans for;
3. the feet in contact are height measurements of the elevation map, and at ``depth_hz`` the head's
   depth camera (:class:`~quadrupedgpt.robot.depth_camera.DepthCamera`) is fused into it at the
   *estimated* base pose (:class:`~quadrupedgpt.estimation.elevation_mapper.ElevationMapper`).

The ground the controller stands on (:attr:`RobotSenses.ground_height`): ``"perceived"`` the elevation
map (default), ``"truth"`` the world's own heights (an ablation: legged_gym's height measurements),
``"blind"`` none (the controller's plane through its feet). The odometry frame equals the world frame at
the start pose, which the robot is placed at (:meth:`RobotSenses.start`); after that only sensors move
it, so it drifts from the world frame slowly (see ``docs/locomotion.md``).

On the perceived ground the senses also watch what the map does not know (:meth:`RobotSenses.
speed_limit`, which the MPC applies to its velocity command; :class:`WatchConfig`): where less than
half of a patch 0.2-0.5 m ahead along the commanded velocity has a height (seen, stood on, or the
start area's prior) the robot walks at most at 0.3 m/s, and when the depth camera has delivered no
usable frame (a frame with under 5 % valid pixels, an all-NaN frame, a render that fails) for 0.5 s it
stops: a robot that cannot see never steps onto ground it never saw at full speed. Each such event is
noted once in :attr:`RobotSenses.events`.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from quadrupedgpt.errors import ConfigError, PerceptionError, RobotError
from quadrupedgpt.estimation.elevation_mapper import ElevationMapper, ElevationMapperConfig
from quadrupedgpt.estimation.latency import LatencyEstimator
from quadrupedgpt.estimation.state import EstimatorConfig, StateEstimator
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.command import MotorCommand
from quadrupedgpt.robot.depth_camera import DepthCamera
from quadrupedgpt.robot.sensors import SensorNoise, SimSensors
from quadrupedgpt.robot.sim import SimGo2

HeightFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


class Ground(str, enum.Enum):
    """Where the controller's ground comes from."""

    PERCEIVED = "perceived"
    TRUTH = "truth"
    BLIND = "blind"


class StateSource(str, enum.Enum):
    """Where the controller's base state comes from."""

    ESTIMATED = "estimated"
    TRUTH = "truth"


def parse_mode(enum_cls: type[enum.Enum], value: object, what: str) -> enum.Enum:
    """``value`` as a member of ``enum_cls`` (a member or its name), else a ConfigError naming the
    allowed ones."""
    try:
        return value if isinstance(value, enum_cls) else enum_cls(value)
    except ValueError:
        allowed = ", ".join(m.value for m in enum_cls)
        raise ConfigError(f"{what} must be one of {allowed}; got {value!r}") from None


@dataclass(frozen=True)
class WatchConfig:
    """When the controller slows down or stops for ground the map does not know (m, s, m/s)."""

    ahead_m: tuple[float, ...] = (0.2, 0.3, 0.4, 0.5)      # patch ahead along the commanded velocity
    across_m: tuple[float, ...] = (-0.15, 0.0, 0.15)      # and across it
    min_known: float = 0.5              # share of the patch's points that must have a height
    unknown_speed_mps: float = 0.3      # the speed limit below that share
    depth_timeout_s: float = 0.5        # no usable depth frame for this long: stop
    min_valid_pixels: float = 0.05      # a frame with a smaller share of returns is not usable

    def __post_init__(self) -> None:
        if not (0 <= self.min_known <= 1 and 0 <= self.min_valid_pixels <= 1 and self.unknown_speed_mps >= 0
                and self.depth_timeout_s > 0 and self.ahead_m and self.across_m):
            raise ConfigError("WatchConfig needs min_known and min_valid_pixels in [0, 1], "
                              "unknown_speed_mps >= 0, depth_timeout_s > 0 and a non-empty patch")


@dataclass(frozen=True)
class FallConfig:
    """When the senses take the robot for fallen and when for back on its feet (rad, s).

    Down: the estimated tilt (the body's z axis from vertical) above ``down_tilt_rad`` (the fall
    judges' threshold: a Go2 stepping off a bed pitches past 0.8 rad and walks on), or a skill that
    rights the robot says so (:meth:`RobotSenses.mark_down`: stand_up from a side). While down the
    elevation map takes nothing (a rolling camera and feet pressed on anything would write the ground
    at a pose the odometry no longer knows). Up again: tilt under ``upright_tilt_rad`` with all four
    feet in contact for ``settle_s``; then the odometry restarts at rest there, its height put back on
    the ground the feet last stood on, and the map starts afresh about the feet
    (:meth:`~quadrupedgpt.estimation.state.StateEstimator.reanchor`,
    :meth:`~quadrupedgpt.estimation.elevation_mapper.ElevationMapper.restart`). The horizontal position
    keeps whatever error the roll gave it: nothing a Go2 senses can tell it where it rolled to."""

    down_tilt_rad: float = 1.0
    upright_tilt_rad: float = 0.2
    settle_s: float = 0.3

    def __post_init__(self) -> None:
        if not (0 < self.upright_tilt_rad < self.down_tilt_rad < np.pi and self.settle_s >= 0):
            raise ConfigError("FallConfig needs 0 < upright_tilt_rad < down_tilt_rad < pi and settle_s >= 0")


@dataclass(frozen=True)
class SensingConfig:
    """Which senses the controller gets, and theirs settings."""

    ground: Ground = Ground.PERCEIVED
    state: StateSource = StateSource.ESTIMATED
    noise: SensorNoise = field(default_factory=SensorNoise)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    mapper: ElevationMapperConfig = field(default_factory=ElevationMapperConfig)
    depth_hz: float = 20.0
    # the IMU's onboard attitude (LowState's imu_state.quaternion: a Go2 always sends it), which the
    # estimator takes for roll and pitch (EstimatorConfig.use_imu_quat); False: the estimator's own
    # Mahony filter on gyro and accelerometer alone (an ablation: its tilt error grew 0.45 deg/s with the
    # default gyro bias walking on flat ground, the height estimate 0.6 m in 19 s)
    imu_quat: bool = True
    watch: WatchConfig = field(default_factory=WatchConfig)
    fall: FallConfig = field(default_factory=FallConfig)

    def __post_init__(self) -> None:
        object.__setattr__(self, "ground", parse_mode(Ground, self.ground, "ground"))
        object.__setattr__(self, "state", parse_mode(StateSource, self.state, "state"))
        if not 0 < self.depth_hz <= 200:
            raise ConfigError(f"depth_hz must lie in (0, 200], got {self.depth_hz}")

    def describe(self) -> dict[str, str]:
        return {"ground": self.ground.value, "state": self.state.value}


class RobotSenses:
    """The senses of one simulated Go2 (see the module docstring). ``truth_ground`` is the world's
    heights (needed for ``ground="truth"``); ``seed`` drives the sensor and depth noise;
    ``noise_scale`` multiplies the sensor noise (varied dynamics)."""

    def __init__(self, sim: SimGo2, config: SensingConfig = SensingConfig(),
                 truth_ground: HeightFn | None = None, seed: int = 0, noise_scale: float = 1.0):
        if config.ground is Ground.TRUTH and truth_ground is None:
            raise ConfigError("ground='truth' needs the world's heights (truth_ground)")
        self.sim, self.cfg = sim, config
        rng = np.random.default_rng([seed, 0x53454E])          # "SEN": a stream of its own
        self.sensors = SimSensors(sim, config.noise.scaled(noise_scale), rng, imu_quat=config.imu_quat)
        self.estimator = StateEstimator(config.estimator)
        self.latency = LatencyEstimator(sim.control_dt_s, sim.torque_limits)
        self.mapper: ElevationMapper | None = None
        self.camera: DepthCamera | None = None
        if config.ground is Ground.PERCEIVED:
            self.mapper = ElevationMapper(config.mapper)
            self.camera = DepthCamera(sim.model, config.mapper.camera, rng)
        self._truth_ground = truth_ground
        self._depth_every = max(1, int(round(1.0 / (config.depth_hz * sim.control_dt_s))))
        self._steps = 0
        self.state: RobotState | None = None
        self.events: list[str] = []        # what the senses noticed (once each): see the module docstring
        self._depth_s = -np.inf            # the time of the last usable depth frame
        self._patch = np.array([(a, b) for a in config.watch.ahead_m for b in config.watch.across_m])
        self.down = False                  # fallen by the estimated tilt (FallConfig), until back on its feet
        self.reanchors = 0                 # how often the odometry and the map restarted after a fall
        self._feet_z = 0.0                 # the height the feet last stood at, upright (odometry frame)

    @property
    def ground_height(self) -> HeightFn | None:
        """The ground the controller reads (``MPCController(ground_height=...)``)."""
        if self.cfg.ground is Ground.PERCEIVED:
            return self.mapper.ground
        return self._truth_ground if self.cfg.ground is Ground.TRUTH else None

    @property
    def speed_limit(self) -> Callable[[RobotState, np.ndarray], float] | None:
        """``(state, v_world_xy) -> max speed`` for the controller (``MPCController(speed_limit=...)``);
        None unless the ground is perceived."""
        return self._speed_limit if self.mapper is not None else None

    def _speed_limit(self, state: RobotState, v_world: np.ndarray) -> float:
        w = self.cfg.watch
        if state.time_s - self._depth_s > w.depth_timeout_s:
            self._note(f"depth camera: no usable frame for {w.depth_timeout_s} s: stopping")
            return 0.0
        speed = float(np.hypot(v_world[0], v_world[1]))
        if speed <= w.unknown_speed_mps:
            return np.inf
        d = np.asarray(v_world[:2], dtype=float) / speed
        pts = state.base_pos[:2] + self._patch[:, :1] * d + self._patch[:, 1:] * np.array([-d[1], d[0]])
        if self.mapper.map.known_at(pts[:, 0], pts[:, 1]).mean() < w.min_known:
            self._note(f"ground ahead not yet seen: walking at most {w.unknown_speed_mps} m/s")
            return w.unknown_speed_mps
        return np.inf

    def _note(self, event: str) -> None:
        if event not in self.events:
            self.events.append(event)

    @property
    def latency_s(self) -> float:
        return self.latency.latency_s

    def start(self) -> RobotState:
        """At the start pose the robot was placed at: start the estimator's odometry frame there, the
        map on the standing feet, and fuse a first depth frame."""
        truth = self.sim.state()
        reading = self.sensors.read()
        estimate = self.estimator.reset(reading, base_pos=truth.base_pos, yaw_rad=float(truth.rpy[2]))
        self.state = truth if self.cfg.state is StateSource.TRUTH else estimate
        self._steps = 0
        self.down, self._feet_z = False, float(np.mean(estimate.foot_pos[:, 2]))
        if self.mapper is not None:
            self.mapper.start(self.state.foot_pos, _pose(self.state), self.state.time_s)
            self._depth(reading.q)
        return self.state

    def observe(self, sent: MotorCommand) -> RobotState:
        """After a control step whose command was ``sent``: read the sensors, update the estimate, the
        latency and the map; returns the state the controller reads next."""
        reading = self.sensors.read()
        self.latency.record(sent)
        self.latency.update(reading.q, reading.dq, reading.tau_est)
        estimate = self._watch_fall(self.estimator.update(reading), reading)
        self.state = self.sim.state() if self.cfg.state is StateSource.TRUTH else estimate
        self._steps += 1
        if self.mapper is not None and not self.down:
            s = self.state
            self.mapper.add_feet(s.foot_pos, s.foot_contact, s.time_s, s.foot_vel)
            if self._steps % self._depth_every == 0:
                self._depth(reading.q)
        return self.state

    def mark_down(self, why: str) -> None:
        """Take the robot for fallen from now until it is back on its feet (:class:`FallConfig`)."""
        if not self.down:
            self.down = True
            self._note(f"fallen ({why}): the map stops and the odometry restarts once the robot is on its feet")

    def _watch_fall(self, estimate: RobotState, reading) -> RobotState:
        """Track falls and returns to the feet (:class:`FallConfig`); returns the estimate, re-anchored
        at the moment the robot is back on its feet."""
        f = self.cfg.fall
        tilt = float(np.arccos(np.clip(estimate.base_rot[2, 2], -1.0, 1.0)))
        if not self.down:
            if tilt > f.down_tilt_rad:
                self.mark_down(f"tilted {tilt:.2f} rad")
            elif np.count_nonzero(estimate.foot_contact) >= 2:
                self._feet_z = float(np.median(estimate.foot_pos[estimate.foot_contact, 2]))
            return estimate
        if tilt < f.upright_tilt_rad and np.all(self.estimator.odometry.stance_s >= f.settle_s):
            estimate = self.estimator.reanchor(reading, self._feet_z)
            self.down = False
            self.reanchors += 1
            if self.mapper is not None:
                self.mapper.restart(estimate.foot_pos, _pose(estimate), estimate.time_s)
        return estimate

    def _depth(self, q: np.ndarray) -> None:
        """Render and fuse a depth frame, unless the camera delivers nothing usable (then the map keeps
        what it has and :meth:`speed_limit` stops the robot after ``depth_timeout_s``)."""
        try:
            depth = self.camera.render(self.sim.data)
        except (RobotError, PerceptionError) as exc:
            self._note(f"depth camera failed: {exc}")
            return
        depth = np.asarray(depth, dtype=float) if depth is not None else None
        shape = (self.cfg.mapper.camera.height, self.cfg.mapper.camera.width)
        if depth is None or depth.shape != shape:
            self._note(f"depth camera: frame of shape {None if depth is None else depth.shape}, expected {shape}")
            return
        with np.errstate(invalid="ignore"):
            valid = float(np.mean(np.isfinite(depth) & (depth > 0)))
        if valid < self.cfg.watch.min_valid_pixels:
            self._note(f"depth camera: a frame with {valid:.0%} valid pixels (under "
                       f"{self.cfg.watch.min_valid_pixels:.0%}) was not fused")
            return
        self.mapper.add_depth(np.where(np.isfinite(depth), depth, 0.0), _pose(self.state), self.state.time_s, q=q)
        self._depth_s = self.state.time_s

    def close(self) -> None:
        if self.camera is not None:
            self.camera.close()


def _pose(state: RobotState) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = state.base_rot
    T[:3, 3] = state.base_pos
    return T
