"""The simulated Go2 serving the robot's DDS topics in real time.

One thread does everything, paced by the wall clock. The body runs on a
:class:`~quadrupedgpt.skills.sim_runner.SimSkillRunner` whose per-step callback (every 5 ms control
step, two 2.5 ms physics steps) is the bridge's heartbeat: it publishes ``rt/sportmodestate``, sleeps
until the wall clock has caught up with the simulation while publishing ``rt/lowstate`` every 2 ms
(500 Hz; the state inside one control step repeats, only ``tick`` and the CRC change), then polls
``rt/api/sport/request`` and ``rt/lowcmd``. A request answers at once (code 0, or the robot's error
codes: 3203 api not implemented, 3204 bad parameter; nothing for ``noreply`` requests such as ``Move``)
and, when it asks for another activity, interrupts the current one (:class:`Preempted`).

Activities: a motion (:mod:`.motions`) then holding its end; walking (``Move``: the MPC at the
commanded velocity, zero velocity when no ``Move`` came for ``move_timeout_s``, standing up first
when not standing); damping; low-level (``rt/lowcmd``: the newest valid command drives the motors
until the next; a command whose CRC does not match is dropped and counted). A fall while walking
damps the motors. When the simulation lags the wall clock by more than ``max_lag_s`` the bridge lets
simulated time slip (counted as an overrun) instead of racing to catch up.

``rt/quadrupedgpt/bridge_status`` (10 Hz) and :meth:`SimBridge.stats` report the counters.
"""

from __future__ import annotations

import json
import logging
import signal
import threading
import time
from dataclasses import dataclass
from typing import Any

from quadrupedgpt.behavior import BehaviorParams
from quadrupedgpt.errors import ConfigError, RobotError
from quadrupedgpt.locomotion.controller import VelocityCommand
from quadrupedgpt.locomotion.mpc_controller import MPCController
from quadrupedgpt.navigation.session import world_sim
from quadrupedgpt.robot.go2_dds import messages as M
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.robot.go2_dds.lowcmd import from_lowcmd
from quadrupedgpt.robot.go2_dds.transport import DDSNode, take_valid
from quadrupedgpt.robot.sensors import SensorNoise, SimSensors
from quadrupedgpt.sim_bridge import messages as fill
from quadrupedgpt.sim_bridge.motions import DAMP, MODE_AFTER, MOTIONS, run_motion
from quadrupedgpt.skills.registry import Posture
from quadrupedgpt.skills.sim_runner import SimSkillConfig, SimSkillRunner
from quadrupedgpt.world.scenarios import make_world

log = logging.getLogger(__name__)


class Preempted(Exception):
    """A request or a low-level command takes the motors over from the running activity."""


class Finished(Exception):
    """The bridge's time is up."""


@dataclass(frozen=True)
class BridgeConfig:
    lowstate_hz: float = 500.0
    status_hz: float = 10.0
    move_timeout_s: float = 1.0
    max_lag_s: float = 0.05
    chunk_s: float = 0.1          # continuous activities run in chunks of this much simulated time


