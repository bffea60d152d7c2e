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
  * a watchdog (:meth:`RealGo2.check_watchdog`, run by a thread after :meth:`RealGo2.connect`) stops the
    robot — ``Move(0, 0, 0)`` then ``Damp()`` — when no state message came for ``state_timeout_s``; after
    that every command raises :class:`RobotError` until :meth:`RealGo2.clear_fault`;
  * :meth:`RealGo2.close` (and leaving a ``with`` block, including by Ctrl-C) stops and damps the robot.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from quadrupedgpt.errors import RobotError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.robot.base import RobotState
from quadrupedgpt.robot.go2_dds.sport_api import SPORT_STATE_TOPIC
from quadrupedgpt.robot.sport_state import SportState

if TYPE_CHECKING:
    from typing import Self

log = logging.getLogger(__name__)
MOTIONS = ("StandUp", "StandDown", "Sit", "RiseSit", "Hello", "Stretch", "Damp", "RecoveryStand",
           "BalanceStand", "StopMove")


@dataclass(frozen=True)
class Go2RealConfig:
    """Connection and safety settings. ``network_interface``: the PC's Ethernet port wired to the robot
    (e.g. ``eth0``, ``lo`` for ``quadrupedgpt sim-bridge`` on this computer; None lets CycloneDDS
    choose); ``backend``: a key of :data:`BACKENDS`. Velocity limits are deliberately below the Go2's own."""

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


class SportClientLike(Protocol):
    """The part of ``unitree_sdk2py.go2.sport.sport_client.SportClient`` used here (each returns a code;
    the whole-body motions of :data:`MOTIONS` and ``Euler`` are looked up by name)."""

    def Move(self, vx: float, vy: float, vyaw: float) -> int: ...
    def Damp(self) -> int: ...
    def StopMove(self) -> int: ...


class RealGo2:
    """A Go2 in sport mode. Build with :meth:`connect`, or directly from a client (tests use a fake)."""

    def __init__(self, client: SportClientLike, config: Go2RealConfig = Go2RealConfig(),
                 clock: Callable[[], float] = time.monotonic):
        self.client, self.config, self.clock = client, config, clock
        self.t0_s = clock()
        self._lock = threading.Lock()
        self._latest: SportState | None = None
        self.fault: str | None = None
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
        """Subscriber callback (DDS thread): store the newest state."""
        state = SportState.from_msg(msg, self.clock())
        with self._lock:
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
        except RobotError:
            self.stop("a move was asked without fresh state")
            raise
        c = self.config
        sent = [max(-lim, min(lim, float(v))) for v, lim in ((vx, c.max_vx_mps), (vy, c.max_vy_mps),
                                                              (wz, c.max_wz_rps))]
        if sent != [float(vx), float(vy), float(wz)]:
            self.clip_count += 1
            log.warning("velocity (%.2f, %.2f, %.2f) clipped to (%.2f, %.2f, %.2f) (limits %.2f, %.2f, %.2f)",
                        vx, vy, wz, *sent, c.max_vx_mps, c.max_vy_mps, c.max_wz_rps)
        self._check(self.client.Move(*sent), "Move")
        return VelocityCommand(*sent)

    def motion(self, name: str) -> None:
        """Run one of the sport client's whole-body motions (:data:`MOTIONS`)."""
        if name not in MOTIONS:
            raise RobotError(f"unknown sport motion {name!r}; allowed: {', '.join(MOTIONS)}")
        if name != "Damp":
            self._ready()
        self._check(getattr(self.client, name)(), name)

    def euler(self, roll: float, pitch: float, yaw: float) -> None:
        """Body attitude in balance stand (rad), the sport client's ``Euler``."""
        self._ready()
        self._check(self.client.Euler(float(roll), float(pitch), float(yaw)), "Euler")

    @staticmethod
    def _check(code: Any, what: str) -> None:
        if code not in (0, None):
            raise RobotError(f"sport client {what} returned error code {code}")

    # -- safety ----------------------------------------------------------------------------------
    def stop(self, reason: str) -> None:
        """Zero velocity, then Damp (the motors go soft: the robot lies down). Never raises."""
        log.error("stopping the Go2: %s", reason)
        for call in (lambda: self.client.Move(0.0, 0.0, 0.0), self.client.Damp):
            try:
                call()
            except Exception as err:  # noqa: BLE001 - the stop must go on even if one call fails
                log.error("stop call failed: %s", err)

    def check_watchdog(self) -> bool:
        """Stop and damp once when the state has gone stale; True while the robot is healthy."""
        if self.fault is not None:
            return False
        with self._lock:
            state = self._latest
        age = math.inf if state is None else self.clock() - state.received_s
        if age > self.config.state_timeout_s:
            self.fault = f"state lost: no {SPORT_STATE_TOPIC} message for {age:.2f} s"
            self.stop(self.fault)
            return False
        return True

    def clear_fault(self) -> None:
        self.fault = None

    def start_watchdog(self) -> None:
        def loop() -> None:
            while not self._stop_event.wait(self.config.watchdog_period_s):
                self.check_watchdog()

        self._thread = threading.Thread(target=loop, name="go2-watchdog", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the watchdog, zero the velocity and damp the motors."""
        self._stop_event.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        self.stop("closing the connection")

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _dds_link(config: Go2RealConfig) -> tuple[SportClientLike, Callable[[Callable[[Any], None]], Any]]:
    from quadrupedgpt.robot.go2_dds.sport_client import open_sport_link

    return open_sport_link(config.network_interface, config.domain_id, config.rpc_timeout_s)


def _sdk_link(config: Go2RealConfig) -> tuple[SportClientLike, Callable[[Callable[[Any], None]], Any]]:
    from quadrupedgpt.robot.unitree_sdk import open_sdk_link

    return open_sdk_link(config.network_interface, config.domain_id, config.rpc_timeout_s)


#: backend name -> the function that opens its sport client and its state subscription
BACKENDS: dict[str, Callable[[Go2RealConfig], tuple[SportClientLike, Callable[[Callable[[Any], None]], Any]]]] = {
    "dds": _dds_link, "unitree_sdk2py": _sdk_link}
