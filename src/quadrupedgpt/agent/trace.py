"""The agent's trace: one JSON object per line for every event of a run, and a reasoner that records
every call it answers.

Event kinds (field ``kind``): ``run_start``, ``instruction``, ``reasoner_call``, ``plan``,
``skill`` (name, args, robot start/end time ``start_s``/``end_s``, wall-clock ``wall_start``/``wall_end``,
``ok``, ``reason``, ``role``: plan, repair or recovery, and the measurements), ``recovery``, ``replan``,
``stop``, ``instruction_end``, ``run_end``. Every event carries ``t_wall`` (Unix time, s) and
``seq`` (its index in the run).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any, TypeVar

import numpy as np

from quadrupedgpt.reasoning.base import ImageInput, Reasoner
from quadrupedgpt.reasoning.models import (
    CategoryList,
    CostAssignment,
    NavigationTarget,
    ParamPrediction,
    Plan,
    RangeLocation,
    TerrainMatch,
)
from quadrupedgpt.skills.registry import SkillSpec

T = TypeVar("T")


def json_safe(value: Any) -> Any:
    """``value`` as plain JSON types: numpy arrays and scalars to lists and numbers, pydantic models
    to dicts, images (arrays larger than 1000 elements, bytes) to a short description, NaN to None."""
    if hasattr(value, "model_dump"):
        return json_safe(value.model_dump())
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.size > 1000:
            return f"<array {value.shape} {value.dtype}>"
        return json_safe(value.tolist())
    if isinstance(value, (bytes, bytearray)):
        return f"<{len(value)} bytes>"
    if isinstance(value, np.generic):
        return json_safe(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, str):          # undecodable bytes (surrogates) become U+FFFD: always UTF-8
        return value.encode("utf-8", "replace").decode("utf-8") if not value.isascii() else value
    if value is None or isinstance(value, (bool, int)):
        return value
    return str(value)


class Trace:
    """Collects events in memory and, when ``path`` is given, appends each as a JSON line (flushed at
    once, so a crash keeps everything before it). With ``partial`` the lines go to ``.<name>.partial``
    beside ``path``, renamed to ``path`` by :meth:`close`: a run that died never leaves a trace that
    looks finished."""

    def __init__(self, path: str | Path | None = None, partial: bool = False) -> None:
        self.path = Path(path) if path is not None else None
        self.events: list[dict[str, Any]] = []
        self.listeners: list[Callable[[dict[str, Any]], None]] = []   # called with each event
        self._file: IO[str] | None = None
        self._writing: Path | None = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._writing = self.path.with_name(f".{self.path.name}.partial") if partial else self.path
            self._file = self._writing.open("w", encoding="utf-8")

    def event(self, kind: str, **fields: Any) -> dict[str, Any]:
        """Record one event and return it."""
        ev = {"seq": len(self.events), "kind": kind, "t_wall": round(time.time(), 4), **json_safe(fields)}
        self.events.append(ev)
        if self._file is not None:
            self._file.write(json.dumps(ev, ensure_ascii=False) + "\n")
            self._file.flush()
        for listener in self.listeners:
            listener(ev)
        return ev

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["kind"] == kind]

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
            if self._writing is not None and self._writing != self.path:
                self._writing.replace(self.path)


def read_trace(path: str | Path) -> list[dict[str, Any]]:
    """The events of a trace file."""
    return [json.loads(line) for line in Path(path).read_text(encoding="utf-8").splitlines() if line.strip()]


class RecordingReasoner:
    """A :class:`~quadrupedgpt.reasoning.Reasoner` that forwards every question to ``inner`` and records a
    ``reasoner_call`` event: method, arguments (images summarised), result or error, wall-clock times,
    and, for an LMM backend, ``attempts``: each attempt's raw answer (first 2,000 characters), its
    validation or transport error and its seconds."""

    def __init__(self, inner: Reasoner, trace: Trace) -> None:
        self.inner, self.trace = inner, trace
        self.name = getattr(inner, "name", type(inner).__name__)
        self.config = getattr(inner, "config", None)
        self.calls = 0

    def _attempts(self) -> dict[str, Any]:
        drain = getattr(self.inner, "drain_attempts", None)
        attempts = drain() if drain is not None else None
        return {"attempts": attempts} if attempts else {}

    def _call(self, method: str, args: dict[str, Any], fn: Callable[[], T]) -> T:
        t0 = time.time()
        self.calls += 1
        try:
            result = fn()
        except Exception as exc:
            self.trace.event("reasoner_call", method=method, args=args, backend=self.name, wall_start=t0,
                             wall_end=time.time(), error=f"{type(exc).__name__}: {exc}", **self._attempts())
            raise
        self.trace.event("reasoner_call", method=method, args=args, backend=self.name, wall_start=t0,
                         wall_end=time.time(), result=result, **self._attempts())
        return result

    def preflight(self) -> str | None:
        """The inner reasoner's cheap endpoint check (recorded as method ``preflight``); None when it has
        none."""
        check = getattr(self.inner, "preflight", None)
        if check is None:
            return None
        return self._call("preflight", {}, check)

    @staticmethod
    def _img(image: ImageInput | None) -> str | None:
        return None if image is None else f"<image {type(image).__name__}>"

    def locate_ranges(self, terrain: str, image: ImageInput | None = None) -> RangeLocation:
        return self._call("locate_ranges", {"terrain": terrain, "image": self._img(image)},
                          lambda: self.inner.locate_ranges(terrain, image))

    def predict_params(self, terrain: str, image: ImageInput | None = None,
                       prior: bool = False) -> ParamPrediction:
        return self._call("predict_params", {"terrain": terrain, "image": self._img(image), "prior": prior},
                          lambda: self.inner.predict_params(terrain, image, prior))

    def list_categories(self, image: ImageInput | None = None,
                        labels: Sequence[str] | None = None) -> CategoryList:
        return self._call("list_categories", {"image": self._img(image), "labels": labels},
                          lambda: self.inner.list_categories(image, labels))

    def assign_costs(self, categories: Sequence[str], instruction: str) -> CostAssignment:
        return self._call("assign_costs", {"categories": list(categories), "instruction": instruction},
                          lambda: self.inner.assign_costs(categories, instruction))

    def parse_goal(self, instruction: str) -> NavigationTarget:
        return self._call("parse_goal", {"instruction": instruction}, lambda: self.inner.parse_goal(instruction))

    def match_sim_terrain(self, description: str, image: ImageInput | None = None) -> TerrainMatch:
        return self._call("match_sim_terrain", {"description": description, "image": self._img(image)},
                          lambda: self.inner.match_sim_terrain(description, image))

    def decompose(self, instruction: str, skills: Sequence[SkillSpec] | None = None) -> Plan:
        names = None if skills is None else [s.name for s in skills]
        return self._call("decompose", {"instruction": instruction, "skills": names},
                          lambda: self.inner.decompose(instruction, skills))
