"""A real Unitree Go2 through its sport-mode service, with safety.

Two links reach the robot's DDS interface, chosen by :attr:`Go2RealConfig.backend` (:data:`BACKENDS`):
``"dds"`` (the default) is the project's own message types and sport client on the ``cyclonedds``
binding (:mod:`quadrupedgpt.robot.go2_dds`, the ``[go2]`` extra); ``"unitree_sdk2py"`` is Unitree's SDK.
Both reach the same ``RealGo2``: one safety implementation whatever the link.

The Go2's onboard controller walks; this class sends it body velocities (``Move(vx, vy, wz)``, as the
paper's real-world navigation did) and whole-body motions (StandUp, Sit, Hello, …), and reads its state
from ``rt/sportmodestate``. It does *not* offer joint torques: the torque-level
:class:`~quadrupedgpt.robot.base.Robot` protocol would need Unitree's low-level mode (sport mode off),
which this project does not drive on hardware.

Safety:
  * velocity commands are clipped to :class:`Go2RealConfig` limits, with a warning;
  * one stop sequence, :meth:`RealGo2.stop`, for every stop: ``StopMove`` (stop walking), wait
    ``stop_walk_s``, ``StandDown`` (lie down gently), wait ``lie_down_s``, then ``Damp`` — or, with
    ``stop_posture="BalanceStand"``, stand and stay standing (no Damp). The waits are timed from the
    sending of each call, not from the state, which may be gone;
  * a watchdog (:meth:`RealGo2.check_watchdog`, run by a thread after :meth:`RealGo2.connect`) runs that
    stop when no fresh state message came for ``state_timeout_s``, or when fresh state keeps coming
    but its rate (over ``rate_window_s``) has stayed below ``min_state_hz`` for ``low_rate_s``; after
    that every command raises :class:`RobotError` until :meth:`RealGo2.clear_fault`;
  * :meth:`RealGo2.stats` reports the stream's rates, message age percentiles and ignored counts;
  * :meth:`RealGo2.close` (and leaving a ``with`` block, including by Ctrl-C) runs the same stop.
    :attr:`RealGo2.fault` says why a run stopped abnormally, :attr:`RealGo2.stop_reason` why the last
    stop happened.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.go2_dds.sport_api import SPORT_STATE_TOPIC
from quadrupedgpt.robot.sport_state import SportState
from quadrupedgpt.robot.state_monitor import StateMonitor, stamp_seconds

if TYPE_CHECKING:
    from typing import Self

log = logging.getLogger(__name__)
MOTIONS = ("StandUp", "StandDown", "Sit", "RiseSit", "Hello", "Stretch", "Damp", "RecoveryStand",
           "BalanceStand", "StopMove")
#: where the stop sequence leaves the robot: lying (then damped) or standing in balance
STOP_POSTURES = ("StandDown", "BalanceStand")


@dataclass(frozen=True)
class Go2RealConfig:
    """Connection and safety settings. ``network_interface``: the PC's Ethernet port wired to the robot
    (e.g. ``eth0``, ``lo`` for ``quadrupedgpt sim-bridge`` on this computer; None lets CycloneDDS
    choose); ``backend``: a key of :data:`BACKENDS`. Velocity limits are deliberately below the Go2's own.
    The stop sequence (:meth:`RealGo2.stop`): ``StopMove``, ``stop_walk_s``, ``stop_posture`` (one of
    :data:`STOP_POSTURES`), ``lie_down_s``, then ``Damp`` when the posture is ``StandDown``. The rate
    check: fresh ``rt/sportmodestate`` messages per second over the last ``rate_window_s``, below
    ``min_state_hz`` (0: off; well below the robot's and the bridge's 200+ Hz) for ``low_rate_s``."""

    network_interface: str | None = None
    domain_id: int = 0
    backend: str = "dds"
    max_vx_mps: float = 0.6
    max_vy_mps: float = 0.3
    max_wz_rps: float = 1.0
    state_timeout_s: float = 0.5
    first_state_timeout_s: float = 3.0
    rpc_timeout_s: float = 10.0
    watchdog_period_s: float = 0.05
    stop_walk_s: float = 1.0
    stop_posture: str = "StandDown"
    lie_down_s: float = 3.0
    min_state_hz: float = 50.0
    low_rate_s: float = 0.5
    rate_window_s: float = 0.25

    def __post_init__(self) -> None:
        if self.stop_posture not in STOP_POSTURES:
            raise ConfigError(f"stop_posture {self.stop_posture!r} is not allowed; allowed: {', '.join(STOP_POSTURES)}")
        for name in ("stop_walk_s", "lie_down_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 30.0):
                raise ConfigError(f"{name} must be within [0, 30] s, got {value}")
        for name in ("low_rate_s", "rate_window_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 < value <= 10.0):
                raise ConfigError(f"{name} must be within (0, 10] s, got {value}")
        if not (math.isfinite(self.min_state_hz) and self.min_state_hz >= 0.0):
            raise ConfigError(f"min_state_hz must be >= 0 Hz (0 turns the rate check off), got {self.min_state_hz}")


class SportClientLike(Protocol):
    """The part of ``unitree_sdk2py.go2.sport.sport_client.SportClient`` used here (each returns a code;
    the whole-body motions of :data:`MOTIONS` and ``Euler`` are looked up by name)."""

    def Move(self, vx: float, vy: float, vyaw: float) -> int: ...
    def Damp(self) -> int: ...
    def StopMove(self) -> int: ...


class RealGo2:
    """A Go2 in sport mode. Build with :meth:`connect`, or directly from a client (tests use a fake)."""

    def __init__(self, client: SportClientLike, config: Go2RealConfig = Go2RealConfig(),
                 clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep):
        self.client, self.config, self.clock, self.sleep = client, config, clock, sleep
        self.t0_s = clock()
        self._lock = threading.Lock()
        self._stop_lock = threading.Lock()
        self._latest: SportState | None = None
        self.monitor = StateMonitor(max_age_s=config.state_timeout_s, rate_window_s=config.rate_window_s)
        self.fault: str | None = None
        self.stop_reason: str | None = None
        self._stopped = False
        self.clip_count = 0
        self._stop_event = threading.Event()
        self._thread: threading.Thread | None = None
        self._subscriber: Any = None

    @classmethod
    def connect(cls, config: Go2RealConfig = Go2RealConfig()) -> RealGo2:
        """Open the configured link (:data:`BACKENDS`) on the configured interface, subscribe to the
        state, wait for the first state message, start the watchdog."""
        if config.backend not in BACKENDS:
            raise RobotError(f"unknown Go2 backend {config.backend!r}; allowed: {', '.join(BACKENDS)}")
        client, subscribe = BACKENDS[config.backend](config)
        robot = cls(client, config)
        robot._subscriber = subscribe(robot.on_state_msg)
        robot.wait_for_state(config.first_state_timeout_s)
        robot.start_watchdog()
        return robot

    # -- state -----------------------------------------------------------------------------------
    def on_state_msg(self, msg: Any) -> None:
        """Subscriber callback (DDS thread): store the newest state unless it is out of order or late
        by its stamp (:class:`~quadrupedgpt.robot.state_monitor.StateMonitor`; ignored and counted)."""
        state = SportState.from_msg(msg, self.clock())
        with self._lock:
            if self.monitor.check(stamp_seconds(msg), state.received_s) is None:
                self._latest = state

    def wait_for_state(self, timeout_s: float, sleep: Callable[[float], None] = time.sleep) -> SportState:
        end = self.clock() + timeout_s
        while self._latest is None:
            if self.clock() > end:
                raise RobotError(f"no message on {SPORT_STATE_TOPIC} within {timeout_s} s: is the robot on, "
                                 "in sport mode, and is network_interface the port wired to it?")
            sleep(0.02)
        return self._latest

    def sport_state(self) -> SportState:
        """The newest state; RobotError when there is none or it is older than ``state_timeout_s``."""
        with self._lock:
            state = self._latest
        if state is None:
            raise RobotError(f"no state received yet on {SPORT_STATE_TOPIC}")
        age = self.clock() - state.received_s
        if age > self.config.state_timeout_s:
            raise RobotError(f"robot state is {age:.2f} s old (limit {self.config.state_timeout_s} s)")
        return state

    def state(self) -> RobotState:
        """The newest state as a :class:`RobotState` (time since this object was made)."""
        return self.sport_state().to_robot_state(self.clock() - self.t0_s)

    def stats(self) -> dict[str, float | int | None]:
        """The state stream so far (:meth:`StateMonitor.stats`): message counts, ``state_hz`` (fresh) and
        ``received_hz`` over the last ``rate_window_s``, ``age_p50_ms``/``p95``/``p99``/``max``."""
        with self._lock:
            return self.monitor.stats(self.clock())

    @property
    def time_s(self) -> float:
        return self.clock() - self.t0_s

    # -- commands --------------------------------------------------------------------------------
    def _ready(self) -> None:
        if self.fault is not None:
            raise RobotError(f"robot stopped for safety: {self.fault}; check it, then call clear_fault()")
        self.sport_state()

    def move(self, command: VelocityCommand | tuple[float, float, float]) -> VelocityCommand:
        """Send a body velocity (m/s, m/s, rad/s), clipped to the limits; returns what was sent."""
        vx, vy, wz = command.as_array() if isinstance(command, VelocityCommand) else command
        if not all(math.isfinite(float(v)) for v in (vx, vy, wz)):
            raise RobotError(f"velocity command must be finite, got {(vx, vy, wz)}")
        try:
            self._ready()
        except RobotError as err:
            if self._trip(f"a move was asked without fresh state ({err})"):
                self.stop(self.fault)
            raise
        c = self.config
        sent = [max(-lim, min(lim, float(v))) for v, lim in ((vx, c.max_vx_mps), (vy, c.max_vy_mps),
                                                              (wz, c.max_wz_rps))]
        if sent != [float(vx), float(vy), float(wz)]:
            self.clip_count += 1
            log.warning("velocity (%.2f, %.2f, %.2f) clipped to (%.2f, %.2f, %.2f) (limits %.2f, %.2f, %.2f)",
                        vx, vy, wz, *sent, c.max_vx_mps, c.max_vy_mps, c.max_wz_rps)
        self._stopped = False
        self._check(self.client.Move(*sent), "Move")
        return VelocityCommand(*sent)

    def motion(self, name: str) -> None:
        """Run one of the sport client's whole-body motions (:data:`MOTIONS`)."""
        if name not in MOTIONS:
            raise RobotError(f"unknown sport motion {name!r}; allowed: {', '.join(MOTIONS)}")
        if name != "Damp":
            self._ready()
        self._stopped = name == "Damp"
        self._check(getattr(self.client, name)(), name)

    def euler(self, roll: float, pitch: float, yaw: float) -> None:
        """Body attitude in balance stand (rad), the sport client's ``Euler``."""
        self._ready()
        self._stopped = False
        self._check(self.client.Euler(float(roll), float(pitch), float(yaw)), "Euler")

    @staticmethod
    def _check(code: Any, what: str) -> None:
        if code not in (0, None):
            raise RobotError(f"sport client {what} returned error code {code}")

    # -- safety ----------------------------------------------------------------------------------
    def stop(self, reason: str) -> None:
        """The one stop sequence: ``StopMove``, wait ``stop_walk_s``, ``stop_posture`` (``StandDown``: lie
        down gently), wait ``lie_down_s``, then ``Damp`` (after ``StandDown`` only). Each wait counts from
        the sending of its call (a call that waits for an answer the robot never sends uses up its wait).
        Runs once until a new command is sent (a second stop, e.g. ``close`` after the watchdog, does
        nothing). Never raises, but a Ctrl-C during the waits damps at once and is raised again."""
        with self._stop_lock:
            if self._stopped:
                log.info("not stopping again for %r: already stopped (%s)", reason, self.stop_reason)
                return
            c = self.config
            log.error("stopping the Go2: %s", reason)
            self.stop_reason = reason
            steps = [("StopMove", c.stop_walk_s), (c.stop_posture, c.lie_down_s)]
            if c.stop_posture == "StandDown":
                steps.append(("Damp", 0.0))
            try:
                for name, wait_s in steps:
                    sent_s = self.clock()
                    self._stop_call(name)
                    while (left := sent_s + wait_s - self.clock()) > 0:
                        self.sleep(min(left, 0.05))
            except KeyboardInterrupt:
                log.error("interrupted during the stop: damping now")
                self._stop_call("Damp")
                raise
            finally:
                self._stopped = True

    def _stop_call(self, name: str) -> None:
        try:
            code = getattr(self.client, name)()
        except Exception as err:  # noqa: BLE001 - the stop must go on even if one call fails
            log.error("stop call %s failed: %s", name, err)
            return
        if code not in (0, None):
            log.error("stop call %s returned error code %s", name, code)

    def _trip(self, fault: str) -> bool:
        """Record ``fault`` unless one is recorded already; True when this call recorded it."""
        with self._lock:
            if self.fault is not None:
                return False
            self.fault = fault
            return True

    def check_watchdog(self) -> bool:
        """Run the stop once when the state has gone stale or its rate has stayed too low; True while
        the robot is healthy."""
        if self.fault is not None:
            return False
        c, now = self.config, self.clock()
        with self._lock:
            state, ignored = self._latest, self.monitor.ignored()
            low_s = self.monitor.low_rate_s(now, c.min_state_hz)
            hz = self.monitor.rate_hz(now)
        age = math.inf if state is None else now - state.received_s
        if age > c.state_timeout_s:
            fault = f"state lost: no fresh {SPORT_STATE_TOPIC} message for {age:.2f} s ({ignored})"
        elif low_s >= c.low_rate_s:
            fault = (f"state rate low: {hz:.1f} Hz of fresh {SPORT_STATE_TOPIC} over the last {c.rate_window_s:g} s, "
                     f"below min_state_hz {c.min_state_hz:g} Hz for {low_s:.2f} s ({ignored})")
        else:
            return True
        if self._trip(fault):
            self.stop(fault)
        return False

    def clear_fault(self) -> None:
        """Allow commands again (a rate that is still low trips again after ``low_rate_s`` more)."""
        with self._lock:
            self.monitor.reset_low_rate()
        self.fault = None

    def start_watchdog(self) -> None:
        def loop() -> None:
            while not self._stop_event.wait(self.config.watchdog_period_s):
                self.check_watchdog()

        self._thread = threading.Thread(target=loop, name="go2-watchdog", daemon=True)
        self._thread.start()

    def close(self, reason: str = "closing the connection") -> None:
        """Stop the watchdog, then run the stop sequence (nothing when the robot is stopped already)."""
        self._stop_event.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)
        self.stop(reason)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: object) -> None:
        """Leaving the block stops the robot; an exception (Ctrl-C included) is recorded as the fault."""
        if exc_type is KeyboardInterrupt:
            self._trip("interrupted (Ctrl-C)")
        elif exc is not None:
            self._trip(f"{exc_type.__name__}: {exc}")
        self.close(self.fault or "closing the connection")


def _dds_link(config: Go2RealConfig) -> tuple[SportClientLike, Callable[[Callable[[Any], None]], Any]]:
    from quadrupedgpt.robot.go2_dds.sport_client import open_sport_link

    return open_sport_link(config.network_interface, config.domain_id, config.rpc_timeout_s)


def _sdk_link(config: Go2RealConfig) -> tuple[SportClientLike, Callable[[Callable[[Any], None]], Any]]:
    from quadrupedgpt.robot.unitree_sdk import open_sdk_link

    return open_sdk_link(config.network_interface, config.domain_id, config.rpc_timeout_s)


#: backend name -> the function that opens its sport client and its state subscription
BACKENDS: dict[str, Callable[[Go2RealConfig], tuple[SportClientLike, Callable[[Callable[[Any], None]], Any]]]] = {
    "dds": _dds_link, "unitree_sdk2py": _sdk_link}
