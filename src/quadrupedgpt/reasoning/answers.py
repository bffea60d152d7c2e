"""The answers an LMM may give, as pydantic models: the one source of the JSON schemas sent to the
endpoint (``response_format``, or the schema written into the prompt) and of their validation.

Validation is strict: a number must be a JSON number (``"0.5"`` and ``true`` are not numbers), a
boolean a JSON boolean (``"yes"`` is not), names are cleaned by :func:`clean_name`, every string and
list has a length limit, and unknown keys are ignored. :func:`answer_schema` turns a model into a
plain JSON schema (references inlined, pydantic's titles and the length limits dropped) that every
OpenAI-compatible server can read: llama.cpp's grammar converter, for one, fails on a ``maxLength`` of
300 (it unrolls it into a grammar it cannot parse). Validation still enforces every limit.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import cache
from typing import Annotated, Any, Literal, Union

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, create_model, model_validator

from quadrupedgpt.behavior import PARAM_SPECS, PITCH_LEVEL_NAMES, Gait, Level
from quadrupedgpt.terrain.registry import TERRAIN_NAMES

MAX_NAME_CHARS = 60
MAX_REASON_CHARS = 500
#: skills in one plan: one instruction asks for a handful (the gold sets: at most 5)
MAX_PLAN_SKILLS = 10
_NAME = re.compile(r"[a-z0-9][a-z0-9 '\-_]*")


def clean_name(value: Any) -> str:
    """A category or attribute name in its plain form: lower case, single spaces, at most 60 characters
    of letters, digits, spaces, apostrophes, hyphens and underscores (ValueError otherwise)."""
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"must be a non-empty string, got {value!r:.60}")
    name = " ".join(value.strip().lower().split())
    if len(name) > MAX_NAME_CHARS or not _NAME.fullmatch(name):
        raise ValueError(f"{name[:MAX_NAME_CHARS]!r} is not a plain name (letters, digits, spaces, ' - _; "
                         f"at most {MAX_NAME_CHARS} characters)")
    return name


#: the plain-name alphabet as a JSON-schema pattern too, so grammar-constrained servers cannot write
#: "<colour or null>" where a name belongs (case and spacing are cleaned after)
NAME_PATTERN = r"^ *[A-Za-z0-9][A-Za-z0-9 '\-_]*$"
Name = Annotated[str, Field(min_length=1, max_length=MAX_NAME_CHARS, pattern=NAME_PATTERN), AfterValidator(clean_name)]
Reason = Annotated[str, Field(max_length=MAX_REASON_CHARS)]


def _not_zeroth(v: int) -> int:
    if v == 0:
        raise ValueError("ordinal counts from 1 (first); -1 is the last")
    return v


#: "the second" is 2, "the last" -1; 0 is no ordinal
Ordinal = Annotated[int, Field(ge=-1, le=20), AfterValidator(_not_zeroth)]
GaitName = Literal[tuple(g.value for g in Gait)]          # type: ignore[valid-type]
LevelName = Literal[tuple(lv.value for lv in Level)]      # type: ignore[valid-type]
PitchLevelName = Literal[tuple(lv.value for lv in Level) + PITCH_LEVEL_NAMES]  # type: ignore[valid-type]
TerrainName = Literal[TERRAIN_NAMES]                      # type: ignore[valid-type]


class Answer(BaseModel):
    """Base of every answer model: strict types, extra keys ignored, immutable."""

    model_config = ConfigDict(strict=True, extra="ignore", frozen=True)


def _level_field(name: str) -> Any:
    return (PitchLevelName if name == "body_pitch_rad" else LevelName, ...)


def _number_field(name: str) -> Any:
    lo, hi = PARAM_SPECS[name].full_range
    return (Annotated[float, Field(ge=lo, le=hi, allow_inf_nan=False)], ...)


RangesAnswer: type[Answer] = create_model(
    "RangesAnswer", __base__=Answer, __doc__="A level per behaviour parameter, a gait and a reason.",
    **{n: _level_field(n) for n in PARAM_SPECS}, gait=(GaitName, ...), reason=(Reason, ""))

ParamsAnswer: type[Answer] = create_model(
    "ParamsAnswer", __base__=Answer, __doc__="A value per behaviour parameter (inside the range table).",
    **{n: _number_field(n) for n in PARAM_SPECS}, gait=(GaitName, ...), reason=(Reason, ""))


class CategoriesAnswer(Answer):
    """Object and terrain names seen in a view; at least one."""

    objects: list[Name] = Field(default_factory=list, max_length=50)
    terrains: list[Name] = Field(default_factory=list, max_length=50)

    @model_validator(mode="after")
    def _some(self) -> CategoriesAnswer:
        if not self.objects and not self.terrains:
            raise ValueError("no categories listed")
        return self


class CostItem(Answer):
    """A traversal cost in [0, 1] (1 = never traverse) for one category."""

    category: Name
    cost: float = Field(ge=0.0, le=1.0, allow_inf_nan=False)
    reason: Reason = ""


class CostsAnswer(Answer):
    costs: list[CostItem] = Field(max_length=100)


class GoalAnswer(Answer):
    """A navigation target: a category plus attributes (colour; ordinal: 1 first, -1 last, counted by
    distance from the robot; near: a reference category the target is nearest to)."""

    category: Name
    color: Name | None = None
    ordinal: Ordinal | None = None
    near: Name | None = None
    attributes: list[Name] = Field(default_factory=list, max_length=10)


class TargetAnswer(Answer):
    """What ``parse_goal`` answers: the goal (or null) and the categories to go through or avoid."""

    goal: GoalAnswer | None = None
    through: list[Name] = Field(default_factory=list, max_length=20)
    avoid: list[Name] = Field(default_factory=list, max_length=20)
    cautious: bool = False


class TerrainAnswer(Answer):
    terrain: TerrainName
    reason: Reason = ""


def _arg_type(kind: str) -> Any:
    if kind == "string":
        return Annotated[str, Field(min_length=1, max_length=300)]
    if kind == "string_list":
        return list[Name]
    if kind == "boolean":
        return bool
    return GoalAnswer | None        # "goal"


@cache
def skill_call_answer(name: str) -> type[Answer]:
    """The answer model of one call of skill ``name``: its name as a constant and its own arguments
    (from the skill registry's ArgSpecs; no other argument allowed)."""
    from quadrupedgpt.skills.registry import SKILLS  # local: the registry imports the reasoning models

    spec = SKILLS[name]
    fields = {a.name: (_arg_type(a.kind), ... if a.required else None) for a in spec.args}
    args = create_model(f"{name}_args", __base__=Answer, __config__=None, **fields)
    args.model_config["extra"] = "forbid"
    args.model_rebuild(force=True)
    return create_model(f"{name}_call", __base__=Answer, name=(Literal[name], ...), args=(args, ...))


@cache
def plan_answer(skill_names: tuple[str, ...]) -> type[Answer]:
    """The answer model of ``decompose`` for the allowed skills: a list of calls, each one of the
    skills with exactly its arguments (so that grammar-constrained servers can only write valid calls)."""
    calls = tuple(skill_call_answer(n) for n in skill_names)
    item = Annotated[Union[calls], Field(discriminator="name")] if len(calls) > 1 else calls[0]
    return create_model("PlanAnswer", __base__=Answer, skills=(list[item], Field(max_length=MAX_PLAN_SKILLS)),
                        refusal=(Annotated[str, Field(max_length=300)] | None, None))


#: schema keywords not sent: pydantic's bookkeeping, and the string length limits, which grammar
#: converters (llama.cpp's) unroll character by character into grammars too large to parse; validation
#: still enforces them. List lengths are sent: a grammar then closes a list that a small model would
#: repeat until ``max_tokens`` (SmolLM2-135M listed every skill over and over).
_NOT_SENT = ("title", "$defs", "default", "discriminator", "description", "maxLength")


def _inline(node: Any, defs: dict[str, Any]) -> Any:
    if isinstance(node, dict):
        if "$ref" in node:
            return _inline(defs[node["$ref"].rsplit("/", 1)[-1]], defs)
        return {k: _inline(v, defs) for k, v in node.items() if k not in _NOT_SENT}
    if isinstance(node, list):
        return [_inline(v, defs) for v in node]
    return node


def answer_schema(model: type[BaseModel]) -> dict[str, Any]:
    """``model``'s JSON schema with references inlined and titles dropped; every field is required
    (so that servers with grammar-constrained output generate each one)."""
    raw = model.model_json_schema()
    out = _inline(raw, raw.get("$defs", {}))
    out["required"] = list(out.get("properties", {}))
    return out


def skill_names(skills: Sequence[Any]) -> tuple[str, ...]:
    return tuple(s.name for s in skills)
