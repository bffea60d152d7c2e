"""The skill schema: every skill's name, typed arguments, description and postures.

This module describes skills; it does not run them (execution on the robot lives elsewhere). It gives:

- :data:`SKILLS`, the registry ``name -> SkillSpec`` of the built-in skills;
- :func:`validate_call`, which turns untrusted ``(name, args)`` into a :class:`SkillCall` or raises
  :class:`~quadrupedgpt.errors.SkillError` (unknown names get close-match suggestions);
- :func:`tool_schemas`, JSON schemas in the OpenAI tool-calling format;
- :func:`check_preconditions` / :func:`repair_preconditions`, the posture rules that make a sequence
  executable (the robot starts standing; walking needs standing, and so on).

``greet`` is a skill of its own: on the real Go2 it maps to the sport client's ``Hello`` motion, in
simulation to ``lift_up_paw`` followed by ``speaking("Hello!")``. One name keeps plans short and
matches what users say ("greet me"), while the execution layer decides how to perform it.
"""

from __future__ import annotations

import difflib
import enum
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from quadrupedgpt.errors import SkillError


class Posture(str, enum.Enum):
    """The body posture that skills require and leave behind."""

    STANDING = "standing"
    SITTING = "sitting"
    CROUCHING = "crouching"


ANY_POSTURE = frozenset(Posture)
MAX_TEXT_CHARS = 300


@dataclass(frozen=True)
class ArgSpec:
    """One skill argument. ``kind`` is one of ``string`` (control characters removed), ``string_list``
    (plain category names, :func:`~quadrupedgpt.reasoning.answers.clean_name`), ``boolean``, ``goal``."""

    name: str
    kind: str
    description: str
    required: bool = False

    def json_schema(self) -> dict[str, Any]:
        base: dict[str, Any] = {"description": self.description}
        if self.kind == "string":
            return {**base, "type": "string", "maxLength": MAX_TEXT_CHARS}
        if self.kind == "string_list":
            return {**base, "type": "array", "items": {"type": "string", "maxLength": 60}, "maxItems": 20}
        if self.kind == "boolean":
            return {**base, "type": "boolean"}
        if self.kind == "goal":
            return {**base, "type": ["object", "null"], "properties": {
                "category": {"type": "string"}, "color": {"type": ["string", "null"]},
                "ordinal": {"type": ["integer", "null"], "minimum": -1, "maximum": 20,
                            "description": "which one, counted by distance from the robot: 1 the "
                                           "nearest, 2 the second, -1 the last (farthest); 0 is not allowed"},
                "near": {"type": ["string", "null"],
                         "description": "a reference category: the target nearest to one "
                                        "(the clothes nearest the bed: near = bed)"},
                "attributes": {"type": "array", "items": {"type": "string"}}},
                "required": ["category"], "additionalProperties": False}
        raise SkillError(f"unknown argument kind {self.kind!r}")


@dataclass(frozen=True)
class SkillSpec:
    """A skill: its name, arguments, description, the postures it needs and the one it leaves."""

    name: str
    description: str
    args: tuple[ArgSpec, ...] = ()
    requires: frozenset[Posture] = field(default_factory=lambda: frozenset({Posture.STANDING}))
    results: Posture | None = None

    def tool_schema(self) -> dict[str, Any]:
        """This skill as an OpenAI-style tool (function) definition."""
        return {"type": "function", "function": {
            "name": self.name, "description": self.description,
            "parameters": {"type": "object", "additionalProperties": False,
                           "properties": {a.name: a.json_schema() for a in self.args},
                           "required": [a.name for a in self.args if a.required]}}}


_NAV_ARGS = (
    ArgSpec("instruction", "string", "the navigation part of the user's words, e.g. "
            "'walk through the grass and find the blue clothes'", required=True),
    ArgSpec("goal", "goal", "the target: a category plus attributes such as colour, ordinal or near"),
    ArgSpec("through", "string_list", "categories the user asks to go through or walk on"),  # plain names
    ArgSpec("avoid", "string_list", "categories the user asks to avoid or bypass"),
    ArgSpec("cautious", "boolean", "true when the user asks to go safely or carefully"),
)

SKILLS: dict[str, SkillSpec] = {s.name: s for s in (
    SkillSpec("navigate_to", "walk to a target found with the camera and the semantic map", _NAV_ARGS),
    SkillSpec("sit_down", "sit on the hind legs", results=Posture.SITTING),
    SkillSpec("stand_up", "stand up from any posture", requires=ANY_POSTURE, results=Posture.STANDING),
    SkillSpec("squat_down", "lower the body to the ground (crouch, lie down)", results=Posture.CROUCHING),
    SkillSpec("lift_up_paw", "lift a front paw (give a paw, shake hands)",
              requires=frozenset({Posture.STANDING, Posture.SITTING})),
    SkillSpec("shake_body", "shake the whole body like a wet dog"),
    SkillSpec("speaking", "say a short sentence through the speaker",
              (ArgSpec("text", "string", "what to say", required=True),), requires=ANY_POSTURE),
    SkillSpec("greet", "greet the user: wave a paw and say hello",
              requires=frozenset({Posture.STANDING, Posture.SITTING})),
)}


