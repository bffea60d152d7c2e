"""Typed results of every reasoner question (pydantic models), shared by all backends.

Numeric behaviour values and levels come from :mod:`quadrupedgpt.behavior` (the one range table).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from quadrupedgpt.behavior import NUMERIC_PARAMS, PARAM_SPECS, BehaviorParams, Gait, Level
from quadrupedgpt.reasoning.answers import Name, Ordinal
from quadrupedgpt.skills.registry import SkillCall
from quadrupedgpt.terrain.registry import TERRAIN_NAMES

#: The benchmark terrains that ``match_sim_terrain`` may answer: the terrain package's registry.
SIM_TERRAINS: tuple[str, ...] = TERRAIN_NAMES
FallbackPolicy = Literal["medium", "full"]


class RangeLocation(BaseModel):
    """A level per numeric behaviour parameter and a gait (the "Location" of LSS).

    ``levels`` always holds all five parameters. Where the answer was missing, unknown or
    contradictory for a parameter, ``fallback`` names it with the reason, its level is ``medium``,
    and :meth:`ranges` gives either the medium range or the full range for it (``policy``).
    """

    model_config = ConfigDict(frozen=True)

    levels: dict[str, Level]
    gait: Gait = Gait.TROT
    fallback: dict[str, str] = Field(default_factory=dict)
    reason: str = ""
    warnings: list[str] = Field(default_factory=list)

    @field_validator("levels")
    @classmethod
    def _all_params(cls, v: dict[str, Level]) -> dict[str, Level]:
        if set(v) != set(NUMERIC_PARAMS):
            raise ValueError(f"levels must name exactly {list(NUMERIC_PARAMS)}, got {sorted(v)}")
        return v

    def ranges(self, policy: FallbackPolicy = "full") -> dict[str, tuple[float, float]]:
        """Value range per parameter; fell-back parameters get the medium or the full range."""
        out = {}
        for name, level in self.levels.items():
            spec = PARAM_SPECS[name]
            out[name] = spec.full_range if (name in self.fallback and policy == "full") \
                else spec.level_range(level)
        return out

    def midpoints(self) -> BehaviorParams:
        """Every parameter at the middle of its located level."""
        mids = {n: round(sum(PARAM_SPECS[n].level_range(lv)) / 2, 6) for n, lv in self.levels.items()}
        return BehaviorParams(gait=self.gait, **mids)


class ParamPrediction(BaseModel):
    """Numeric behaviour parameters ("Auto", "Auto+prior"), always inside the range table."""

    model_config = ConfigDict(frozen=True)

    values: dict[str, float]
    gait: Gait = Gait.TROT
    prior: bool = False
    fallback: dict[str, str] = Field(default_factory=dict)
    reason: str = ""
    warnings: list[str] = Field(default_factory=list)

    @field_validator("values")
    @classmethod
    def _in_table(cls, v: dict[str, float]) -> dict[str, float]:
        if set(v) != set(NUMERIC_PARAMS):
            raise ValueError(f"values must name exactly {list(NUMERIC_PARAMS)}")
        BehaviorParams(**v)  # raises ConfigError (a ValueError) when a value is out of the table
        return v

    @property
    def params(self) -> BehaviorParams:
        return BehaviorParams(gait=self.gait, **self.values)


class CategoryList(BaseModel):
    """Object and terrain names seen in a view."""

    objects: list[str] = Field(default_factory=list)
    terrains: list[str] = Field(default_factory=list)

    @property
    def all(self) -> list[str]:
        return list(dict.fromkeys(self.terrains + self.objects))


class CategoryCost(BaseModel):
    """A traversal cost in [0, 1] (1 = never traverse) with a short reason."""

    category: str = Field(min_length=1, max_length=60)
    cost: float = Field(ge=0.0, le=1.0, allow_inf_nan=False)
    reason: str = Field(default="", max_length=300)


#: with caution asked for, a category at least this costly is not walked at all
CHALLENGING_COST = 0.3


def cautious_cost(cost: float) -> float:
    """A traversal cost when the user asks for caution ("safely", "carefully"): challenging ground
    (cost >= :data:`CHALLENGING_COST`) becomes 1, milder ground (0 < cost) doubles."""
    if cost >= CHALLENGING_COST:
        return 1.0
    return min(1.0, 2.0 * cost) if cost > 0 else cost


class CostAssignment(BaseModel):
    """Costs for every category asked about."""

    costs: list[CategoryCost]
    warnings: list[str] = Field(default_factory=list)

    def as_dict(self) -> dict[str, float]:
        return {c.category: c.cost for c in self.costs}


class Goal(BaseModel):
    """A navigation target: a category plus attributes (colour, ordinal, a nearby reference).

    - ``category``: what to reach ("clothes", "chair").
    - ``color``: its colour, or None.
    - ``ordinal``: which of the matching instances: they are counted by their distance from the robot
      where the walk starts, nearest first; 1 = the first (nearest), 2 = the second, ..., -1 = the
      last (farthest). None: any instance (the navigation side picks). "The second red chair" counts
      only the red chairs.
    - ``near``: a reference category the target is by ("the clothes nearest the bed", "the ball
      closest to the sofa", "the chair next to the table"): of the matching instances, the one
      nearest to an instance of ``near`` on the map. With an ordinal too, the ordinal counts the
      matching instances by their distance from the nearest ``near`` instance instead ("the second
      clothes nearest the bed").
    - ``attributes``: other words (sizes, other relations such as "behind door"), plain names.
    - ``phrase``: the words the goal was read from (for messages only).

    Strict types, no other keys; category, colour, near and attributes are plain names
    (:func:`~.answers.clean_name`)."""

    model_config = ConfigDict(strict=True, extra="forbid")

    category: Name
    color: Name | None = None
    ordinal: Ordinal | None = None                       # 1 = first (nearest the robot), 2 = second, -1 = last
    near: Name | None = None                             # reference category: the one nearest a <near>
    attributes: list[Name] = Field(default_factory=list, max_length=10)
    phrase: str = Field(default="", max_length=120)


_ORDINAL_WORDS = {1: "first", 2: "second", 3: "third", 4: "fourth", 5: "fifth", 6: "sixth", -1: "last"}


def goal_text(goal: Mapping[str, Any] | None) -> str:
    """A goal (as in a navigate_to's arguments) in a few words: ``big red clothes #2 near bed``
    (``#-1`` is the last); ``none`` for no goal."""
    if not goal:
        return "none"
    words = list(goal.get("attributes") or []) + [goal.get("color"), goal.get("category")]
    if goal.get("ordinal"):
        words.append(f"#{goal['ordinal']}")
    if goal.get("near"):
        words.append(f"near {goal['near']}")
    return " ".join(str(w) for w in words if w)


def goal_words(goal: Mapping[str, Any]) -> str:
    """A goal as an English noun phrase that the offline reader reads back to the same goal:
    ``the second big red clothes nearest the bed``."""
    ordinal = goal.get("ordinal")
    words = ["the", _ORDINAL_WORDS.get(ordinal) or (f"{ordinal}th" if ordinal else None),
             *[a for a in goal.get("attributes") or [] if " " not in a], goal.get("color"), goal.get("category")]
    words += [a for a in goal.get("attributes") or [] if " " in a]       # "behind door"
    if goal.get("near"):
        words += ["nearest the", goal["near"]]
    return " ".join(str(w) for w in words if w)


class NavigationTarget(BaseModel):
    """What ``parse_goal`` returns: the goal and the categories (plain names) to go through or avoid."""

    model_config = ConfigDict(strict=True)

    goal: Goal | None = None
    through: list[Name] = Field(default_factory=list, max_length=20)
    avoid: list[Name] = Field(default_factory=list, max_length=20)
    cautious: bool = False


class TerrainMatch(BaseModel):
    """The benchmark terrain closest to a described (or seen) real scene."""

    terrain: str
    reason: str = ""

    @field_validator("terrain")
    @classmethod
    def _known(cls, v: str) -> str:
        if v not in SIM_TERRAINS:
            raise ValueError(f"terrain must be one of {list(SIM_TERRAINS)}")
        return v


class Plan(BaseModel):
    """An ordered list of validated skill calls, or a refusal with its reason."""

    skills: list[SkillCall] = Field(default_factory=list)
    refusal: str | None = None
    warnings: list[str] = Field(default_factory=list)

    def to_json_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"skills": [s.to_dict() for s in self.skills]}
        if self.refusal:
            out["refusal"] = self.refusal
        if self.warnings:
            out["warnings"] = list(self.warnings)
        return out
