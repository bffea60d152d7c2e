"""JSON schemas of the answers, sent as ``response_format`` (or written into the prompt): each one is
generated from its answer model in :mod:`~quadrupedgpt.reasoning.answers`, which also validates it."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

from quadrupedgpt.reasoning import answers
from quadrupedgpt.skills.registry import SkillSpec


@cache
def _schema(model: type) -> dict[str, Any]:
    return answers.answer_schema(model)


def _copy(schema: dict[str, Any]) -> dict[str, Any]:
    import copy

    return copy.deepcopy(schema)


def ranges_schema() -> dict[str, Any]:
    return _copy(_schema(answers.RangesAnswer))


def params_schema() -> dict[str, Any]:
    return _copy(_schema(answers.ParamsAnswer))


def categories_schema() -> dict[str, Any]:
    return _copy(_schema(answers.CategoriesAnswer))


def costs_schema() -> dict[str, Any]:
    return _copy(_schema(answers.CostsAnswer))


def goal_schema() -> dict[str, Any]:
    return _copy(_schema(answers.TargetAnswer))


def terrain_schema() -> dict[str, Any]:
    return _copy(_schema(answers.TerrainAnswer))


def plan_schema(skills: Sequence[SkillSpec]) -> dict[str, Any]:
    return _copy(_schema(answers.plan_answer(answers.skill_names(skills))))
