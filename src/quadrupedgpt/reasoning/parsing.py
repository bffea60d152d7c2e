"""Turning untrusted LMM text into typed answers.

Every function here either returns a valid model or raises :class:`InvalidAnswer` (a
:class:`~quadrupedgpt.errors.ReasonerError`) whose message is short enough to feed back to the LMM.
Nothing is ever evaluated: JSON is read with :func:`json.loads` only; NaN, Infinity, numbers that
overflow a float (``1e400``) and integers of more than 15 digits are refused. The shapes are checked
by the answer models of :mod:`~quadrupedgpt.reasoning.answers` (the same models that give the JSON
schemas sent to the endpoint).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from typing import Any

from pydantic import BaseModel, ValidationError

from quadrupedgpt.errors import ReasonerError, SkillError
from quadrupedgpt.reasoning import answers
from quadrupedgpt.reasoning.models import (
    SIM_TERRAINS,
    CategoryCost,
    CategoryList,
    CostAssignment,
    Goal,
    NavigationTarget,
    Plan,
    TerrainMatch,
)
from quadrupedgpt.skills.registry import SKILLS, validate_call

MAX_ANSWER_CHARS = 64_000
MAX_INT_DIGITS = 15
_FENCE = re.compile(r"```(?:json)?\s*(.*?)```", re.DOTALL)


class InvalidAnswer(ReasonerError):
    """An LMM answer that is not valid JSON of the expected shape, or fails a domain check; ``answer``:
    the text, where the transport rejected it before parsing (an answer cut at the token limit)."""

    def __init__(self, message: str, answer: str | None = None) -> None:
        super().__init__(message)
        self.answer = answer


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not allowed")


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise ValueError(f"an integer of {len(text.lstrip('-'))} digits (at most {MAX_INT_DIGITS})")
    return int(text)


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text[:24]} is not a finite number")
    return value


def extract_json(text: Any) -> dict[str, Any]:
    """The JSON object in an answer (bare, or inside a ``json`` code fence, or the outermost braces)."""
    if not isinstance(text, str):
        raise InvalidAnswer(f"the answer must be text, got {type(text).__name__}")
    if len(text) > MAX_ANSWER_CHARS:
        raise InvalidAnswer(f"the answer is longer than {MAX_ANSWER_CHARS} characters")
    candidates = [text.strip()]
    candidates += [m.strip() for m in _FENCE.findall(text)]
    start, end = text.find("{"), text.rfind("}")
    if 0 <= start < end:
        candidates.append(text[start:end + 1])
    last_error = "no JSON object found"
    for cand in candidates:
        try:
            value = json.loads(cand, parse_constant=_no_constants, parse_int=_int, parse_float=_float)
        except (ValueError, RecursionError) as exc:
            last_error = f"invalid JSON: {str(exc)[:120]}"
            continue
        if isinstance(value, dict):
            return value
        last_error = f"expected a JSON object, got {type(value).__name__}"
    raise InvalidAnswer(last_error)


def _first_error(exc: ValidationError) -> str:
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err.get("loc", ())) or "answer"
    return f"{loc}: {str(err.get('msg', 'invalid'))[:200]}"


def validate(model: type[BaseModel], data: Any) -> Any:
    """``model.model_validate(data)``, or InvalidAnswer naming the first problem."""
    if not isinstance(data, dict):
        raise InvalidAnswer(f"expected a JSON object, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise InvalidAnswer(_first_error(exc)) from None


def parse_categories(data: dict[str, Any]) -> CategoryList:
    """``{"objects": [...], "terrains": [...]}`` with plain, de-duplicated names."""
    ans = validate(answers.CategoriesAnswer, data)
    return CategoryList(objects=list(dict.fromkeys(ans.objects)), terrains=list(dict.fromkeys(ans.terrains)))


def parse_costs(data: dict[str, Any], categories: Sequence[str]) -> CostAssignment:
    """A cost in [0, 1] for every asked category (matched case-insensitively, returned under the
    caller's own names); extra names are dropped with a warning, contradicting duplicates refused."""
    raw = data.get("costs") if isinstance(data, dict) else None
    if isinstance(raw, dict):  # {"grass": 0.2, ...} or {"grass": {"cost": .., "reason": ..}}
        raw = [{**(v if isinstance(v, dict) else {"cost": v}), "category": k} for k, v in raw.items()]
    ans = validate(answers.CostsAnswer, {"costs": raw})
    got: dict[str, answers.CostItem] = {}
    for item in ans.costs:
        if item.category in got and got[item.category].cost != item.cost:
            raise InvalidAnswer(f"two different costs for {item.category!r}")
        got[item.category] = item
    asked = {" ".join(str(c).strip().lower().split()): str(c) for c in categories}
    missing = [c for c in asked if c not in got]
    if missing:
        raise InvalidAnswer(f"no cost given for {missing[:10]}")
    extra = sorted(set(got) - set(asked))
    warnings = [f"dropped costs for categories that were not asked: {extra[:10]}"] if extra else []
    costs = [CategoryCost(category=name.strip()[:60] or key, cost=got[key].cost, reason=got[key].reason[:300])
             for key, name in asked.items()]
    return CostAssignment(costs=costs, warnings=warnings)


def parse_target(data: dict[str, Any]) -> NavigationTarget:
    """``{"goal": {...} | null, "through": [...], "avoid": [...], "cautious": bool}``."""
    ans = validate(answers.TargetAnswer, data)
    try:
        goal = None if ans.goal is None else Goal(**ans.goal.model_dump())
    except ValidationError as exc:       # the two models agree; this guards against them drifting apart
        raise InvalidAnswer(_first_error(exc)) from None
    return NavigationTarget(goal=goal, through=list(dict.fromkeys(ans.through)),
                            avoid=list(dict.fromkeys(ans.avoid)), cautious=ans.cautious)


def parse_terrain(data: dict[str, Any]) -> TerrainMatch:
    """``{"terrain": one of SIM_TERRAINS, "reason": ...}`` (case, spaces and hyphens forgiven)."""
    name = data.get("terrain") if isinstance(data, dict) else None
    if isinstance(name, str) and len(name) <= 60:
        name = name.strip().lower().replace(" ", "_").replace("-", "_")
    if name not in SIM_TERRAINS:
        raise InvalidAnswer(f"terrain must be one of {list(SIM_TERRAINS)}, got {str(name)[:40]!r}")
    ans = validate(answers.TerrainAnswer, {**data, "terrain": name})
    return TerrainMatch(terrain=ans.terrain, reason=ans.reason)


def parse_plan(data: dict[str, Any]) -> Plan:
    """``{"skills": [{"name": ..., "args": {...}}, ...]}`` or ``{"skills": [], "refusal": "..."}``.

    Each call goes through the skill registry first (its errors suggest close skill names), then the
    whole answer through the plan's answer model."""
    raw = data.get("skills") if isinstance(data, dict) else None
    if not isinstance(raw, list):
        raise InvalidAnswer('"skills" must be a list of {"name", "args"} objects')
    if len(raw) > answers.MAX_PLAN_SKILLS:
        raise InvalidAnswer(f"a plan has at most {answers.MAX_PLAN_SKILLS} skill calls")
    calls = []
    for i, item in enumerate(raw):
        if not isinstance(item, dict):
            raise InvalidAnswer(f"skills[{i}] must be an object")
        try:
            calls.append(validate_call(item.get("name"), item.get("args")))
        except SkillError as exc:
            raise InvalidAnswer(f"skills[{i}]: {exc}") from None
    cleaned = {"skills": [c.to_dict() for c in calls], "refusal": data.get("refusal")}
    ans = validate(answers.plan_answer(tuple(SKILLS)), cleaned)
    refusal = ans.refusal.strip() if ans.refusal and ans.refusal.strip() else None
    if not calls and refusal is None:
        refusal = "no skill matches the instruction"
    return Plan(skills=calls, refusal=refusal)


def finite_number(value: Any) -> float | None:
    """``value`` as a finite float when it is a JSON number (an int of at most 15 digits or a finite
    float), else None: booleans, strings (``"0.5"``) and everything else are not numbers."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return float(value) if abs(value) < 10 ** MAX_INT_DIGITS else None
    if isinstance(value, float) and math.isfinite(value):
        return value
    return None
