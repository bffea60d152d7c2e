"""Turning untrusted LMM text into typed answers.

Every function here either returns a valid model or raises :class:`InvalidAnswer` (a
:class:`~quadrupedgpt.errors.ReasonerError`) whose message is short enough to feed back to the LMM.
Nothing is ever evaluated: JSON is read with :func:`json.loads` only, and NaN/Infinity are refused.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from typing import Any

from pydantic import ValidationError

from quadrupedgpt.errors import ReasonerError, SkillError
from quadrupedgpt.reasoning.models import (
    SIM_TERRAINS,
    CategoryCost,
    CategoryList,
    CostAssignment,
    NavigationTarget,
    Plan,
    TerrainMatch,
)
from quadrupedgpt.skills.registry import validate_call

MAX_ANSWER_CHARS = 64_000
_FENCE = re.compile(r"```(?:json)?\s*(.*?)```", re.DOTALL)


class InvalidAnswer(ReasonerError):
    """An LMM answer that is not valid JSON of the expected shape, or fails a domain check."""


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not allowed")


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
            value = json.loads(cand, parse_constant=_no_constants)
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
    return f"{loc}: {err.get('msg', 'invalid')}"


def _clean_name(value: Any, what: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise InvalidAnswer(f"{what} must be a non-empty string, got {value!r:.60}")
    name = " ".join(value.strip().lower().split())
    if len(name) > 60 or not re.fullmatch(r"[a-z0-9][a-z0-9 '\-_/]*", name):
        raise InvalidAnswer(f"{what} {name[:60]!r} is not a plain category name")
    return name


def parse_categories(data: dict[str, Any]) -> CategoryList:
    """``{"objects": [...], "terrains": [...]}`` with plain, de-duplicated names."""
    out: dict[str, list[str]] = {}
    for key in ("objects", "terrains"):
        items = data.get(key, [])
        if not isinstance(items, list) or len(items) > 50:
            raise InvalidAnswer(f"{key} must be a list of at most 50 names")
        out[key] = list(dict.fromkeys(_clean_name(v, f"{key} entry") for v in items))
    if not out["objects"] and not out["terrains"]:
        raise InvalidAnswer("no categories listed")
    return CategoryList(**out)


def parse_costs(data: dict[str, Any], categories: Sequence[str]) -> CostAssignment:
    """A cost in [0, 1] for every asked category (matched case-insensitively, returned under the
    caller's own names); extra names are dropped with a warning."""
    raw = data.get("costs")
    if isinstance(raw, dict):  # {"grass": 0.2, ...} or {"grass": {"cost": .., "reason": ..}}
        raw = [{"category": k, **(v if isinstance(v, dict) else {"cost": v})} for k, v in raw.items()]
    if not isinstance(raw, list):
        raise InvalidAnswer('"costs" must be a list of {"category", "cost", "reason"} objects')
    got: dict[str, CategoryCost] = {}
    for item in raw:
        if not isinstance(item, dict):
            raise InvalidAnswer("every costs entry must be an object")
        if isinstance(item.get("cost"), bool):
            raise InvalidAnswer("cost must be a number in [0, 1], not a boolean")
        try:
            cc = CategoryCost.model_validate(
                {**item, "category": _clean_name(item.get("category"), "category")})
        except ValidationError as exc:
            raise InvalidAnswer(f"costs entry {item.get('category')!r:.40}: {_first_error(exc)}") from None
        got[cc.category] = cc
    asked = {" ".join(str(c).strip().lower().split()): str(c) for c in categories}
    missing = [c for c in asked if c not in got]
    if missing:
        raise InvalidAnswer(f"no cost given for {missing}")
    extra = sorted(set(got) - set(asked))
    warnings = [f"dropped costs for categories that were not asked: {extra}"] if extra else []
    costs = [got[key].model_copy(update={"category": name.strip()[:60] or key}) for key, name in asked.items()]
    return CostAssignment(costs=costs, warnings=warnings)


def parse_target(data: dict[str, Any]) -> NavigationTarget:
    """``{"goal": {...} | null, "through": [...], "avoid": [...], "cautious": bool}``."""
    try:
        target = NavigationTarget.model_validate(data, strict=False)
    except ValidationError as exc:
        raise InvalidAnswer(_first_error(exc)) from None
    clean = {k: [_clean_name(v, k) for v in getattr(target, k)] for k in ("through", "avoid")}
    goal = target.goal
    if goal is not None:
        goal = goal.model_copy(update={"category": _clean_name(goal.category, "goal.category")})
    return target.model_copy(update={**clean, "goal": goal})


def parse_terrain(data: dict[str, Any]) -> TerrainMatch:
    """``{"terrain": one of SIM_TERRAINS, "reason": ...}``."""
    name = data.get("terrain")
    if isinstance(name, str):
        name = name.strip().lower().replace(" ", "_").replace("-", "_")
    if name not in SIM_TERRAINS:
        raise InvalidAnswer(f"terrain must be one of {list(SIM_TERRAINS)}, got {str(name)[:40]!r}")
    reason = data.get("reason", "")
    return TerrainMatch(terrain=name, reason=reason if isinstance(reason, str) else "")


def parse_plan(data: dict[str, Any]) -> Plan:
    """``{"skills": [{"name": ..., "args": {...}}, ...]}`` or ``{"skills": [], "refusal": "..."}``."""
    raw = data.get("skills")
    if not isinstance(raw, list):
        raise InvalidAnswer('"skills" must be a list of {"name", "args"} objects')
    if len(raw) > 30:
        raise InvalidAnswer("a plan has at most 30 skill calls")
    calls = []
    for i, item in enumerate(raw):
        if not isinstance(item, dict):
            raise InvalidAnswer(f"skills[{i}] must be an object")
        try:
            calls.append(validate_call(item.get("name"), item.get("args")))
        except SkillError as exc:
            raise InvalidAnswer(f"skills[{i}]: {exc}") from None
    refusal = data.get("refusal")
    refusal = refusal.strip()[:300] if isinstance(refusal, str) and refusal.strip() else None
    if not calls and refusal is None:
        refusal = "no skill matches the instruction"
    return Plan(skills=calls, refusal=refusal)


def finite_number(value: Any) -> float | None:
    """``value`` as a finite float, or None (booleans and strings that are not numbers give None)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, str):
        try:
            value = float(value.strip())
        except ValueError:
            return None
    if isinstance(value, (int, float)) and math.isfinite(float(value)):
        return float(value)
    return None
