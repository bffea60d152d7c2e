"""The skill executor interface that the simulated and the real Go2 both implement.

``runner.run(name, args) -> SkillResult``: the call is checked against the skill schema
(:func:`~quadrupedgpt.skills.registry.validate_call`), then the precondition (the measured posture must
be one the skill accepts) — both raise :class:`~quadrupedgpt.errors.SkillError` — then the skill runs and
its outcome is *measured*: ``ok`` says whether the body did what the skill promises, ``reason`` says
why not, ``data`` holds the measurements (and, for ``speaking``, the speech record). Skills that accept
any posture (stand_up, speaking) also start from an unknown one, e.g. after a fall.
Times are the robot's clock (simulation time, or seconds since the real robot was connected).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from quadrupedgpt.errors import SkillError
from quadrupedgpt.skills.registry import ANY_POSTURE, SKILLS, Posture, SkillCall, validate_call


@dataclass(frozen=True)
class SkillResult:
    """Outcome of one skill: success, why (empty on success), robot start/end time (s), measurements."""

    ok: bool
    reason: str
    start_s: float
    end_s: float
    data: dict[str, Any] = field(default_factory=dict)
    skill: str = ""
    args: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form for traces."""
        return {"skill": self.skill, "args": dict(self.args), "ok": self.ok, "reason": self.reason,
                "start_s": round(self.start_s, 4), "end_s": round(self.end_s, 4), "data": self.data}


@dataclass(frozen=True)
class Outcome:
    """What a skill implementation returns; the runner adds the times and the call."""

    ok: bool
    reason: str = ""
    data: dict[str, Any] = field(default_factory=dict)


@runtime_checkable
class SkillRunner(Protocol):
    """Runs skills on a robot (see the module docstring)."""

    def run(self, skill_name: str, args: dict[str, Any] | None = None) -> SkillResult: ...

    def posture(self) -> Posture | None:
        """The measured posture now (None: fallen or between postures)."""


def check_precondition(call: SkillCall, posture: Posture | None) -> None:
    """Raise SkillError when ``call`` cannot start from ``posture``."""
    spec = SKILLS[call.name]
    if posture in spec.requires or (posture is None and spec.requires == ANY_POSTURE):
        return
    need = " or ".join(sorted(p.value for p in spec.requires))
    now = posture.value if posture is not None else "neither standing, sitting nor crouching (fallen?)"
    hint = " (run stand_up first)" if Posture.STANDING in spec.requires and call.name != "stand_up" else ""
    raise SkillError(f"{call.name} needs the robot {need}, but it is {now}{hint}")


def prepare(skill_name: str, args: dict[str, Any] | None, posture: Posture | None,
            available: set[str]) -> SkillCall:
    """Validate the call, check that this runner has the skill, check its precondition."""
    call = validate_call(skill_name, args)
    if call.name not in available:
        raise SkillError(f"{call.name} is not available on this robot; available: {', '.join(sorted(available))}"
                         + (" (navigate_to is registered by the navigation layer: runner.register(...))"
                            if call.name == "navigate_to" else ""))
    check_precondition(call, posture)
    return call
