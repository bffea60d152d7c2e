"""The sport service's client over the project's own types: what ``unitree_sdk2py``'s ``SportClient``
does, without the SDK (needs ``cyclonedds``).

Each call writes a ``Request_`` on ``rt/api/sport/request`` and, unless the api is sent without reply
(``Move``), waits up to ``timeout_s`` for the ``Response_`` with its request id on
``rt/api/sport/response``; it returns the response's code, :data:`~.sport_api.ERR_CLIENT_API_TIMEOUT`
when none came, :data:`~.sport_api.ERR_CLIENT_SEND` when no server listens. The method names are the
SDK's (``Move``, ``StandUp``, ``Damp`` …), so :class:`~quadrupedgpt.robot.go2_real.RealGo2` drives either.
"""

from __future__ import annotations

import json
import math
import threading
import time
from typing import Any

from quadrupedgpt.robot.go2_dds import messages as M
from quadrupedgpt.robot.go2_dds import sport_api as api
from quadrupedgpt.robot.go2_dds.transport import DDSNode, wait_matched


class SportClient:
    """Request/response client of the Go2's sport service on ``node``."""

    def __init__(self, node: DDSNode, timeout_s: float = 1.0, match_timeout_s: float = 2.0):
        self.timeout_s, self.match_timeout_s = timeout_s, match_timeout_s
        self._lock = threading.Lock()
        self._waiting: dict[int, tuple[threading.Event, list[Any]]] = {}
        self._last_id = 0
        self._writer = node.writer(api.SPORT_REQUEST_TOPIC, M.Request_)
        self._reader = node.reader(api.SPORT_RESPONSE_TOPIC, M.Response_, on_sample=self._on_response)

    def SetTimeout(self, timeout_s: float) -> None:
        self.timeout_s = float(timeout_s)

    def _new_id(self) -> int:
        with self._lock:
            self._last_id = max(self._last_id + 1, time.monotonic_ns())
            return self._last_id

    def _on_response(self, response: Any) -> None:
        with self._lock:
            slot = self._waiting.get(int(response.header.identity.id))
        if slot is not None:
            slot[1].append(response)
            slot[0].set()

    def call(self, name: str, parameter: dict[str, float] | None = None) -> int:
        """Send the sport api ``name`` with ``parameter`` (JSON); the return code (0: accepted)."""
        api_id = api.SPORT_API_IDS[name]
        noreply = name in api.NOREPLY_APIS
        req_id = self._new_id()
        request = M.Request_(header=M.RequestHeader_(identity=M.RequestIdentity_(id=req_id, api_id=api_id),
                                                     policy=M.RequestPolicy_(priority=0, noreply=noreply)),
                             parameter=json.dumps(parameter or {}))
        if not wait_matched(self._writer, self.match_timeout_s):
            return api.ERR_CLIENT_SEND
        if noreply:
            self._writer.write(request)
            return api.OK
        slot: tuple[threading.Event, list[Any]] = (threading.Event(), [])
        with self._lock:
            self._waiting[req_id] = slot
        try:
            self._writer.write(request)
            if not slot[0].wait(self.timeout_s):
                return api.ERR_CLIENT_API_TIMEOUT
        finally:
            with self._lock:
                self._waiting.pop(req_id, None)
        response = slot[1][0]
        if int(response.header.identity.api_id) != api_id:
            return api.ERR_CLIENT_API_NOT_MATCH
        return int(response.header.status.code)

    # -- the SDK's method names ------------------------------------------------------------------
    def Move(self, vx: float, vy: float, vyaw: float) -> int:
        return self.call("Move", _xyz(vx, vy, vyaw))

    def Euler(self, roll: float, pitch: float, yaw: float) -> int:
        return self.call("Euler", _xyz(roll, pitch, yaw))

    def __getattr__(self, name: str) -> Any:
        if name in api.SPORT_API_IDS and name not in api.XYZ_APIS:
            return lambda: self.call(name)
        raise AttributeError(name)


def _xyz(x: float, y: float, z: float) -> dict[str, float]:
    values = {"x": float(x), "y": float(y), "z": float(z)}
    if not all(math.isfinite(v) for v in values.values()):
        raise ValueError(f"sport command arguments must be finite, got {values}")
    return values


def open_sport_link(interface: str | None, domain_id: int = 0, timeout_s: float = 1.0):
    """A participant on ``interface``, the sport client on it, and ``subscribe(on_state)``, which starts
    handing every ``SportModeState_`` of ``rt/sportmodestate`` to ``on_state`` (returns the reader; keep
    it)."""
    node = DDSNode(interface, domain_id)
    client = SportClient(node, timeout_s)
    client.node = node        # the participant lives as long as the client

    def subscribe(on_state):
        return node.reader(api.SPORT_STATE_TOPIC, M.SportModeState_, on_sample=on_state)

    return client, subscribe