class SkillCall(BaseModel):
    """One validated skill call."""

    model_config = ConfigDict(frozen=True)

    name: str
    args: dict[str, Any] = Field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "args": dict(self.args)}


def suggest(name: str, n: int = 3) -> list[str]:
    """Registered skill names close to ``name``."""
    return difflib.get_close_matches(str(name), list(SKILLS), n=n, cutoff=0.4)


def _check_arg(skill: str, spec: ArgSpec, value: Any) -> Any:
    where = f"{skill}.{spec.name}"
    if spec.kind == "string":
        if not isinstance(value, str):
            raise SkillError(f"{where} must be a string, got {type(value).__name__}")
        if len(value) > MAX_TEXT_CHARS:
            raise SkillError(f"{where} is longer than {MAX_TEXT_CHARS} characters")
        return plain_text(value)
    if spec.kind == "string_list":
        from quadrupedgpt.reasoning.answers import clean_name  # local, as Goal below

        if not isinstance(value, list) or not all(isinstance(v, str) and len(v) <= 60 for v in value):
            raise SkillError(f"{where} must be a list of short strings, got {value!r:.80}")
        if len(value) > 20:
            raise SkillError(f"{where} has more than 20 entries")
        try:
            return list(dict.fromkeys(clean_name(v) for v in value if v.strip()))
        except ValueError as exc:
            raise SkillError(f"{where}: {exc}") from None
    if spec.kind == "boolean":
        if not isinstance(value, bool):
            raise SkillError(f"{where} must be true or false, got {value!r:.40}")
        return value
    if spec.kind == "goal":
        if value is None:
            return None
        from quadrupedgpt.reasoning.models import Goal  # local: the models module imports this one

        try:
            return Goal.model_validate(value).model_dump()
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err.get("loc", ())) or "goal"
            raise SkillError(f"{where} is not a valid goal: {loc}: {str(err.get('msg'))[:160]}") from None
    raise SkillError(f"{where}: unknown argument kind {spec.kind!r}")


def plain_text(text: str) -> str:
    """``text`` without control and format characters (terminal escapes, bidi overrides, NUL), its
    whitespace runs made single spaces."""
    kept = "".join(ch if unicodedata.category(ch)[0] != "C" else " " for ch in text)
    return " ".join(kept.split())


def validate_call(name: Any, args: Any = None) -> SkillCall:
    """Check a skill name and its arguments against the registry; return the cleaned call."""
    if not isinstance(name, str) or name not in SKILLS:
        hint = suggest(str(name))
        extra = f"; did you mean {', '.join(hint)}?" if hint else ""
        raise SkillError(f"unknown skill {str(name)[:60]!r}{extra} (allowed: {', '.join(SKILLS)})")
    spec = SKILLS[name]
    args = {} if args is None else args
    if not isinstance(args, Mapping):
        raise SkillError(f"{name}: args must be a JSON object, got {type(args).__name__}")
    known = {a.name: a for a in spec.args}
    unknown = sorted(set(args) - set(known))
    if unknown:
        raise SkillError(f"{name}: unknown argument(s) {unknown}; allowed: {sorted(known) or 'none'}")
    clean: dict[str, Any] = {}
    for arg in spec.args:
        if arg.name not in args:
            if arg.required:
                raise SkillError(f"{name}: missing required argument {arg.name!r}")
            continue
        clean[arg.name] = _check_arg(name, arg, args[arg.name])
    for arg in spec.args:
        if arg.required and arg.kind == "string" and not clean.get(arg.name):
            raise SkillError(f"{name}: argument {arg.name!r} must not be empty")
    return SkillCall(name=name, args=clean)


def tool_schemas() -> list[dict[str, Any]]:
    """All registered skills as OpenAI-style tool definitions."""
    return [spec.tool_schema() for spec in SKILLS.values()]


def check_preconditions(calls: Sequence[SkillCall], start: Posture = Posture.STANDING) -> list[str]:
    """Posture problems of a sequence (empty when every call's precondition holds in turn)."""
    posture, problems = start, []
    for i, call in enumerate(calls):
        spec = SKILLS[call.name]
        if posture not in spec.requires:
            need = " or ".join(sorted(p.value for p in spec.requires))
            problems.append(f"step {i + 1} {call.name} needs the robot {need}, but it is {posture.value}")
        posture = spec.results or posture
    return problems


def repair_preconditions(calls: Sequence[SkillCall], start: Posture = Posture.STANDING) -> list[SkillCall]:
    """Insert ``stand_up`` wherever a call needs standing and the robot is not (the only repair)."""
    out: list[SkillCall] = []
    posture = start
    for call in calls:
        spec = SKILLS[call.name]
        if posture not in spec.requires and Posture.STANDING in spec.requires:
            out.append(SkillCall(name="stand_up"))
            posture = Posture.STANDING
        out.append(call)
        posture = spec.results or posture
    return out
