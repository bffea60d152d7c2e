"""JSON schemas of the answers, sent as ``response_format`` (or written into the prompt)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from quadrupedgpt.behavior import PARAM_SPECS, PITCH_LEVEL_NAMES, Gait, Level
from quadrupedgpt.reasoning.models import SIM_TERRAINS
from quadrupedgpt.skills.registry import SkillSpec

_GAITS = [g.value for g in Gait]
_STR_LIST = {"type": "array", "items": {"type": "string"}}


def _obj(props: dict[str, Any], required: Sequence[str] | None = None) -> dict[str, Any]:
    return {"type": "object", "properties": props, "required": list(required or props)}


def ranges_schema() -> dict[str, Any]:
    levels = [lv.value for lv in Level]
    props: dict[str, Any] = {n: {"type": "string", "enum": levels + (list(PITCH_LEVEL_NAMES)
                                                                     if n == "body_pitch_rad" else [])}
                             for n in PARAM_SPECS}
    return _obj({**props, "gait": {"type": "string", "enum": _GAITS}, "reason": {"type": "string"}})


def params_schema() -> dict[str, Any]:
    props: dict[str, Any] = {n: {"type": "number", "minimum": s.full_range[0], "maximum": s.full_range[1]}
                             for n, s in PARAM_SPECS.items()}
    return _obj({**props, "gait": {"type": "string", "enum": _GAITS}, "reason": {"type": "string"}})


def categories_schema() -> dict[str, Any]:
    return _obj({"objects": _STR_LIST, "terrains": _STR_LIST})


def costs_schema() -> dict[str, Any]:
    item = _obj({"category": {"type": "string"}, "cost": {"type": "number", "minimum": 0, "maximum": 1},
                 "reason": {"type": "string"}})
    return _obj({"costs": {"type": "array", "items": item}})


def goal_schema() -> dict[str, Any]:
    goal = {"type": ["object", "null"], "properties": {
        "category": {"type": "string"}, "color": {"type": ["string", "null"]},
        "ordinal": {"type": ["integer", "null"]}, "attributes": _STR_LIST}, "required": ["category"]}
    return _obj({"goal": goal, "through": _STR_LIST, "avoid": _STR_LIST, "cautious": {"type": "boolean"}})


def terrain_schema() -> dict[str, Any]:
    return _obj({"terrain": {"type": "string", "enum": list(SIM_TERRAINS)}, "reason": {"type": "string"}})


def plan_schema(skills: Sequence[SkillSpec]) -> dict[str, Any]:
    call = {"type": "object", "properties": {"name": {"type": "string", "enum": [s.name for s in skills]},
                                             "args": {"type": "object"}}, "required": ["name", "args"]}
    return _obj({"skills": {"type": "array", "items": call}, "refusal": {"type": ["string", "null"]}},
                required=["skills"])
