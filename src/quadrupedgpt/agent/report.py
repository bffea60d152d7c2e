"""What the agent hands back for one instruction: the plan, every skill's outcome, the ending, and a
readable summary; and :func:`describe_call`, a skill call told back in words (for re-planning)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from quadrupedgpt.reasoning.models import goal_text, goal_words
from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.skills.runner import SkillResult

_PHRASES = {"sit_down": "sit down", "stand_up": "stand up", "squat_down": "squat down",
            "lift_up_paw": "give me your paw", "shake_body": "shake your body", "greet": "greet me"}


def _reads_back(text: str, goal: dict[str, Any]) -> bool:
    """Whether the offline reader finds ``goal`` (category, colour, ordinal, near) in ``text``."""
    from quadrupedgpt.reasoning.offline.goals import parse_navigation
    from quadrupedgpt.reasoning.offline.text import normalise_instruction

    got = parse_navigation(normalise_instruction(text)).goal
    keys = ("category", "color", "ordinal", "near")
    return got is not None and all(getattr(got, k) == goal.get(k) for k in keys)


def _navigation_words(args: dict[str, Any]) -> str:
    """A navigate_to's validated arguments in words that read back to the same goal and modifiers."""
    words = [f"go to {goal_words(args['goal'])}"]
    if args.get("through"):
        words.append("through " + " and ".join(f"the {c}" for c in args["through"]))
    if args.get("avoid"):
        words.append("avoid " + " and ".join(f"the {c}" for c in args["avoid"]))
    if args.get("cautious"):
        words.append("carefully")
    return ", ".join(words)


def describe_call(call: SkillCall) -> str:
    """The call as an instruction the reasoner can decompose again ("sit down", 'say "Hi"', or the
    navigate_to's own instruction; its goal in words when the instruction does not read back to it,
    so that a re-plan seeks the same goal, ordinal and reference)."""
    if call.name == "navigate_to":
        text = str(call.args["instruction"])
        goal = call.args.get("goal")
        return text if not goal or _reads_back(text, goal) else _navigation_words(call.args)
    if call.name == "speaking":
        return 'say "' + str(call.args["text"]).replace('"', "'") + '"'
    return _PHRASES.get(call.name, call.name.replace("_", " "))


def format_call(call: SkillCall) -> str:
    """``name(arg=...)`` in one short line."""
    if call.name == "navigate_to":
        goal = call.args.get("goal") or {}
        bits = [f"'{call.args['instruction']}'"]
        if goal:
            bits.append("goal=" + goal_text(goal))
        for key in ("through", "avoid"):
            if call.args.get(key):
                bits.append(f"{key}={'+'.join(call.args[key])}")
        if call.args.get("cautious"):
            bits.append("cautious")
        return f"navigate_to({', '.join(bits)})"
    if call.name == "speaking":
        return f"speaking({call.args['text']!r})"
    return f"{call.name}()"


@dataclass(frozen=True)
class StepOutcome:
    """One executed skill: the call, its measured result, why it ran (plan, repair, recovery), wall s."""

    call: SkillCall
    result: SkillResult
    role: str
    wall_s: float

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.call.name, "args": dict(self.call.args), "role": self.role, "ok": self.result.ok,
                "reason": self.result.reason, "start_s": self.result.start_s, "end_s": self.result.end_s}


@dataclass
class AgentReport:
    """The ending of one instruction: ``status`` is done, stopped, refused or interrupted; ``reason``
    says why."""

    instruction: str
    plan: list[SkillCall] = field(default_factory=list)
    steps: list[StepOutcome] = field(default_factory=list)
    status: str = "running"
    reason: str = ""
    replans: int = 0
    recoveries: int = 0
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status == "done"

    def planned_steps(self) -> list[StepOutcome]:
        """The steps that belong to the plan (not repairs or recoveries)."""
        return [s for s in self.steps if s.role == "plan"]

    def summary(self) -> str:
        """A few readable lines: the plan, each skill with its outcome and time, the ending."""
        lines = [f"instruction: {self.instruction}",
                 "plan: " + (" -> ".join(format_call(c) for c in self.plan) or "(none)")]
        lines += [f"  note: {w}" for w in self.warnings]
        for i, s in enumerate(self.steps, 1):
            r = s.result
            sim = f"{r.end_s - r.start_s:5.1f} s" if math.isfinite(r.start_s) else "   -   "
            tag = "" if s.role == "plan" else f" [{s.role}]"
            mark = "ok  " if r.ok else "FAIL"
            extra = "" if r.ok else f": {r.reason}"
            lines.append(f"  {i:2d}. {mark} {format_call(s.call)}{tag}  {sim} robot time{extra}")
        end = {"done": "done", "stopped": "STOPPED", "refused": "REFUSED",
               "interrupted": "INTERRUPTED"}.get(self.status, self.status)
        tail = f" ({self.replans} re-plan(s), {self.recoveries} recovery(ies))" if self.replans or self.recoveries \
            else ""
        lines.append(f"result: {end}{': ' + self.reason if self.reason else ''}{tail}")
        return "\n".join(lines)