class SimBridge:
    """The Go2 in world ``world_name`` (seed ``seed``) on DDS interface ``interface``."""

    def __init__(self, world_name: str, seed: int = 0, interface: str | None = "lo",
                 config: BridgeConfig = BridgeConfig(), domain_id: int = 0):
        self.config = config
        self.sim = world_sim(make_world(world_name, seed))
        self.runner = SimSkillRunner(self.sim, SimSkillConfig(callback_hz=1.0 / self.sim.control_dt_s),
                                     on_step=self._on_step)
        self.sensors = SimSensors(self.sim, SensorNoise.none(), imu_quat=True)
        self.params = BehaviorParams()
        self.mpc = MPCController(joint_damping=self.sim.joint_damping)
        self.node = DDSNode(interface, domain_id)
        self.w_low = self.node.writer(api.LOWSTATE_TOPIC, M.LowState_)
        self.w_sport = self.node.writer(api.SPORT_STATE_TOPIC, M.SportModeState_)
        self.w_response = self.node.writer(api.SPORT_RESPONSE_TOPIC, M.Response_)
        self.w_status = self.node.writer(api.BRIDGE_STATUS_TOPIC, M.BridgeStatus_)
        self.r_request = self.node.reader(api.SPORT_REQUEST_TOPIC, M.Request_, depth=64)   # every one counts
        self.r_lowcmd = self.node.reader(api.LOWCMD_TOPIC, M.LowCmd_, depth=64)
        self.task: tuple[Any, ...] = ("hold",)
        self.mode = api.MODE_BALANCE_STAND
        self.velocity = VelocityCommand()
        self.last_move_s = 0.0
        self.command = DAMP
        self.counts = dict.fromkeys(("lowstate_sent", "sportstate_sent", "lowcmd_accepted", "lowcmd_bad_crc",
                                     "requests", "overruns"), 0)
        self._low = M.LowState_()
        self._stop_asked = False
        self._reading = self.sensors.read()

    # -- the loop --------------------------------------------------------------------------------
    def serve(self, seconds: float | None = None) -> dict[str, Any]:
        """Serve until ``seconds`` of wall time passed (None: until Ctrl-C); returns :meth:`stats`."""
        now = time.monotonic()
        self._wall0, self._sim0, self._start = now, self.sim.time_s, now
        self._next_low, self._next_status = now, now
        self._end = None if seconds is None else now + seconds
        # Ctrl-C and SIGTERM end the loop at the next control step (a KeyboardInterrupt raised inside a
        # callback of the skills' loop or of the DDS binding could be taken for that layer's own error)
        self._stop_asked = False
        previous = {sig: signal.signal(sig, self._ask_stop) for sig in (signal.SIGINT, signal.SIGTERM)} \
            if threading.current_thread() is threading.main_thread() else {}
        try:
            while True:
                try:
                    self._run(self.task)
                except Preempted:
                    continue
        except (Finished, KeyboardInterrupt):
            pass
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        if self.runner.unstable:
            raise RobotError(f"the simulation became unstable: {self.runner.unstable}")
        return self.stats()

    def _ask_stop(self, signum: int, frame: Any) -> None:
        self._stop_asked = True

    def _run(self, task: tuple[Any, ...]) -> None:
        kind, r, chunk = task[0], self.runner, self.config.chunk_s
        if kind == "motion":
            name, xyz = task[1], task[2]
            self.mode = api.MODE_RECOVERY_STAND if name == "RecoveryStand" else api.MODE_POSE
            ok = run_motion(r, name, xyz)
            self.mode = MODE_AFTER.get(name, api.MODE_BALANCE_STAND)
            log.info("%s done (%s)", name, "as intended" if ok else "not as intended")
            self.task = ("hold",)
        elif kind == "walk":
            if r.posture() != Posture.STANDING:
                run_motion(r, "BalanceStand")
            self.mpc.reset(r.sensed(), self.params)
            self.mode = api.MODE_LOCOMOTION
            while True:
                if time.monotonic() - self.last_move_s > self.config.move_timeout_s:
                    self.velocity = VelocityCommand()
                if r.drive(lambda s: self.mpc.compute(s, self.velocity, self.params), chunk).fell:
                    log.warning("the simulated Go2 fell while walking: damping")
                    self.task = ("damp",)
                    return
        elif kind == "damp":
            self.mode = api.MODE_DAMPING
            while True:
                r.drive(lambda s: DAMP, chunk, falls=False)
        elif kind == "lowcmd":
            self.mode = api.MODE_IDLE
            while True:
                r.drive(lambda s: self.command, chunk, falls=False)
        else:
            while True:
                r.hold(chunk, falls=False)
        if r.unstable:
            raise Finished

    # -- every control step ----------------------------------------------------------------------
    def _on_step(self, sim: Any) -> None:
        if self.runner.unstable or self._stop_asked:
            raise Finished
        self._reading = self.sensors.read()
        fill.fill_lowstate(self._low, self._reading)
        self._publish_sport()
        self._pace()
        self._poll()
        now = time.monotonic()
        if now >= self._next_status:
            self._next_status = now + 1.0 / self.config.status_hz
            self.w_status.write(M.BridgeStatus_(wall_s=now - self._start, sim_s=self.sim.time_s - self._sim0,
                                                control=self.task[0] if self.task[0] != "motion" else self.task[1],
                                                **self.counts))
        if self._end is not None and now >= self._end:
            raise Finished

    def _publish_sport(self) -> None:
        state = self.sim.state()
        msg = fill.sport_state(state, self.runner.measure(), self._reading, self.mode, self.task[0] == "walk",
                               self.params.swing_height_m)
        self.w_sport.write(msg)
        self.counts["sportstate_sent"] += 1

    def _pace(self) -> None:
        dt = 1.0 / self.config.lowstate_hz
        target = self._wall0 + (self.sim.time_s - self._sim0)
        while True:
            now = time.monotonic()
            if now >= self._next_low:
                self.w_low.write(fill.stamp_lowstate(self._low, int((now - self._start) * 1000)))
                self.counts["lowstate_sent"] += 1
                self._next_low = max(self._next_low + dt, now - dt)
            if now >= target:
                break
            time.sleep(max(0.0, min(self._next_low, target) - now))
        lag = time.monotonic() - target
        if lag > self.config.max_lag_s:
            self._wall0 += lag
            self.counts["overruns"] += 1

    def _poll(self) -> None:
        new: tuple[Any, ...] | None = None
        for cmd in take_valid(self.r_lowcmd):
            try:
                self.command = from_lowcmd(cmd)
            except RobotError as err:
                self.counts["lowcmd_bad_crc"] += 1
                log.debug("lowcmd dropped: %s", err)
                continue
            self.counts["lowcmd_accepted"] += 1
            if self.task[0] != "lowcmd":
                new = ("lowcmd",)
        for req in take_valid(self.r_request):
            self.counts["requests"] += 1
            code, task = self._answer(req)
            if not req.header.policy.noreply:
                ident = req.header.identity
                self.w_response.write(M.Response_(header=M.ResponseHeader_(
                    identity=M.RequestIdentity_(id=ident.id, api_id=ident.api_id),
                    status=M.ResponseStatus_(code=code))))
            new = task or new
        if new is not None:
            self.task = new
            raise Preempted

    def _answer(self, req: Any) -> tuple[int, tuple[Any, ...] | None]:
        """The return code of a sport request and the activity it asks for (None: keep the current)."""
        name = api.SPORT_API_NAMES.get(int(req.header.identity.api_id))
        if name is None:
            return api.ERR_SERVER_API_NOT_IMPL, None
        xyz = (0.0, 0.0, 0.0)
        if name in api.XYZ_APIS:
            try:
                p = json.loads(req.parameter)
                xyz = (float(p["x"]), float(p["y"]), float(p["z"]))
                velocity = VelocityCommand(*xyz) if name == "Move" else None
            except (ValueError, TypeError, KeyError, ConfigError):
                return api.ERR_SERVER_API_PARAMETER, None
        (log.debug if name == "Move" else log.info)("request %s %s", name, xyz if name in api.XYZ_APIS else "")
        if name == "Move":
            self.velocity, self.last_move_s = velocity, time.monotonic()
            return api.OK, None if self.task[0] == "walk" else ("walk",)
        if name == "Damp":
            return api.OK, ("damp",)
        if name == "StopMove" and self.task[0] != "walk":
            self.velocity = VelocityCommand()
            return api.OK, None
        assert name in MOTIONS
        return api.OK, ("motion", name, xyz)

    def stats(self) -> dict[str, Any]:
        wall = max(time.monotonic() - self._start, 1e-9)
        sim = self.sim.time_s - self._sim0
        return {**self.counts, "wall_s": round(wall, 3), "sim_s": round(sim, 3),
                "real_time_factor": round(sim / wall, 3),
                "lowstate_hz": round(self.counts["lowstate_sent"] / wall, 1),
                "sportstate_hz": round(self.counts["sportstate_sent"] / wall, 1)}
